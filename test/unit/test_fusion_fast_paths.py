"""The batched association and the closed-form intersection trace give what the per-pair code they replaced gave."""

import numpy as np

from perception_formation.fusion.gating import mahalanobis_squared
from perception_formation.fusion.kalman import ConstantVelocityKF, intersection_trace, symmetrise
from perception_formation.fusion.object_map import ObjectMap, _choose

COLORS = ("red", "blue", "green")


def random_spd(rng, scale):
    a = rng.normal(0.0, 1.0, (3, 3))
    return scale * (a.dot(a.T) + 0.2 * np.eye(3))


def test_intersection_trace_equals_the_trace_of_the_inverse():
    rng = np.random.RandomState(3)
    for _ in range(200):
        a, b = np.linalg.inv(random_spd(rng, 0.01)), np.linalg.inv(random_spd(rng, 0.001))
        trace = intersection_trace(a, b)
        for w in (0.001, 0.2, 0.5, 0.77, 0.999):
            direct = np.trace(np.linalg.inv(w * a + (1.0 - w) * b))
            assert abs(trace(w) - direct) <= 1e-9 * direct


def reference_update_intersection(kf, z, r, iterations=40):
    """The golden-section search with one 3x3 inverse per step, as it was before intersection_trace."""
    prior_info, measurement_info = np.linalg.inv(kf.P[:3, :3]), np.linalg.inv(r)

    def trace(w):
        return float(np.trace(np.linalg.inv(w * prior_info + (1.0 - w) * measurement_info)))

    lo, hi = 1e-3, 1.0 - 1e-3
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = trace(a), trace(b)
    for _ in range(iterations):
        if fa <= fb:
            hi, b, fb = b, a, fa
            a = hi - ratio * (hi - lo)
            fa = trace(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + ratio * (hi - lo)
            fb = trace(b)
    w = 0.5 * (lo + hi)
    scale = np.concatenate((np.full(3, 1.0 / np.sqrt(w)), np.ones(3)))
    kf.P = symmetrise(kf.P * np.outer(scale, scale))
    kf.update(z, r / (1.0 - w))
    return w


def test_update_intersection_matches_the_per_step_inverse_search():
    rng = np.random.RandomState(4)
    for _ in range(100):
        p = np.eye(6)
        p[:3, :3] = random_spd(rng, 0.01)
        x = rng.normal(0.0, 1.0, 6)
        fast, slow = ConstantVelocityKF(1e-3, 1e-3, 1.0), ConstantVelocityKF(1e-3, 1e-3, 1.0)
        fast.reset(x, p)
        slow.reset(x, p)
        z, r = rng.normal(0.0, 1.0, 3), random_spd(rng, 0.001)
        w_fast, w_slow = fast.update_intersection(z, r), reference_update_intersection(slow, z, r)
        assert abs(w_fast - w_slow) <= 1e-6
        np.testing.assert_allclose(fast.x, slow.x, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(fast.P, slow.P, rtol=1e-6, atol=1e-9)  # P entries ~1e-3


def reference_pairs(m, detections):
    """The pair-by-pair gate of ObjectMap.add_detections before the batched solve."""
    pairs = []
    for d, (color, z, r) in enumerate(detections):
        for k, o in enumerate(m.objects):
            if o.color == color:
                d2 = mahalanobis_squared(z - o.position, o.covariance + r + m.association_noise)
                if d2 <= m.gate_chi2:
                    pairs.append((not o.confirmed, d2, d, k))
    return pairs


def test_batched_association_gives_the_pairwise_pairs_and_maps():
    rng = np.random.RandomState(5)
    world = [(COLORS[k % 3], rng.uniform(0.0, 10.0, 3)) for k in range(12)]
    m = ObjectMap(16.27, 3, 0.1, 1e-4, 1.0, association_noise=0.01)
    checked = 0
    for frame in range(300):
        t = 0.05 * frame
        picks = rng.choice(len(world), rng.randint(0, 6), replace=False)
        detections = [(world[k][0], world[k][1] + rng.normal(0.0, 0.2, 3), random_spd(rng, 0.002)) for k in picks]
        detections.append(("red", rng.uniform(0.0, 10.0, 3), random_spd(rng, 0.002)))  # a false positive
        expected = reference_pairs(m, detections)
        got = m._gated_pairs(detections)
        assert [p[2:] for p in got] == [p[2:] for p in expected]
        np.testing.assert_allclose([p[1] for p in got], [p[1] for p in expected], rtol=1e-9)
        checked += len(expected)
        m.add_detections(detections, t)
    assert checked > 500
    assert 12 <= len(m.confirmed()) <= 20


def reference_choose(rows, gate_chi2, first):
    """merge_maps' object-by-object choice before the vectorised first step."""
    taken, joined, joins, new = set(), [], [], []
    for i, row in enumerate(rows.tolist(), first):
        best, best_d2 = None, gate_chi2
        for k, d2 in enumerate(row):
            if d2 <= best_d2 and k not in taken:
                best, best_d2 = k, d2
        if best is None:
            new.append(i)
        else:
            taken.add(best)
            joined.append(best)
            joins.append(i)
    return joined, joins, new


def test_cluster_choice_equals_the_object_by_object_rule():
    rng = np.random.RandomState(6)
    conflicts = 0
    for _ in range(2000):
        m, k = rng.randint(1, 8), rng.randint(0, 8)
        rows = (
            rng.choice([0.5, 1.0, 3.0, 20.0, np.inf], size=(m, k)) if rng.rand() < 0.5 else rng.exponential(6, (m, k))
        )
        expected = reference_choose(rows, 9.0, 5)
        assert _choose(rows, 9.0, 5) == expected
        conflicts += len(expected[0]) < int(
            np.sum(np.min(np.where(rows <= 9.0, rows, np.inf), axis=1, initial=np.inf) < np.inf)
        )
    assert conflicts > 100  # the one-by-one path was exercised too
