"""Coverage search core: region, partition (equal areas, deterministic, N 1..10, non-convex), lane spacing from the
camera footprint, coverage map and its summary, and the whole search on an ideal point-mass team."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from perception_formation.control.coverage_map import CoverageMap, CoverageSummary
from perception_formation.control.coverage_partition import (
    MIN_GAIN_S,
    assign,
    bands,
    gap_angle,
    part_masks,
    partition,
    sectors,
)
from perception_formation.control.coverage_path import Footprint, LanePlan, boustrophedon, lanes, path_length
from perception_formation.control.coverage_region import CoverageRegion, points_in_polygon
from perception_formation.control.coverage_search import CoverageSearch, Polyline
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea

D435 = RGBDSensorModel.realsense_d435()
FOOTPRINT = Footprint(D435, 5.0)
SQUARE = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)
# An L-shaped (non-convex) region and a U-shaped one whose bands split into two pieces.
L_SHAPE = [[0, 0], [12, 0], [12, 4], [4, 4], [4, 12], [0, 12]]
U_SHAPE = [[0, 0], [12, 0], [12, 10], [8, 10], [8, 4], [4, 4], [4, 10], [0, 10]]
NAMES = ["uav%d" % k for k in range(1, 11)]


def _names(n):
    return NAMES[:n]


# -- region ------------------------------------------------------------------------------------------------------
def test_disc_region_area_is_the_disc_area_within_the_cell_resolution():
    region = CoverageRegion.from_disc((1.3, -0.7), 6.0, 0.25)
    assert abs(region.area_m2 - math.pi * 36.0) < 0.02 * math.pi * 36.0


def test_region_is_clipped_to_the_safety_area_with_its_margin():
    area = SafetyArea([[-5, -5], [3, -5], [3, 5], [-5, 5]], 0.5, 10.0)
    region = CoverageRegion.from_disc((0, 0), 6.0, 0.5, area, margin=1.0)
    centres = region.centres(region.cell_indices())
    assert centres[:, 0].max() <= 2.0 and centres[:, 0].min() >= -4.0
    assert centres[:, 1].max() <= 4.0
    assert region.area_m2 < CoverageRegion.from_disc((0, 0), 6.0, 0.5).area_m2 - 20.0


def test_polygon_region_l_shape_area():
    region = CoverageRegion.from_polygon(L_SHAPE, 0.5)
    assert region.area_m2 == pytest.approx(12 * 4 + 4 * 8)
    assert not points_in_polygon([[8, 8]], L_SHAPE)[0] and points_in_polygon([[2, 8]], L_SHAPE)[0]


def test_bad_regions_are_refused():
    with pytest.raises(ValueError):
        CoverageRegion.from_disc((0, 0), -1.0, 0.5)
    with pytest.raises(ValueError):
        CoverageRegion.from_polygon([[0, 0], [1, 1]], 0.5)
    with pytest.raises(ValueError):
        CoverageRegion.from_disc((0, 0), 1.0, 0.0)


# -- partition ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", range(1, 11))
@pytest.mark.parametrize("shape", ["disc", "l_shape", "u_shape"])
def test_partition_equal_areas_and_exact_cover(n, shape):
    region = {
        "disc": lambda: CoverageRegion.from_disc((0.4, 0.2), 7.0, 0.5),
        "l_shape": lambda: CoverageRegion.from_polygon(L_SHAPE, 0.5),
        "u_shape": lambda: CoverageRegion.from_polygon(U_SHAPE, 0.5),
    }[shape]()
    parts = partition(region, _names(n))
    sizes = [len(parts[name]) for name in _names(n)]
    assert max(sizes) - min(sizes) <= 1
    masks = part_masks(region, parts)
    total = np.sum([m.astype(int) for m in masks.values()], axis=0)
    assert np.array_equal(total, region.mask.astype(int))  # every cell in exactly one part


def test_partition_is_deterministic_and_ignores_name_order():
    region = CoverageRegion.from_polygon(U_SHAPE, 0.5)
    a = partition(region, ["uav3", "uav1", "uav2"])
    b = partition(CoverageRegion.from_polygon(U_SHAPE, 0.5), ["uav2", "uav3", "uav1"])
    assert sorted(a) == sorted(b) == ["uav1", "uav2", "uav3"]
    for name in a:
        assert np.array_equal(a[name], b[name])


def test_partition_parts_are_bands_in_name_order():
    region = CoverageRegion.from_disc((0, 0), 6.0, 0.5)
    parts = partition(region, ["b", "a", "c"])
    tops = [parts[name][:, 1].max() for name in ("a", "b", "c")]
    bottoms = [parts[name][:, 1].min() for name in ("a", "b", "c")]
    assert tops[0] <= bottoms[1] and tops[1] <= bottoms[2]


def test_assign_minimises_the_largest_cost_then_the_sum():
    cost = np.array([[1.0, 9.0, 9.0], [2.0, 3.0, 8.0], [4.0, 2.5, 3.0]])
    assert list(assign(cost)) == [0, 1, 2]  # largest 3.0; any other assignment has a larger one
    cost = np.array([[5.0, 5.0], [1.0, 5.0]])
    assert list(assign(cost)) == [1, 0]  # the largest is 5 either way: the least sum
    assert list(assign(cost)) == list(assign(cost.copy()))


def test_partition_by_cost_gives_each_drone_the_band_near_it_on_every_drone():
    region = CoverageRegion.from_disc((-1.2, -2.4), 9.0, 0.5)
    anchors = {"uav1": (0, 0), "uav2": (-6, 0), "uav3": (6, 0), "uav4": (0, -6), "uav5": (-6, -6)}

    def cost(name, band):
        return abs(anchors[name][1] - region.centres(band)[:, 1].mean())

    parts = partition(region, anchors, cost=cost)
    split = bands(region, 5)
    assert sorted(map(len, parts.values())) == sorted(map(len, split))
    bottom_two = {n for n in anchors if parts[n][:, 1].max() <= split[1][:, 1].max()}
    assert bottom_two == {"uav4", "uav5"}  # the drones at y = -6 sweep the two lowest bands
    unseen = region.cell_indices()[5:]  # another drone's cells to split differ a little: the same assignment
    other = partition(region, list(reversed(list(anchors))), unseen, cost=cost)
    for n in anchors:
        assert abs(len(other[n]) - len(parts[n])) <= 1 and abs(other[n][:, 1].mean() - parts[n][:, 1].mean()) < 0.5


@settings(max_examples=60, deadline=None)
@given(
    cx=st.floats(-20, 20),
    cy=st.floats(-20, 20),
    radius=st.floats(1.0, 12.0),
    n=st.integers(1, 10),
)
def test_partition_property_any_disc(cx, cy, radius, n):
    region = CoverageRegion.from_disc((cx, cy), radius, 0.5)
    parts = partition(region, _names(n))
    sizes = [len(p) for p in parts.values()]
    assert sum(sizes) == region.cell_count and max(sizes) - min(sizes) <= 1
    again = partition(CoverageRegion.from_disc((cx, cy), radius, 0.5), list(reversed(_names(n))))
    assert all(np.array_equal(parts[k], again[k]) for k in parts)


# -- lanes and path ----------------------------------------------------------------------------------------------
def test_footprint_of_the_d435_model_at_5_m():
    # 640 x 480 px with fx = fy = 615 px: 5.20 m across the body y axis, 3.90 m along x.
    assert 2 * FOOTPRINT.half_y == pytest.approx(640 * 5.0 / 615.0)
    assert 2 * FOOTPRINT.half_x == pytest.approx(480 * 5.0 / 615.0)
    along, across = FOOTPRINT.world_half_extents(math.pi / 2)
    assert along == pytest.approx(FOOTPRINT.half_y) and across == pytest.approx(FOOTPRINT.half_x)


@pytest.mark.parametrize("overlap", [0.0, 0.2, 0.5])
def test_lane_spacing_from_footprint_and_overlap(overlap):
    plan = LanePlan(FOOTPRINT, 0.0, overlap=overlap, edge_margin=0.3)
    assert plan.swath == pytest.approx(640 * 5.0 / 615.0)
    assert plan.width == pytest.approx(plan.swath - 0.6)
    assert plan.spacing == pytest.approx(plan.width * (1 - overlap))
    # A 20 m tall rectangle: neighbouring lanes at most `spacing` apart, the outer strips end at its edges.
    region = CoverageRegion.from_polygon([[0, 0], [10, 0], [10, 20], [0, 20]], 0.5)
    rows = lanes(region.cell_indices(), 0.5, plan)
    ys = np.array([y for y, _ in rows])
    assert np.all(np.diff(ys) <= plan.spacing + 1e-9)
    assert ys[0] - 0.5 * plan.width == pytest.approx(0.0) and ys[-1] + 0.5 * plan.width == pytest.approx(20.0)
    assert len(rows) == int(math.ceil((20.0 - plan.width) / plan.spacing - 1e-9)) + 1


def test_lanes_are_shortened_by_the_reach_and_a_thin_band_needs_one_lane():
    plan = LanePlan(FOOTPRINT, 0.0, overlap=0.2, edge_margin=0.3)
    region = CoverageRegion.from_polygon([[0, 0], [10, 0], [10, 4], [0, 4]], 0.5)
    rows = lanes(region.cell_indices(), 0.5, plan)
    assert len(rows) == 1 and rows[0][0] == pytest.approx(2.0)
    ((x0, x1),) = rows[0][1]
    assert x0 == pytest.approx(plan.reach) and x1 == pytest.approx(10.0 - plan.reach)


def test_u_shape_lanes_split_into_two_runs_and_path_alternates():
    plan = LanePlan(FOOTPRINT, 0.0, overlap=0.2, edge_margin=0.3)
    cells = CoverageRegion.from_polygon(U_SHAPE, 0.5).cell_indices()
    rows = lanes(cells, 0.5, plan)
    assert any(len(intervals) == 2 for _, intervals in rows)
    path = boustrophedon(cells, 0.5, plan, start=(12.0, 0.0))
    assert np.linalg.norm(path[0] - [12.0, 0.0]) < 3.0  # the sweep starts at the corner nearest the start
    assert path_length(path) > 0


def test_bad_lane_parameters_are_refused():
    with pytest.raises(ValueError):
        LanePlan(FOOTPRINT, 0.0, overlap=1.0)
    with pytest.raises(ValueError):
        LanePlan(FOOTPRINT, 0.0, edge_margin=5.0)


# -- coverage map ------------------------------------------------------------------------------------------------
def test_map_marks_the_turned_footprint():
    region = CoverageRegion.from_polygon([[-10, -10], [10, -10], [10, 10], [-10, 10]], 0.5)
    m = CoverageMap(region)
    assert m.mark((0, 0), 0.0, 2.0, 1.0) == 4 * 2 * 4  # 4 m x 2 m of 0.5 m cells
    assert m.mark((0, 0), 0.0, 2.0, 1.0) == 0
    m2 = CoverageMap(region)
    m2.mark((0, 0), math.pi / 2, 2.0, 1.0)
    xs = region.centres(np.argwhere(m2.seen) + [region.i0, region.j0])
    assert np.ptp(xs[:, 0]) < 2.0 and np.ptp(xs[:, 1]) > 3.0
    assert m.fraction == pytest.approx(32 / 1600.0) and m.seen_area_m2 == pytest.approx(8.0)


def test_summary_round_trip_and_merge_of_other_boxes():
    region = CoverageRegion.from_disc((0, 0), 6.0, 0.5)
    a = CoverageMap(region)
    a.mark((3, 0), 0.0, 2.0, 2.5)
    s = a.summary()
    assert len(s.bits) == (s.nx * s.ny + 7) // 8 <= 80  # compact: one bit per cell of the box
    b = CoverageMap(CoverageRegion.from_disc((0, 0), 6.0, 0.5))
    assert b.merge(CoverageSummary(s.cell, s.i0, s.j0, s.nx, s.ny, s.bits)) == int(a.seen.sum())
    assert b.fraction == pytest.approx(a.fraction)
    shifted = CoverageMap(CoverageRegion.from_disc((2, 0), 6.0, 0.5))
    assert 0 < shifted.merge(s) <= int(a.seen.sum())
    with pytest.raises(ValueError):
        b.merge(CoverageSummary(0.25, s.i0, s.j0, s.nx, s.ny, s.bits))
    with pytest.raises(ValueError):
        b.merge(CoverageSummary(0.5, s.i0, s.j0, s.nx, s.ny, s.bits[:-1]))


def test_map_keeps_the_ground_seen_around_the_region_for_the_next_region():
    region = CoverageRegion.from_disc((0, 0), 3.0, 0.5)
    m = CoverageMap(region, pad=4)
    assert m.shape == (region.shape[0] + 8, region.shape[1] + 8)
    assert m.mark((4.5, 0.0), 0.0, 1.0, 1.0) == 0  # beyond the disc's box: no region cell, but remembered
    assert m.fraction == 0.0 and m.seen.sum() == 16
    bigger = CoverageMap(CoverageRegion.from_disc((0, 0), 6.0, 0.5))
    assert bigger.merge(m.summary()) == 16
    assert bigger.seen_area_m2 == pytest.approx(16 * 0.25)
    with pytest.raises(ValueError):
        CoverageMap(region, pad=-1)


def test_map_marks_the_ground_beyond_the_region_in_whole_cells_only():
    region = CoverageRegion.from_polygon([[0, 0], [2, 0], [2, 2], [0, 2]], 0.5)  # cells 0..3 x 0..3
    m = CoverageMap(region, pad=4)
    # the rectangle reaches x 0.3 .. 3.7: in the region every cell whose centre it holds (x 0.25 is out), beyond it
    # only the cells wholly in it (x 2 .. 3.5: three columns; x 3.5 .. 4 holds its centre 3.75 out anyway)
    m.mark((2.0, 1.0), 0.0, 1.7, 0.75, whole_outside=True)
    cols = sorted(set((np.argwhere(m.seen)[:, 0] + m.i0).tolist()))
    assert cols == [1, 2, 3, 4, 5, 6]
    m2 = CoverageMap(region, pad=4)
    m2.mark((2.0, 1.2), 0.0, 1.7, 0.75, whole_outside=True)  # y 0.45 .. 1.95: in the region rows 1..3 by centre
    rows_in = sorted(set((np.argwhere(m2.seen & m2._in_region)[:, 1] + m2.j0).tolist()))
    rows_out = sorted(set((np.argwhere(m2.seen & ~m2._in_region)[:, 1] + m2.j0).tolist()))
    assert rows_in == [1, 2, 3] and rows_out == [1, 2]  # beyond it the rows wholly in y 0.45 .. 1.95 only
    m3 = CoverageMap(region, pad=4)
    m3.mark((2.0, 1.2), 0.0, 1.7, 0.75)
    assert int(m3.seen.sum()) > int(m2.seen.sum())  # the centres' rule (the swept-area metric's) marks more


# -- the search --------------------------------------------------------------------------------------------------
def test_polyline_point_and_projection():
    line = Polyline([[0, 0], [4, 0], [4, 3]])
    assert line.length == pytest.approx(7.0)
    assert np.allclose(line.point_at(5.0), [4, 1])
    assert line.project(np.array([4.5, 2.0]), 0.0, 7.0) == pytest.approx(6.0)


def _fly(names, starts, center, radius, speed=0.444, dt=0.2, fail=None, max_speed=1.0, limit=400.0):
    """Ideal point masses chasing their goals at max_speed, sharing summaries every tick: seconds to complete."""
    search = {n: CoverageSearch(n, FOOTPRINT, safety_area=SQUARE, speed=speed) for n in names}
    pos = {n: np.array(p, dtype=float) for n, p in zip(names, starts)}
    live = list(names)
    for n in names:
        search[n].set_region(center, radius)
        search[n].set_team(names)
    t = 0.0
    while t < limit:
        if fail is not None and t >= fail[1] and fail[0] in live:
            live.remove(fail[0])
            for n in live:
                search[n].set_team(live)
        for n in live:
            search[n].mark((pos[n][0], pos[n][1], 5.0), 0.0)
        for n in live:
            for other in live:
                if other != n:
                    search[n].merge(search[other].map.summary())
                    if search[other].anchor is not None:
                        search[n].set_anchor(other, *search[other].anchor)
        if all(search[n].complete for n in live):
            return t, search
        for n in live:
            d = search[n].goal(pos[n], dt) - pos[n]
            dist = float(np.linalg.norm(d))
            if dist > 0:
                pos[n] = pos[n] + d / dist * min(dist, max_speed * dt)
        t += dt
    return t, search


def test_three_ideal_drones_cover_the_default_disc_within_twice_the_bound():
    t, search = _fly(["uav1", "uav2", "uav3"], [(0, 0), (-6, 0), (6, 0)], (0, 0), 6.0)
    s = search["uav1"]
    bound = s.region.area_m2 / (3 * s.lanes.swath * 0.444)
    assert s.fraction >= 0.99
    assert t <= 2.0 * bound, (t, bound)


def test_a_lost_drones_part_is_covered_by_the_others():
    names = ["uav1", "uav2", "uav3", "uav4", "uav5"]
    starts = [(0, 0), (-6, 0), (6, 0), (0, -6), (-6, -6)]
    t, search = _fly(names, starts, (-1.2, -2.4), 8.0, fail=("uav2", 8.0))
    assert t < 400.0
    for n in names:
        if n != "uav2":
            assert search[n].fraction >= 0.99 and search[n].names == ("uav1", "uav3", "uav4", "uav5")
            assert search[n].epoch == 3  # region, team, the team without uav2


def _anchored_pair(own, names, anchors):
    """Two CoverageSearch of `own` with the same region, team and anchors, each after its first goal."""
    pair = [CoverageSearch(own, FOOTPRINT, safety_area=SQUARE) for _ in range(2)]
    for s in pair:
        s.set_region((-1.2, -2.4), 9.0)
        s.set_team(names)
        for name in names:
            if name != own and name in anchors:
                s.set_anchor(name, s.plan_key, anchors[name])
        s.goal(anchors[own], 0.2)
    return pair


def test_identical_anchors_give_identical_plans_and_the_parts_go_by_where_the_drones_are():
    names = ["uav1", "uav2", "uav3", "uav4", "uav5"]
    anchors = {"uav1": (0.0, 0.0), "uav2": (-6.0, 0.0), "uav3": (6.0, 0.0), "uav4": (0.0, -6.0), "uav5": (-6.0, -6.0)}
    parts = {}
    for own in names:
        a, b = _anchored_pair(own, names, anchors)
        assert a.plan_anchors() == b.plan_anchors() == anchors and a.plan_key == b.plan_key
        assert np.array_equal(a.own_part(), b.own_part()) and np.allclose(a.path.points, b.path.points)
        parts[own] = a.own_part()
    cells = np.vstack(list(parts.values()))
    region = CoverageRegion.from_disc((-1.2, -2.4), 9.0, 0.5)
    assert len(cells) == region.cell_count == len(set(map(tuple, cells.tolist())))  # every cell in one part
    by_name = partition(region, names)  # name order sends uav1 at y = 0 to the lowest band, 9 m away
    assert by_name["uav1"][:, 1].min() == region.cell_indices()[:, 1].min() != parts["uav1"][:, 1].min()
    s = _anchored_pair("uav1", names, anchors)[0]
    longest = max(s._band_time(anchors[n], parts[n]) for n in names)  # anchor to the end of the part's sweep
    assert longest <= max(s._band_time(anchors[n], by_name[n]) for n in names) - MIN_GAIN_S


def test_name_order_until_every_live_members_anchor_for_the_plan_is_known():
    names = ["uav1", "uav2", "uav3"]
    anchors = {"uav1": (0.0, 0.0), "uav2": (-6.0, 0.0), "uav3": (6.0, 0.0)}
    s, _ = _anchored_pair("uav3", names, {"uav3": anchors["uav3"], "uav1": anchors["uav1"]})
    region = CoverageRegion.from_disc((-1.2, -2.4), 9.0, 0.5)
    assert s.anchor == (s.plan_key, (6.0, 0.0)) and s.plan_anchors() is None  # uav2's is missing
    assert np.array_equal(s.own_part(), partition(region, names)["uav3"])
    s.set_anchor("uav2", s.plan_key + 1, (-6.0, 0.0))  # an anchor for another plan does not count
    s.goal((6.0, 0.0), 0.2)
    assert s.plan_anchors() is None and np.array_equal(s.own_part(), partition(region, names)["uav3"])
    s.set_anchor("uav2", s.plan_key, (-6.0, 0.0))
    s.goal((6.0, 0.0), 0.2)  # all known: the part by the anchors, and a new path
    t, _ = _anchored_pair("uav3", names, anchors)
    assert s.plan_anchors() == anchors and np.array_equal(s.own_part(), t.own_part())
    assert np.allclose(s.path.points[1:], t.path.points[1:])
    key = s.plan_key
    s.set_team(["uav1", "uav3"])  # a new plan: new key, own anchor renewed at the next goal, the others' wanted
    assert s.plan_key != key and s.plan_anchors() is None
    s.goal((5.0, 1.0), 0.2)
    assert s.anchor == (s.plan_key, (5.0, 1.0))


def _follow_up_pair(anchors):
    """Two drones' searches after a follow-up disc whose new ground is the top crescent, with every anchor known."""
    names = sorted(anchors)
    pair = [CoverageSearch(n, FOOTPRINT, safety_area=SQUARE) for n in names]
    for s in pair:
        s.set_team(names)
        s.set_region((0.0, 0.0), 4.0)
        s.map.seen[s.map._in_region] = True
        s.set_region((0.0, 4.0), 4.0)  # the follow-up: its new ground is the top of the disc
        for name, xy in anchors.items():
            s.set_anchor(name, s.plan_key, xy)
        s.goal(anchors[s.own_name], 0.2)
        assert s.plan_anchors() == anchors
    return {s.own_name: s.own_part() for s in pair}


