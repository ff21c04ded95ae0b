"""tmux sessions: the simulation session starts detached, the commander window drives every drone, and killing the
session leaves no process behind; the field sessions render and refuse to start without UAV_NAME.

The simulation session runs on its own tmux socket and its own ROS master port, so it never meets another session.
Drone states are observed by a separate rospy process (this pytest process never becomes a ROS node).
"""

import json
import os
import socket
import subprocess
import sys
import threading
import time

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TMUX_DIR = os.path.join(REPO, "tmux")
WS = os.environ.get("PF_WS", os.path.join(REPO, ".catkin_ws"))
UAVS = ["uav1", "uav2"]
SEARCHING, FORM_FORMATION = 0, 1

OBSERVER = """
import json, sys, rospy
from perception_formation.msg import MotionState
rospy.init_node("pf_tmux_test_observer", anonymous=True, disable_signals=True)
def report(msg):
    print(json.dumps({"uav": msg.uav_name, "mode": msg.mode, "motion": msg.motion_enabled,
                      "ignore": msg.ignore_detections, "radius": msg.search_radius}), flush=True)
subs = [rospy.Subscriber("/%s/motion_optimizer/state" % uav, MotionState, report, queue_size=10)
        for uav in sys.argv[1:]]
rospy.spin()
"""


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _alive(pid):
    """True while the process exists and is not a zombie."""
    try:
        with open("/proc/%d/stat" % pid) as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _descendants(roots):
    """roots and every process below them (from /proc)."""
    children = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open("/proc/%s/stat" % entry) as handle:
                    ppid = int(handle.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    found, todo = set(), list(roots)
    while todo:
        pid = todo.pop()
        if pid not in found:
            found.add(pid)
            todo.extend(children.get(pid, []))
    return found


def _with_master(marker):
    """Processes whose environment names this test's ROS master (catches orphans reparented to init)."""
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != os.getpid():
            try:
                with open("/proc/%s/environ" % entry, "rb") as handle:
                    if marker in handle.read().split(b"\0") and _alive(int(entry)):
                        out.add(int(entry))
            except OSError:
                continue
    return out


class States:
    """Latest MotionState fields per drone, read from the observer's JSON lines."""

    def __init__(self, proc):
        self.latest = {}
        self.lock = threading.Lock()
        threading.Thread(target=self._read, args=(proc,), daemon=True).start()

    def _read(self, proc):
        for line in proc.stdout:
            try:
                state = json.loads(line)
            except ValueError:
                continue
            with self.lock:
                self.latest[state["uav"]] = state

    def snapshot(self):
        with self.lock:
            return {uav: dict(state) for uav, state in self.latest.items()}

    def wait(self, predicate, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            snap = self.snapshot()
            if all(uav in snap for uav in UAVS) and predicate(snap):
                return snap
            time.sleep(0.2)
        raise AssertionError("timeout waiting for %s; states: %s" % (what, self.snapshot()))


def test_simulation_session_commander_drives_every_drone_and_kill_leaves_nothing():
    port = _free_port()
    tag = "pf_test_%d" % os.getpid()
    master = "http://localhost:%d" % port
    env = dict(os.environ, ROS_MASTER_URI=master, PF_UAV_NAMES=" ".join(UAVS), PF_TMUX_SOCKET=tag, PF_TMUX_SESSION=tag)
    env.pop("TMUX", None)
    setup = os.path.join(WS, "devel", "setup.bash")
    if os.path.exists(setup):
        env["PF_SETUP"] = setup
    tmux = ["tmux", "-L", tag]
    observer = None
    try:
        start = subprocess.run(
            [os.path.join(TMUX_DIR, "simulation", "start.sh"), "--detached"],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            timeout=60,
        )
        assert start.returncode == 0, start.stdout.decode(errors="replace")
        windows = subprocess.check_output(tmux + ["list-windows", "-t", tag, "-F", "#{window_name}"]).decode().split()
        assert windows == ["roscore", "simulator"] + UAVS + ["commander", "rosbag"]

        observer = subprocess.Popen(
            [sys.executable, "-u", "-c", OBSERVER] + UAVS, env=env, stdout=subprocess.PIPE, text=True
        )
        states = States(observer)
        initial = states.wait(lambda s: True, 150, "every drone's motion_optimizer/state")

        def commander_ready():
            screen = subprocess.check_output(
                tmux + ["capture-pane", "-p", "-S", "-", "-t", tag + ":commander"]
            ).decode()
            rows = [line.lstrip("> ") for line in screen.splitlines()]
            rows = [row for row in rows if row.split()[:1] and row.split()[0] in UAVS]
            last = "\n".join(rows[-len(UAVS) :])
            return screen, "mode" in screen and len(rows) >= len(UAVS) and "no answer" not in last

        deadline = time.time() + 60
        while not commander_ready()[1]:
            assert time.time() < deadline, "commander not ready:\n" + commander_ready()[0]
            time.sleep(1.0)

        def press(key):
            subprocess.check_call(tmux + ["send-keys", "-t", tag + ":commander", key])

        assert {s["mode"] for s in initial.values()} == {SEARCHING}
        press("m")
        states.wait(lambda s: all(s[u]["mode"] == FORM_FORMATION for u in UAVS), 20, "mode form_formation on all")
        ignore = initial["uav1"]["ignore"]
        press("i")
        states.wait(lambda s: all(s[u]["ignore"] == (not ignore) for u in UAVS), 20, "ignore toggled on all")
        radius = initial["uav1"]["radius"]
        press("0")
        states.wait(lambda s: all(abs(s[u]["radius"] - (radius + 1.0)) < 1e-6 for u in UAVS), 20, "radius + 1 m")
        press("1")
        snap = states.wait(lambda s: s["uav1"]["motion"] != initial["uav1"]["motion"], 20, "uav1 motion toggled")
        assert snap["uav2"]["motion"] == initial["uav2"]["motion"], "key 1 must address uav1 only"
        screen = commander_ready()[0]
        assert "uav1 ok, uav2 ok" in screen, screen

        pane_pids = subprocess.check_output(tmux + ["list-panes", "-s", "-t", tag, "-F", "#{pane_pid}"]).split()
        server = int(subprocess.check_output(tmux + ["display-message", "-p", "-t", tag, "#{pid}"]))
        session_pids = _descendants([int(pid) for pid in pane_pids] + [server])
        assert len(session_pids) > len(UAVS) + 4, "expected roscore, simulator and drone processes"
        observer.terminate()
        observer.wait(10)
        observer = None
    finally:
        if observer is not None:
            observer.kill()
        subprocess.call(tmux + ["kill-server"], stderr=subprocess.DEVNULL)

    marker = ("ROS_MASTER_URI=" + master).encode()
    deadline = time.time() + 40
    while time.time() < deadline:
        left = {pid for pid in session_pids if _alive(pid)} | _with_master(marker)
        if not left:
            break
        time.sleep(0.5)
    described = []
    for pid in sorted(left):
        try:
            with open("/proc/%d/cmdline" % pid, "rb") as handle:
                described.append("%d %s" % (pid, handle.read().replace(b"\0", b" ").decode(errors="replace")[:120]))
        except OSError:
            pass
    assert not left, "processes left after tmux kill-server:\n" + "\n".join(described)


def _render(session_dir, **extra):
    env = dict(os.environ, **extra)
    return subprocess.run(
        ["tmuxinator", "debug", "-p", os.path.join(TMUX_DIR, session_dir, "session.yml")],
        cwd=os.path.join(TMUX_DIR, session_dir),
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=30,
    )


def test_uav_session_needs_uav_name_in_the_team():
    env = {k: v for k, v in os.environ.items() if k != "UAV_NAME"}
    run = subprocess.run(
        [os.path.join(TMUX_DIR, "uav", "start.sh"), "--detached"],
        env=dict(env, PF_TMUX_SOCKET="pf_test_never_%d" % os.getpid()),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=30,
    )
    assert run.returncode == 1 and "UAV_NAME is not set" in run.stdout
    assert "not in PF_UAV_NAMES" in _render("uav", UAV_NAME="uav7", PF_UAV_NAMES="uav1 uav2").stdout


def test_field_sessions_render_for_both_profiles():
    mrs_env = dict(UAV_TYPE="x500", WORLD_NAME="field")  # what a drone's ~/.bashrc sets (1.5 needs them)
    for profile, core, run_type in (
        ("1.0", "mrs_uav_general core.launch", "uav"),
        ("1.5", "mrs_uav_core core.launch", "realworld"),
    ):
        out = _render("uav", UAV_NAME="uav2", PF_UAV_NAMES="uav1 uav2 uav3", PF_MRS_PROFILE=profile, **mrs_env).stdout
        assert core.replace(" ", "\\ ") in out, out
        for window in ("roscore", "nimbro", "sensors", "core", "camera", "perception_formation", "commander", "rosbag"):
            assert "-n %s" % window in out
        assert "export\\ RUN_TYPE\\=%s\\;" % run_type in out
        assert "RUN_TYPE:\\=\\$RUN_TYPE" in out and 'uav_names:\\=\\"\\$PF_UAV_LIST\\"' in out
    env = {
        k: v for k, v in os.environ.items() if k not in ("PLATFORM_CONFIG", "WORLD_CONFIG", "UAV_TYPE", "WORLD_NAME")
    }
    refused = subprocess.run(
        ["tmuxinator", "debug", "-p", "session.yml"],
        cwd=os.path.join(TMUX_DIR, "uav"),
        env=dict(env, UAV_NAME="uav2", PF_UAV_NAMES="uav1 uav2", PF_MRS_PROFILE="1.5"),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=30,
    ).stdout
    assert "PLATFORM_CONFIG is not set and neither is UAV_TYPE" in refused, refused
    station = _render("commander", PF_UAV_NAMES="uav1 uav2").stdout
    assert "mode_commander" in station and "run_nimbro.py" in station


def test_nimbro_config_lists_exactly_what_crosses_between_drones():
    with open(os.path.join(TMUX_DIR, "uav", "nimbro.yaml")) as handle:
        config = yaml.safe_load(handle)
    topics = {t["name"]: t["rate"] for t in config["topics"]}
    assert topics["sens_fuse/estimate"] == 5.0 and topics["motion_optimizer/claim"] == 5.0
    assert topics["motion_optimizer/state"] == 1.0
    assert not any(name.startswith("blob_det/") or "image" in name for name in topics)
    services = {s["name"]: s["type"] for s in config["services"]}
    for name in ("set_mode", "set_flag", "set_search_circle", "get_state"):
        assert services["motion_optimizer/" + name].startswith("perception_formation/")
    assert services["trigger_mode"] == "std_srvs/Trigger" and len(services) == 4 + 11
