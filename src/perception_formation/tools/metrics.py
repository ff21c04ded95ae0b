"""The mission's figures of merit, computed from plain time series (numpy arrays) without ROS.

Every metric of the mission report lives here so that it can be tested on hand-made numbers: the report generator
only turns a bag into arrays and calls these functions. Times are sim time in seconds, positions metres in the
shared world frame. A metric that the data cannot give (e.g. no hold phase recorded) is None, never a made-up 0.
"""

import itertools
import math

import numpy as np

#: Horizontal distance [m] to the own slot under which a drone counts as being in its slot.
SLOT_TOLERANCE_M = 0.5

#: Spacing [s] of the common time grid the drones' paths are compared on.
GRID_STEP_S = 0.05


class Track:
    """A time series of points: `t` (n,) strictly increasing, `p` (n, k); unsorted or repeated input is cleaned."""

    def __init__(self, t, p):
        t = np.asarray(t, dtype=float).reshape(-1)
        p = np.asarray(p, dtype=float).reshape(len(t), -1) if len(t) else np.zeros((0, 3))
        order = np.argsort(t, kind="stable")
        t, p = t[order], p[order]
        if len(t):
            keep = np.concatenate([[True], np.diff(t) > 0])
            t, p = t[keep], p[keep]
        self.t = t
        self.p = p

    def __len__(self):
        return len(self.t)

    def interpolate(self, grid):
        """Linear interpolation on `grid`; NaN outside the recorded time span."""
        grid = np.asarray(grid, dtype=float)
        out = np.full((len(grid), self.p.shape[1] if self.p.ndim == 2 else 3), np.nan)
        if len(self.t) == 0:
            return out
        inside = (grid >= self.t[0]) & (grid <= self.t[-1])
        for k in range(out.shape[1]):
            out[inside, k] = np.interp(grid[inside], self.t, self.p[:, k])
        return out

    def hold(self, grid):
        """The latest sample at or before each grid time (zero-order hold); NaN before the first sample."""
        grid = np.asarray(grid, dtype=float)
        out = np.full((len(grid), self.p.shape[1] if self.p.ndim == 2 else 3), np.nan)
        if len(self.t) == 0:
            return out
        idx = np.searchsorted(self.t, grid, side="right") - 1
        ok = idx >= 0
        out[ok] = self.p[idx[ok]]
        return out


def time_grid(tracks, start=None, end=None, step=GRID_STEP_S):
    """A regular grid over the span all tracks cover together (intersection), clipped to [start, end]."""
    tracks = [tr for tr in tracks if len(tr)]
    if not tracks:
        return np.zeros(0)
    lo = max(tr.t[0] for tr in tracks)
    hi = min(tr.t[-1] for tr in tracks)
    if start is not None:
        lo = max(lo, start)
    if end is not None:
        hi = min(hi, end)
    if not hi >= lo:
        return np.zeros(0)
    n = int(math.floor((hi - lo) / step)) + 1
    return lo + step * np.arange(n)


