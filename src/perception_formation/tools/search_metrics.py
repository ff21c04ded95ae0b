"""The search's figures of merit, for both search modes, from plain arrays (no ROS).

- time_to_all_detected: ground truth; seconds from the search start until every detectable object has had a
  detection within `radius` of it (None while one never had).
- swept area: the ground the drones' cameras covered during the search, from their odometry and the camera model
  (the D435 footprint at each recorded height, less the edge margin, at the fixed heading), the same measure for
  the circle and the coverage search. Its cells (0.5 m) are the coverage figure's shading.
- the bound of the coverage search (issue 14): region area / (N * swath * speed), the time N drones sweeping
  the camera's whole swath at the search speed would need, ignoring turns and transits.
"""

import math

import numpy as np

from perception_formation.control.coverage_map import CoverageMap, CoverageSummary
from perception_formation.control.coverage_path import Footprint
from perception_formation.control.coverage_region import CoverageRegion
from perception_formation.perception.sensor_model import RGBDSensorModel

#: [m] a detection this close (horizontally) to a true object counts as a detection of it.
DETECTION_RADIUS_M = 0.5
#: [m] cell of the swept-area grid; [m] image border not counted (as coverage/edge_margin); [s] odometry spacing.
SWEPT_CELL_M = 0.5
EDGE_MARGIN_M = 0.3
SWEPT_STEP_S = 0.2
#: The camera and flight height the swath of the bound is computed for (the defaults of the package).
FORMATION_HEIGHT_M = 5.0


def default_footprint(height=FORMATION_HEIGHT_M):
    return Footprint(RGBDSensorModel.realsense_d435(), height)


def time_to_all_detected(objects, det_times, det_points, t_start, radius=DETECTION_RADIUS_M):
    """Seconds from t_start until each of `objects` ((M, >=2) true positions) has had a detection (times (K,),
    points (K, >=2)) within `radius`, at or after t_start; None without objects, start or a detection of each."""
    objs = np.asarray(objects, dtype=float).reshape(-1, 3)[:, :2] if len(objects) else np.zeros((0, 2))
    if t_start is None or len(objs) == 0:
        return None
    t = np.asarray(det_times, dtype=float).reshape(-1)
    p = np.asarray(det_points, dtype=float).reshape(-1, 3)[:, :2] if len(t) else np.zeros((0, 2))
    after = t >= t_start
    t, p = t[after], p[after]
    firsts = []
    for o in objs:
        near = np.hypot(p[:, 0] - o[0], p[:, 1] - o[1]) <= radius
        if not np.any(near):
            return None
        firsts.append(float(t[near].min()))
    return max(firsts) - t_start


def swept_map(tracks, t_start, t_end, footprint=None, heading=0.0, step=SWEPT_STEP_S):
    """CoverageMap over the box of the drones' positions in [t_start, t_end] (tracks: metrics.Track per drone) with
    what their footprints saw; None without positions in the window."""
    footprint = footprint or default_footprint()
    samples = []
    for tr in tracks:
        if not len(tr) or t_start is None or t_end is None:
            continue
        lo, hi = max(t_start, tr.t[0]), min(t_end, tr.t[-1])
        if hi < lo:
            continue
        grid = lo + step * np.arange(int(math.floor((hi - lo) / step)) + 1)
        samples.append(tr.interpolate(grid))
    if not samples:
        return None
    pts = np.vstack(samples)
    pts = pts[np.all(np.isfinite(pts[:, :3]), axis=1) & (pts[:, 2] > 0)]
    if not len(pts):
        return None
    reach = math.hypot(footprint.half_x, footprint.half_y) * float(pts[:, 2].max()) / footprint.height
    lo, hi = pts[:, :2].min(axis=0) - reach, pts[:, :2].max(axis=0) + reach
    box = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]
    swept = CoverageMap(CoverageRegion.from_polygon(box, SWEPT_CELL_M))
    for x, y, z in pts[:, :3]:
        scale = z / footprint.height
        swept.mark((x, y), heading, footprint.half_x * scale - EDGE_MARGIN_M, footprint.half_y * scale - EDGE_MARGIN_M)
    return swept


def union_of_summaries(summaries, discs=()):
    """CoverageMap over the box of every summary ((cell, i0, j0, nx, ny, bits) tuples of one cell size) with the
    union of their seen cells; None without summaries. `discs` ((centre, radius) of the regions the mission
    covered): the map's region is their union (a summary also holds the ground seen around its region), else the
    whole box."""
    summaries = [CoverageSummary(*s) for s in summaries]
    summaries = [s for s in summaries if not s.problem()]
    if not summaries:
        return None
    cell = summaries[0].cell
    summaries = [s for s in summaries if abs(s.cell - cell) < 1e-9]
    i0, j0 = min(s.i0 for s in summaries), min(s.j0 for s in summaries)
    i1, j1 = max(s.i0 + s.nx for s in summaries), max(s.j0 + s.ny for s in summaries)
    inside = np.ones((i1 - i0, j1 - j0), dtype=bool)
    if discs:
        ii, jj = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), indexing="ij")
        x, y = (ii + 0.5) * cell, (jj + 0.5) * cell
        inside = np.zeros_like(inside)
        for centre, radius in discs:
            inside |= (x - centre[0]) ** 2 + (y - centre[1]) ** 2 <= radius * radius
    union = CoverageMap(CoverageRegion(cell, i0, j0, inside))
    for s in summaries:
        union.merge(s)
    return union


def coverage_bound_s(area_m2, drones, swath_m, speed):
    """Time [s] N drones need to sweep `area_m2` with swaths of `swath_m` at `speed`; None for no data."""
    if not (area_m2 and drones and swath_m > 0 and speed > 0):
        return None
    return float(area_m2) / (drones * swath_m * speed)
