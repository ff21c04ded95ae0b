"""Safety filter (perception_formation.control.safety_filter)."""

import numpy as np
import pytest

from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.safety_area import SafetyArea

AREA = SafetyArea([(-10, -10), (10, -10), (10, 10), (-10, 10)], 1.0, 8.0)


def make(**kwargs):
    args = dict(safety_distance=1.5, max_step=3.0)
    args.update(kwargs)
    return SafetyFilter(AREA, **args)


def test_admissible_point_passes_unchanged():
    res = make().filter((1.0, 1.0, 5.0), (0.0, 0.0, 5.0), [(5.0, 5.0)])
    assert res.accepted and res.reason == ""
    np.testing.assert_allclose(res.point, (1.0, 1.0, 5.0))


@pytest.mark.parametrize("bad", [(float("nan"), 0.0, 5.0), (0.0, float("inf"), 5.0)])
def test_non_finite_candidates_are_refused(bad):
    res = make().filter(bad, (0.0, 0.0, 5.0))
    assert not res.accepted and "not finite" in res.reason


def test_non_finite_current_position_is_refused():
    assert not make().filter((0.0, 0.0, 5.0), (float("nan"), 0.0, 5.0)).accepted


def test_height_outside_the_band_is_refused():
    res = make().filter((0.0, 0.0, 9.0), (0.0, 0.0, 5.0))
    assert not res.accepted and "height" in res.reason


def test_point_outside_the_area_is_moved_inside():
    res = make(max_step=100.0).filter((30.0, 0.0, 5.0), (9.0, 0.0, 5.0))
    assert res.accepted and "safety area" in res.reason
    assert AREA.contains_xy(res.point[0], res.point[1])
    assert res.point[0] == pytest.approx(10.0, abs=1e-6)


def test_long_step_is_shortened_to_the_maximum():
    res = make(max_step=2.0).filter((6.0, 8.0, 5.0), (0.0, 0.0, 5.0))
    assert res.accepted and "shortened" in res.reason
    np.testing.assert_allclose(res.point, (1.2, 1.6, 5.0))


def test_a_step_towards_a_neighbour_stops_at_its_protected_disc():
    res = make().filter((1.0, 0.0, 5.0), (-2.0, 0.0, 5.0), [(2.0, 0.0)])
    assert res.accepted and not res.held and "neighbour 0" in res.reason
    assert res.point[0] == pytest.approx(0.5, abs=1e-5)
    assert np.linalg.norm(res.point[:2] - (2.0, 0.0)) >= 1.5


def test_a_drone_already_too_close_may_hold_or_move_away_but_not_closer():
    nb = [(1.0, 0.0)]
    cur = (0.0, 0.0, 5.0)
    hold = make().filter((0.0, 0.0, 5.0), cur, nb)
    np.testing.assert_allclose(hold.point, cur)
    escape = make().filter((-0.5, 0.0, 5.0), cur, nb)
    assert not escape.held
    np.testing.assert_allclose(escape.point, (-0.5, 0.0, 5.0))
    closer = make().filter((0.3, 0.0, 5.0), cur, nb)
    assert closer.accepted and closer.held and "neighbour 0" in closer.reason
    np.testing.assert_allclose(closer.point, cur)


def test_every_neighbour_counts():
    nbs = [(5.0, 5.0), (-5.0, 5.0), (0.0, 2.0)]
    cut = make().filter((0.0, 1.0, 5.0), (0.0, -2.0, 5.0), nbs)
    assert "neighbour 2" in cut.reason and cut.point[1] == pytest.approx(0.5, abs=1e-5)
    free = make().filter((0.0, 1.0, 5.0), (0.0, -2.0, 5.0), nbs[:2])
    assert free.reason == ""
    np.testing.assert_allclose(free.point, (0.0, 1.0, 5.0))


U_SHAPE = SafetyArea([(0, 0), (20, 0), (20, 20), (11, 20), (11, 5), (9, 5), (9, 20), (0, 20)], 1.0, 8.0)


def test_u_shaped_area_reference_and_path_stay_inside():
    """Issue 19: on a6eb2c6 this returned (10, 11.25, 5), outside the area, as 'projected into the safety area'."""
    res = SafetyFilter(U_SHAPE, 1.5, 3.0).filter((10, 12, 5), (8, 11, 5), [])
    assert res.accepted
    assert U_SHAPE.contains(res.point)
    assert U_SHAPE.path_inside_xy((8, 11), res.point)


def test_an_inside_reference_across_a_notch_is_cut_to_the_last_inside_point():
    res = SafetyFilter(U_SHAPE, 1.5, 30.0).filter((15, 10, 5), (5, 10, 5), [])
    assert "leaves the safety area" in res.reason and not res.held
    np.testing.assert_allclose(res.point, (9.0, 10.0, 5.0), atol=1e-5)
    assert res.point[0] <= 9.0


