"""The batched association and the closed-form intersection trace give what the per-pair code they replaced gave."""

import numpy as np

from perception_formation.fusion.gating import mahalanobis_squared
from perception_formation.fusion.kalman import ConstantVelocityKF, golden_section_minimum, intersection_trace
from perception_formation.fusion.object_map import ObjectMap, choose_clusters, choose_one_by_one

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


def per_step_inverse_weight(kf, r, iterations=40):
    """The weight as it was chosen before intersection_trace: one 3x3 inverse per golden-section step."""
    prior_info, measurement_info = np.linalg.inv(kf.P[:3, :3]), np.linalg.inv(r)

    def trace(w):
        return float(np.trace(np.linalg.inv(w * prior_info + (1.0 - w) * measurement_info)))

    return golden_section_minimum(trace, 1e-3, 1.0 - 1e-3, iterations)


def test_golden_section_minimum_finds_the_minimum_of_a_convex_function():
    for centre in (0.001, 0.1, 0.37, 0.9, 0.999):
        x = golden_section_minimum(lambda w, c=centre: (w - c) ** 2 + 1.0, 1e-3, 1.0 - 1e-3, 40)
        assert abs(x - centre) <= 1e-7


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
        w_slow = per_step_inverse_weight(slow, r)
        w_fast = fast.update_intersection(z, r)
        assert abs(w_fast - w_slow) <= 1e-6
        # the update at the weight chosen: compared at the same weight, since the 1e-6 the weights may differ by
        # moves the state by about as much relatively (1.2e-6 seen on one machine's BLAS)
        slow.apply_intersection(z, r, w_fast)
        np.testing.assert_allclose(fast.x, slow.x, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(fast.P, slow.P, rtol=1e-9, atol=1e-12)  # P entries ~1e-3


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


def test_the_one_by_one_rule():
    gate = 9.0
    inf = np.inf
    # Both objects want cluster 0: the first takes it, the second its next nearest within the gate.
    assert choose_one_by_one(np.array([[1.0, 5.0], [0.5, 4.0]]), gate, 0) == ([0, 1], [0, 1], [])
    # The second's only cluster within the gate is taken: it starts a new cluster.
    assert choose_one_by_one(np.array([[1.0, 5.0], [0.5, 12.0]]), gate, 3) == ([0], [3], [4])
    # Outside the gate or another colour (inf): new clusters.
    assert choose_one_by_one(np.array([[9.5, inf], [inf, inf]]), gate, 0) == ([], [], [0, 1])
    # On the gate is within; of equally near clusters the last.
    assert choose_one_by_one(np.array([[9.0, inf]]), gate, 0) == ([0], [0], [])
    assert choose_one_by_one(np.array([[2.0, 2.0, 3.0]]), gate, 0) == ([1], [0], [])


def test_the_vectorised_choice_equals_the_one_by_one_rule():
    rng = np.random.RandomState(6)
    vectorised = 0
    for _ in range(2000):
        m, k = rng.randint(1, 8), rng.randint(0, 8)
        rows = (
            rng.choice([0.5, 1.0, 3.0, 20.0, np.inf], size=(m, k)) if rng.rand() < 0.5 else rng.exponential(6, (m, k))
        )
        expected = choose_one_by_one(rows, 9.0, 5)
        assert choose_clusters(rows, 9.0, 5) == expected
        within = np.where(rows <= 9.0, rows, np.inf)
        firsts = [int(np.argmin(r[::-1])) for r in within if k and np.isfinite(r).any()]
        vectorised += len(set(firsts)) == len(firsts)
    assert 500 < vectorised < 1900  # both paths: rows without conflicts (vectorised) and with (one by one)