def test_a_follow_up_region_is_split_in_sectors_of_its_new_ground_by_where_the_drones_are():
    left, right = _follow_up_pair({"uav1": (-6.0, 6.0), "uav2": (6.0, 6.0)}).values()
    region = CoverageRegion.from_disc((0.0, 4.0), 4.0, 0.5, touching=True)
    new = sectors(region, 2, np.vstack([left, right]), (0.0, 4.0), -0.5 * math.pi)
    assert np.array_equal(new[0], right) and np.array_equal(new[1], left)  # counter-clockwise from the bottom
    assert region.centres(left)[:, 0].max() <= 0.25 and region.centres(right)[:, 0].min() >= -0.25
    # name order would give uav1 the first sector (the right side): the anchors swap them
    swapped = _follow_up_pair({"uav1": (6.0, 6.0), "uav2": (-6.0, 6.0)})
    assert np.array_equal(swapped["uav1"], right) and np.array_equal(swapped["uav2"], left)


def test_a_drone_far_from_a_follow_ups_new_ground_gets_no_part_when_the_others_end_sooner_without_it():
    parts = _follow_up_pair({"uav1": (0.0, 8.0), "uav2": (0.0, -40.0)})  # 27 s away at the 1.5 m/s transit speed
    assert len(parts["uav2"]) == 0 and len(parts["uav1"]) > 0  # uav1 sweeps the crescent alone


