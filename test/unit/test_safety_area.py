import math

import pytest

from perception_formation.safety_area import SafetyArea

SQUARE = [[-10, -10], [10, -10], [10, 10], [-10, 10]]


def test_inside_outside_and_height_band():
    area = SafetyArea(SQUARE, 0.5, 10.0)
    assert area.contains((0, 0, 5))
    assert area.contains((10, 0, 5))  # border counts as inside
    assert not area.contains((10.01, 0, 5))
    assert not area.contains((0, 0, 0.4))
    assert not area.contains((0, 0, 10.5))
    assert not area.contains((math.nan, 0, 5))
    assert not area.contains((0, math.inf, 5))


def test_concave_polygon():
    l_shape = [[0, 0], [10, 0], [10, 4], [4, 4], [4, 10], [0, 10]]
    area = SafetyArea(l_shape, 0, 5)
    assert area.contains_xy(2, 8)
    assert not area.contains_xy(8, 8)


def test_project_keeps_margin():
    area = SafetyArea(SQUARE, 0.5, 10.0)
    x, y = area.project_xy(25.0, 0.0, margin=1.0)
    assert area.contains_xy(x, y)
    assert area.distance_to_border_xy(x, y) >= 1.0 - 1e-6
    assert x == pytest.approx(9.0, abs=1e-3)
    assert area.project_xy(1.0, 2.0) == (1.0, 2.0)


U_SHAPE = [(0, 0), (20, 0), (20, 20), (11, 20), (11, 5), (9, 5), (9, 20), (0, 20)]


def test_projection_into_a_non_convex_area_is_the_nearest_admissible_point():
    area = SafetyArea(U_SHAPE, 0, 10)
    # The vertex mean (10, 9.4) lies in the notch: the old walk from it stayed outside.
    x, y = area.project_xy(10.0, 15.0, margin=0.5)
    assert area.admissible_xy(x, y, 0.5)
    assert abs(x - 10.0) == pytest.approx(1.5, abs=1e-6) and y == pytest.approx(15.0)
    x, y = area.project_xy(10.0, 5.5, margin=0.5)  # nearest is below the notch's bottom edge
    assert (x, y) == pytest.approx((10.0, 4.5), abs=1e-6)
    x, y = area.project_xy(12.0, 4.0, margin=2.0)  # next to the reflex corner (11, 5): on its circle
    assert (x, y) == pytest.approx((11.0 + math.sqrt(2.0), 5.0 - math.sqrt(2.0)), abs=1e-6)


def test_projection_is_none_when_the_margin_leaves_nothing():
    assert SafetyArea([(0, 0), (4, 0), (4, 1), (0, 1)], 0, 5).project_xy(2.0, 3.0, margin=0.6) is None


def test_straight_paths_across_the_notch_leave_the_area():
    area = SafetyArea(U_SHAPE, 0, 10)
    assert area.path_inside_xy((5, 10), (5, 2))
    assert not area.path_inside_xy((5, 10), (15, 10))
    assert not area.path_inside_xy((5, 10), (15, 10), margin=0.5)
    assert area.path_inside_xy((5, 3), (15, 3)) and not area.path_inside_xy((5, 3), (15, 3), margin=2.5)
    assert area.path_inside_xy((9, 10), (9, 20))  # along the border counts as inside
    assert area.step_limit_xy((5, 10), (15, 10), margin=1.0) == pytest.approx(0.3, abs=1e-6)
    assert area.step_limit_xy((5, 10), (15, 10)) == pytest.approx(0.4, abs=1e-6)
    assert area.step_limit_xy((25, 10), (15, 10)) is None
    assert area.path_clearance_xy((5, 10), (8, 10)) == pytest.approx(1.0)


def test_a_closing_repeated_point_is_dropped():
    assert len(SafetyArea(SQUARE + [SQUARE[0]], 0, 1).polygon) == 4


@pytest.mark.parametrize(
    "polygon,min_z,max_z",
    [
        ([[0, 0], [1, 1]], 0, 1),
        (SQUARE, 2, 1),
        (SQUARE, 0, math.nan),
        ([[0, 0], [1, math.nan], [1, 1]], 0, 1),
        ([[0, 0], [2, 2], [2, 0], [0, 2]], 0, 1),  # a bow tie crosses itself
        ([[0, 0], [2, 0], [1, 0]], 0, 1),  # no area
        ([[0, 0], [4, 0], [4, 4], [2, 0], [0, 4]], 0, 1),  # touches itself at (2, 0)
    ],
)
def test_bad_definitions_are_refused(polygon, min_z, max_z):
    with pytest.raises(ValueError):
        SafetyArea(polygon, min_z, max_z)
