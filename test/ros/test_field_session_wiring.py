"""The field sessions (tmux/uav) are wired right: rendered for both MRS profiles, with and without a custom config,
every topic this package subscribes to has a publisher among the nodes the session starts, every topic and service
of nimbro.yaml is one that really exists, and every MRS launch file the session names exists.

This package's launch files are run for real (uav.launch and camera_mount.launch, exactly as the rendered panes
say, on a private ROS master) and the master is asked what they subscribe to, publish and serve. The MRS, RealSense
and nimbro nodes cannot run here; what they publish is the table below, from ../shared/reference/mrs_interfaces.md
(§2 control manager and state outputs, §3 sessions and nimbro, §5 environment) and the MRS repositories it cites.
"""

import os
import shlex
import signal
import socket
import subprocess
import time
import xmlrpc.client

import pytest
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SESSION_DIR = os.path.join(REPO, "tmux", "uav")
TEAM = ["uav1", "uav2", "uav3"]
OWN = "uav2"

# (package, launch file) -> what it publishes (relative to /$UAV_NAME/ unless absolute) and serves. The launch files
# are those of the MRS package layout: 1.0.x mrs_uav_general (launch/{core,sensors,automatic_start}.launch,
# scripts/run_nimbro.py), 1.5 mrs_uav_core (core.launch), mrs_uav_px4_api (api.launch), mrs_uav_autostart
# (automatic_start.launch), mrs_uav_deployment (launch/sensors.launch, scripts/run_nimbro.py), mrs_uav_status
# (status.launch, both eras).
_CONTROL_MANAGER = [
    "control_manager/diagnostics",
    "control_manager/mpc_tracker/predicted_trajectory",
    "control_manager/mpc_tracker/diagnostics",
    "control_manager/offboard_on",
    "uav_manager/diagnostics",
    "/tf",
]
_CONTROL_SERVICES = ["control_manager/reference", "control_manager/goto", "uav_manager/takeoff", "uav_manager/land"]
MRS_LAUNCH = {
    ("mrs_uav_general", "core.launch"): (
        _CONTROL_MANAGER
        + ["odometry/odom_main", "odometry/uav_state", "odometry/slow_odom", "control_manager/position_cmd"],
        _CONTROL_SERVICES,
    ),
    ("mrs_uav_general", "sensors.launch"): (["garmin/range", "/tf_static"], []),
    ("mrs_uav_general", "automatic_start.launch"): ([], []),
    ("mrs_uav_core", "core.launch"): (
        _CONTROL_MANAGER
        + ["estimation_manager/odom_main", "estimation_manager/uav_state", "control_manager/tracker_cmd"],
        _CONTROL_SERVICES,
    ),
    ("mrs_uav_deployment", "sensors.launch"): (["garmin/range", "/tf_static"], []),
    ("mrs_uav_px4_api", "api.launch"): (["hw_api/connected", "hw_api/status"], ["hw_api/arming", "hw_api/offboard"]),
    ("mrs_uav_autostart", "automatic_start.launch"): ([], []),
    ("mrs_uav_status", "status.launch"): (["mrs_uav_status/uav_status", "mrs_uav_status/uav_status_short"], []),
}
MRS_SCRIPTS = {("mrs_uav_general", "run_nimbro.py"), ("mrs_uav_deployment", "run_nimbro.py")}
MRS_PACKAGES = {pkg for pkg, _ in MRS_LAUNCH} | {pkg for pkg, _ in MRS_SCRIPTS}