def horizontal_distance(a, b):
    """Row-wise distance in x, y between (n, >=2) arrays (NaN propagates)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    return np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])


def pairwise_distances(paths, grid):
    """3D distance of every drone pair on the grid: {"uav1-uav2": (len(grid),)}; paths = {uav: Track}."""
    pos = {name: paths[name].interpolate(grid) for name in paths}
    out = {}
    for a, b in itertools.combinations(sorted(pos), 2):
        out["%s-%s" % (a, b)] = np.linalg.norm(pos[a][:, :3] - pos[b][:, :3], axis=1)
    return out


def min_pairwise_distance(pair_series, grid):
    """(distance [m], pair, time) of the closest approach over all pairs; (None, None, None) without data."""
    best = (None, None, None)
    for pair, d in sorted(pair_series.items()):
        if not np.any(np.isfinite(d)):
            continue
        i = int(np.nanargmin(d))
        if best[0] is None or d[i] < best[0]:
            best = (float(d[i]), pair, float(grid[i]))
    return best


def slot_errors(path, slots, grid):
    """Horizontal distance of a drone to the slot of its latest claim on the grid (NaN before a claim).

    `slots` is a Track of claimed slot positions (claims without a slot left out by the caller).
    """
    return horizontal_distance(path.interpolate(grid), slots.hold(grid))


def time_to_formation(grid, errors, t_command, tolerance=SLOT_TOLERANCE_M):
    """Seconds from the form-formation command until every drone is within `tolerance` of its slot at once."""
    if t_command is None or not errors or len(grid) == 0:
        return None
    stacked = np.vstack([errors[name] for name in sorted(errors)])
    with np.errstate(invalid="ignore"):
        all_in = np.all(stacked <= tolerance, axis=0) & (grid >= t_command)
    hits = np.nonzero(all_in)[0]
    return float(grid[hits[0]] - t_command) if len(hits) else None


def rms_in_window(grid, errors, start, end):
    """RMS over all drones and grid samples in [start, end] of the (finite) errors; None without samples."""
    if start is None or end is None or not errors:
        return None
    mask = (grid >= start) & (grid <= end)
    values = np.concatenate([np.asarray(errors[name])[mask] for name in sorted(errors)])
    values = values[np.isfinite(values)]
    return float(math.sqrt(np.mean(values**2))) if len(values) else None


def first_detection_time(times, counts, t_reference):
    """Seconds from `t_reference` to the first message with at least one detection at or after it; None if none."""
    times = np.asarray(times, dtype=float)
    counts = np.asarray(counts)
    mask = counts > 0
    if t_reference is not None:
        mask &= times >= t_reference
    if not np.any(mask):
        return None
    return float(times[mask].min() - (t_reference if t_reference is not None else 0.0))


#: What the reference counts are when the bag holds no reference at all: a count of 0 would claim a clean record.
NO_REFERENCES = "no references"


def reference_violations(points, safety_area):
    """(outside, nonfinite): finite references outside the safety area, references with a NaN/inf coordinate.

    `safety_area` is a perception_formation.safety_area.SafetyArea or None (then outside is None). Without any
    reference both are NO_REFERENCES: nothing was checked, which is not the same as nothing wrong.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        return NO_REFERENCES, NO_REFERENCES
    finite = np.all(np.isfinite(points), axis=1)
    nonfinite = int(np.count_nonzero(~finite))
    if safety_area is None:
        return None, nonfinite
    outside = sum(1 for p in points[finite] if not safety_area.contains(p))
    return int(outside), nonfinite


def latency_percentiles_ms(receive_times, stamps):
    """p50/p99 [ms] of receive time minus stamp; stamps of 0 (no image behind the reference) are skipped."""
    receive_times = np.asarray(receive_times, dtype=float)
    stamps = np.asarray(stamps, dtype=float)
    mask = (stamps > 0) & np.isfinite(stamps) & np.isfinite(receive_times)
    return percentiles_ms(receive_times[mask] - stamps[mask])


def percentiles_ms(seconds):
    """p50/p99 [ms] and count of delays [s]."""
    lat = 1000.0 * np.asarray(seconds, dtype=float)
    if len(lat) == 0:
        return {"p50": None, "p99": None, "count": 0}
    return {"p50": float(np.percentile(lat, 50)), "p99": float(np.percentile(lat, 99)), "count": int(len(lat))}


#: the pipeline's stages after the image, in order
PIPELINE_STAGES = ("detection", "estimate", "goal", "reference")
#: the stage each one follows: SensFuse makes the goal from the detections and shares the estimate beside it (at
#: most at its publish rate, nodelets/sens_fuse.py), so the goal does not wait for the estimate
PIPELINE_FOLLOWS = {"detection": None, "estimate": "detection", "goal": "detection", "reference": "goal"}


def pipeline_latency_ms(image_stamps, stages, max_scan=200):
    """p50/p99 [ms] per stage of pipeline_delays."""
    return {name: percentiles_ms(delays) for name, delays in pipeline_delays(image_stamps, stages, max_scan).items()}


