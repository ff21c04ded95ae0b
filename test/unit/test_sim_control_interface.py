"""The MRS control-manager answers: what is refused, with which text, and which frames are accepted."""

import math

import numpy as np
import pytest

from perception_formation.safety_area import SafetyArea
from perception_formation.sim import control_interface as ci
from perception_formation.sim.flight import FLYING, LANDED, TAKING_OFF

AREA = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)
HERE = np.array([1.0, 2.0, 2.5])


def _ci(profile="1.0", area=AREA):
    return ci.ControlInterface("uav1", profile, area, local_origin=[-6.0, 0.0, 0.0])


def test_reference_set_in_the_control_frame():
    for frame in ("", "uav1/gps_origin", "gps_origin", "/uav1/gps_origin"):
        ok, msg, goal, heading = _ci().set_reference(FLYING, frame, [5.0, 6.0, 3.0], 0.5, HERE, 0.0)
        assert (ok, msg) == (True, "reference set")
        assert np.allclose(goal, [5.0, 6.0, 3.0]) and heading == 0.5


def test_local_origin_and_fcu_untilted_frames():
    ok, _, goal, _ = _ci().set_reference(FLYING, "uav1/local_origin", [1.0, 0.0, 3.0], 0.0, HERE, 0.0)
    assert ok and np.allclose(goal, [-5.0, 0.0, 3.0])
    ok, _, goal, heading = _ci().set_reference(FLYING, "fcu_untilted", [1.0, 0.0, 0.5], 0.1, HERE, math.pi / 2)
    assert ok and np.allclose(goal, [1.0, 3.0, 3.0]) and heading == pytest.approx(0.1 + math.pi / 2)


def test_profile_1_5_uses_world_origin():
    c = _ci("1.5")
    assert c.set_reference(FLYING, "uav1/world_origin", [1, 1, 3], 0, HERE, 0)[0]
    ok, msg, goal, _ = c.set_reference(FLYING, "uav1/gps_origin", [1, 1, 3], 0, HERE, 0)
    assert (ok, msg, goal) == (False, "the reference could not be transformed", None)
    with pytest.raises(ValueError):
        ci.ControlInterface("uav1", "2.0", AREA, [0, 0, 0])


@pytest.mark.parametrize(
    "frame, point, heading, text",
    [
        ("", [float("nan"), 0.0, 3.0], 0.0, "NaN detected"),
        ("", [0.0, 0.0, 3.0], float("inf"), "not finite"),
        ("uav2/gps_origin", [0.0, 0.0, 3.0], 0.0, "could not be transformed"),
        ("map", [0.0, 0.0, 3.0], 0.0, "could not be transformed"),
        ("", [40.0, 0.0, 3.0], 0.0, "outside of the safety area!"),
        ("", [0.0, 0.0, 12.0], 0.0, "outside of the safety area!"),
        ("", [0.0, 0.0, 0.2], 0.0, "outside of the safety area!"),
    ],
)
def test_refusals(frame, point, heading, text):
    ok, msg, goal, _ = _ci().set_reference(FLYING, frame, point, heading, HERE, 0.0)
    assert not ok and text in msg and goal is None


def test_refused_before_and_during_takeoff():
    ok, msg, _, _ = _ci().set_reference(LANDED, "", [1, 1, 3], 0, HERE, 0)
    assert not ok and msg == "the tracker 'NullTracker' does not implement the 'setReference()' function!"
    ok, msg, _, _ = _ci().set_reference(TAKING_OFF, "", [1, 1, 3], 0, HERE, 0)
    assert not ok and "LandoffTracker" in msg


def test_path_through_a_concave_area_is_refused():
    l_shape = SafetyArea([[0, 0], [10, 0], [10, 2], [2, 2], [2, 10], [0, 10]], 0.5, 10.0)
    c = _ci(area=l_shape)
    start = np.array([9.0, 1.0, 3.0])
    ok, msg, _, _ = c.set_reference(FLYING, "", [1.0, 9.0, 3.0], 0.0, start, 0.0)
    assert not ok and "path" in msg and "outside the safety area" in msg
    assert c.set_reference(FLYING, "", [1.0, 1.0, 3.0], 0.0, start, 0.0)[0]


def test_goto_relative_adds_to_the_last_command():
    ok, msg, goal, heading = _ci().goto_relative(FLYING, [1.0, -1.0, 0.5, 0.2], HERE, 0.3, 0.3)
    assert ok and msg == "reference set" and np.allclose(goal, HERE + [1.0, -1.0, 0.5])
    assert heading == pytest.approx(0.5)
    assert _ci().goto_relative(LANDED, [1.0, 0.0, 0.0, 0.0], HERE, 0.0, 0.0)[:2] == (False, "not flying")


def test_takeoff_and_land_answers():
    assert ci.takeoff_answer(LANDED) == (True, "taking off")
    assert not ci.takeoff_answer(FLYING)[0]
    assert ci.land_answer(FLYING) == (True, "landing")
    assert not ci.land_answer(LANDED)[0]
