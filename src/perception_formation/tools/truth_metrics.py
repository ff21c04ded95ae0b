"""The mission judged against ground truth, for drones whose localisation is off (GPS offsets between them).

A drone's odometry, estimates, goals, claims and references are all in its own estimated frame, which its
localisation error (stub simulator: `sim/localisation.py`) puts off the true one by its bias = estimated - true
position. Judged on odometry alone, a team whose frames disagree can look perfect while its formation is truly off
the objects. The simulator publishes the true poses (`/stub_sim/ground_truth/uav_poses`); from them:
- the bias of each drone over time: its odometry less its true position at the same time;
- a point a drone gives in its own frame (its centroid estimate), in the true frame: the point less its bias;
- the formation error of a drone: its true position against its slot placed around the objects' TRUE centroid
  (the slot's offset from the drone's own goal, which is how its formation controller placed it), so the error of
  its goal counts as much as its tracking;
- duplicate objects: the size of a drone's merged object map (SensFuse's estimate `num_objects`) beyond the true
  number of detectable objects.
With perfect localisation (bias 0) and a goal on the true centroid these equal the odometry-based figures of
`metrics`. Plain numpy, no ROS; positions in metres, times sim seconds.
"""

import numpy as np

from perception_formation.tools.metrics import Track, horizontal_distance


def bias_track(path, truth):
    """Track (t, (n, 2)) of a drone's horizontal localisation bias, odometry minus true position, at the odometry
    times within the truth's span (`path` and `truth` are Tracks of (x, y, z))."""
    if not len(path) or not len(truth):
        return Track([], np.zeros((0, 2)))
    inside = (path.t >= truth.t[0]) & (path.t <= truth.t[-1])
    t = path.t[inside]
    return Track(t, path.p[inside, :2] - truth.interpolate(t)[:, :2])


def bias_at(bias, times):
    """(len(times), 2) bias at `times`, linear between samples and the nearest sample outside their span (the bias
    is a constant offset plus a slow drift); NaN without any sample."""
    times = np.asarray(times, dtype=float).reshape(-1)
    if not len(bias):
        return np.full((len(times), 2), np.nan)
    return np.column_stack([np.interp(times, bias.t, bias.p[:, k]) for k in range(2)])


def in_true_frame(points, times, bias):
    """(n, 2): horizontal points a drone gave in its own frame at `times`, in the true frame (point - bias)."""
    times = np.asarray(times, dtype=float).reshape(-1)
    points = np.asarray(points, dtype=float).reshape(len(times), -1)
    return points[:, :2] - bias_at(bias, times)


def ideal_slot_errors(truth_path, slots, goals, true_centroid, grid):
    """Horizontal distance on `grid` of the drone's true position to its slot placed around the true centroid:
    true centroid + (slot of its latest claim - its latest goal), both in its own frame (NaN before either).

    truth_path: Track of true positions; slots, goals: Tracks of claimed slot positions and valid goal centroids."""
    relative = slots.hold(grid)[:, :2] - goals.hold(grid)[:, :2]
    target = np.asarray(true_centroid, dtype=float)[:2] + relative
    return horizontal_distance(truth_path.interpolate(grid), target)


def duplicate_objects(map_sizes, true_count):
    """Objects beyond `true_count` in the largest of the merged-map sizes `map_sizes`; None without any size."""
    sizes = [int(n) for n in map_sizes]
    if not sizes:
        return None
    return max(0, max(sizes) - int(true_count))
