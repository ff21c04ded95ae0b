"""NetworkFilter (thesis Algorithm 1): consensus cases of Table 3.2, freshness rules, averagings, no drift."""

import numpy as np
import pytest

from perception_formation.fusion.kalman import transition
from perception_formation.fusion.network_filter import (
    ACCEPT,
    INFORMATION,
    INITIALISED,
    MEAN,
    NetworkFilter,
    SharedEstimate,
    average_information,
)

NAMES = ["uav1", "uav2", "uav3"]
Q = 0.1


def make(averaging=MEAN, names=NAMES, own="uav1"):
    return NetworkFilter(
        own, names, q=Q, r=5.0, p0=1.0, averaging=averaging, neighbour_timeout=2.0, max_extrapolation=1.0
    )


def estimate(name, stamp, position, variance=1.0, velocity=(0.0, 0.0, 0.0), valid=True):
    return SharedEstimate(name, stamp, np.r_[position, velocity], variance * np.eye(6), valid)


def test_none_case_starts_from_the_measurement():
    f = make()
    assert f.correct([1.0, 2.0, 3.0], 0.5 * np.eye(3), 10.0) == INITIALISED
    np.testing.assert_allclose(f.kf.x, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(f.kf.P[:3, :3], 0.5 * np.eye(3))
    assert f.valid and f.stamp == 10.0


def test_single_case_is_the_plain_kalman_filter():
    f = make()
    f.correct([0.0, 0.0, 0.0], np.eye(3), 0.0)
    x0, p0 = f.kf.x.copy(), f.kf.P.copy()
    prior = f.prior(0.5)
    a = transition(0.5)
    np.testing.assert_allclose(prior[0], a.dot(x0))
    np.testing.assert_allclose(prior[1], a.dot(p0).dot(a.T) + Q * np.eye(6))


def test_double_case_averages_two_estimates_and_covariances():
    f = make()
    f.correct([0.0, 0.0, 0.0], 2.0 * np.eye(3), 5.0)
    assert f.set_neighbour(estimate("uav2", 5.0, [2.0, 4.0, 0.0], variance=4.0)) is None
    x, p = f.prior(5.0)
    np.testing.assert_allclose(x[:3], [1.0, 2.0, 0.0])
    own_p = f.kf.P
    np.testing.assert_allclose(p, 0.5 * (own_p + 4.0 * np.eye(6)) + Q * np.eye(6))


def test_triple_case_averages_three():
    f = make()
    f.correct([0.0, 0.0, 0.0], np.eye(3), 5.0)
    f.set_neighbour(estimate("uav2", 5.0, [3.0, 0.0, 0.0]))
    f.set_neighbour(estimate("uav3", 5.0, [0.0, 3.0, 0.0]))
    x, _ = f.prior(5.0)
    np.testing.assert_allclose(x[:3], [1.0, 1.0, 0.0])


def test_only_a_neighbour_sees():
    f = make(own="uav2")
    f.set_neighbour(estimate("uav1", 3.0, [1.0, 1.0, 1.0]))
    assert f.propagate(now=3.1)
    np.testing.assert_allclose(f.kf.x[:3], [1.0, 1.0, 1.0])
    np.testing.assert_allclose(f.kf.P, (1.0 + Q) * np.eye(6))
    assert f.stamp == 3.0 and f.valid


def test_stale_invalid_and_non_finite_neighbours_are_left_out():
    f = make()
    f.correct([0.0, 0.0, 0.0], np.eye(3), 10.0)
    f.set_neighbour(estimate("uav2", 7.0, [9.0, 9.0, 9.0]))  # 3 s old > timeout 2 s
    assert f.set_neighbour(estimate("uav3", 10.0, [9.0, 9.0, 9.0], valid=False)) == "not valid"
    bad = estimate("uav3", 10.0, [np.nan, 0.0, 0.0])
    assert f.set_neighbour(bad) == "position is not finite"
    assert [e.name for e in f.fresh_sources(10.0)] == ["uav1"]


def test_unknown_and_own_names_are_refused():
    f = make()
    assert "unknown drone" in f.set_neighbour(estimate("uav9", 0.0, [0.0, 0.0, 0.0]))
    assert "unknown drone" in f.set_neighbour(estimate("uav1", 0.0, [0.0, 0.0, 0.0]))


def test_older_estimate_than_held_is_refused():
    f = make()
    f.set_neighbour(estimate("uav2", 5.0, [0.0, 0.0, 0.0]))
    assert f.set_neighbour(estimate("uav2", 4.0, [1.0, 0.0, 0.0])) is not None


def test_works_for_25_drones():
    names = ["uav%d" % i for i in range(1, 26)]
    f = make(names=names)
    for i, n in enumerate(names[1:]):
        f.set_neighbour(estimate(n, 1.0, [float(i), 0.0, 0.0]))
    assert f.correct([11.5, 0.0, 0.0], np.eye(3), 1.0) == ACCEPT
    np.testing.assert_allclose(f.kf.x[0], 11.5)  # prior mean is 11.5 as well


def test_information_averaging_weights_by_confidence_and_stays_conservative():
    states = [np.r_[0.0, 0, 0, 0, 0, 0], np.r_[10.0, 0, 0, 0, 0, 0]]
    covs = [0.1 * np.eye(6), 10.0 * np.eye(6)]
    x, p = average_information(states, covs)
    assert x[0] == pytest.approx(10.0 * (1.0 / 10.0) / (1.0 / 0.1 + 1.0 / 10.0))
    # never more confident than the best input (no re-counting of shared information)
    assert np.all(np.linalg.eigvalsh(p - 0.1 * np.eye(6)) >= -1e-12)
    # identical inputs give back the input (the plain information sum would halve the covariance)
    x2, p2 = average_information([states[0]] * 3, [covs[0]] * 3)
    np.testing.assert_allclose(p2, covs[0])


def test_velocity_is_not_extrapolated_beyond_the_limit():
    f = make(own="uav2")
    f.max_extrapolation = 0.5
    f.set_neighbour(estimate("uav1", 1.0, [0.0, 0.0, 0.0], velocity=(1.0, 0.0, 0.0)))
    x, _ = f.prior(1.0 + 1.9)  # 1.9 s later but within the neighbour timeout
    assert x[0] == pytest.approx(0.5)


def test_without_new_information_the_estimate_is_kept_as_is():
    f = make(own="uav2")
    f.set_neighbour(estimate("uav1", 1.0, [1.0, 2.0, 3.0], velocity=(1.0, 0.0, 0.0)))
    f.propagate(now=1.05)
    before_x, before_p = f.kf.x.copy(), f.kf.P.copy()
    for now in np.arange(1.1, 30.0, 0.1):
        assert not f.propagate(now)
    np.testing.assert_array_equal(f.kf.x, before_x)
    np.testing.assert_array_equal(f.kf.P, before_p)
    assert f.age(30.0) == pytest.approx(29.0)


def test_three_filters_reach_consensus_when_only_one_sees():
    rng = np.random.RandomState(0)
    filters = [NetworkFilter(n, NAMES, q=1e-3, r=1e-3, p0=1.0, averaging=INFORMATION) for n in NAMES]
    truth = np.array([3.0, -1.0, 0.0])
    errors, disagreement = [], []
    for k in range(300):
        t = k / 30.0
        filters[0].correct(truth + rng.normal(0.0, 0.02, 3), 0.02**2 * np.eye(3), t)
        if k % 3 == 0:
            shared = [f.estimate() for f in filters]
            for f in filters:
                for e in shared:
                    if e.name != f.own_name and e.valid:
                        f.set_neighbour(e)
                f.propagate(t)
        if k >= 150:
            positions = [f.kf.x[:3] for f in filters]
            errors.extend(np.linalg.norm(p - truth) for p in positions)
            disagreement.append(max(np.linalg.norm(a - b) for a in positions for b in positions))
    assert np.sqrt(np.mean(np.square(errors))) < 0.03
    assert np.mean(disagreement) < 0.03
