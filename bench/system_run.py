#!/usr/bin/python3
"""One whole-system run for bench_system: roscore + stub simulator + N drone stacks, clock free-running.

Starts simulation.launch on a free port with real_time_factor 0 (as fast as the machine allows) and the cameras in
lockstep with the drones' BlobDet (a frame waits until the drone answered the previous one), takes every drone
off, switches them to search mode on the automatic circle, then measures a fixed simulated time: wall time, the
CPU time (utime + stime from /proc/<pid>/stat) of every process, the frames answered, the control ticks and the
pipeline latency per stage (image -> detection -> goal -> reference, the shared estimate beside the goal;
tools.metrics.pipeline_delays). With
--profile DIR it also samples every stub_sim and manager process with py-spy during the window and writes the
per-stage breakdown. Prints one JSON object on stdout. Run with the ROS interpreter from a sourced workspace.
"""

import argparse
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE_DIR = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from stage_breakdown import aggregate_raw  # noqa: E402

from perception_formation.tools.metrics import (  # noqa: E402
    PIPELINE_STAGES,
    acquisition_split,
    pipeline_delays,
    pooled_latency_ms,
)

DEFAULT_WORLD = os.path.join(PACKAGE_DIR, "config", "worlds", "grass_plane_color_boxes.yaml")
#: Spawns added to the default world's eight when more drones fly (clear of the others and of the objects).
EXTRA_SPAWNS = [[-9.0, 0.0, 0.0], [9.0, 0.0, 0.0], [-9.0, -6.0, 0.0], [9.0, -6.0, 0.0], [0.0, -9.0, 0.0]]
CLK_TCK = os.sysconf("SC_CLK_TCK")
TAKEOFF_HEIGHT = 2.0
#: Simulated seconds of search before the measurement window opens (the optimisers' start-up transient).
SETTLE_SIM_S = 2.0


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def world_file(n, directory):
    """The default world, with spawns added when it has fewer than n."""
    with open(DEFAULT_WORLD) as handle:
        world = yaml.safe_load(handle)
    world["spawns"] = (world["spawns"] + EXTRA_SPAWNS)[:n] if n > len(world["spawns"]) else world["spawns"]
    if len(world["spawns"]) < n:
        raise ValueError("at most %d drones in the benchmark world" % (len(world["spawns"])))
    path = os.path.join(directory, "world_n%d.yaml" % n)
    with open(path, "w") as handle:
        yaml.safe_dump(world, handle)
    return path


def process_tree(root):
    """{pid: ppid} of every process, then the pids below root."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open("/proc/%s/stat" % entry) as handle:
                    fields = handle.read().rsplit(")", 1)[1].split()
                parents[int(entry)] = int(fields[1])
            except (OSError, IndexError):
                continue
    below, frontier = set(), {root}
    while frontier:
        children = {pid for pid, ppid in parents.items() if ppid in frontier and pid not in below}
        below |= children
        frontier = children
    return below


def process_name(pid):
    """'stub_sim', 'uav1/pf_manager', 'rosmaster', ... from a ROS process's command line."""
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as handle:
            argv = handle.read().decode(errors="replace").split("\0")
    except OSError:
        return None
    name = ns = None
    for arg in argv:
        if arg.startswith("__name:="):
            name = arg.split(":=", 1)[1]
        elif arg.startswith("__ns:="):
            ns = arg.split(":=", 1)[1].strip("/")
    if name and not ns:
        try:
            with open("/proc/%d/environ" % pid, "rb") as handle:
                env = dict(e.split("=", 1) for e in handle.read().decode(errors="replace").split("\0") if "=" in e)
            ns = env.get("ROS_NAMESPACE", "").strip("/")
        except OSError:
            pass
    if name:
        return "%s/%s" % (ns, name) if ns else name
    if any(os.path.basename(a) == "rosmaster" for a in argv):
        return "rosmaster"
    return None


def cpu_seconds(pid):
    """(user, system) CPU seconds of a process."""
    with open("/proc/%d/stat" % pid) as handle:
        fields = handle.read().rsplit(")", 1)[1].split()
    return int(fields[11]) / CLK_TCK, int(fields[12]) / CLK_TCK


def ros_processes(root):
    found = {}
    for pid in process_tree(root):
        name = process_name(pid)
        if name:
            found[name] = pid
    return found


