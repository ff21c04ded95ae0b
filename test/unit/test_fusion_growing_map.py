"""object_map: a map that grows restarts the estimate at once; a map whose known objects moved is still gated.

During the search the merged map gains objects one by one, and each one moves the centroid far outside the gate.
The gate used to reject those frames until confirm_count of them agreed (in a 60 s bench run 11 of 922 images,
0.33-0.5 s late at the reference); a map that only grew is told from an outlier by its objects: every object behind
the estimate is still there.
"""

import numpy as np

from perception_formation.fusion.centroid_fusion import OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.gating import ACCEPT, JUMP, REJECT, JumpConfirmingGate
from perception_formation.fusion.network_filter import INITIALISED, NetworkFilter, SharedEstimate
from perception_formation.fusion.object_map import MapObject, counterparts

SIGMA = 0.03
FRAME = 1.0 / 30.0
R = 0.05**2 * np.eye(3)
TRUTH = np.array([2.0, 1.0, 0.0])
RED, BLUE, PURPLE = ("red", (0.0, 0.0, 0.0)), ("blue", (4.0, 0.0, 0.0)), ("purple", (2.0, 4.0, 0.0))


def frame(objects, rng):
    return [(c, np.asarray(p) + rng.normal(0.0, SIGMA, 3), SIGMA**2 * np.eye(3)) for c, p in objects]


def fly(fusion, objects, rng, t, seconds):
    """Frames of `objects` for `seconds`; the filter's results."""
    results = []
    for _ in range(int(round(seconds / FRAME))):
        t += FRAME
        results.append(fusion.add_detections(frame(objects, rng), t))
    return results, t


def test_each_object_confirmed_during_the_search_restarts_the_estimate_at_once():
    rng = np.random.RandomState(0)
    fusion = CentroidFusion("uav1", ["uav1"], FusionConfig(mode=OBJECT_MAP))
    results, t = fly(fusion, [RED], rng, 0.0, 2.0)
    assert INITIALISED in results
    for seen, centroid in (([RED, BLUE], [2.0, 0.0]), ([RED, BLUE, PURPLE], [2.0, 4.0 / 3.0])):
        results, t = fly(fusion, seen, rng, t, 2.0)
        assert REJECT not in results
        assert results.count(JUMP) == 1  # the frame the new object is confirmed: the map grew
        assert fusion.goal().num_objects == len(seen)
        np.testing.assert_allclose(fusion.goal().centroid[:2], centroid, atol=0.05)
    assert fusion.rejected == 0


def converged_filter(rng):
    f = NetworkFilter("uav1", ["uav1"], q=1e-3, r=1e-3, p0=1.0, gate=JumpConfirmingGate(16.27, 10))
    for k in range(60):
        f.correct(TRUTH + rng.normal(0.0, 0.05, 3), R, k * FRAME)
    return f, 60 * FRAME


def test_a_grown_map_whose_known_objects_stayed_restarts_at_its_centroid():
    rng = np.random.RandomState(1)
    f, t = converged_filter(rng)
    grown = TRUTH + [1.5, -1.0, 0.0]  # far out of the gate
    assert f.correct(grown, R, t + FRAME, grown_from=(TRUTH + rng.normal(0.0, 0.05, 3), R)) == JUMP
    np.testing.assert_allclose(f.kf.x[:3], grown)
    assert f.correct(grown + rng.normal(0.0, 0.05, 3), R, t + 2 * FRAME) == ACCEPT


def test_a_grown_map_whose_known_objects_moved_is_gated():
    rng = np.random.RandomState(2)
    f, t = converged_filter(rng)
    before = f.kf.x.copy()
    moved = TRUTH + [0.0, 1.0, 0.0]  # the objects behind the estimate, 1 m off: an outlier, not a growing map
    for k in range(3):
        assert f.correct(moved + [1.0, 0.0, 0.0], R, t + (k + 1) * FRAME, grown_from=(moved, R)) == REJECT
    np.testing.assert_array_equal(f.kf.x, before)
    assert f.gate.streak_length == 3  # still counted towards a confirmed jump