def test_the_area_margin_holds_for_the_reference_and_the_path():
    res = SafetyFilter(U_SHAPE, 1.5, 30.0, area_margin=1.0).filter((15, 10, 5), (5, 10, 5), [])
    np.testing.assert_allclose(res.point, (8.0, 10.0, 5.0), atol=1e-5)
    assert U_SHAPE.path_clearance_xy((5, 10), res.point) >= 1.0
    projected = SafetyFilter(U_SHAPE, 1.5, 30.0, area_margin=1.0).filter((-3, 10, 5), (5, 10, 5), [])
    assert "projected" in projected.reason
    np.testing.assert_allclose(projected.point, (1.0, 10.0, 5.0), atol=1e-5)
    assert U_SHAPE.distance_to_border_xy(projected.point[0], projected.point[1]) >= 1.0


def test_a_start_within_the_margin_keeps_the_path_inside_and_a_full_step_ends_in_the_inset():
    filt = SafetyFilter(U_SHAPE, 1.5, 30.0, area_margin=1.0)
    inwards = filt.filter((5, 10, 5), (0.2, 10, 5), [])
    assert "within 1.00 m of the safety area's border" in inwards.reason
    np.testing.assert_allclose(inwards.point, (5.0, 10.0, 5.0))
    across = filt.filter((15, 10, 5), (8.5, 10, 5), [])
    assert across.point[0] <= 9.0 and U_SHAPE.path_inside_xy((8.5, 10), across.point)


def test_a_current_position_outside_the_area_is_refused():
    res = SafetyFilter(U_SHAPE, 1.5, 3.0).filter((5, 10, 5), (10, 10, 5), [])
    assert not res.accepted and "outside the safety area" in res.reason


def test_an_area_too_narrow_for_the_margin_refuses():
    strip = SafetyArea([(0, 0), (10, 0), (10, 1), (0, 1)], 1.0, 8.0)
    res = SafetyFilter(strip, 1.5, 3.0, area_margin=1.0).filter((5, 3, 5), (5, 0.5, 5), [])
    assert not res.accepted and "border" in res.reason


def test_an_aged_claim_widens_the_protected_disc():
    filt = SafetyFilter(AREA, 1.5, 3.0, neighbour_speed=2.0)
    fresh = filt.filter((2.0, 0.0, 5.0), (0.0, 0.0, 5.0), [NeighbourObstacle("uav2", (4.0, 0.0), age=0.0)])
    np.testing.assert_allclose(fresh.point, (2.0, 0.0, 5.0))
    old = filt.filter((2.0, 0.0, 5.0), (0.0, 0.0, 5.0), [NeighbourObstacle("uav2", (4.0, 0.0), age=1.0)])
    assert "uav2" in old.reason
    assert old.point[0] == pytest.approx(0.5, abs=1e-5)  # radius 1.5 + 1.0 s * 2 m/s


def test_the_neighbours_intent_is_protected_too():
    filt = SafetyFilter(AREA, 1.5, 3.0)
    at_rest = filt.filter((3.0, 0.0, 5.0), (0.0, 0.0, 5.0), [NeighbourObstacle("uav2", (4.0, 5.0))])
    np.testing.assert_allclose(at_rest.point, (3.0, 0.0, 5.0))
    crossing = filt.filter((3.0, 0.0, 5.0), (0.0, 0.0, 5.0), [NeighbourObstacle("uav2", (4.0, 5.0), (4.0, -5.0))])
    assert "uav2" in crossing.reason
    assert crossing.point[0] == pytest.approx(2.5, abs=1e-5)


def test_a_neighbour_silent_beyond_lost_timeout_is_dropped_and_reported():
    filt = SafetyFilter(AREA, 1.5, 3.0, lost_timeout=4.0)
    silent = NeighbourObstacle("uav2", (2.0, 0.0), age=3.9)
    kept = filt.filter((1.0, 0.0, 5.0), (0.0, 0.0, 5.0), [silent])
    assert kept.held and kept.lost == []
    silent.age = 4.1
    dropped = filt.filter((1.0, 0.0, 5.0), (0.0, 0.0, 5.0), [silent])
    assert dropped.lost == ["uav2"]
    np.testing.assert_allclose(dropped.point, (1.0, 0.0, 5.0))


def test_a_non_finite_neighbour_is_dropped_and_reported():
    res = make().filter((1.0, 0.0, 5.0), (0.0, 0.0, 5.0), [NeighbourObstacle("uav3", (float("nan"), 0.0))])
    assert res.invalid == ["uav3"]
    np.testing.assert_allclose(res.point, (1.0, 0.0, 5.0))


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(safety_distance=-1.0),
        dict(max_step=0.0),
        dict(area_margin=-0.1),
        dict(area_margin=float("nan")),
        dict(neighbour_speed=-1.0),
        dict(separation_margin=float("inf")),
        dict(lost_timeout=0.0),
    ],
)
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        make(**kwargs)