class System:
    """roslaunch simulation.launch in its own process group on its own master."""

    def __init__(self, n, workdir, extra_sim_params, rtf=0.0):
        self.n = n
        self.uavs = ["uav%d" % (i + 1) for i in range(n)]
        self.port = free_port()
        self.workdir = workdir
        sim_config = os.path.join(workdir, "sim.yaml")
        with open(sim_config, "w") as handle:
            yaml.safe_dump(dict({"lockstep": rtf == 0.0}, **extra_sim_params), handle)
        team_config = os.path.join(workdir, "team.yaml")
        with open(team_config, "w") as handle:  # the circle search the figures were measured in (default: coverage)
            yaml.safe_dump({"motion_optimizer": {"search_mode": "circle"}}, handle)
        self.cmd = [
            "roslaunch",
            "-p",
            str(self.port),
            "perception_formation",
            "simulation.launch",
            "uav_names:=[%s]" % ",".join(self.uavs),
            "world:=%s" % world_file(n, workdir),
            "rtf:=%g" % rtf,
            "sim_config:=%s" % sim_config,
            "custom_config:=%s" % team_config,
        ]
        self.log = open(os.path.join(workdir, "launch.log"), "w")
        self.process = None

    def start(self):
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % self.port
        env["ROS_LOG_DIR"] = os.path.join(self.workdir, "ros_log")
        self.process = subprocess.Popen(
            self.cmd, env=env, stdout=self.log, stderr=subprocess.STDOUT, preexec_fn=os.setsid
        )

    def wait_for_sim_time(self, timeout):
        import rosgraph

        master = rosgraph.Master("/bench_wait")
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError("simulation.launch exited, see %s" % self.log.name)
            try:
                if master.getParam("/use_sim_time"):
                    return
            except Exception:  # master not up yet
                pass
            time.sleep(0.2)
        raise RuntimeError("no master with /use_sim_time within %.0f s" % timeout)

    def stop(self):
        if self.process is not None and self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGINT)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        self.log.close()


class Counters:
    """Detections (answered frames), references (control ticks), the height of every drone, and, while
    `tracing`, each drone's pipeline messages (stamp and receive time) for metrics.pipeline_delays."""

    def __init__(self, rospy, uavs):
        from mrs_msgs.msg import ReferenceStamped
        from nav_msgs.msg import Odometry

        from perception_formation.msg import CentroidEstimate, DetectionArray, FormationGoal

        self.rospy = rospy
        self.height = {}
        self.detections = {u: 0 for u in uavs}
        self.references = {u: 0 for u in uavs}
        self.tracing = False
        self.images = {u: [] for u in uavs}
        self.trace = {u: {stage: ([], []) for stage in PIPELINE_STAGES} for u in uavs}
        self.subs = []
        for u in uavs:
            self.subs += [
                rospy.Subscriber("/%s/odometry/odom_main" % u, Odometry, self._on_odom, callback_args=u, queue_size=1),
                rospy.Subscriber(
                    "/%s/blob_det/detections" % u, DetectionArray, self._on_detections, callback_args=u, queue_size=50
                ),
                rospy.Subscriber(
                    "/%s/motion_optimizer/reference" % u, ReferenceStamped, self._on_ref, callback_args=u, queue_size=50
                ),
            ]
            self.subs += [
                rospy.Subscriber(
                    "/%s/sens_fuse/%s" % (u, stage), kind, self._on_stage, callback_args=(u, stage), queue_size=50
                )
                for stage, kind in (("estimate", CentroidEstimate), ("goal", FormationGoal))
            ]

    def _record(self, uav, stage, msg):
        if self.tracing:
            stamps, receive = self.trace[uav][stage]
            stamps.append(msg.header.stamp.to_sec())
            receive.append(self.rospy.get_time())

    def _on_odom(self, msg, uav):
        self.height[uav] = msg.pose.pose.position.z

    def _on_detections(self, msg, uav):
        self.detections[uav] += 1
        self._record(uav, "detection", msg)
        if self.tracing and msg.detections:
            self.images[uav].append(msg.header.stamp.to_sec())

    def _on_stage(self, msg, args):
        if msg.valid:  # an invalid estimate or goal is stamped now and carries no image
            self._record(args[0], args[1], msg)

    def _on_ref(self, msg, uav):
        self.references[uav] += 1
        self._record(uav, "reference", msg)

    def pipeline_latency(self):
        """Per stage, over all drones: p50/p99 [ms] from an image with detections to the stage carrying it, for the
        images after each drone's first valid goal (metrics.acquisition_split) and for all of them; and each
        drone's acquisition [s] (first image with objects -> first valid goal)."""
        operating, everything, acquisition = [], [], {}
        for u in self.images:
            kept, acquisition[u] = acquisition_split(self.images[u], *self.trace[u]["goal"])
            operating.append(pipeline_delays(kept, self.trace[u]))
            everything.append(pipeline_delays(self.images[u], self.trace[u]))
        return {
            "pipeline_latency_ms": pooled_latency_ms(operating),
            "pipeline_latency_ms_with_acquisition": pooled_latency_ms(everything),
            "acquisition_s": acquisition,
        }