def test_sectors_and_the_gap_angle_of_a_crescent():
    region = CoverageRegion.from_disc((0.0, 0.0), 5.0, 0.5)
    ring = region.cell_indices()[np.linalg.norm(region.centres(region.cell_indices()), axis=1) > 4.0]
    top = ring[region.centres(ring)[:, 1] > 0.0]
    assert abs(gap_angle(region, top, (0.0, 0.0)) - 1.5 * math.pi) < 0.2  # the crescent is cut at the bottom
    parts = sectors(region, 3, top, (0.0, 0.0), gap_angle(region, top, (0.0, 0.0)))
    assert sum(len(p) for p in parts) == len(top) and max(map(len, parts)) - min(map(len, parts)) <= 1
    assert len(set(map(tuple, np.vstack(parts).tolist()))) == len(top)
    xs = [region.centres(p)[:, 0].mean() for p in parts]
    assert xs[0] > xs[1] > xs[2]  # counter-clockwise: right, middle, left


def test_a_follow_up_disc_holds_every_cell_it_reaches_into():
    s = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE)
    s.set_team(["uav1"])
    s.set_region((0.0, 0.0), 6.0)
    assert not s.region.mask[s.region.local([[12, 0]])[0, 0], s.region.local([[12, 0]])[0, 1]]  # centre 6.25 m
    s.map.seen[s.map._in_region] = True
    s.set_region((0.0, 0.0), 6.1)  # a follow-up: the cell of a point 6.05 m from the centre is in it
    local = s.region.local([[12, 0]])[0]
    assert s.region.mask[local[0], local[1]]


