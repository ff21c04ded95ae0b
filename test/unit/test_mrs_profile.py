"""The MRS profile table: frames and topics of 1.0 and 1.5, the one world-frame check, and the CLI of the tmux
sessions."""

import os
import subprocess
import sys

import pytest

from perception_formation import mrs_profile

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "src")


def test_the_two_profiles():
    assert mrs_profile.world_frame("uav2", "1.0") == "uav2/gps_origin"
    assert mrs_profile.world_frame("uav2", 1.5) == "uav2/world_origin"  # an unquoted 1.5 from a launch file
    assert mrs_profile.profile("1.0").odometry_topic == "odometry/odom_main"
    assert mrs_profile.profile("1.5").odometry_topic == "estimation_manager/odom_main"
    assert mrs_profile.profile("1.5").slow_odometry_topic == ""
    with pytest.raises(ValueError, match="one of 1.0, 1.5"):
        mrs_profile.profile("2.0")


def test_world_frame_check_accepts_any_drones_prefix_and_refuses_empty_and_other_frames():
    assert mrs_profile.is_world_frame("uav1/gps_origin", "1.0")
    assert mrs_profile.is_world_frame("uav3/gps_origin", "1.0")
    assert mrs_profile.is_world_frame("gps_origin", "1.0")
    assert not mrs_profile.is_world_frame("", "1.0")
    assert not mrs_profile.is_world_frame("uav1/world_origin", "1.0")
    assert not mrs_profile.is_world_frame("uav1/fcu", "1.5")


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=SRC)
    return subprocess.run(
        [sys.executable, "-m", "perception_formation.mrs_profile"] + list(args),
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
    )


def test_cli_prints_one_value_per_line_and_refuses_unknown_names():
    run = _cli("1.5", "world_frame", "odometry_topic", "run_type", "nimbro_package")
    assert run.returncode == 0 and run.stdout.splitlines() == [
        "world_origin",
        "estimation_manager/odom_main",
        "realworld",
        "mrs_uav_deployment",
    ]
    assert _cli("1.0", "run_type").stdout == "uav\n"
    bad = _cli("1.7", "world_frame")
    assert bad.returncode == 2 and "1.0, 1.5" in bad.stderr and bad.stdout == ""
    bad = _cli("1.0", "colour")
    assert bad.returncode == 2 and "unknown field 'colour'" in bad.stderr
    assert _cli("1.0").returncode == 2
