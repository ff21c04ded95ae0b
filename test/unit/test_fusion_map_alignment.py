"""MapAlignment: a neighbour's map offset is found from the objects both drones see, robustly and by bounded steps."""

import numpy as np
import pytest

from perception_formation.fusion.map_alignment import (
    DEFAULTS,
    MapAlignment,
    estimate_transform,
    offset_bound,
)

OBJECTS = [
    ("red", (0.0, 0.0, 0.0)),
    ("blue", (3.0, 0.5, 0.0)),
    ("green", (1.0, 4.0, 0.0)),
    ("red", (5.0, 5.0, 0.0)),
    ("yellow", (-2.0, 3.0, 0.0)),
]


def estimate_offset(own, neighbour, inlier_radius, min_shared, max_offset):
    """Translation-only estimate_transform: (offset (2,), inliers) or (None, inliers)."""
    transform, inliers = estimate_transform(own, neighbour, inlier_radius, min_shared, max_offset)
    return (None if transform is None else transform.t), inliers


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
    "kwargs",
    [
        dict(inlier_radius=0.0),
        dict(max_offset=-1.0),
        dict(max_step=0.0),
        dict(min_shared=0),
        dict(max_rotation=-0.1),
        dict(max_rotation=1.0),
    ],
)
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(ValueError):
        MapAlignment(**kwargs)


#: the default world's detectable objects (config/worlds/grass_plane_color_boxes.yaml; colours as BlobDet's classes)
WORLD = [
    ("blue", (5.0, 5.0, 0.0)),
    ("blue", (8.0, 2.0, 0.0)),
    ("cyan", (7.0, 7.0, 0.0)),
    ("teal", (3.0, 4.0, 0.0)),
    ("teal", (9.0, 7.0, 0.0)),
    ("red", (5.0, 8.0, 0.0)),
    ("red", (2.0, 4.0, 0.0)),
    ("red", (3.0, 6.0, 0.0)),
    ("pink", (9.0, 10.0, 0.0)),
    ("dark_red", (7.0, 6.0, 0.0)),
]


def test_the_bound_is_the_offsets_tail_probability():
    assert offset_bound(1.0) == pytest.approx(5.257, abs=1e-3)
    assert DEFAULTS["align_max_offset"] == pytest.approx(offset_bound(2.0), abs=0.05)
    rng = np.random.default_rng(3)
    difference = rng.normal(0.0, 2.0, (400000, 2)) - rng.normal(0.0, 2.0, (400000, 2))
    beyond = np.mean(np.linalg.norm(difference, axis=1) > offset_bound(2.0))
    assert beyond == pytest.approx(1e-3, abs=2.5e-4)


def test_sigma_2_seed_0s_far_pair_is_aligned_within_the_default_bound_and_not_within_6_m():
    # uav2 and uav3 of the stub simulator's seed 0 at sigma = 2 m: offsets (0.10, 4.92) and (0.70, -1.60), 6.55 m
    # apart; uav3 has mapped seven of the objects, with noise
    relative = np.array([0.10, 4.92]) - np.array([0.70, -1.60])
    own = _shifted(WORLD, [0.10, 4.92], noise=0.05, seed=1)
    neighbour = _shifted(WORLD[3:], [0.70, -1.60], noise=0.05, seed=2)
    offset, inliers = estimate_offset(own, neighbour, 0.7, 2, DEFAULTS["align_max_offset"])
    assert inliers == 7 and offset == pytest.approx(relative, abs=0.1)
    assert estimate_offset(own, neighbour, 0.7, 2, 6.0)[0] is None


def test_a_symmetric_layout_seen_in_part_is_refused_not_guessed():
    grid = [("red", (2.0 * i, 2.0 * j, 0.0)) for i in range(3) for j in range(3)]
    corner = _shifted(grid[:2] + grid[3:5], [0.3, 0.2])  # a 2x2 corner of the 3x3 grid: one-cell shifts fit as well
    assert estimate_offset(grid, corner, 0.7, 2, 10.5) == (None, 4)
    assert estimate_transform(grid, corner, 0.7, 2, 10.5, 0.1)[0] is None
    # one object of another colour breaks the symmetry
    own = grid + [("blue", (0.0, -2.0, 0.0))]
    offset, inliers = estimate_offset(own, corner + _shifted([own[-1]], [0.3, 0.2]), 0.7, 2, 10.5)
    assert inliers == 5 and offset == pytest.approx([-0.3, -0.2], abs=1e-9)


def _turned(objects, theta, shift, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s], [s, c]])
    return [(colour, np.r_[R @ np.array(p[:2]) + shift, p[2]] + rng.normal(0.0, noise, 3)) for colour, p in objects]


@pytest.mark.parametrize("degrees", [-4.0, -2.0, 2.0, 4.0])
def test_a_turned_and_shifted_map_is_brought_back(degrees):
    theta = np.radians(degrees)
    neighbour = _turned(WORLD, theta, [-1.5, 2.0], noise=0.03, seed=4)
    transform, inliers = estimate_transform(WORLD, neighbour, 0.7, 2, 10.5, max_rotation=0.1)
    assert inliers == len(WORLD)
    # turning it back: shrunk by the prior, but most of it
    assert 0.6 * abs(theta) <= -transform.theta * np.sign(theta) <= abs(theta) + 0.005
    moved = transform.apply(np.array([p[:2] for _, p in neighbour]))
    residuals = np.linalg.norm(moved - np.array([p[:2] for _, p in WORLD]), axis=1)
    assert residuals.max() <= 0.2
    # translation only, the far objects stay several times further off
    offset, _ = estimate_offset(WORLD, neighbour, 0.7, 2, 10.5)
    shifted = np.array([p[:2] for _, p in neighbour]) + offset
    translated = np.linalg.norm(shifted - np.array([p[:2] for _, p in WORLD]), axis=1)
    assert translated.max() >= 2.0 * residuals.max()


def test_rotation_is_bounded_and_two_close_objects_cannot_turn_a_map():
    neighbour = _turned(WORLD, 0.4, [0.0, 0.0])
    transform, _ = estimate_transform(WORLD, neighbour, 0.7, 2, 10.5, max_rotation=0.1)
    assert transform is None or abs(transform.theta) <= 0.1
    # two objects 1 m apart, one of them 0.1 m off: at most a hundredth of a radian
    pair = [("red", (0.0, 0.0, 0.0)), ("blue", (1.0, 0.0, 0.0))]
    transform, inliers = estimate_transform(pair, [pair[0], ("blue", (1.0, 0.1, 0.0))], 0.7, 2, 10.5, 0.1)
    assert inliers == 2 and abs(transform.theta) <= 0.01


def test_bounded_steps_move_no_object_further_than_max_step():
    align = MapAlignment(max_step=0.5, max_rotation=0.1)
    neighbour = _turned(WORLD, np.radians(4.0), [-2.0, 1.0])
    points = np.array([p[:2] for _, p in neighbour])
    before = points
    for _ in range(12):
        after = align.update("uav2", WORLD, neighbour).apply(points)
        assert np.linalg.norm(after - before, axis=1).max() <= 0.5 + 1e-9
        before = after
    residuals = np.linalg.norm(after - np.array([p[:2] for _, p in WORLD]), axis=1)
    assert residuals.max() <= 0.2
