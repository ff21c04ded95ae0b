"""Formation slots on a circle and who takes which slot.

N slots are evenly spaced on a circle around the formation centre (slot k at angle offset + 2 pi k / N; with
N = 3 and offset 0 these are the original's 0, +120, -120 degrees). Two assignment rules:
- greedy (the original): a drone takes the nearest slot not claimed by its neighbours' last claims, ties to the
  later index. Two drones deciding at the same time can pick the same slot.
- hungarian: every drone solves the same assignment problem (minimum total squared distance,
  scipy.optimize.linear_sum_assignment) over the same shared data (the positions the drones published in their
  claims, drones in sorted-name order, squared distances rounded to a micrometre squared so that tiny float
  differences cannot change the result), so the drones hold distinct slots by construction.

Absurd but finite inputs (a radius of 1e200 m, positions of 1e155 m) are not clamped: they are handled exactly.
The squared distances would overflow to inf, so they are computed on distances divided by a common scale, which
does not change the minimiser. Only inputs that are not finite, or slots that are not representable (|centre| +
radius beyond the float range), raise FormationInputError, a ValueError the caller catches.
"""

import math

import numpy as np
from scipy.optimize import linear_sum_assignment

ASSIGNMENTS = ("greedy", "hungarian")
#: Largest distance [m] whose square is computed as it is; beyond it the assignment cost is scaled.
UNSCALED_DISTANCE = 1e100


class FormationInputError(ValueError):
    """A non-finite input of the slot geometry or the assignment, or slots beyond the float range."""


def slot_positions(center, radius, count, angle_offset=0.0):
    """(count x 2) slot positions on the circle of `radius` around `center`."""
    if count < 1:
        raise ValueError("need at least one slot, got %r" % (count,))
    if not (math.isfinite(radius) and radius >= 0):
        raise FormationInputError("radius must be finite and >= 0, got %r" % (radius,))
    if not math.isfinite(angle_offset):
        raise FormationInputError("angle offset must be finite, got %r" % (angle_offset,))
    angles = angle_offset + 2.0 * math.pi * np.arange(count) / count
    c = np.asarray(center, dtype=float).reshape(-1)[:2]
    if not np.all(np.isfinite(c)):
        raise FormationInputError("formation centre must be finite, got %r" % (c.tolist(),))
    with np.errstate(over="ignore", invalid="ignore"):
        slots = c[None, :] + radius * np.column_stack([np.cos(angles), np.sin(angles)])
    if not np.all(np.isfinite(slots)):
        raise FormationInputError("slots of radius %r around %r exceed the float range" % (radius, c.tolist()))
    return slots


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
    With more drones than slots, the drones left over get -1. FormationInputError on non-finite input.
    """
    names = sorted(positions)
    if not names:
        return {}
    pos = np.array([np.asarray(positions[n], dtype=float).reshape(-1)[:2] for n in names])
    slots = np.asarray(slots, dtype=float).reshape(-1, 2)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(slots))):
        raise FormationInputError("positions and slots must be finite")
    rows, cols = linear_sum_assignment(assignment_cost(pos, slots))
    result = {n: -1 for n in names}
    for r, c in zip(rows, cols):
        result[names[int(r)]] = int(c)
    return result


def assignment_cost(positions, slots):
    """(drones x slots) squared distances rounded to 1e-12 m^2, always finite for finite input: when a distance
    exceeds UNSCALED_DISTANCE, all are divided by the largest one first (the same minimiser, no overflow)."""
    with np.errstate(over="ignore", invalid="ignore"):
        diff = positions[:, None, :] - slots[None, :, :]
    if not np.all(np.isfinite(diff)):  # opposite signs near the float limit: halve both before subtracting
        diff = 0.5 * positions[:, None, :] - 0.5 * slots[None, :, :]
    scale = float(np.max(np.abs(diff))) if diff.size else 0.0
    if scale > UNSCALED_DISTANCE:
        diff = diff / scale
    return np.round(np.sum(diff * diff, axis=2), 12)
