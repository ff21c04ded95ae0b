"""The mission's processes: roslaunch (with its own roscore on a free port) and rosbag record.

Each runs in its own process group so that stopping it with SIGINT reaches every child (nodes, the master, the
recorder's writer) and nothing outlives the mission; a process that ignores SIGINT is killed after a timeout.
Each also gets SIGINT when the process that started it dies, even by SIGKILL: a mission killed by a test's timeout
must not leave its recorder or its simulation running without it.
"""

import ctypes
import json
import os
import signal
import socket
import subprocess
import time


def free_port():
    """A TCP port on the loopback interface that nothing listens on at the moment."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


_PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: Seconds the recorder gets to close its bag; whoever stops a mission must wait longer than this.
RECORDER_STOP_TIMEOUT = 30.0


def _libc_prctl():
    """libc's prctl, looked up once here: a preexec_fn of a process with threads must not load libraries."""
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (AttributeError, OSError):
        return None


_PRCTL = _libc_prctl()


def own_group_ending_with_parent():
    """preexec_fn for Popen: a new process group (session), SIGINT back to its default action, and SIGINT when the
    thread that started it ends, the parent's death by SIGKILL included (Linux; elsewhere only the group). Start it
    from the main thread. A shell starts background jobs with SIGINT ignored, and Python keeps an ignored SIGINT:
    started from a CI job, the process would otherwise ignore both this signal and stop_process_group's."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, signal.SIGINT)


def stop_process_group(process, timeout):
    """SIGINT to the process group of `process`, SIGKILL after `timeout` [s]; nothing if it has exited."""
    if process is None or process.poll() is not None:
        return
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def roslaunch_command(port, package, launch_file, launch_args):
    """roslaunch of `package`'s `launch_file` with its own master on `port`; launch_args = {name: value}."""
    cmd = ["roslaunch", "-p", str(port), "--screen", package, launch_file]
    return cmd + ["%s:=%s" % (name, value) for name, value in launch_args.items()]


class SystemLauncher:
    """Starts roscore + a launch file on a free port in its own process group, and stops it.

    `configs` = {launch argument: (file name, parameters)}: each is written to that file in `out_dir` and its path
    passed as that launch argument (e.g. the simulator's fault parameters as `sim_config`).
    """

    def __init__(self, out_dir, package, launch_file, launch_args, configs):
        self.out_dir = out_dir
        self.package = package
        self.launch_file = launch_file
        self.launch_args = dict(launch_args)
        self.configs = dict(configs)
        self.port = free_port()
        self.process = None
        self.log = None

    def start(self):
        """Start roslaunch, and point this process' ROS_MASTER_URI at its master."""
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = "http://localhost:%d" % self.port
        env["ROS_LOG_DIR"] = os.path.join(self.out_dir, "ros_log")
        os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
        launch_args = dict(self.launch_args)
        for name, (file_name, params) in self.configs.items():
            path = os.path.join(self.out_dir, file_name)
            with open(path, "w") as handle:
                json.dump(params, handle)  # JSON is YAML
            launch_args[name] = path
        cmd = roslaunch_command(self.port, self.package, self.launch_file, launch_args)
        self.log = open(os.path.join(self.out_dir, "launch.log"), "w")
        print("[mission] starting: %s (log: %s)" % (" ".join(cmd), self.log.name), flush=True)
        self.process = subprocess.Popen(
            cmd, env=env, stdout=self.log, stderr=subprocess.STDOUT, preexec_fn=own_group_ending_with_parent
        )

    def wait_for_sim_time(self, timeout):
        """Block until the master runs and /use_sim_time is set: rospy reads it once, in init_node."""
        import rosgraph

        master = rosgraph.Master("/mission_wait")
        deadline = time.time() + timeout
        while time.time() < deadline:
            if not self.alive():
                raise RuntimeError("%s exited, see %s" % (self.launch_file, self.log.name))
            try:
                if master.getParam("/use_sim_time"):
                    return
            except Exception:  # master not up yet, or the parameter not set yet
                pass
            time.sleep(0.2)
        raise RuntimeError("no ROS master with /use_sim_time within %.0f s, see %s" % (timeout, self.log.name))

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def stop(self):
        if self.process is None:
            return
        stop_process_group(self.process, timeout=20)
        self.log.close()


class BagRecorder:
    """rosbag record of the given topics into `path`, closed cleanly with SIGINT."""

    def __init__(self, path, topics):
        self.path = path
        self.topics = list(topics)
        self.process = None

    def start(self):
        cmd = ["rosbag", "record", "--quiet", "-O", self.path] + self.topics
        self.process = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, preexec_fn=own_group_ending_with_parent
        )

    def stop(self):
        """Stop recording and wait (up to 5 s) until rosbag has renamed `.bag.active` to the final file."""
        if self.process is None or self.process.poll() is not None:
            return
        stop_process_group(self.process, timeout=RECORDER_STOP_TIMEOUT)
        for _ in range(50):
            if os.path.exists(self.path) and not os.path.exists(self.path + ".active"):
                break
            time.sleep(0.1)
