"""Localisation error of the stub simulator: seeded offsets and drift, the estimate in odometry, the truth in the
cameras; the drone flies its estimate to the reference, so it truly stands off by the bias."""

import math
import os

import numpy as np
import pytest

from perception_formation.sim.localisation import LocalisationError
from perception_formation.sim.simulation import Localisation, Simulation
from perception_formation.sim.world import load_world

WORLD = load_world(os.path.join(os.path.dirname(__file__), "..", "..", "config", "worlds", "test_4.yaml"))


def _run(sim, seconds):
    for _ in range(int(round(seconds / sim.dt))):
        sim.step()


def test_offsets_have_the_requested_spread_and_are_seeded():
    offsets = np.array([Localisation(2.0).for_drone(seed, i).offset for seed in range(200) for i in range(3)])
    assert offsets.std() == pytest.approx(2.0, rel=0.08) and abs(offsets.mean()) < 0.15
    a, b = Localisation(1.0, 0.1, 0.05).for_drone(3, 1), Localisation(1.0, 0.1, 0.05).for_drone(3, 1)
    assert np.array_equal(a.offset, b.offset) and a.heading_offset == b.heading_offset != 0.0
    assert not np.array_equal(a.offset, Localisation(1.0).for_drone(3, 2).offset)  # each drone its own
    # the offset of a drone does not depend on the drift or heading settings
    assert np.array_equal(Localisation(1.0).for_drone(3, 1).offset, a.offset)


def test_drift_is_a_random_walk_of_the_requested_rate():
    finals = []
    for seed in range(300):
        error = LocalisationError(0.0, drift_sigma=0.1, rng=np.random.default_rng(seed))
        for _ in range(100):
            error.step(0.1)  # 10 s
        finals.append(error.drift.copy())
    # std after t seconds: sigma sqrt(t)
    assert np.std(finals) == pytest.approx(0.1 * math.sqrt(10.0), rel=0.08)


def test_zero_sigmas_are_perfect_localisation():
    error = LocalisationError()
    error.step(1.0)
    p, r = np.array([1.0, 2.0, 3.0]), np.eye(3)
    assert np.array_equal(error.true_position(p), p) and np.array_equal(error.true_rotation(r), r)


@pytest.mark.parametrize("kwargs", [dict(offset_sigma=-1.0), dict(drift_sigma=float("nan")), dict(heading_sigma=1.0)])
def test_bad_sigmas_are_refused(kwargs):
    with pytest.raises(ValueError):
        LocalisationError(**kwargs)


def test_the_drone_flies_its_estimate_and_truly_stands_off_by_the_bias():
    sim = Simulation(WORLD, ["uav1", "uav2"], localisation=Localisation(1.5, 0.0, 0.1), seed=5)
    drone = sim.by_name["uav1"]
    bias, dpsi = drone.localisation.bias.copy(), drone.localisation.heading_offset
    assert np.linalg.norm(bias) > 0.3 and abs(dpsi) > 0.01
    # it stands on its true spawn; its estimator puts it at spawn + bias
    assert np.allclose(drone.true_position(), WORLD.spawn_for(0))
    assert np.allclose(drone.estimated_pose()[0][:2], np.asarray(WORLD.spawn_for(0))[:2] + bias)
    sim.takeoff("uav1")
    _run(sim, 6.0)
    goal = np.array([3.0, 2.0, 4.0])
    assert sim.reference("uav1", "", goal, 0.0)[0]
    _run(sim, 10.0)
    estimated, rotation = drone.estimated_pose()
    assert np.linalg.norm(estimated - goal) < 0.05
    assert np.allclose(drone.true_position()[:2], goal[:2] - bias, atol=0.05)
    true_heading = math.atan2(drone.true_rotation()[1, 0], drone.true_rotation()[0, 0])
    assert true_heading == pytest.approx(-dpsi, abs=1e-6)  # the drone believes it heads 0
    # the camera sees from the true pose
    assert np.allclose(drone.camera_pose().position[:2], drone.true_position()[:2], atol=0.2)
    assert np.linalg.norm(drone.camera_pose().position[:2] - estimated[:2]) > 0.3


def test_collisions_are_judged_on_the_true_positions():
    sim = Simulation(WORLD, ["uav1", "uav2"], localisation=Localisation(3.0), seed=1, collision_distance=1.0)
    a, b = sim.by_name["uav1"], sim.by_name["uav2"]
    for name in ("uav1", "uav2"):
        sim.takeoff(name)
    _run(sim, 6.0)
    # send uav2 to where uav1 truly is, in uav2's own estimated frame
    target = b.localisation.estimated_position(a.true_position())
    assert sim.reference("uav2", "", target, 0.0)[0]
    started = []
    for _ in range(int(20.0 / sim.dt)):
        started += sim.step()
    assert started and started[0][:2] == ("uav1", "uav2")


def test_a_seen_point_is_mapped_with_the_bias_and_the_turned_view():
    error = LocalisationError(offset_sigma=1.0, heading_sigma=0.1, rng=np.random.default_rng(5))
    drone, point = np.array([3.0, -2.0, 5.0]), np.array([5.0, 1.0, 0.0])
    estimated_rotation = np.eye(3)  # the estimator's heading 0; the true one is -heading_offset
    true_rotation = error.true_rotation(estimated_rotation)
    # the camera measures the point in the body frame (true pose); the estimator puts it with its own pose
    expected = error.estimated_position(drone) + estimated_rotation @ true_rotation.T @ (point - drone)
    assert error.observed_position(point, drone) == pytest.approx(expected, abs=1e-12)
    # straight below the drone only the bias; 3.6 m aside about heading_offset * 3.6 m more
    below = drone - [0.0, 0.0, 5.0]
    assert error.observed_position(below, drone) == pytest.approx(error.estimated_position(below), abs=1e-12)
    extra = np.linalg.norm(error.observed_position(point, drone) - error.estimated_position(point))
    assert extra == pytest.approx(abs(error.heading_offset) * np.hypot(2.0, 3.0), rel=0.01)
