"""Safety filter (perception_formation.control.safety_filter)."""

import numpy as np
import pytest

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


def test_point_too_close_to_a_neighbour_is_refused():
    res = make().filter((1.0, 0.0, 5.0), (-2.0, 0.0, 5.0), [(2.0, 0.0)])
    assert not res.accepted and "neighbour" in res.reason


def test_a_drone_already_too_close_may_hold_or_move_away_but_not_closer():
    nb = [(1.0, 0.0)]
    cur = (0.0, 0.0, 5.0)
    assert make().filter((0.0, 0.0, 5.0), cur, nb).accepted  # hold
    assert make().filter((-0.5, 0.0, 5.0), cur, nb).accepted  # escape
    assert not make().filter((0.3, 0.0, 5.0), cur, nb).accepted  # closer


def test_every_neighbour_counts():
    nbs = [(5.0, 5.0), (-5.0, 5.0), (0.0, 2.0)]
    assert not make().filter((0.0, 1.0, 5.0), (0.0, -2.0, 5.0), nbs).accepted
    assert make().filter((0.0, 1.0, 5.0), (0.0, -2.0, 5.0), nbs[:2]).accepted


@pytest.mark.parametrize("kwargs", [dict(safety_distance=-1.0), dict(max_step=0.0)])
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        make(**kwargs)
