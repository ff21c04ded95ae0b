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


@pytest.mark.parametrize(
    "polygon,min_z,max_z",
    [([[0, 0], [1, 1]], 0, 1), (SQUARE, 2, 1), (SQUARE, 0, math.nan), ([[0, 0], [1, math.nan], [1, 1]], 0, 1)],
)
def test_bad_definitions_are_refused(polygon, min_z, max_z):
    with pytest.raises(ValueError):
        SafetyArea(polygon, min_z, max_z)