def test_the_configured_circles_disc_set_before_the_search_does_not_make_its_first_region_a_follow_up():
    names = ["uav1", "uav2", "uav3"]
    anchors = {"uav1": (0.0, 0.0), "uav2": (-6.0, 0.0), "uav3": (6.0, 0.0)}
    s = CoverageSearch("uav3", FOOTPRINT, safety_area=SQUARE)
    s.set_team(names)
    s.set_region((0.0, 0.0), 2.0)  # the motion_optimizer's search circle, before the mission sets the region
    s.mark((6.0, 0.0, 2.5), 0.0)  # seen during the take-off
    s.set_region((0.0, 0.0), 6.0)
    for name, xy in anchors.items():
        s.set_anchor(name, s.plan_key, xy)
    s.goal(anchors["uav3"], 0.2)
    assert not s._follow_up and s._by_anchors  # the search's first region: bands by the anchors
    region = CoverageRegion.from_disc((0.0, 0.0), 6.0, 0.5)
    assert s.region.cell_count == region.cell_count  # cells by their centres, as a first region
    assert s.region.centres(s.own_part())[:, 1].min() > 1.0  # uav3: the top band (name order's, kept)


def test_a_column_one_lane_sees_wholly_is_swept_by_that_lane_alone():
    plan = LanePlan(FOOTPRINT, 0.0)
    # an arch: a tall left end, a low middle; taller than one strip, so two lanes
    cells = [(i, j) for i in range(0, 30) for j in range(0, 3)] + [(i, j) for i in range(0, 4) for j in range(3, 14)]
    rows = lanes(np.array(cells), 0.5, plan)
    assert len(rows) == 2
    low, high = rows
    assert low[1][0][1] - low[1][0][0] > 8.0  # the lower lane runs along the whole part
    assert all(x1 <= 2.0 + 1e-9 for _, x1 in high[1])  # the upper lane only over the tall end