def call_all(rospy, uavs, service, kind, *request):
    for u in uavs:
        name = "/%s/%s" % (u, service)
        rospy.wait_for_service(name, timeout=120.0)
        resp = rospy.ServiceProxy(name, kind)(*request)
        if hasattr(resp, "success") and not resp.success:
            raise RuntimeError("%s refused by %s: %s" % (service, u, resp.message))


def wait_sim(rospy, condition, wall_timeout, what):
    deadline = time.time() + wall_timeout
    while not condition():
        if time.time() > deadline:
            raise RuntimeError("timeout waiting for %s" % what)
        time.sleep(0.02)


def start_profilers(py_spy, processes, directory, rate, gil=False):
    os.makedirs(directory, exist_ok=True)
    profilers = {}
    for name, pid in processes.items():
        if name in ("rosmaster", "rosout"):
            continue
        out = os.path.join(directory, "%s.txt" % name.replace("/", "_"))
        cmd = [py_spy, "record", "--nonblocking", "--format", "raw", "--rate", str(rate), "-o", out, "--pid", str(pid)]
        cmd += ["--gil"] if gil else []
        log = open(out + ".log", "w")
        profilers[name] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), out)
    return profilers


def stop_profilers(profilers):
    outputs = {}
    for proc, _out in profilers.values():
        proc.send_signal(signal.SIGINT)
    for name, (proc, out) in profilers.items():
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
        outputs[name] = out
    return outputs


