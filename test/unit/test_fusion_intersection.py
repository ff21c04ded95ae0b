"""Covariance-intersection correction (kalman.update_intersection) and where the network filter uses it."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.kalman import ConstantVelocityKF
from perception_formation.fusion.network_filter import INTERSECTION, KALMAN, NetworkFilter

R = np.diag([0.02, 0.03, 0.05])


def filter_at(p_position):
    kf = ConstantVelocityKF(1e-3, 1e-3, 1.0)
    p = np.eye(6)
    p[:3, :3] = p_position
    kf.reset(np.zeros(6), p)
    return kf


def test_the_same_information_twice_is_not_counted_twice():
    ci, kalman = filter_at(R), filter_at(R)
    ci.update_intersection(np.zeros(3), R)
    kalman.update(np.zeros(3), R)
    np.testing.assert_allclose(ci.P[:3, :3], R, rtol=1e-3)  # intersection of identical estimates: unchanged
    np.testing.assert_allclose(kalman.P[:3, :3], R / 2, rtol=1e-9)  # the Kalman update halves it


def test_weight_minimises_the_trace_and_the_result_is_the_intersection():
    prior = np.array([[0.1, 0.02, 0.0], [0.02, 0.01, 0.0], [0.0, 0.0, 0.2]])
    kf = filter_at(prior)
    w = kf.update_intersection(np.array([0.1, -0.1, 0.0]), R)

    def intersection(w):
        return np.linalg.inv(w * np.linalg.inv(prior) + (1 - w) * np.linalg.inv(R))

    grid = np.linspace(0.001, 0.999, 9981)
    best = grid[np.argmin([np.trace(intersection(g)) for g in grid])]
    assert w == pytest.approx(best, abs=2e-4)
    np.testing.assert_allclose(kf.P[:3, :3], intersection(w), rtol=1e-6)
    # the state is the intersection's weighted mean of prior (0) and measurement
    expected = intersection(w) @ ((1 - w) * np.linalg.inv(R) @ np.array([0.1, -0.1, 0.0]))
    np.testing.assert_allclose(kf.x[:3], expected, atol=1e-9)


def test_repeated_updates_keep_the_velocity_variance_bounded():
    kf = filter_at(R)
    for _ in range(3000):  # 100 s of 30 Hz frames of one static point
        kf.predict(1.0 / 30.0)
        kf.update_intersection(np.zeros(3), R)
    assert np.all(np.isfinite(kf.P))
    assert np.max(np.diag(kf.P)[3:]) < 1.0  # P0's velocity variance is 1: never inflated beyond it
    assert np.trace(kf.P[:3, :3]) <= np.trace(R) * 1.05


def test_object_map_fuses_by_intersection_and_centroid_memory_by_kalman():
    names = ["uav1", "uav2"]
    assert CentroidFusion("uav1", names, FusionConfig(mode=OBJECT_MAP)).filter.correction == INTERSECTION
    assert CentroidFusion("uav1", names, FusionConfig(mode=CENTROID_MEMORY)).filter.correction == KALMAN
    with pytest.raises(ValueError):
        NetworkFilter("uav1", names, 0.1, 5.0, 1.0, correction="average")