def test_identical_inputs_give_identical_plans():
    a = CoverageSearch("uav2", FOOTPRINT, safety_area=SQUARE)
    b = CoverageSearch("uav2", FOOTPRINT, safety_area=SQUARE)
    for s in (a, b):
        s.set_region((1.0, 2.0), 6.0)
        s.set_team(["uav3", "uav1", "uav2"])
    assert np.array_equal(a.own_part(), b.own_part()) and a.epoch == b.epoch == 2
    assert np.allclose(a.goal((0, 0), 0.2), b.goal((0, 0), 0.2))
    assert not a.set_team(["uav1", "uav2", "uav3"])  # the same team: no new plan


def test_complete_search_holds_and_bad_parameters_are_refused():
    s = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE, threshold=0.5)
    assert s.goal((0, 0), 0.2) is None  # no region yet
    s.set_region((0, 0), 2.0)
    s.set_team(["uav1"])
    s.mark((0, 0, 5.0), 0.0)
    assert s.complete and np.allclose(s.goal((0.3, 0.1), 0.2), [0.3, 0.1])
    for kwargs in ({"threshold": 0.0}, {"threshold": 1.5}, {"speed": 0.0}, {"cell": float("nan")}):
        with pytest.raises(ValueError):
            CoverageSearch("uav1", FOOTPRINT, **kwargs)


