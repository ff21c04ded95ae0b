"""A bad parameter stops `roslaunch perception_formation uav.launch` (a drone's stack) or simulation.launch (the
stub simulator alone) at start with a message naming it."""

import os
import re
import socket
import subprocess
import time

import pytest
import yaml


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _launch(tmp_path, args, config=None, wait=60, launch="uav.launch", config_arg="custom_config"):
    """Run `launch` on its own master, `config` loaded through its `config_arg`; return (still running after
    `wait` s, output)."""
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_LOG_DIR=str(tmp_path / "log"))
    if config is not None:
        path = tmp_path / "custom.yaml"
        path.write_text(yaml.safe_dump(config))
        args = args + ["%s:=%s" % (config_arg, path)]
    proc = subprocess.Popen(
        ["roslaunch", "-p", str(port), "perception_formation", launch] + args,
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


#: The stub simulator alone (simulation.launch without the drones' stacks and the diagnostics aggregator, one
#: drone): its parameters come from config/stub_sim.yaml, the launch arguments and the `sim_config` YAML.
SIM_ARGS = ["uav_names:=[uav1]", "start_uavs:=false", "diagnostics:=false"]
SIM_CASES = {
    "control lockstep topic with a space": (
        SIM_ARGS,
        {"lockstep_control_topic": "bad topic"},
        "/stub_sim/lockstep_control_topic",
    ),
    "control lockstep topic with an empty component": (
        SIM_ARGS,
        {"lockstep_control_topic": "motion_optimizer//claim"},
        "/stub_sim/lockstep_control_topic",
    ),
    "private control lockstep topic": (
        SIM_ARGS,
        {"lockstep_control_topic": "~claim"},
        "/stub_sim/lockstep_control_topic",
    ),
    "empty camera lockstep topic": (SIM_ARGS, {"lockstep_topic": ""}, "/stub_sim/lockstep_topic"),
    "camera lockstep topic with a space": (SIM_ARGS, {"lockstep_topic": "blob det"}, "/stub_sim/lockstep_topic"),
    "zero lockstep timeout": (
        SIM_ARGS + ["rtf:=0", "lockstep:=true"],
        {"lockstep_timeout": 0.0},
        "/stub_sim/lockstep_timeout",
    ),
    "lockstep at a real-time factor": (SIM_ARGS + ["rtf:=1.0", "lockstep:=true"], None, "/stub_sim/lockstep"),
    "negative real-time factor": (SIM_ARGS + ["rtf:=-1.0"], None, "/stub_sim/real_time_factor"),
    "unknown constraints": (SIM_ARGS, {"constraints": "ludicrous"}, "/stub_sim/constraints"),
    "camera fault on a drone not flying": (
        SIM_ARGS,
        {"fault": {"camera_stop_uav": "uav9"}},
        "/stub_sim/fault/camera_stop_uav",
    ),
    "heading offset beyond pi/4": (
        SIM_ARGS,
        {"localisation": {"heading_sigma": 1.0}},
        "/stub_sim/localisation/heading_sigma",
    ),
}


def _assert_refused(case, name, still_running, output, launch):
    assert not still_running, "%s kept running with %s:\n%s" % (launch, case, output[-2000:])
    fatal = [line for line in output.splitlines() if "FATAL" in line or "refusing to start" in line]
    assert fatal, output[-2000:]
    # the whole name (or its group, name/*): /stub_sim/lockstep is not /stub_sim/lockstep_topic
    named = re.compile(re.escape(name) + r"(?!\w|/\w)")
    assert any(named.search(line) for line in fatal), "no FATAL line names %s:\n%s" % (name, "\n".join(fatal))


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_parameter_stops_the_launch_naming_it(tmp_path, case):
    args, config, name = CASES[case]
    start = time.time()
    still_running, output = _launch(tmp_path, args, config)
    _assert_refused(case, name, still_running, output, "uav.launch")
    assert time.time() - start < 60


@pytest.mark.parametrize("case", sorted(SIM_CASES))
def test_bad_simulator_parameter_stops_the_simulation_naming_it(tmp_path, case):
    args, config, name = SIM_CASES[case]
    start = time.time()
    still_running, output = _launch(tmp_path, args, config, launch="simulation.launch", config_arg="sim_config")
    _assert_refused(case, name, still_running, output, "simulation.launch")
    assert time.time() - start < 60


@pytest.mark.parametrize("config", [None, {"lockstep_control_topic": ""}], ids=["defaults", "control lockstep off"])
def test_good_simulator_parameters_keep_running(tmp_path, config):
    still_running, output = _launch(
        tmp_path, SIM_ARGS, config, wait=20, launch="simulation.launch", config_arg="sim_config"
    )
    assert still_running, output[-2000:]
    assert "FATAL" not in output and "refusing to start" not in output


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