def test_a_neighbour_map_that_adds_an_object_is_taken_from_the_next_own_frame():
    rng = np.random.RandomState(2)
    fusion = CentroidFusion("uav1", ["uav1", "uav2"], FusionConfig(mode=OBJECT_MAP))
    _, t = fly(fusion, [RED, BLUE], rng, 0.0, 3.0)
    cov = 0.01**2 * np.eye(3)
    same = [MapObject(i, c, p, cov, 50, True) for i, (c, p) in enumerate([RED, BLUE, PURPLE])]
    # its estimate predates uav1's last frame: only its map tells uav1 about PURPLE
    estimate = SharedEstimate("uav2", t - 1.0, np.r_[2.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.01 * np.eye(6), True, 2.0, 2)
    assert fusion.add_neighbour(estimate, same) is None
    results, t = fly(fusion, [RED, BLUE], rng, t, 0.2)
    assert REJECT not in results and fusion.goal().num_objects == 3
    np.testing.assert_allclose(fusion.goal().centroid[:2], [2.0, 4.0 / 3.0], atol=0.05)


def test_counterparts_pair_each_earlier_object_with_one_of_its_colour_within_the_gate():
    cov = 0.1**2 * np.eye(3)

    def objects(*items):
        return [MapObject(i, c, p, cov) for i, (c, p) in enumerate(items)]

    earlier = objects(("red", (0.0, 0.0, 0.0)), ("red", (1.0, 0.0, 0.0)))
    now = objects(BLUE, ("red", (1.0, 0.05, 0.0)), ("red", (0.05, 0.0, 0.0)))
    assert [o.id for o in counterparts(now, earlier, 16.27)] == [2, 1]
    assert counterparts(objects(("red", (0.05, 0.0, 0.0)), BLUE), earlier, 16.27) is None  # one red for two
    assert counterparts(objects(("blue", (0.0, 0.0, 0.0)), ("red", (1.0, 0.0, 0.0))), earlier, 16.27) is None
    assert counterparts(objects(("red", (0.0, 0.0, 0.0)), ("red", (1.0, 0.9, 0.0))), earlier, 16.27) is None
    assert counterparts(objects(), [], 16.27) == []


def test_a_map_whose_count_flickers_restarts_the_estimate_only_when_it_reaches_a_new_size():
    """A neighbour's red object flickering between the own red one and 2.5 m off (an unaligned duplicate near the
    merge gate, as in mission_offsets_coverage.test): the merged map holds 3, then 4, 3, 4... objects. Before the
    rule, every 3 -> 4 restarted the estimate (20 restarts in 5 s here)."""
    rng = np.random.RandomState(0)
    fusion = CentroidFusion("uav1", ["uav1", "uav2"], FusionConfig(mode=OBJECT_MAP))
    _, t = fly(fusion, [RED, BLUE], rng, 0.0, 2.0)
    cov = 0.01**2 * np.eye(3)
    purple = MapObject(1, "purple", np.array([2.0, 4.0, 0.0]), cov, 50, True)
    near = [MapObject(0, "red", np.array([0.0, 0.0, 0.0]), cov, 50, True), purple]
    far = [MapObject(0, "red", np.array([0.0, 2.5, 0.0]), cov, 50, True), purple]
    results, counts = [], set()
    for k in range(150):
        t += FRAME
        estimate = SharedEstimate("uav2", t, np.r_[2.0, 1.3, 0.0, 0.0, 0.0, 0.0], np.eye(6), True, 3.0, 2)
        fusion.add_neighbour(estimate, near if (k // 4) % 2 == 0 else far)
        results.append(fusion.add_detections(frame([RED, BLUE], rng), t))
        counts.add(len(fusion.merged_map()))
    assert counts == {3, 4}
    assert results.count(JUMP) == 2  # 2 -> 3 and 3 -> 4 objects, the first time each
    assert fusion.largest_map_behind == 4