def test_a_follow_up_region_is_complete_only_when_its_fresh_ground_reaches_the_threshold_too():
    s = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE)
    s.set_team(["uav1"])
    s.set_region((0, 0), 5.0)
    s.map.seen[s.map._in_region] = True
    s.set_region((0, 0), 6.0)  # follow-up discs hold every cell they reach into, as the next one does
    s.map.seen[s.map._in_region] = True  # the region seen wholly
    assert s.complete and s.fresh_fraction == 1.0
    s.set_region((0.5, 0), 6.0)  # a follow-up disc: a crescent of fresh ground at its rim, the rest seen
    fresh = s.map.unseen_cells()
    assert 0 < len(fresh) < 0.1 * s.region.cell_count
    s.map.seen[tuple((fresh[1:] - [s.map.i0, s.map.j0]).T)] = True  # all but one fresh cell
    assert s.fraction >= 0.99 and s.fresh_fraction < 0.99
    assert not s.complete  # the region's 1 % would leave that cell, where the next object is expected, unseen
    s.map.seen[tuple((fresh[:1] - [s.map.i0, s.map.j0]).T)] = True
    assert s.complete


def test_goal_waits_at_a_turn_for_the_drone_then_gives_up_after_the_corner_wait():
    from perception_formation.control.coverage_search import CORNER_WAIT_S

    s = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE, lookahead=100.0, transit_speed=0.444)
    s.set_region((0, 0), 6.0)
    s.set_team(["uav1"])
    start = np.array([0.0, 0.0])
    s.goal(start, 0.0)
    corner = s.path.points[1]  # the end of the transit: the first lane's start
    for _ in range(200):  # the drone stays at the start: the goal point stops at the corner
        g = s.goal(start, 0.2)
        if s._waited > 0:
            break
    assert np.allclose(g, corner)
    held = [s.goal(start, 0.2) for _ in range(int(CORNER_WAIT_S / 0.2) - 2)]
    assert all(np.allclose(h, corner) for h in held)
    for _ in range(5):
        g = s.goal(start, 0.2)
    assert not np.allclose(g, corner)  # let on after the wait
    s2 = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE, lookahead=100.0, transit_speed=0.444)
    s2.set_region((0, 0), 6.0)
    s2.set_team(["uav1"])
    s2.goal(start, 0.0)
    for _ in range(200):
        g = s2.goal(start, 0.2)
        if s2._waited > 0:
            break
    g = s2.goal(s2.path.points[1] + [0.3, 0.0], 0.2)  # the drone arrives: the goal point goes on at once
    assert not np.allclose(g, s2.path.points[1])


