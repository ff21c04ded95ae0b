"""Mahalanobis gate: a false positive (thesis Fig. 5.14) is rejected, a real jump is accepted after confirmation."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.gating import ACCEPT, JUMP, REJECT, JumpConfirmingGate
from perception_formation.fusion.network_filter import INITIALISED, NetworkFilter

R = 0.05**2 * np.eye(3)


def converged_filter(truth, rng, confirm_count=5):
    f = NetworkFilter("uav1", ["uav1"], q=1e-3, r=1e-3, p0=1.0, gate=JumpConfirmingGate(16.27, confirm_count))
    for k in range(60):
        f.correct(truth + rng.normal(0.0, 0.05, 3), R, k / 30.0)
    return f, 60 / 30.0


def test_gate_alone():
    gate = JumpConfirmingGate(chi2=9.0, confirm_count=3)
    s = np.eye(3)
    assert gate.test([1.0, 1.0, 1.0], np.zeros(3), s, s) == ACCEPT  # d2 = 3
    assert gate.test([5.0, 0.0, 0.0], np.zeros(3), s, s) == REJECT
    assert gate.test([0.0, 5.0, 0.0], np.zeros(3), s, s) == REJECT  # not consistent with the first: new streak
    assert gate.streak_length == 1
    assert gate.test([0.1, 5.0, 0.0], np.zeros(3), s, s) == REJECT
    assert gate.test([0.0, 5.1, 0.0], np.zeros(3), s, s) == JUMP
    np.testing.assert_allclose(gate.streak_mean(), [0.1 / 3, 15.1 / 3, 0.0])


def test_false_positive_is_rejected_and_does_not_move_the_estimate():
    rng = np.random.RandomState(1)
    truth = np.array([2.0, 1.0, 0.0])
    f, t = converged_filter(truth, rng)
    before = f.kf.x.copy()
    # the hanging object: seen from 0.3 m, i.e. close to the drone at 5 m height, in a few scattered frames
    for k, fp in enumerate(([2.5, 1.2, 4.7], [3.1, 0.8, 4.6], [1.2, 1.9, 4.7])):
        assert f.correct(fp, R, t + 0.1 * (k + 1)) == REJECT
    np.testing.assert_array_equal(f.kf.x, before)
    assert f.correct(truth + rng.normal(0.0, 0.05, 3), R, t + 0.5) == ACCEPT


def test_real_jump_is_accepted_after_confirm_count_consistent_measurements():
    rng = np.random.RandomState(2)
    truth = np.array([2.0, 1.0, 0.0])
    f, t = converged_filter(truth, rng, confirm_count=5)
    moved = truth + np.array([1.5, -1.0, 0.0])
    results = [f.correct(moved + rng.normal(0.0, 0.05, 3), R, t + (k + 1) / 30.0) for k in range(5)]
    assert results == [REJECT] * 4 + [JUMP]
    assert np.linalg.norm(f.kf.x[:3] - moved) < 0.1
    assert f.correct(moved + rng.normal(0.0, 0.05, 3), R, t + 6 / 30.0) == ACCEPT


def _frame(objects, rng, sigma=0.03):
    cov = sigma**2 * np.eye(3)
    return [(c, np.asarray(p) + rng.normal(0.0, sigma, 3), cov) for c, p in objects]


OBJECTS = [("red", (0.0, 0.0, 0.0)), ("blue", (2.0, 0.0, 0.0)), ("purple", (1.0, 2.0, 0.0))]


def test_centroid_memory_keeps_a_frame_with_a_hanging_object_out_of_the_memory():
    rng = np.random.RandomState(3)
    f = CentroidFusion(
        "uav1", ["uav1"], FusionConfig(mode=CENTROID_MEMORY, q=1e-3, measurement_noise=1e-3, confirm_count=10)
    )
    for k in range(60):
        f.add_detections(_frame(OBJECTS, rng), k / 30.0)
    goal_before = f.goal().centroid
    hanging = ("red", np.array([1.2, 0.5, 1.2]), 0.03**2 * np.eye(3))  # low enough to pass the height filter
    for k in range(3):
        assert f.add_detections(_frame(OBJECTS, rng) + [hanging], 2.0 + k / 30.0) == REJECT
    assert np.linalg.norm(f.goal().centroid - goal_before) < 0.02
    np.testing.assert_allclose(f.goal().centroid, [1.0, 2.0 / 3.0, 0.0], atol=0.03)


@pytest.mark.parametrize("mode", [CENTROID_MEMORY, OBJECT_MAP])
def test_detections_high_above_the_ground_are_dropped(mode):
    rng = np.random.RandomState(5)
    f = CentroidFusion("uav1", ["uav1"], FusionConfig(mode=mode, max_object_height=1.5))
    airborne = ("red", np.array([0.5, 0.5, 4.0]), 0.01**2 * np.eye(3))  # hanging 1 m under a drone at 5 m
    for k in range(90):
        f.add_detections(_frame(OBJECTS, rng) + [airborne], k / 30.0)
    assert f.rejected_airborne == 90
    np.testing.assert_allclose(f.goal().centroid[:2], [1.0, 2.0 / 3.0], atol=0.05)


def test_object_map_never_confirms_a_false_positive_that_moves_with_the_drone():
    rng = np.random.RandomState(4)
    f = CentroidFusion("uav1", ["uav1"], FusionConfig(mode=OBJECT_MAP))
    for k in range(120):
        t = k / 30.0
        drone = np.array([0.3 * t, 0.0, 5.0])  # flying at 0.3 m/s, the hanging part stays 0.3 m below the camera
        hanging = ("red", drone - [0.0, 0.0, 0.3] + rng.normal(0.0, 0.01, 3), 0.01**2 * np.eye(3))
        f.add_detections(_frame(OBJECTS, rng) + [hanging], t)
    assert len(f.map.confirmed()) == 3
    assert f.goal().num_objects == 3
    np.testing.assert_allclose(f.goal().centroid, [1.0, 2.0 / 3.0, 0.0], atol=0.03)


def test_first_measurement_initialises_without_gate():
    f = NetworkFilter("uav1", ["uav1"], q=1e-3, r=1e-3, p0=1.0, gate=JumpConfirmingGate(16.27, 5))
    assert f.correct([100.0, 0.0, 0.0], R, 0.0) == INITIALISED
