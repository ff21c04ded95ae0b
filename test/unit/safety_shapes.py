"""Random and fixed simple polygons for the property tests, each with a start drawn inside it.

Shapes come from an integer seed (cheap for hypothesis to draw, which then explores the seed and everything else):
star-shaped polygons, orthogonal combs (columns of random heights: U shapes, notches, stairs) rotated and shifted,
and fixed MRS-style field polygons.
"""

import math
import os

import numpy as np
import safety_oracle as oracle
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

#: Settings of every safety property test: 2,000 examples each (SAFETY_EXAMPLES=<n> for a quicker pass while
#: developing), reproducible, no example database written.
EXAMPLES = settings(
    max_examples=int(os.environ.get("SAFETY_EXAMPLES", "2000")),
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

# MRS world files give the polygon as a flat list (safety_area/horizontal/points: [x1, y1, x2, y2, ...]) in the
# world frame. The project's own areas, the U and field-like shapes with a river bend, a missing corner and
# a narrow neck.
MRS_POINTS = {
    "simulation_square": [-30, -30, 30, -30, 30, 30, -30, 30],
    "uav_square": [-15, -15, 15, -15, 15, 15, -15, 15],
    "issue_19_u": [0, 0, 20, 0, 20, 20, 11, 20, 11, 5, 9, 5, 9, 20, 0, 20],
    "river_field_10": [-40, -25, -5, -32, 18, -20, 35, -28, 42, 5, 20, 12, 8, 30, -10, 8, -28, 26, -45, 10],
    "field_missing_corner_8": [-20, -20, 25, -20, 25, 5, 10, 5, 10, 20, -5, 20, -5, 12, -20, 12],
    "neck_12": [0, 0, 12, 0, 12, 10, 7, 10, 7, 12, 12, 12, 12, 22, 0, 22, 0, 12, 5, 12, 5, 10, 0, 10],
}


def mrs_polygon(points):
    return [(float(points[i]), float(points[i + 1])) for i in range(0, len(points), 2)]


def _placed(pts, angle, shift):
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y + shift[0], s * x + c * y + shift[1]) for x, y in pts]


def star_polygon(seed):
    """Vertices sorted by angle around a centre, every angular gap below pi: always simple, rarely convex.
    Returns the polygon and a start inside it (in one of the fan triangles centre, v_k, v_k+1)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 15))
    weights = rng.uniform(0.5, 1.0, n)
    angles = (
        rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.concatenate([[0.0], np.cumsum(weights)[:-1]]) / weights.sum()
    )
    radii = rng.uniform(1.5, 30.0, n)
    pts = [(r * math.cos(a), r * math.sin(a)) for r, a in zip(radii, angles)]
    k = int(rng.integers(0, n))
    s, w = rng.uniform(0.0, 0.97), rng.uniform(0.0, 1.0)
    a, b = pts[k], pts[(k + 1) % n]
    start = (s * (a[0] + w * (b[0] - a[0])), s * (a[1] + w * (b[1] - a[1])))
    shift = rng.uniform(-50, 50, 2)
    return _placed(pts, 0.0, shift), _placed([start], 0.0, shift)[0]


def comb_polygon(seed):
    """Columns of random widths and heights on a common base (an orthogonal comb: U shapes, notches, stairs),
    rotated and shifted, and a start inside one column (possibly on its border)."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 8))
    widths = rng.uniform(1.0, 8.0, k)
    heights = rng.choice([0.5, 1.0, 2.0, 4.0, 5.0, 9.0, 15.0, 20.0], k)
    xs = np.concatenate([[0.0], np.cumsum(widths)])
    pts = [(0.0, 0.0), (float(xs[-1]), 0.0)]
    for i in range(k - 1, -1, -1):
        pts += [(float(xs[i + 1]), float(heights[i])), (float(xs[i]), float(heights[i]))]
    col = int(rng.integers(0, k))
    u, v = rng.choice([0.0, 1.0, rng.uniform()]), rng.choice([0.0, 1.0, rng.uniform(), rng.uniform()])
    start = (xs[col] + u * widths[col], v * heights[col])
    angle = rng.choice([0.0, math.pi / 2, rng.uniform(0.0, 2 * math.pi)])
    shift = rng.uniform(-50, 50, 2)
    return _placed(pts, angle, shift), _placed([start], angle, shift)[0]


def mrs_field(seed):
    """One of the fixed MRS-style polygons and a start drawn inside it."""
    rng = np.random.default_rng(seed)
    pts = mrs_polygon(MRS_POINTS[sorted(MRS_POINTS)[int(rng.integers(0, len(MRS_POINTS)))]])
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    while True:
        start = (rng.uniform(min(xs), max(xs)), rng.uniform(min(ys), max(ys)))
        if oracle.winding_inside(pts, start):
            return pts, start


SEEDS = st.integers(0, 2**32 - 1)


# Shapes come from a seed (cheap to draw; hypothesis explores the seed and everything else).

POLYGONS = st.one_of(SEEDS.map(star_polygon), SEEDS.map(comb_polygon), SEEDS.map(mrs_field))
