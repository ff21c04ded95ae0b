"""centroid_memory (thesis) vs object_map on scripted detection sequences with a known true centroid."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.centroid_memory import CentroidMemory, frame_centroid
from perception_formation.fusion.object_map import MapObject, ObjectMap, map_centroid, merge_maps

NAMES = ["uav1", "uav2"]
A, B, C, D = ("red", (0.0, 0.0, 0.0)), ("blue", (2.0, 0.0, 0.0)), ("red", (6.0, 0.0, 0.0)), ("purple", (6.0, 4.0, 0.0))
TRUE_CENTROID = np.array([3.5, 1.0, 0.0])


def frame(objects, rng, sigma=0.02):
    cov = sigma**2 * np.eye(3)
    return [(c, np.asarray(p) + rng.normal(0.0, sigma, 3), cov) for c, p in objects]


def exchange(fusions, t):
    for f in fusions:
        f.tick(t)
    shared = [(f.estimate(), f.shared_objects()) for f in fusions]
    for f in fusions:
        for e, objects in shared:
            if e.name != f.filter.own_name and e.valid:
                f.add_neighbour(e, objects)


def run_two_drones(mode, seconds=6.0):
    """uav1 sees A and B, uav2 sees C and D: neither sees all, the network does."""
    rng = np.random.RandomState(0)
    fusions = [CentroidFusion(n, NAMES, FusionConfig(mode=mode)) for n in NAMES]
    for k in range(int(seconds * 30)):
        t = k / 30.0
        fusions[0].add_detections(frame([A, B], rng), t)
        fusions[1].add_detections(frame([C, D], rng), t + 0.005)
        if k % 3 == 0:
            exchange(fusions, t + 0.01)
    return fusions


def test_object_map_finds_the_true_centroid_of_all_detectable_objects():
    for f in run_two_drones(OBJECT_MAP):
        g = f.goal()
        assert g.valid and g.num_objects == 4
        np.testing.assert_allclose(g.centroid, TRUE_CENTROID, atol=0.02)


def test_centroid_memory_is_biased_when_drones_see_different_subsets():
    goals = [f.goal().centroid for f in run_two_drones(CENTROID_MEMORY)]
    # each drone's memory holds filtered centroids of its own subset, pulled towards the other drone's by the
    # consensus prediction: the goals lie on the segment between the subset centroids, each nearer its own subset
    subset1, subset2 = np.array([1.0, 0.0, 0.0]), np.array([6.0, 2.0, 0.0])
    direction = (subset2 - subset1) / np.linalg.norm(subset2 - subset1)
    along = []
    for g in goals:
        s = (g - subset1).dot(direction)
        assert np.linalg.norm(subset1 + s * direction - g) < 0.05
        along.append(s / np.linalg.norm(subset2 - subset1))
    assert 0.0 < along[0] < 0.5 < along[1] < 1.0
    for g in goals:
        assert np.linalg.norm(g - TRUE_CENTROID) > 0.3
    assert np.linalg.norm(goals[0] - goals[1]) > 0.5


def test_centroid_memory_of_one_drone_seeing_everything_is_the_true_centroid():
    rng = np.random.RandomState(1)
    f = CentroidFusion("uav1", ["uav1"], FusionConfig(mode=CENTROID_MEMORY))
    for k in range(90):
        f.add_detections(frame([A, B, C, D], rng), k / 30.0)
    np.testing.assert_allclose(f.goal().centroid, TRUE_CENTROID, atol=0.03)


def test_memory_is_a_fifo_of_20_whose_mean_is_the_goal():
    m = CentroidMemory(20)
    for k in range(30):
        m.push([float(k), 0.0, 0.0], np.eye(3))
    assert len(m) == 20
    assert m.mean()[0] == pytest.approx(np.mean(np.arange(10, 30)))
    assert np.all(np.diag(m.covariance()) >= 1.0)
    m.clear()
    assert m.mean() is None


def test_frame_centroid_covariance_of_independent_detections():
    z, cov = frame_centroid([[0, 0, 0], [2, 0, 0]], [np.eye(3), 3.0 * np.eye(3)])
    np.testing.assert_allclose(z, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(cov, np.eye(3))


def test_object_map_associates_by_colour_and_distance_and_confirms_after_k_hits():
    m = ObjectMap(gate_chi2=16.27, confirm_hits=3, confirm_time=0.0, process_noise=0.0, tentative_timeout=1.0)
    r = 0.01 * np.eye(3)
    m.add_detections([("red", [0, 0, 0], r), ("blue", [0.05, 0, 0], r)], 0.0)
    assert len(m.objects) == 2 and not m.confirmed()
    m.add_detections([("red", [0.02, 0, 0], r), ("red", [3, 0, 0], r)], 0.1)  # far red = another object
    assert len(m.objects) == 3
    m.add_detections([("red", [0.01, 0, 0], r)], 0.2)
    assert [o.color for o in m.confirmed()] == ["red"]
    np.testing.assert_allclose(m.confirmed()[0].position, [0.01, 0, 0], atol=1e-9)
    m.add_detections([("red", [0.0, 0, 0], r)], 1.5)  # the unconfirmed ones time out
    assert len(m.objects) == 1


def test_object_map_keeps_one_track_when_a_well_known_object_is_seen_a_few_cm_off():
    """Hundreds of hits shrink a track's covariance to millimetres; a detection with a 9 cm systematic error
    (drone localisation, a cube's side face) must still join it instead of spawning a duplicate object."""
    m = ObjectMap(
        16.27, confirm_hits=3, confirm_time=0.0, process_noise=0.0, tentative_timeout=1.0, association_noise=0.0625
    )
    r = 1e-4 * np.eye(3)  # 1 cm camera noise
    for k in range(300):
        m.add_detections([("red", [2.0, 4.0, 0.15], r)], 0.033 * k)
    m.add_detections([("red", [2.08, 4.04, 0.15], r)], 10.0)
    assert len(m.objects) == 1
    m.add_detections([("red", [3.5, 4.0, 0.15], r)], 10.1)  # 1.5 m away: another object
    assert len(m.objects) == 2
    without = ObjectMap(16.27, confirm_hits=3, confirm_time=0.0, process_noise=0.0, tentative_timeout=1.0)
    for k in range(300):
        without.add_detections([("red", [2.0, 4.0, 0.15], r)], 0.033 * k)
    without.add_detections([("red", [2.08, 4.04, 0.15], r)], 10.0)
    assert len(without.objects) == 2  # the failure the association noise prevents


def test_merge_adds_information_of_the_same_object_seen_by_two_drones():
    r = 0.02 * np.eye(3)
    mine = [MapObject(0, "red", [0.0, 0.0, 0.0], r, 10, True)]
    theirs = [MapObject(0, "red", [0.1, 0.0, 0.0], r, 10, True), MapObject(1, "blue", [0.1, 0.0, 0.0], r, 10, True)]
    merged = merge_maps([mine, theirs], gate_chi2=16.27, localisation_noise=0.0)
    assert sorted(o.color for o in merged) == ["blue", "red"]
    red = [o for o in merged if o.color == "red"][0]
    np.testing.assert_allclose(red.position, [0.05, 0.0, 0.0])
    np.testing.assert_allclose(red.covariance, 0.01 * np.eye(3))
    c, cov = map_centroid(merged)
    np.testing.assert_allclose(c, [0.075, 0.0, 0.0])
    np.testing.assert_allclose(cov, (0.01 + 0.02) / 4.0 * np.eye(3))


def test_localisation_noise_lets_offset_maps_merge():
    r = 1e-4 * np.eye(3)
    mine = [MapObject(0, "red", [0.0, 0.0, 0.0], r, 10, True)]
    theirs = [MapObject(0, "red", [0.3, 0.0, 0.0], r, 10, True)]
    assert len(merge_maps([mine, theirs], 16.27, 0.0)) == 2
    assert len(merge_maps([mine, theirs], 16.27, 0.0625)) == 1


def test_clear_forgets_everything():
    f = run_two_drones(OBJECT_MAP, seconds=2.0)[0]
    f.clear()
    assert not f.goal().valid and not f.map.objects and not f.filter.neighbours
