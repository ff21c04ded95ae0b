"""Property-based tests of the safety area and the safety filter over random non-convex simple polygons.

Polygons: random star-shaped ones, random orthogonal combs (columns of random heights: U shapes, notches, stairs),
rotated and shifted, and fixed MRS-style field polygons. Current positions are drawn inside, references anywhere
(including NaN and infinities), steps and margins at random. Every result is checked with safety_oracle, an
independent implementation.
"""

import math

import numpy as np
import pytest
import safety_oracle as oracle
from hypothesis import assume, given
from hypothesis import strategies as st
from safety_shapes import EXAMPLES, MRS_POINTS, POLYGONS, mrs_polygon

from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.safety_area import SafetyArea

MIN_Z, MAX_Z = 1.0, 10.0
COORD = st.one_of(st.floats(-120.0, 120.0), st.sampled_from([math.nan, math.inf, -math.inf]))
MARGINS = st.sampled_from([0.0, 0.25, 1.0])


@pytest.mark.parametrize("name", sorted(MRS_POINTS))
def test_mrs_style_polygons_are_accepted(name):
    area = SafetyArea(mrs_polygon(MRS_POINTS[name]), MIN_Z, MAX_Z)
    assert len(area.polygon) == len(MRS_POINTS[name]) // 2


@EXAMPLES
@given(POLYGONS, COORD, COORD, st.floats(0.0, 12.0), st.floats(0.1, 40.0), MARGINS)
def test_every_reference_and_its_path_are_inside_with_the_margin(shape, rx, ry, rz, max_step, margin):
    polygon, start = shape
    area = SafetyArea(polygon, MIN_Z, MAX_Z)
    assume(oracle.path_clearance(polygon, start, start) >= margin + 1e-6)
    current = (start[0], start[1], 5.0)
    res = SafetyFilter(area, 1.5, max_step, area_margin=margin).filter((rx, ry, rz), current, [])
    if not (math.isfinite(rx) and math.isfinite(ry) and MIN_Z <= rz <= MAX_Z):
        assert not res.accepted
        return
    assert res.accepted, res.reason
    point = tuple(float(c) for c in res.point)
    assert all(math.isfinite(c) for c in point) and point[2] == rz
    assert math.hypot(point[0] - start[0], point[1] - start[1]) <= max_step + 1e-9
    assert oracle.path_inside(polygon, start, point[:2], margin), (polygon, start, point, res.reason)
    assert oracle.path_clearance(polygon, start, point[:2]) > 0.0


def near_border(polygon, edge, along, depth):
    """A point inside the polygon `depth` [m] from edge number `edge` (on the edge when neither side is inside)."""
    (x1, y1), (x2, y2) = polygon[edge % len(polygon)], polygon[(edge + 1) % len(polygon)]
    length = math.hypot(x2 - x1, y2 - y1)
    nx, ny = -(y2 - y1) / length, (x2 - x1) / length
    foot = (x1 + along * (x2 - x1), y1 + along * (y2 - y1))
    for side in (1.0, -1.0):
        p = (foot[0] + side * depth * nx, foot[1] + side * depth * ny)
        if oracle.winding_inside(polygon, p, on_border=0.0):
            return p
    return foot


@EXAMPLES
@given(
    POLYGONS,
    st.integers(0, 40),
    st.floats(0.0, 1.0),
    st.floats(0.0, 0.99),
    st.floats(-120.0, 120.0),
    st.floats(-120.0, 120.0),
    st.floats(0.1, 40.0),
    st.floats(0.3, 1.5),
)
def test_from_within_the_margin_the_path_stays_inside_and_a_full_step_ends_in_the_inset(
    shape, edge, along, depth, rx, ry, max_step, margin
):
    area = SafetyArea(shape[0], MIN_Z, MAX_Z)
    polygon = [tuple(v) for v in area.polygon]  # without repeated vertices: every edge has a length
    start = near_border(polygon, edge, along, depth * margin)
    assert oracle.winding_inside(polygon, start) and oracle.path_clearance(polygon, start, start) < margin
    res = SafetyFilter(area, 1.5, max_step, area_margin=margin).filter((rx, ry, 5.0), (start[0], start[1], 5.0), [])
    if area.project_xy(rx, ry, margin) is None:
        assert not res.accepted
        return
    assert res.accepted, res.reason
    point = (float(res.point[0]), float(res.point[1]))
    assert math.hypot(point[0] - start[0], point[1] - start[1]) <= max_step + 1e-9
    assert oracle.path_inside(polygon, start, point, 0.0), (polygon, start, point, res.reason)
    if "cut" not in res.reason and "shortened" not in res.reason and "hold" not in res.reason:
        assert oracle.path_clearance(polygon, point, point) >= margin - 1e-9


