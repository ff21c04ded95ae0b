"""A bad parameter stops `roslaunch perception_formation uav.launch` at start with a message naming it."""

import os
import socket
import subprocess
import time

import pytest
import yaml


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _launch(tmp_path, args, config=None, wait=60):
    """Run uav.launch on its own master; return (still running after `wait` s, output)."""
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_LOG_DIR=str(tmp_path / "log"))
    if config is not None:
        path = tmp_path / "custom.yaml"
        path.write_text(yaml.safe_dump(config))
        args = args + ["custom_config:=%s" % path]
    proc = subprocess.Popen(
        ["roslaunch", "-p", str(port), "perception_formation", "uav.launch"] + args,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        output, _ = proc.communicate(timeout=wait)
        return False, output.decode(errors="replace")
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 2)
        output, _ = proc.communicate(timeout=30)
        return True, output.decode(errors="replace")


CASES = {
    "unknown colour set": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"blob_det": {"color_set": "lava"}},
        "/uav1/blob_det/color_set",
    ),
    "negative search radius": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"motion_optimizer": {"search_circle": {"radius": -2.0}}},
        "/uav1/motion_optimizer/search_circle/radius",
    ),
    "negative formation radius": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"sens_fuse": {"formation": {"min_radius": -4.0}}},
        "/uav1/sens_fuse/formation/min_radius",
    ),
    "negative input bound": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"sens_fuse": {"input_bounds": {"max_spread": -1.0}}},
        "/uav1/sens_fuse/input_bounds",
    ),
    "unknown input bound": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"blob_det": {"input_bounds": {"max_imag_side": 100}}},
        "/uav1/blob_det/input_bounds",
    ),
    "no tick may fail": (
        ["UAV_NAME:=uav1", "uav_names:=[uav1]"],
        {"motion_optimizer": {"failsafe": {"max_tick_failures": 0}}},
        "/uav1/motion_optimizer/failsafe/max_tick_failures",
    ),
    "empty uav_names": (["UAV_NAME:=uav1", "uav_names:=[]"], None, "uav_names"),
    "UAV_NAME not in uav_names": (["UAV_NAME:=uav9", "uav_names:=[uav1, uav2]"], None, "uav_name"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_parameter_stops_the_launch_naming_it(tmp_path, case):
    args, config, name = CASES[case]
    start = time.time()
    still_running, output = _launch(tmp_path, args, config)
    assert not still_running, "uav.launch kept running with %s:\n%s" % (case, output[-2000:])
    fatal = [line for line in output.splitlines() if "FATAL" in line or "refusing to start" in line]
    assert fatal, output[-2000:]
    assert any(name in line for line in fatal), "no FATAL line names %s:\n%s" % (name, "\n".join(fatal))
    assert time.time() - start < 60


def test_good_parameters_keep_running(tmp_path):
    still_running, output = _launch(tmp_path, ["UAV_NAME:=uav1", "uav_names:=[uav1, uav2]"], wait=20)
    assert still_running, output[-2000:]
    assert "FATAL" not in output


def test_in_the_simulation_only_the_simulator_is_required():
    """One crashed drone stack must not end the others' simulation (issue 18); uav.launch alone stays required."""
    import roslaunch.config
    import roslaunch.xmlloader

    def required(launch, args):
        config = roslaunch.config.ROSLaunchConfig()
        path = os.path.join(os.path.dirname(__file__), "..", "..", "launch", launch)
        roslaunch.xmlloader.XmlLoader().load(path, config, argv=args, verbose=False)
        return {node.namespace + node.name: node.required for node in config.nodes}

    sim = required("simulation.launch", ["uav_names:=[uav1, uav2]"])
    assert sim == {
        "/stub_sim": True,
        "/uav1/pf_manager": False,
        "/uav2/pf_manager": False,
        "/diagnostic_aggregator": False,
        "/uav1/diagnostics_group": False,
        "/uav2/diagnostics_group": False,
    }
    assert set(required("simulation.launch", ["uav_names:=[uav1]", "standalone:=true"]).values()) == {True, False}
    assert required("uav.launch", ["UAV_NAME:=uav1"]) == {"/uav1/pf_manager": True, "/uav1/diagnostics_group": False}