def measure(args):
    workdir = tempfile.mkdtemp(prefix="pf_bench_n%d_" % args.uavs)
    extra = json.loads(args.sim_params) if args.sim_params else {}
    system = System(args.uavs, workdir, extra, args.rtf)
    system.start()
    try:
        system.wait_for_sim_time(args.timeout)  # roslaunch alone can take minutes on a loaded machine
        import rospy
        from geometry_msgs.msg import Point
        from std_srvs.srv import Trigger

        from perception_formation.msg import MotionState
        from perception_formation.srv import SetFlag, SetFlagRequest, SetMode, SetSearchCircle

        rospy.init_node("bench_system", disable_signals=True)
        counters = Counters(rospy, system.uavs)
        call_all(rospy, system.uavs, "uav_manager/takeoff", Trigger)
        wait_sim(
            rospy,
            lambda: len(counters.height) == args.uavs and min(counters.height.values()) > TAKEOFF_HEIGHT,
            args.timeout,
            "takeoff",
        )
        call_all(rospy, system.uavs, "motion_optimizer/set_search_circle", SetSearchCircle, True, 2.0, False, Point())
        call_all(rospy, system.uavs, "motion_optimizer/set_mode", SetMode, MotionState.MODE_SEARCHING)
        for flag in (SetFlagRequest.FLAG_IGNORE, SetFlagRequest.FLAG_AUTOMATIC, SetFlagRequest.FLAG_MOTION):
            call_all(rospy, system.uavs, "motion_optimizer/set_flag", SetFlag, flag, True)
        settle = rospy.get_time() + SETTLE_SIM_S
        wait_sim(rospy, lambda: rospy.get_time() >= settle, args.timeout, "the settling time")
        processes = ros_processes(system.process.pid)
        profilers = start_profilers(args.py_spy, processes, args.profile, args.rate, args.gil) if args.profile else {}
        cpu0 = {name: cpu_seconds(pid) for name, pid in processes.items()}
        det0, ref0 = dict(counters.detections), dict(counters.references)
        counters.tracing = True
        wall0, sim0 = time.monotonic(), rospy.get_time()
        end = sim0 + args.sim_seconds
        wait_sim(rospy, lambda: rospy.get_time() >= end, args.timeout, "the measurement window")
        wall1, sim1 = time.monotonic(), rospy.get_time()
        cpu1 = {}
        for name, pid in list(processes.items()):
            try:
                cpu1[name] = cpu_seconds(pid)
            except OSError:  # exited during the window (diagnostic_aggregator's bond breaks under heavy load)
                print("   (%s exited during the measurement; left out)" % name, file=sys.stderr)
                del processes[name]
        det1, ref1 = dict(counters.detections), dict(counters.references)
        counters.tracing = False
        outputs = stop_profilers(profilers)
        sim = sim1 - sim0
        frames_expected = args.camera_rate * sim
        result = {
            "uavs": args.uavs,
            "sim_s": sim,
            "wall_s": wall1 - wall0,
            "rtf": sim / (wall1 - wall0),
            "cpu_per_sim_s": {
                name: {
                    "user": (cpu1[name][0] - cpu0[name][0]) / sim,
                    "system": (cpu1[name][1] - cpu0[name][1]) / sim,
                }
                for name in processes
            },
            "frames_answered_fraction": sum(det1[u] - det0[u] for u in system.uavs) / (frames_expected * args.uavs),
            "control_ticks_per_sim_s": sum(ref1[u] - ref0[u] for u in system.uavs) / (sim * args.uavs),
        }
        result.update(counters.pipeline_latency())
        if args.trace:
            with open(args.trace, "w") as handle:
                json.dump({"images": counters.images, "stages": counters.trace}, handle)
        if outputs:
            result["stages"] = {}
            for name, path in outputs.items():
                if name not in cpu1:
                    continue
                cpu = sum(cpu1[name]) - sum(cpu0[name])
                shares = aggregate_raw(path)
                result["stages"][name] = {stage: share * cpu / sim for stage, share in shares.items()}
        return result
    finally:
        system.stop()


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--uavs", type=int, default=3)
    parser.add_argument("--sim-seconds", type=float, default=20.0)
    parser.add_argument("--timeout", type=float, default=600.0, help="wall seconds for each phase")
    parser.add_argument("--camera-rate", type=float, default=30.0)
    parser.add_argument("--profile", help="directory for py-spy's raw profiles (off when not given)")
    parser.add_argument("--py-spy", default="py-spy")
    parser.add_argument("--rate", type=int, default=25, help="py-spy samples per second")
    parser.add_argument("--gil", action="store_true", help="py-spy samples only the thread holding the GIL")
    parser.add_argument(
        "--rtf",
        type=float,
        default=0.0,
        help="0: free-running with lockstep cameras (the benchmark); > 0: clock paced at this real-time factor, "
        "without lockstep, so that two commits are compared at the same message rates whatever the machine's load",
    )
    parser.add_argument("--trace", help="JSON file for every drone's image stamps and pipeline messages")
    parser.add_argument("--sim-params", default="", help="JSON of extra stub_sim parameters")
    args = parser.parse_args(argv)
    for option, value, ok, need in (
        ("--uavs", args.uavs, args.uavs >= 1, ">= 1"),
        ("--sim-seconds", args.sim_seconds, math.isfinite(args.sim_seconds) and args.sim_seconds > 0, "finite and > 0"),
        ("--timeout", args.timeout, math.isfinite(args.timeout) and args.timeout > 0, "finite and > 0"),
        ("--camera-rate", args.camera_rate, math.isfinite(args.camera_rate) and args.camera_rate > 0, "finite and > 0"),
        ("--rate", args.rate, args.rate >= 1, ">= 1"),
        ("--rtf", args.rtf, math.isfinite(args.rtf) and args.rtf >= 0, "finite and >= 0"),
    ):
        if not ok:
            parser.error("%s must be %s, got %r" % (option, need, value))
    if args.profile and shutil.which(args.py_spy) is None:
        parser.error(
            "--profile needs py-spy: %r is not an executable (make bench installs one into "
            ".catkin_ws/tools-venv/bin/py-spy; pass --py-spy PATH)" % args.py_spy
        )
    print(json.dumps(measure(args)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