def test_a_new_region_is_split_by_the_ground_it_has_left_to_see():
    searches = [CoverageSearch(n, FOOTPRINT, safety_area=SQUARE) for n in ("uav1", "uav2")]
    for cov in searches:
        cov.set_team(["uav1", "uav2"])
        cov.set_region((0.0, 0.0), 4.0)
        for x in np.arange(-4.0, 4.1, 1.0):  # the first disc wholly seen, and the ground around it
            cov.mark((x, 0.0, 5.0), 0.0)
            cov.mark((x, 3.0, 5.0), 0.0)
            cov.mark((x, -3.0, 5.0), 0.0)
        assert cov.complete
        cov.set_region((4.0, 0.0), 4.0)  # overlaps the first disc: only the rest is split
    unseen = searches[0].map.unseen_cells()
    assert 0 < len(unseen) < 0.8 * searches[0].region.cell_count
    parts = [cov.own_part() for cov in searches]
    assert abs(len(parts[0]) - len(parts[1])) <= 1 and len(parts[0]) + len(parts[1]) == len(unseen)
    assert not np.any(searches[0].map.is_seen(np.vstack(parts)))


def test_goal_crosses_ground_already_seen_at_the_transit_speed():
    strip = [[0, 0], [30, 0], [30, 4], [0, 4]]
    cov = CoverageSearch("uav1", FOOTPRINT, safety_area=SQUARE, polygon=strip, speed=0.444, transit_speed=1.0)
    cov.set_team(["uav1"])
    cov.set_region(None, None)
    cov.map.mark((15.0, 2.0), 0.0, 7.0, 3.0)  # the middle, x 8 .. 22, seen already: the lane is in two pieces
    drone, steps = np.array([0.0, 2.0]), {}
    for _ in range(400):
        goal = cov.goal(drone, 0.2)
        steps[round(float(goal[0]), 1)] = float(np.linalg.norm(goal - drone))
        drone = goal
        if cov.progress >= cov.path.length:
            break
    at = np.array(sorted(steps))
    assert at.max() > 25.0  # the whole lane was flown
    over_new = [steps[x] for x in at if 2.5 < x < 5.0 or 25.0 < x < 27.5]
    over_seen = [steps[x] for x in at if 12.0 < x < 18.0]
    assert over_new and np.allclose(over_new, 0.444 * 0.2, atol=1e-6)
    assert over_seen and np.allclose(over_seen, 1.0 * 0.2, atol=1e-6)
