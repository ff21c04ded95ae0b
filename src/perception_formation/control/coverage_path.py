"""The boustrophedon path over one part of the coverage region, its line spacing from the camera footprint.

The downward camera sees a rectangle of the ground: image width * h / fx along the body y axis and image height
* h / fy along the body x axis at height h (the D435 colour camera at 5 m: 6.9 m x 3.8 m; the image's u axis lies
along the body's -y, as sim.renderer's R_FCU_OPTICAL_DOWN mounts it). Lanes run along the world x axis, so the
swath is the footprint's extent across them (along world y) and the lane spacing is that swath, less an edge
margin on both sides (an object must lie wholly in the image to be detected), times (1 - overlap). Along a lane
the camera sees `reach` ahead and behind, so a lane starts and ends that far inside its part's edge. Where a part
is taller than one strip, a lane runs only over the columns that need it (_column_lanes): a sector of a follow-up's
crescent is curved, and both lanes along its whole width flew each of its ends twice (`--ros-free 20`, before the
follow-up discs held every cell they reach into: 3 drones 58.8 s instead of 60.0 s, 5 drones 59.1 s and 58.6 s).
"""

import math

import numpy as np


class Footprint:
    """The camera's ground rectangle at a height: half extents along the body x and y axes [m]."""

    def __init__(self, sensor, height):
        if not (math.isfinite(height) and height > 0):
            raise ValueError("footprint height must be finite and > 0, got %r" % (height,))
        self.height = float(height)
        self.half_x = 0.5 * sensor.height * height / sensor.fy
        self.half_y = 0.5 * sensor.width * height / sensor.fx

    def world_half_extents(self, heading):
        """Half extents [m] along world x and y of the rectangle turned by `heading` [rad]."""
        c, s = abs(math.cos(heading)), abs(math.sin(heading))
        return self.half_x * c + self.half_y * s, self.half_x * s + self.half_y * c


class LanePlan:
    """Lane geometry [m]: the camera's swath across a lane, the strip it sees wholly (`width`, the swath less the
    edge margins), the largest distance between neighbouring lanes (`spacing`, width * (1 - overlap)) and how far
    ahead and behind the drone it sees (`reach`)."""

    def __init__(self, footprint, heading, overlap=0.2, edge_margin=0.3):
        if not (math.isfinite(overlap) and 0.0 <= overlap < 1.0):
            raise ValueError("overlap must be in [0, 1), got %r" % (overlap,))
        half_along, half_across = footprint.world_half_extents(heading)
        if not (math.isfinite(edge_margin) and 0.0 <= edge_margin < min(half_along, half_across)):
            raise ValueError("edge_margin must be in [0, %.3f) m, got %r" % (min(half_along, half_across), edge_margin))
        self.swath = 2.0 * half_across
        self.width = self.swath - 2.0 * edge_margin
        self.spacing = self.width * (1.0 - overlap)
        self.reach = half_along - edge_margin


def _runs(columns):
    """Runs of consecutive integers in sorted distinct `columns`: [(first, last)]."""
    runs = []
    for c in columns:
        if runs and c == runs[-1][1] + 1:
            runs[-1][1] = c
        else:
            runs.append([c, c])
    return [(a, b) for a, b in runs]


def lanes(cells, cell, lane_plan):
    """[(y, [(x_start, x_end), ...])] lanes over the part's cells (K, 2 global indices), bottom to top.

    The fewest lanes whose seen strips (`width` wide) span the part's rows with neighbouring lanes at most
    `spacing` apart: the outer lanes' strips end at the part's lowest and highest row edges. A lane covers the
    columns it sweeps (_column_lanes), as runs of consecutive columns, shortened by the reach at both ends.
    """
    cells = np.asarray(cells, dtype=int).reshape(-1, 2)
    if len(cells) == 0:
        return []
    y_lo, y_hi = cells[:, 1].min() * cell, (cells[:, 1].max() + 1) * cell
    height, width = y_hi - y_lo, lane_plan.width
    count = 1 if height <= width else int(math.ceil((height - width) / lane_plan.spacing - 1e-9)) + 1
    centres = [0.5 * (y_lo + y_hi)] if count == 1 else np.linspace(y_lo + 0.5 * width, y_hi - 0.5 * width, count)
    row_y = (cells[:, 1] + 0.5) * cell
    owner = _column_lanes(cells[:, 0], row_y, np.asarray(centres, dtype=float), 0.5 * width)
    out = []
    for k, y in enumerate(centres):
        in_strip = owner == k
        if not np.any(in_strip):
            continue
        intervals = []
        for a, b in _runs(sorted(set(cells[in_strip, 0].tolist()))):
            x0, x1 = a * cell + lane_plan.reach, (b + 1) * cell - lane_plan.reach
            if x0 > x1:
                x0 = x1 = 0.5 * (a + b + 1) * cell
            intervals.append((x0, x1))
        out.append((float(y), intervals))
    return out


def _column_lanes(columns, row_y, lane_y, half):
    """(K,) index of the lane that sweeps each cell: a column whose cells one lane's strip holds wholly is swept by
    that lane alone (the lane of the column before when it can, so that the runs stay long), else each cell by the
    nearest lane. A curved part taller than one strip (a crescent's sector) so needs its second lane only where it
    is that tall, not along the whole part."""
    owner = np.abs(row_y[:, None] - lane_y[None, :]).argmin(axis=1)
    previous = -1
    for col in np.unique(columns):
        sel = columns == col
        alone = [k for k in range(len(lane_y)) if np.all(np.abs(row_y[sel] - lane_y[k]) <= half + 1e-9)]
        if alone:
            previous = previous if previous in alone else alone[0]
            owner[sel] = previous
        else:
            previous = -1
    return owner


def boustrophedon(cells, cell, lane_plan, start=None):
    """(M, 2) waypoints sweeping the part's lanes in alternating directions.

    Of the four ways to sweep (from the bottom or the top lane, first lane left to right or back), the one whose
    first waypoint is nearest `start` (x, y) is taken; the first of them without a start.
    """
    rows = lanes(cells, cell, lane_plan)
    if not rows:
        return np.zeros((0, 2))
    best = None
    for order in (rows, rows[::-1]):
        for first_forward in (True, False):
            points = []
            for n, (y, intervals) in enumerate(order):
                forward = first_forward == (n % 2 == 0)
                seq = intervals if forward else [(x1, x0) for x0, x1 in intervals[::-1]]
                for x0, x1 in seq:
                    points.append((x0, y))
                    if x1 != x0:
                        points.append((x1, y))
            path = np.array(points, dtype=float)
            d = 0.0 if start is None else float(np.linalg.norm(path[0] - np.asarray(start, dtype=float)[:2]))
            if best is None or d < best[0] - 1e-9:
                best = (d, path)
    return best[1]


def path_length(waypoints):
    """Length [m] of the polyline."""
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    return float(np.sum(np.linalg.norm(np.diff(w, axis=0), axis=1))) if len(w) > 1 else 0.0
