"""The last check before a reference leaves the drone: finite, inside the safety area, a bounded step, and not
closer than the safety distance to any fresh neighbour.

A point outside the area is moved to the nearest admissible point on the line to the area's centre; a step
longer than `max_step` is shortened. A point too close to a neighbour is refused, unless it does not come closer to
any neighbour it is too close to (a drone already too close may hold or escape). The caller decides what to
do with a refused point (the MotionOptimizer holds the current position when that is admissible).
"""

import math

import numpy as np


class FilterResult:
    """point: (x, y, z) to send, or None when refused; reason: why it was changed or refused ('' when unchanged)."""

    def __init__(self, point, reason=""):
        self.point = point
        self.reason = reason

    @property
    def accepted(self):
        return self.point is not None


class SafetyFilter:
    """Checks candidate references against a SafetyArea, the neighbours and the maximum step."""

    def __init__(self, area, safety_distance=1.5, max_step=3.0):
        if not (math.isfinite(safety_distance) and safety_distance >= 0):
            raise ValueError("safety_distance must be finite and >= 0, got %r" % (safety_distance,))
        if not (math.isfinite(max_step) and max_step > 0):
            raise ValueError("max_step must be finite and > 0, got %r" % (max_step,))
        self.area = area
        self.safety_distance = float(safety_distance)
        self.max_step = float(max_step)

    def filter(self, candidate, current, neighbours=()):
        """FilterResult for the 3-D `candidate` given the drone's `current` 3-D position and neighbours' (x, y)."""
        cand = np.asarray(candidate, dtype=float).reshape(3)
        cur = np.asarray(current, dtype=float).reshape(3)
        if not np.all(np.isfinite(cand)):
            return FilterResult(None, "candidate %s is not finite" % _fmt(cand))
        if not np.all(np.isfinite(cur)):
            return FilterResult(None, "current position %s is not finite" % _fmt(cur))
        if not (self.area.min_z <= cand[2] <= self.area.max_z):
            return FilterResult(
                None, "height %.2f outside the safety band [%.2f, %.2f]" % (cand[2], self.area.min_z, self.area.max_z)
            )
        reasons = []
        if not self.area.contains_xy(cand[0], cand[1]):
            x, y = self.area.project_xy(cand[0], cand[1])
            cand = np.array([x, y, cand[2]])
            reasons.append("projected into the safety area")
        step = cand[:2] - cur[:2]
        length = float(np.linalg.norm(step))
        if length > self.max_step:
            cand = np.array(
                [cur[0] + step[0] * self.max_step / length, cur[1] + step[1] * self.max_step / length, cand[2]]
            )
            reasons.append("step %.2f m shortened to %.2f m" % (length, self.max_step))
            if not self.area.contains_xy(cand[0], cand[1]):
                return FilterResult(None, "shortened step leaves the safety area")
        for k, nb in enumerate(np.asarray(neighbours, dtype=float).reshape(-1, 2)):
            dist = float(np.linalg.norm(cand[:2] - nb))
            if dist < self.safety_distance and dist < float(np.linalg.norm(cur[:2] - nb)) - 1e-9:
                return FilterResult(
                    None,
                    "candidate %s is %.2f m from neighbour %d at %s (safety distance %.2f m)"
                    % (_fmt(cand), dist, k, _fmt(nb), self.safety_distance),
                )
        return FilterResult(cand, "; ".join(reasons))


def _fmt(v):
    return "(" + ", ".join("%.2f" % c for c in v) + ")"
