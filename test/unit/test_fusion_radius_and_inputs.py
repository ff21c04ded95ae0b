"""Formation radius (continuous, with a minimum) and input validation (stamps, clock jumps, finiteness)."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.formation_radius import FormationRadius, spread_radius
from perception_formation.fusion.input_validation import ClockWatch, StampPolicy, all_finite, is_covariance


def original_radius(top):
    """The original's rule (SensFuse.cpp L454-463), for comparison."""
    return 4.0 if top < 4.0 else 0.5 * top


def test_radius_has_a_minimum_and_follows_the_spread():
    radius = FormationRadius(min_radius=4.0, radius_scale=0.5)
    assert radius(0.0) == 4.0
    assert radius(3.9) == 4.0
    assert radius(10.0) == 5.0


def test_radius_is_continuous_where_the_original_jumps():
    radius = FormationRadius(min_radius=4.0, radius_scale=0.5)
    assert original_radius(3.999) - original_radius(4.001) > 1.9  # the original's jump: 4.0 m -> 2.0 m
    spreads = np.linspace(0.0, 20.0, 20001)
    values = np.array([radius(s) for s in spreads])
    assert np.max(np.abs(np.diff(values))) <= 0.5 * (spreads[1] - spreads[0]) + 1e-12
    assert np.all(values >= 4.0)
    for s in (0.0, 2.0, 8.0, 12.0):  # equal to the original wherever the original is not below the minimum
        assert radius(s) == pytest.approx(original_radius(s))


def test_spread_is_horizontal():
    assert spread_radius([[3.0, 4.0, 10.0], [0.0, 1.0, 0.0]], [0.0, 0.0, 0.0]) == pytest.approx(5.0)
    assert spread_radius([], [0.0, 0.0, 0.0]) == 0.0


def test_stamp_policy():
    policy = StampPolicy(max_future=0.2, max_age=1.0)
    assert policy.problem(10.0, 10.0) is None
    assert "future" in policy.problem(10.5, 10.0)
    assert "old" in policy.problem(8.0, 10.0)
    assert policy.problem(float("nan"), 10.0) == "non-finite stamp"


def test_clock_jump_backwards_is_detected_once():
    watch = ClockWatch(tolerance=0.5)
    assert not watch.jumped_back(100.0)
    assert not watch.jumped_back(99.8)  # small jitter
    assert watch.jumped_back(3.0)
    assert not watch.jumped_back(3.1)


def test_finiteness_and_covariance_checks():
    assert all_finite([1.0, 2.0], np.eye(2))
    assert not all_finite([1.0, np.inf])
    assert is_covariance(np.eye(3))
    assert not is_covariance(np.array([[1.0, 2.0], [2.0, 1.0]]))
    assert not is_covariance(np.array([[1.0, 0.1], [0.0, 1.0]]))


def test_after_a_reset_the_pipeline_starts_cleanly_at_the_new_clock():
    f = CentroidFusion("uav1", ["uav1", "uav2"], FusionConfig())
    r = 0.01 * np.eye(3)
    for k in range(60):
        f.add_detections([("red", [1.0, 1.0, 0.0], r)], 1000.0 + k / 30.0)
    assert f.goal().valid
    f.clear()  # what the nodelet does when its ClockWatch reports a jump backwards
    for k in range(60):
        f.add_detections([("red", [5.0, 1.0, 0.0], r)], 1.0 + k / 30.0)
    np.testing.assert_allclose(f.goal().centroid, [5.0, 1.0, 0.0], atol=1e-3)