def pipeline_delays(image_stamps, stages, max_scan=200):
    """Delays [s] from each camera image with detections to each stage that first carries it.

    image_stamps: stamps [s] of the images whose detections held objects (the detection message carries the
    image's stamp); stages: {stage name: (stamps, receive times)} for "detection", "estimate", "goal" and
    "reference" (the recorded reference copy is stamped with its goal's stamp), each in receive order. An image
    has reached a stage at the first message received after the image reached the stage it follows
    (PIPELINE_FOLLOWS: the estimate and the goal both follow the detection) whose stamp is at least the image's:
    SensFuse stamps its estimate and goal with the newest measurement they rest on. The figure of each stage is
    cumulative, from the image's stamp. An image not carried by a later message within `max_scan` messages is left
    out of that stage and those that follow it. Returns {stage: array of delays}."""
    out = {}
    images = np.asarray(image_stamps, dtype=float).copy()
    usable = np.isfinite(images) & (images > 0)
    reached = {None: np.where(usable, images, np.nan)}  # stage -> receive time of each image there (NaN: never)
    for name in PIPELINE_STAGES:
        stamps, receive = (np.asarray(v, dtype=float) for v in stages[name])
        before = reached[PIPELINE_FOLLOWS[name]]
        arrived = np.full(len(images), np.nan)
        for i in np.flatnonzero(np.isfinite(before)):
            k = int(np.searchsorted(receive, before[i], side="left"))
            for j in range(k, min(k + max_scan, len(receive))):
                if stamps[j] >= images[i]:
                    arrived[i] = receive[j]
                    break
        reached[name] = arrived
        carried = np.isfinite(arrived)
        out[name] = arrived[carried] - images[carried]
    return out


def pooled_latency_ms(delays):
    """p50/p99 [ms] per pipeline stage over several drones' pipeline_delays."""
    delays = list(delays)
    return {stage: percentiles_ms(np.concatenate([d[stage] for d in delays] or [[]])) for stage in PIPELINE_STAGES}


def acquisition_split(image_stamps, goal_stamps, goal_receive):
    """(images of the pipeline in operation, acquisition delay [s] or None) of one drone.

    Until SensFuse confirms a first object (object_map/confirm_hits detections spread over confirm_time, 1 s by
    default: the thesis' guard against a false positive that moves with the drone) there is no goal at all; the
    images seen until then are carried by the first valid goal when it comes. Their delay is that confirmation
    window, not the pipeline's, so they are kept apart: the acquisition runs from the first image with objects to
    the first valid goal received, and the images after the first valid goal's stamp (the newest image it rests
    on) are the pipeline's. goal_stamps, goal_receive: the valid goals, in receive order."""
    images = np.asarray(image_stamps, dtype=float)
    images = images[np.isfinite(images) & (images > 0)]
    if len(goal_stamps) == 0:
        return images[:0], None
    first_stamp, first_receive = float(goal_stamps[0]), float(goal_receive[0])
    before = images[images <= first_stamp]
    acquisition = first_receive - float(before.min()) if len(before) else None
    return images[images > first_stamp], acquisition


def position_covariance_trace(covariance36):
    """Trace [m^2] of the position block (x, y, z) of a 6x6 row-major covariance."""
    cov = np.asarray(covariance36, dtype=float).reshape(6, 6)
    return float(np.trace(cov[:3, :3]))


def mean_point(points):
    """Mean [x, y] of a list of points (>= 2 coordinates each); None for an empty list."""
    points = [p for p in points if p is not None]
    if not points:
        return None
    arr = np.asarray(points, dtype=float)[:, :2]
    return [float(v) for v in arr.mean(axis=0)]


def planar_error(estimate, truth):
    """Horizontal distance [m] between two points; None when one is missing."""
    if estimate is None or truth is None:
        return None
    return float(math.hypot(estimate[0] - truth[0], estimate[1] - truth[1]))


def series_summary(t, values):
    """first/final/min/max/mean of the finite values of a series, with the times of first and final."""
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    ok = np.isfinite(values)
    if not np.any(ok):
        return None
    t, values = t[ok], values[ok]
    return {
        "first": float(values[0]),
        "first_time": float(t[0]),
        "final": float(values[-1]),
        "final_time": float(t[-1]),
        "min": float(values.min()),
        "max": float(values.max()),
        "mean": float(values.mean()),
    }
