"""MapAlignment: a neighbour's map offset is found from the objects both drones see, robustly and by bounded steps."""

import numpy as np
import pytest

from perception_formation.fusion.map_alignment import MapAlignment, estimate_offset

OBJECTS = [
    ("red", (0.0, 0.0, 0.0)),
    ("blue", (3.0, 0.5, 0.0)),
    ("green", (1.0, 4.0, 0.0)),
    ("red", (5.0, 5.0, 0.0)),
    ("yellow", (-2.0, 3.0, 0.0)),
]


def _shifted(objects, offset, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    return [(c, np.array(p) + np.r_[offset, 0.0] + rng.normal(0.0, noise, 3)) for c, p in objects]


def test_the_offset_of_a_shifted_map_is_found():
    neighbour = _shifted(OBJECTS, [-1.7, 1.1], noise=0.05)
    offset, inliers = estimate_offset(OBJECTS, neighbour, 0.7, 2, 6.0)
    assert inliers == 5 and offset == pytest.approx([1.7, -1.1], abs=0.06)


def test_partly_overlapping_maps_and_a_wrong_object_do_not_pull_it():
    # the neighbour saw three of the own objects and two the own drone never saw, plus a mis-placed red one
    neighbour = _shifted(OBJECTS[:3], [2.0, 2.0]) + [("cyan", (9.0, 9.0, 0.0)), ("red", (-4.0, -4.0, 0.0))]
    offset, inliers = estimate_offset(OBJECTS, neighbour, 0.7, 2, 6.0)
    assert inliers == 3 and offset == pytest.approx([-2.0, -2.0], abs=1e-9)


def test_too_few_shared_objects_or_too_far_give_nothing():
    assert estimate_offset(OBJECTS, _shifted(OBJECTS[:1], [1.0, 0.0]), 0.7, 2, 6.0)[0] is None
    assert estimate_offset(OBJECTS, _shifted(OBJECTS, [8.0, 0.0]), 0.7, 2, 6.0)[0] is None
    assert estimate_offset([], OBJECTS, 0.7, 2, 6.0) == (None, 0)


def test_the_kept_offset_moves_by_bounded_steps_and_stays_without_evidence():
    align = MapAlignment(max_step=0.5)
    neighbour = _shifted(OBJECTS, [-2.0, 0.0])
    steps = [align.update("uav2", OBJECTS, neighbour).t[0] for _ in range(5)]
    assert steps == pytest.approx([0.5, 1.0, 1.5, 2.0, 2.0])
    assert align.update("uav2", OBJECTS, neighbour[:1]).t[0] == pytest.approx(2.0)  # one shared object: kept
    assert align.shared["uav2"] == 1
    assert np.array_equal(align.offset("uav3"), [0.0, 0.0])
    align.clear()
    assert np.array_equal(align.offset("uav2"), [0.0, 0.0])


@pytest.mark.parametrize(
    "kwargs", [dict(inlier_radius=0.0), dict(max_offset=-1.0), dict(max_step=0.0), dict(min_shared=0)]
)
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(ValueError):
        MapAlignment(**kwargs)
