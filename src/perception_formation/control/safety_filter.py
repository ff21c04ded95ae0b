"""The last check before a reference leaves the drone: finite, in the height band, inside the safety area with a
margin, a bounded step, and a straight path from the current position that stays inside the area and out of every
neighbour's protected capsule (see neighbour_obstacles).

What it guarantees, for a finite candidate in the height band and a current position inside the area:
- The reference is finite, its height is the candidate's, and its horizontal step is at most `max_step`.
- Current position at least `area_margin` inside: the reference and the whole straight path to it are at least
  `area_margin` inside the polygon (any simple polygon). Closer to the border than that: both are inside the polygon,
  and a full step ends at least `area_margin` inside.
- The path enters no protected capsule it starts outside of, and comes no closer to the core of one it starts
  inside (move away or hold).
A candidate outside the inset area is first moved to the nearest point of it; a path that would break a rule is
cut just before it does (possibly to zero length: hold at the current position). Every result is re-checked,
shortened or not; a failed re-check holds. A current position outside the area is refused: no straight path from
there is inside, and the tracker keeps the last (inside) reference. What happens between references (tracking
error, the tracker's own path) is left to the MRS trackers.
"""

import math

import numpy as np

from perception_formation.control.neighbour_obstacles import Separation


class FilterResult:
    """point: (x, y, z) to send, or None when refused; reason: why it was changed or refused ('' when unchanged).

    held: the point is the current position (the step was cut to zero); lost / invalid: names of neighbours dropped
    because their claim is older than lost_timeout / has a non-finite value (for the caller to warn about).
    """

    def __init__(self, point, reason="", held=False, lost=(), invalid=()):
        self.point = point
        self.reason = reason
        self.held = held
        self.lost = list(lost)
        self.invalid = list(invalid)

    @property
    def accepted(self):
        return self.point is not None


class SafetyFilter:
    """Checks candidate references against a SafetyArea, the neighbours and the maximum step."""

    def __init__(
        self,
        area,
        safety_distance=1.5,
        max_step=3.0,
        area_margin=0.0,
        neighbour_speed=2.0,
        separation_margin=0.0,
        lost_timeout=5.0,
    ):
        if not (math.isfinite(max_step) and max_step > 0):
            raise ValueError("max_step must be finite and > 0, got %r" % (max_step,))
        if not (math.isfinite(area_margin) and area_margin >= 0):
            raise ValueError("area_margin must be finite and >= 0, got %r" % (area_margin,))
        self.area = area
        self.separation = Separation(safety_distance, neighbour_speed, separation_margin, lost_timeout)
        self.safety_distance = self.separation.safety_distance
        self.max_step = float(max_step)
        self.area_margin = float(area_margin)

    def filter(self, candidate, current, neighbours=()):
        """FilterResult for the 3-D `candidate` given the drone's `current` 3-D position and its neighbours.

        neighbours: NeighbourObstacle items (position, reference, age) or plain (x, y) positions (age 0).
        """
        cand = np.asarray(candidate, dtype=float).reshape(3)
        cur = np.asarray(current, dtype=float).reshape(3)
        if not np.all(np.isfinite(cand)):
            return FilterResult(None, "candidate %s is not finite" % _fmt(cand))
        if not np.all(np.isfinite(cur)):
            return FilterResult(None, "current position %s is not finite" % _fmt(cur))
        area = self.area
        if not (area.min_z <= cand[2] <= area.max_z):
            return FilterResult(
                None, "height %.2f outside the safety band [%.2f, %.2f]" % (cand[2], area.min_z, area.max_z)
            )
        if not area.contains_xy(cur[0], cur[1]):
            return FilterResult(None, "current position %s is outside the safety area" % _fmt(cur))
        capsules, lost, invalid = self.separation.capsules(neighbours)
        margin = self.area_margin
        reasons = []
        target = cand[:2]
        if not area.admissible_xy(target[0], target[1], margin):
            projected = area.project_xy(target[0], target[1], margin)
            if projected is None:
                return FilterResult(
                    None, "no point of the safety area is %.2f m from its border" % margin, lost=lost, invalid=invalid
                )
            target = np.array(projected)
            reasons.append("projected into the safety area (margin %.2f m)" % margin)
        step = target - cur[:2]
        length = float(np.linalg.norm(step))
        if length > self.max_step:
            target = cur[:2] + step * (self.max_step / length)
            reasons.append("step %.2f m shortened to %.2f m" % (length, self.max_step))

        inset_start = area.starts_inside_inset_xy(cur[0], cur[1], margin)
        if not inset_start:
            reasons.append("current position is within %.2f m of the safety area's border" % margin)
        t_area = area.step_limit_xy(cur[:2], target, margin)
        t_sep, blocker = self.separation.step_limit(cur[:2], target, capsules)
        t = min(t_area, t_sep)
        if t < 1.0:
            if t_area <= t_sep:
                reasons.append("path leaves the safety area: cut to %.0f %%" % (100 * t))
            else:
                reasons.append("path enters the protected region of %s: cut to %.0f %%" % (blocker, 100 * t))
            target = cur[:2] + t * (target - cur[:2])
        held = t <= 0.0
        # The re-check of every result, shortened or not.
        path_ok = area.path_inside_xy(cur[:2], target, margin if inset_start else 0.0)
        violated = self.separation.path_respects(cur[:2], target, capsules)
        if not held and not (path_ok and not violated):
            reasons.append("re-check failed (%s): hold" % ("safety area" if not path_ok else violated))
            target, held = cur[:2], True
        elif held:
            reasons.append("hold")
        point = np.array([target[0], target[1], cand[2]])
        return FilterResult(point, "; ".join(reasons), held, lost, invalid)


def _fmt(v):
    return "(" + ", ".join("%.2f" % c for c in v) + ")"
