"""The search's metrics: time until every object was detected, swept area from odometry and the footprint, the
union of the drones' coverage summaries, the coverage bound; the mission's view of the team's coverage."""

from types import SimpleNamespace as NS

import numpy as np
import pytest

from perception_formation.control.coverage_map import CoverageMap
from perception_formation.control.coverage_region import CoverageRegion
from perception_formation.tools import search_metrics as sm
from perception_formation.tools.metrics import Track
from perception_formation.tools.team import TeamView


def test_time_to_all_detected_waits_for_the_last_object_after_the_start():
    objects = [[0, 0, 0.15], [5, 5, 0.15]]
    times = [1.0, 12.0, 15.0, 20.0]
    points = [[5, 5, 0.1], [0.2, 0.1, 0.1], [0.1, 0.0, 0.1], [5.3, 5.0, 0.1]]
    # the detection of (5, 5) at t = 1 is before the start: the one at 20 counts
    assert sm.time_to_all_detected(objects, times, points, 10.0) == pytest.approx(10.0)
    assert sm.time_to_all_detected(objects, times[:3], points[:3], 10.0) is None  # (5, 5) never after the start
    assert sm.time_to_all_detected([], times, points, 10.0) is None
    assert sm.time_to_all_detected(objects, times, points, None) is None


def test_swept_area_of_a_straight_line_is_length_plus_footprint_times_width():
    fp = sm.default_footprint()
    t = np.arange(0.0, 20.01, 0.1)
    p = np.stack([0.5 * t, np.zeros_like(t), np.full_like(t, 5.0)], axis=1)  # 10 m along x at 5 m
    swept = sm.swept_map([Track(t, p)], 0.0, 20.0, fp)
    width = 2 * (fp.half_y - sm.EDGE_MARGIN_M)
    length = 10.0 + 2 * (fp.half_x - sm.EDGE_MARGIN_M)
    assert swept.seen_area_m2 == pytest.approx(width * length, rel=0.08)
    # only the window counts
    assert sm.swept_map([Track(t, p)], 0.0, 2.0, fp).seen_area_m2 < 0.5 * swept.seen_area_m2
    assert sm.swept_map([Track(t, p)], 30.0, 40.0, fp) is None


def test_union_of_summaries_adds_the_drones_maps():
    region = CoverageRegion.from_disc((0, 0), 6.0, 0.5)
    a, b = CoverageMap(region), CoverageMap(region)
    a.mark((-3, 0), 0.0, 1.0, 1.0)
    b.mark((3, 0), 0.0, 1.0, 1.0)
    summaries = [(s.cell, s.i0, s.j0, s.nx, s.ny, s.bits) for s in (a.summary(), b.summary())]
    union = sm.union_of_summaries(summaries)
    assert union.seen_area_m2 == pytest.approx(a.seen_area_m2 + b.seen_area_m2)
    assert sm.union_of_summaries([]) is None


def test_union_of_summaries_counts_only_the_covered_regions():
    region = CoverageRegion.from_disc((0, 0), 2.0, 0.5)
    m = CoverageMap(region, pad=6)
    m.mark((0, 0), 0.0, 1.0, 1.0)  # in the disc: 16 cells
    m.mark((4, 0), 0.0, 1.0, 1.0)  # beyond it, remembered by the map: 16 cells
    s = m.summary()
    summaries = [(s.cell, s.i0, s.j0, s.nx, s.ny, s.bits)]
    assert sm.union_of_summaries(summaries).seen_area_m2 == pytest.approx(32 * 0.25)
    assert sm.union_of_summaries(summaries, [((0.0, 0.0), 2.0)]).seen_area_m2 == pytest.approx(16 * 0.25)


def test_coverage_bound():
    assert sm.coverage_bound_s(113.0, 3, 5.2, 0.444) == pytest.approx(113.0 / (3 * 5.2 * 0.444))
    assert sm.coverage_bound_s(None, 3, 5.2, 0.444) is None


def _summary(fraction, complete, epoch):
    return NS(coverage_fraction=fraction, complete=complete, epoch=epoch)


def test_team_coverage_complete_needs_every_living_drone_at_the_epoch():
    clock = [0.0]
    team = TeamView(["a", "b"], clock=lambda: clock[0])
    assert not team.coverage_complete()
    team.on_coverage("a", _summary(0.995, True, 2))
    team.on_coverage("b", _summary(0.90, False, 2))
    assert not team.coverage_complete(2) and team.coverage_epoch() == 2
    team.on_coverage("b", _summary(0.992, True, 2))
    assert team.coverage_complete(2) and not team.coverage_complete(3)
    assert "coverage[99%,99%]" in team.progress()
    # b falls silent and dies: a alone decides
    team.on_claim("a", NS(slot_index=-1))
    team.on_claim("b", NS(slot_index=-1))
    team.on_coverage("b", _summary(0.5, False, 3))
    team.on_coverage("a", _summary(0.991, True, 3))
    assert not team.coverage_complete(3)
    clock[0] = 10.0
    team.on_claim("a", NS(slot_index=-1))
    assert team.newly_dead() == [("b", 0.0)]
    assert team.coverage_complete(3)


def test_a_dead_drone_does_not_block_agreement_objects_or_slots():
    clock = [0.0]
    team = TeamView(["a", "b"], clock=lambda: clock[0])
    est = NS(position=NS(x=1.0, y=1.0, z=0.0), num_objects=4, valid=True)
    stale = NS(position=NS(x=3.0, y=1.0, z=0.0), num_objects=1, valid=True)
    team.on_estimate("a", est)
    team.on_estimate("b", stale)
    assert team.agreed_estimate() is None and team.objects_known() == 1
    clock[0] = 10.0
    team.on_estimate("a", est)
    team.newly_dead()
    centre, n = team.agreed_estimate()
    assert centre.tolist() == pytest.approx([1.0, 1.0]) and n == 4 and team.objects_known() == 4
    team.on_odometry("a", NS(pose=NS(pose=NS(position=NS(x=0.0, y=0.0, z=5.0)))))
    team.on_claim("a", NS(slot_index=0, slot_position=NS(x=0.1, y=0.0, z=5.0)))
    assert team.all_in_slots(0.5)
