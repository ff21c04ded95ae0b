"""Formation slots on a circle and who takes which slot.

N slots are evenly spaced on a circle around the formation centre (slot k at angle offset + 2 pi k / N; with
N = 3 and offset 0 these are the original's 0, +120, -120 degrees). Two assignment rules:
- greedy (the original): a drone takes the nearest slot not claimed by its neighbours' last claims, ties to the
  later index. Two drones deciding at the same time can pick the same slot.
- hungarian: every drone solves the same assignment problem (minimum total squared distance,
  scipy.optimize.linear_sum_assignment) over the same shared data (the positions the drones published in their
  claims, drones in sorted-name order, squared distances rounded to a micrometre squared so that tiny float
  differences cannot change the result), so the drones hold distinct slots by construction.
"""

import math

import numpy as np
from scipy.optimize import linear_sum_assignment

ASSIGNMENTS = ("greedy", "hungarian")


def slot_positions(center, radius, count, angle_offset=0.0):
    """(count x 2) slot positions on the circle of `radius` around `center`."""
    if count < 1:
        raise ValueError("need at least one slot, got %r" % (count,))
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError("radius must be finite and >= 0, got %r" % (radius,))
    angles = angle_offset + 2.0 * math.pi * np.arange(count) / count
    c = np.asarray(center, dtype=float).reshape(-1)[:2]
    return c[None, :] + radius * np.column_stack([np.cos(angles), np.sin(angles)])


def greedy_slot(own, slots, taken=()):
    """The original rule: nearest free slot (not in `taken`), ties to the later index; -1 when none is free."""
    best, best_dist = -1, math.inf
    own = np.asarray(own, dtype=float).reshape(-1)[:2]
    for k, slot in enumerate(np.asarray(slots, dtype=float)):
        if k in taken:
            continue
        dist = float(np.linalg.norm(own - slot))
        if dist <= best_dist:
            best, best_dist = k, dist
    return best


def hungarian_assignment(positions, slots):
    """{drone name: slot index} minimising the total squared distance; identical for identical inputs.

    `positions` maps drone names to (x, y); drones are ordered by name, so the dictionary order does not matter.
    With more drones than slots, the drones left over get -1.
    """
    names = sorted(positions)
    if not names:
        return {}
    pos = np.array([np.asarray(positions[n], dtype=float).reshape(-1)[:2] for n in names])
    slots = np.asarray(slots, dtype=float).reshape(-1, 2)
    diff = pos[:, None, :] - slots[None, :, :]
    cost = np.round(np.sum(diff * diff, axis=2), 12)
    rows, cols = linear_sum_assignment(cost)
    result = {n: -1 for n in names}
    for r, c in zip(rows, cols):
        result[names[int(r)]] = int(c)
    return result
