"""The mission runner's command line and the ground truth it announces (the ROS-free parts of tools/mission.py)."""

import os
import subprocess
import sys

import pytest
import yaml

from perception_formation.nodelets.motion_optimizer_params import PARAMS as MOTION_OPTIMIZER_PARAMS
from perception_formation.sim.world import load_world
from perception_formation.tools.mission_cli import (
    PACKAGE_DIR,
    WORLDS_DIR,
    launch_configuration,
    parse_args,
    sim_fault_params,
    world_summary,
)


def test_defaults_fly_the_thesis_world_with_three_drones():
    args = parse_args([])
    assert args.uavs == ["uav1", "uav2", "uav3"]
    assert args.world == "grass_plane_color_boxes"
    assert args.rtf == 1.0


def test_any_number_of_drones_and_the_fault_options():
    args = parse_args(
        ["--uavs", "a", "b", "c", "d", "e", "--false-positive", "b", "--camera-stop", "c:30", "--drone-fail", "e:45.5"]
    )
    assert args.uavs == ["a", "b", "c", "d", "e"]
    assert sim_fault_params(args) == {
        "fault/false_positive_uav": "b",
        "fault/camera_stop_uav": "c",
        "fault/camera_stop_time": 30.0,
        "fault/drone_fail_uav": "e",
        "fault/drone_fail_time": 45.5,
    }


@pytest.mark.parametrize(
    "argv",
    [
        ["--uavs", "a", "a"],
        ["--rtf", "-1"],
        ["--camera-stop", "uav9:3"],
        ["--drone-fail", "uav1"],
        ["--false-positive", "uav7"],
        ["--search-step", "0"],
        ["--search-radius", "1", "--initial-search-radius", "2"],
    ],
)
def test_bad_options_are_refused(argv):
    with pytest.raises(SystemExit):
        parse_args(argv)


def test_world_summary_is_the_centroid_of_the_detectable_objects():
    world = load_world(os.path.join(WORLDS_DIR, "grass_plane_color_boxes.yaml"))
    summary = world_summary(world, os.path.join(WORLDS_DIR, "grass_plane_color_boxes.yaml"))
    assert len(summary["detectable_objects"]) == 10  # dark red (V 191 < 200) is invisible to the red range
    assert summary["true_centroid"] == pytest.approx([6.0, 5.7])
    assert summary["safety_area"]["min_z"] == 0.5


def test_the_launch_configuration_carries_every_option():
    args = parse_args(
        ["--uavs", "a", "b", "--world", "test_2", "--rtf", "0.5", "--seed", "4", "--mrs-profile", "1.5"]
        + ["--search-speed", "0.3", "--drone-fail", "b:12", "--search", "circle"]
    )
    launch_args, configs = launch_configuration(args)
    assert launch_args == {"uav_names": "[a,b]", "world": "test_2", "rtf": 0.5, "seed": "4", "mrs_profile": "1.5"}
    assert configs["sim_config"] == (
        "sim_faults.yaml",
        {"fault/drone_fail_uav": "b", "fault/drone_fail_time": 12.0},
    )
    assert configs["custom_config"] == (
        "team_config.yaml",
        {"motion_optimizer": {"search_mode": "circle", "search_circle": {"linear_speed": 0.3}}},
    )


def test_rtf_zero_runs_the_simulator_free_running_with_lockstep_cameras():
    launch_args, _ = launch_configuration(parse_args(["--rtf", "0"]))
    assert launch_args["rtf"] == 0.0 and launch_args["lockstep"] == "true"
    assert "lockstep" not in launch_configuration(parse_args(["--rtf", "1"]))[0]


def test_the_default_search_is_coverage_in_the_mission_the_config_and_the_node():
    """Issue 14: coverage is the default; the mission, config/default.yaml and the node's own default agree."""
    with open(os.path.join(PACKAGE_DIR, "config", "default.yaml")) as f:
        config = yaml.safe_load(f)
    node_default = next(p.default for p in MOTION_OPTIMIZER_PARAMS if p.name == "search_mode")
    assert parse_args([]).search == config["motion_optimizer"]["search_mode"] == node_default == "coverage"


@pytest.mark.parametrize(
    "argv",
    [
        ["--search-speed", "0"],
        ["--centroid-lap-radius", "0.5"],
        ["--mrs-profile", "2.0"],
        ["--rtf", "nan"],
        ["--search", "spiral"],
        ["--coverage-margin", "0"],
    ],
)
def test_more_bad_options_are_refused(argv):
    with pytest.raises(SystemExit) as exit_info:
        parse_args(argv)
    assert exit_info.value.code == 2


def test_the_command_lines_import_no_ros():
    # They must parse (and --help work) without ROS: rospy, rosbag and the state machine are imported late.
    src = os.path.join(os.path.dirname(__file__), "..", "..", "src")
    check = (
        "import sys; import perception_formation.tools.mission_cli, perception_formation.tools.report; "
        "ros = ('rospy', 'rosbag', 'rosgraph', 'perception_formation.tools.mission'); "
        "loaded = [m for m in ros if m in sys.modules]; "
        "assert not loaded, loaded"
    )
    env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
    proc = subprocess.run([sys.executable, "-c", check], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert proc.returncode == 0, proc.stdout.decode()


def test_localisation_options_reach_the_simulator_only_when_given():
    args = parse_args(["--localisation-offset", "1.0", "--localisation-drift", "0.02", "--drone-fail", "uav2:5"])
    _, configs = launch_configuration(args)
    assert configs["sim_config"][1] == {
        "fault/drone_fail_uav": "uav2",
        "fault/drone_fail_time": 5.0,
        "localisation/offset_sigma": 1.0,
        "localisation/drift_sigma": 0.02,
    }
    assert "localisation/offset_sigma" not in launch_configuration(parse_args([]))[1]["sim_config"][1]


@pytest.mark.parametrize(
    "argv",
    [["--localisation-offset", "-1"], ["--localisation-drift", "nan"], ["--localisation-heading", "1.0"]],
)
def test_bad_localisation_options_are_refused(argv):
    with pytest.raises(SystemExit) as exit_info:
        parse_args(argv)
    assert exit_info.value.code == 2
