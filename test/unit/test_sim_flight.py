"""Flight: MRS-like life cycle, travel time as the constraints predict, heading rate, tilt, wind."""

import math

import numpy as np
import pytest

from perception_formation.sim.flight import (
    CONSTRAINTS,
    FLYING,
    LANDED,
    TAKEOFF_HEIGHT,
    Multirotor,
    predicted_travel_time,
    profile_time,
)

DT = 0.01


def _flying(constraints="medium", spawn=(0.0, 0.0, 0.0), **kw):
    body = Multirotor(spawn, CONSTRAINTS[constraints], **kw)
    assert body.takeoff()
    for _ in range(2000):
        body.step(DT)
        if body.state == FLYING:
            for _ in range(200):  # settle into the hover
                body.step(DT)
            return body
    raise AssertionError("takeoff did not finish")


def _fly_to(body, goal, timeout=60.0):
    body.set_reference(goal, body.goal_heading)
    t = 0.0
    while t < timeout:
        body.step(DT)
        t += DT
        if np.linalg.norm(body.position - goal) < 0.05 and np.linalg.norm(body.velocity) < 0.05:
            return t
    raise AssertionError("did not arrive")


def test_stays_on_the_ground_until_takeoff_then_hovers_at_takeoff_height():
    body = Multirotor((1.0, 2.0, 0.0), CONSTRAINTS["medium"])
    for _ in range(300):
        body.step(DT)
    assert body.state == LANDED and np.allclose(body.position, [1.0, 2.0, 0.0])
    body = _flying(spawn=(1.0, 2.0, 0.0))
    assert body.position[2] == pytest.approx(TAKEOFF_HEIGHT, abs=0.03)
    for _ in range(300):
        body.step(DT)
    assert np.allclose(body.position, [1.0, 2.0, TAKEOFF_HEIGHT], atol=0.03)
    assert not body.takeoff()


@pytest.mark.parametrize("constraints", ["slow", "medium", "fast"])
@pytest.mark.parametrize(
    "goal", [(10.0, 0.0, 2.5), (3.0, 4.0, 4.0), (0.5, 0.0, 2.5), (-6.0, 8.0, 1.5), (0.0, 0.0, 6.0), (0.0, 0.0, 1.0)]
)
def test_travel_time_matches_the_constraints(constraints, goal):
    body = _flying(constraints)
    start = body.position.copy()
    goal = np.array(goal)
    predicted = predicted_travel_time(start, goal, CONSTRAINTS[constraints])
    took = _fly_to(body, goal)
    assert took == pytest.approx(predicted, rel=0.2)
    for _ in range(200):  # it hovers there
        body.step(DT)
    assert np.linalg.norm(body.position - goal) < 0.05


def test_speed_and_acceleration_limits_hold():
    c = CONSTRAINTS["medium"]
    body = _flying("medium")
    body.set_reference(np.array([20.0, 0.0, 6.0]), 0.0)
    for _ in range(1500):
        body.step(DT)
        assert np.linalg.norm(body.velocity[:2]) <= c.h_speed + 1e-6
        assert np.linalg.norm(body.acceleration[:2]) <= c.h_acc + 1e-6
        assert body.velocity[2] <= c.v_speed_up + 1e-6


def test_profile_time():
    assert profile_time(8.0, 2.0, 2.0) == pytest.approx(5.0)  # 4 s cruise + 1 s accelerating/braking
    assert profile_time(1.0, 2.0, 2.0) == pytest.approx(2.0 * math.sqrt(0.5))
    assert profile_time(0.0, 2.0, 2.0) == 0.0


def test_heading_follows_with_its_rate_limit():
    body = _flying("medium")
    body.set_reference(body.position.copy(), math.pi / 2)
    steps = 0
    while abs(body.heading - math.pi / 2) > 1e-6 and steps < 1000:
        body.step(DT)
        steps += 1
    assert steps * DT == pytest.approx((math.pi / 2) / CONSTRAINTS["medium"].heading_rate, abs=0.05)
    rot = body.true_rotation()
    assert math.atan2(rot[1, 0], rot[0, 0]) == pytest.approx(math.pi / 2, abs=1e-6)


def test_body_tilts_with_acceleration():
    body = _flying("fast")
    rot = body.true_rotation()
    assert np.allclose(rot, np.eye(3), atol=1e-3)  # hovering level, heading 0
    body.set_reference(body.position + np.array([10.0, 0.0, 0.0]), 0.0)
    body.step(DT)
    rot = body.true_rotation()
    assert np.allclose(rot.T @ rot, np.eye(3), atol=1e-9)
    # accelerating forward (+x): thrust leans forward, the body z axis has a +x component
    tilt = math.atan2(rot[0, 2], rot[2, 2])
    assert tilt == pytest.approx(math.atan(CONSTRAINTS["fast"].h_acc / 9.81), abs=1e-3)


def test_wind_moves_the_true_pose_but_not_the_setpoint():
    body = _flying("medium", wind_sigma=0.2, wind_tau=1.0, rng=np.random.default_rng(3))
    offsets = []
    for _ in range(6000):
        body.step(DT)
        offsets.append(body.true_position() - body.position)
    offsets = np.array(offsets)
    assert np.allclose(body.position, [0, 0, TAKEOFF_HEIGHT], atol=1e-6)
    assert 0.1 < offsets[:, 0].std() < 0.3


def test_land_and_fail():
    body = _flying("medium")
    assert body.land()
    for _ in range(1000):
        body.step(DT)
    assert body.state == LANDED and body.position[2] == pytest.approx(0.0)
    body = _flying("medium")
    body.fail()
    for _ in range(200):
        body.step(DT)
    assert body.position[2] == 0.0 and not body.flying