def _realsense(namespace, args):
    """realsense2_camera rs_camera.launch: topics under /<ns>/<camera>/, aligned depth only with align_depth."""
    base = "/%s/%s/" % (namespace.strip("/"), args["camera"])
    topics = [base + t for t in ("color/image_raw", "color/camera_info", "depth/image_rect_raw", "depth/camera_info")]
    if args.get("align_depth") == "true":
        topics += [base + "aligned_depth_to_color/image_raw", base + "aligned_depth_to_color/camera_info"]
    return topics + ["/tf_static"]


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _render(profile, custom):
    env = dict(os.environ, UAV_NAME=OWN, PF_UAV_NAMES=" ".join(TEAM), PF_MRS_PROFILE=profile)
    for name in ("PF_CUSTOM_CONFIG", "PLATFORM_CONFIG", "WORLD_CONFIG", "CUSTOM_CONFIG", "PF_CAMERA_MOUNT"):
        env.pop(name, None)
    env.update(UAV_TYPE="x500", WORLD_NAME="field")
    if custom:
        env["PF_CUSTOM_CONFIG"] = custom
    out = subprocess.run(
        ["tmuxinator", "debug", "-p", "session.yml"],
        cwd=SESSION_DIR,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    panes, pre = [], None
    for line in out.splitlines():
        words = shlex.split(line) if line.lstrip().startswith("tmux") else []
        if "send-keys" not in words:
            continue
        command = words[words.index("send-keys") + 3]
        if command.startswith("cd "):
            continue
        if "pf_shell_additions.sh" in command:
            pre = command
            continue
        panes.append(command)
    assert pre is not None and panes, out
    exports = dict(part.strip()[len("export ") :].split("=", 1) for part in pre.split(";") if "export " in part)
    return panes, {k: v.strip('"') for k, v in exports.items()}


def _steps(command):
    """The shell steps of a pane without the wait helpers and exports: [(env prefix, argv)]."""
    steps = []
    for part in command.split(";"):
        words = shlex.split(part)
        if not words or words[0].startswith("pf_wait") or words[0] in ("export", "mkdir", "echo"):
            continue
        prefix = {}
        while "=" in words[0] and not words[0].startswith("-"):
            key, value = words.pop(0).split("=", 1)
            prefix[key] = value
        steps.append((prefix, words, part))
    return steps


def _launch_args(words):
    return dict(word.split(":=", 1) for word in words if ":=" in word)


def _model(panes, env, nimbro):
    """(published topics, services, perception_formation roslaunch command lines, MRS launch files named)."""
    own = "/" + env["UAV_NAME"] + "/"
    topics, services, ours, named = {"/rosout"}, set(), [], []
    for command in panes:
        for prefix, words, text in _steps(command):
            if words[0] == "roslaunch":
                pkg, launch = words[1], words[2]
                args = {k: v.replace("$UAV_NAME", env["UAV_NAME"]) for k, v in _launch_args(words[3:]).items()}
                if pkg == "perception_formation":
                    ours.append(text.strip())
                elif pkg == "realsense2_camera":
                    assert launch == "rs_camera.launch", text
                    topics.update(
                        _realsense(prefix.get("ROS_NAMESPACE", "").replace("$UAV_NAME", env["UAV_NAME"]), args)
                    )
                else:
                    named.append((pkg, launch))
                    published, served = MRS_LAUNCH.get((pkg, launch), ([], []))
                    topics.update(t if t.startswith("/") else own + t for t in published)
                    services.update(own + s for s in served)
            elif words[0] == "rosrun" and words[2] == "run_nimbro.py":
                named.append((words[1], words[2]))
                assert words[-1] == "./nimbro.yaml", text
                peers = [uav for uav in env["PF_UAV_LIST"].strip("[]").split(",") if uav != env["UAV_NAME"]]
                topics.update("/%s/%s" % (peer, t["name"]) for peer in peers for t in nimbro["topics"])
                services.update("/%s/%s" % (peer, s["name"]) for peer in peers for s in nimbro["services"])
    return topics, services, ours, named


class Master:
    """A private roscore and this package's launch files run in it, as the panes say."""

    def __init__(self):
        self.port = _free_port()
        self.uri = "http://127.0.0.1:%d" % self.port
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_HOME=os.environ.get("ROS_HOME", "/tmp/pf_ros_home"))
        self.core = subprocess.Popen(
            ["roscore", "-p", str(self.port)],
            env=self.env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        self.proxy = xmlrpc.client.ServerProxy(self.uri)
        deadline = time.time() + 60
        while True:
            try:
                self.proxy.getSystemState("/pf_wiring_test")
                break
            except OSError:
                assert time.time() < deadline, "roscore did not start"
                time.sleep(0.5)

    def run(self, lines, env, ready, timeout=90):
        """Start every command line with `env` exported, wait until ready(state), return (state, processes)."""
        procs = [
            subprocess.Popen(
                ["bash", "-c", line],
                env=dict(self.env, **env),
                stdout=subprocess.DEVNULL,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
            for line in lines
        ]
        deadline = time.time() + timeout
        while True:
            state = self.state()
            if ready(state):
                time.sleep(2.0)  # late subscribers of the same node
                return self.state(), procs
            died = [p.args for p in procs if p.poll() is not None]
            assert not died, "exited early: %s" % died
            assert time.time() < deadline, "not ready in %d s: %s" % (timeout, state)
            time.sleep(0.5)

    def state(self):
        _, _, (pubs, subs, srvs) = self.proxy.getSystemState("/pf_wiring_test")
        return {
            "pub": {topic for topic, nodes in pubs if nodes},
            "sub": {topic for topic, nodes in subs if nodes},
            "srv": {name for name, nodes in srvs if nodes},
        }

    def service_type(self, name):
        out = subprocess.run(["rosservice", "type", name], env=self.env, stdout=subprocess.PIPE, text=True, timeout=30)
        return out.stdout.strip()

    @staticmethod
    def stop(procs):
        for proc in procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
        for proc in procs:
            try:
                proc.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(5)

    def close(self):
        self.stop([self.core])


@pytest.fixture(scope="module")
def master():
    m = Master()
    yield m
    m.close()


@pytest.fixture(scope="module")
def nimbro():
    with open(os.path.join(SESSION_DIR, "nimbro.yaml")) as handle:
        return yaml.safe_load(handle)


@pytest.fixture(scope="module")
def custom_config(tmp_path_factory):
    """A user's custom config as PF_CUSTOM_CONFIG: another safety area (it must change nothing in the wiring)."""
    path = tmp_path_factory.mktemp("custom") / "custom.yaml"
    path.write_text("motion_optimizer:\n  safety_area:\n    polygon: [[-40, -40], [40, -40], [40, 40], [-40, 40]]\n")
    return str(path)


def _ours_ready(own):
    return (
        lambda s: own + "motion_optimizer/get_state" in s["srv"]
        and {own + "sens_fuse/estimate", "/tf_static"} <= s["pub"]
        and own + "down_rgbd/color/camera_info" in s["sub"]
    )


@pytest.mark.parametrize("profile", ["1.0", "1.5"])
@pytest.mark.parametrize("with_custom", [False, True], ids=["package_config", "custom_config"])
def test_field_session_is_wired(master, nimbro, custom_config, profile, with_custom):
    panes, env = _render(profile, custom_config if with_custom else None)
    own = "/%s/" % env["UAV_NAME"]
    topics, services, ours, named = _model(panes, env, nimbro)

    # the MRS launch files exist in the profile's MRS layout, and only that profile's packages are used
    era = {
        "1.0": {"mrs_uav_general", "mrs_uav_status"},
        "1.5": {"mrs_uav_core", "mrs_uav_px4_api", "mrs_uav_autostart", "mrs_uav_deployment", "mrs_uav_status"},
    }[profile]
    for pkg, name in named:
        assert pkg in MRS_PACKAGES, "unknown MRS package %s (%s)" % (pkg, name)
        assert (pkg, name) in MRS_LAUNCH or (pkg, name) in MRS_SCRIPTS, "%s has no %s in the MRS layout" % (pkg, name)
        assert pkg in era, "%s is not a package of MRS %s" % (pkg, profile)
    assert any(name == "core.launch" for _, name in named) and any(name == "run_nimbro.py" for _, name in named)

    # this package's launch lines: uav.launch with the profile's RUN_TYPE (and config file), the camera mount (and the
    # diagnostics aggregator since the tooling merge); every one of them runs below
    assert env["RUN_TYPE"] == {"1.0": "uav", "1.5": "realworld"}[profile]
    assert os.path.exists(os.path.join(REPO, "config", env["RUN_TYPE"] + ".yaml"))
    assert (
        len(ours) >= 2
        and any("uav.launch" in line for line in ours)
        and any("camera_mount.launch" in line for line in ours)
    )
    assert any(("custom_config:=" + custom_config) in line for line in ours) == with_custom
    state, procs = master.run(ours, env, _ours_ready(own))
    try:
        published = topics | state["pub"]
        unfed = sorted(t for t in state["sub"] if t not in published)
        assert not unfed, "subscribed but nothing in the session publishes them: %s" % unfed
        # the camera topics are BlobDet's (the check above would pass vacuously if BlobDet never subscribed)
        assert own + "down_rgbd/color/image_raw" in state["sub"]
        assert any(t.startswith(own) and t.endswith("odom_main") for t in state["sub"])
        assert {"/%s/sens_fuse/estimate" % u for u in TEAM if u != OWN} <= state["sub"]

        # what nimbro shares: this package's topics and services, or MRS's of the same profile
        ours_published = {t for t in state["pub"] if t.startswith(own)}
        mrs_published = {t for t in topics if t.startswith(own)}
        for entry in nimbro["topics"]:
            name = own + entry["name"]
            assert name in ours_published or name in mrs_published, "nimbro.yaml topic %s: no such topic" % name
        for entry in nimbro["services"]:
            name = own + entry["name"]
            assert name in state["srv"], "nimbro.yaml service %s: this package serves no such service" % name
            assert master.service_type(name) == entry["type"], name
    finally:
        master.stop(procs)
    deadline = time.time() + 30
    while master.state()["srv"] & {own + "motion_optimizer/get_state"} and time.time() < deadline:
        time.sleep(0.5)