@EXAMPLES
@given(POLYGONS, st.floats(-120.0, 120.0), st.floats(-120.0, 120.0), MARGINS, st.data())
def test_projection_is_admissible_and_nearest(shape, qx, qy, margin, data):
    polygon, start = shape
    area = SafetyArea(polygon, MIN_Z, MAX_Z)
    assume(oracle.path_clearance(polygon, start, start) >= margin)
    p = area.project_xy(qx, qy, margin)
    assert p is not None  # the start is admissible, so the inset is not empty
    assert oracle.winding_inside(polygon, p) and oracle.path_clearance(polygon, p, p) >= margin
    # No admissible point is nearer: the start, and points on the way from the start to the query.
    dist = math.hypot(p[0] - qx, p[1] - qy)
    assert dist <= math.hypot(start[0] - qx, start[1] - qy) + 1e-6
    w = data.draw(st.floats(0.0, 1.0))
    other = (start[0] + w * (qx - start[0]), start[1] + w * (qy - start[1]))
    if oracle.winding_inside(polygon, other) and oracle.path_clearance(polygon, other, other) >= margin:
        assert dist <= math.hypot(other[0] - qx, other[1] - qy) + 1e-6
    if oracle.winding_inside(polygon, (qx, qy)) and oracle.path_clearance(polygon, (qx, qy), (qx, qy)) >= margin:
        assert p == (qx, qy)


@EXAMPLES
@given(POLYGONS, st.floats(-120.0, 120.0), st.floats(-120.0, 120.0))
def test_path_inside_agrees_with_the_oracle(shape, bx, by):
    polygon, start = shape
    area = SafetyArea(polygon, MIN_Z, MAX_Z)
    exact = area.path_inside_xy(start, (bx, by))
    if exact != oracle.path_inside(polygon, start, (bx, by), 0.0, samples=256):
        # Only a path that touches the border without crossing an edge (it may leave through a vertex, between
        # the oracle's samples) may be judged differently.
        n = len(polygon)
        assert oracle.path_clearance(polygon, start, (bx, by)) < 1e-9
        assert not any(oracle.crosses(start, (bx, by), polygon[i], polygon[(i + 1) % n]) for i in range(n))
    if exact:
        t = area.step_limit_xy(start, (bx, by), 0.0)
        assert t == pytest.approx(1.0, abs=1e-6) or oracle.path_clearance(polygon, start, (bx, by)) < 1e-6


def test_projection_matches_a_brute_force_search_on_the_u():
    polygon = mrs_polygon(MRS_POINTS["issue_19_u"])
    area = SafetyArea(polygon, MIN_Z, MAX_Z)
    grid = np.stack(np.meshgrid(np.linspace(-1, 21, 441), np.linspace(-1, 21, 441)), axis=-1).reshape(-1, 2)
    inside = _winding(grid, polygon) != 0
    clearance = np.min([_segment_distances(grid, a, b) for a, b in zip(polygon, polygon[1:] + polygon[:1])], axis=0)
    admissible = grid[inside & (clearance >= 1.0)]
    rng = np.random.default_rng(7)
    for q in rng.uniform(-5, 25, size=(200, 2)):
        p = area.project_xy(q[0], q[1], 1.0)
        brute = float(np.min(np.linalg.norm(admissible - q, axis=1)))
        assert brute - 0.05 <= math.hypot(p[0] - q[0], p[1] - q[1]) <= brute + 1e-6


def _segment_distances(points, a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    t = np.clip((points - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)


def _winding(points, polygon):
    """Winding numbers of many points (as in safety_oracle.winding_inside, vectorised)."""
    total = np.zeros(len(points), dtype=int)
    x, y = points[:, 0], points[:, 1]
    for (x1, y1), (x2, y2) in zip(polygon, polygon[1:] + polygon[:1]):
        side = (x2 - x1) * (y - y1) - (x - x1) * (y2 - y1)
        total += ((y1 <= y) & (y < y2) & (side > 0)).astype(int) - ((y2 <= y) & (y < y1) & (side < 0)).astype(int)
    return total
