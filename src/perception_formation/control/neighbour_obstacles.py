"""Other drones as obstacles: the region a neighbour may occupy, from its last claim, the claim's age and its intent.

A claim says where the neighbour was (position) and where it was sent (its last reference). Since then it may have
moved at most `max_speed * age`, along its path or off it, so it is protected by a capsule: the disc of radius
safety_distance + margin + max_speed * age swept along the segment from its claimed position to its reference.
A silent neighbour keeps its last capsule, growing with the age, until `lost_timeout`; then it is dropped and
reported as lost, so that the caller can warn (nothing is known about where it is any more).
"""

import math

import numpy as np

from perception_formation.planar_geometry import capsule_step_limit, segment_segment_distance


class NeighbourObstacle:
    """What a neighbour's last claim tells the separation check: (x, y) position, (x, y) reference or None, age [s]."""

    def __init__(self, name, position, reference=None, age=0.0):
        self.name = str(name)
        self.position = np.asarray(position, dtype=float).reshape(-1)[:2]
        self.reference = None if reference is None else np.asarray(reference, dtype=float).reshape(-1)[:2]
        self.age = float(age)

    def __repr__(self):
        ref = None if self.reference is None else tuple(self.reference)
        return "NeighbourObstacle(%r, %r, %r, %r)" % (self.name, tuple(self.position), ref, self.age)


class ProtectedCapsule:
    """The disc of `radius` [m] swept along start -> end, which no reference or path of ours may enter."""

    def __init__(self, name, start, end, radius):
        self.name = name
        self.start = start
        self.end = end
        self.radius = float(radius)

    def distance(self, point):
        """Distance [m] from the (x, y) point to the capsule's core segment."""
        return segment_segment_distance(point, point, self.start, self.end)


class Separation:
    """Turns neighbours' claims into protected capsules and limits a straight step so that it respects them."""

    def __init__(self, safety_distance=1.5, max_speed=2.0, margin=0.0, lost_timeout=5.0):
        for name, value in (("safety_distance", safety_distance), ("max_speed", max_speed), ("margin", margin)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError("%s must be finite and >= 0, got %r" % (name, value))
        if not (math.isfinite(lost_timeout) and lost_timeout > 0):
            raise ValueError("lost_timeout must be finite and > 0, got %r" % (lost_timeout,))
        self.safety_distance = float(safety_distance)
        self.max_speed = float(max_speed)
        self.margin = float(margin)
        self.lost_timeout = float(lost_timeout)

    def radius(self, age):
        """Protected radius [m] around a neighbour whose claim is `age` [s] old."""
        return self.safety_distance + self.margin + self.max_speed * max(0.0, age)

    def capsules(self, neighbours):
        """(capsules, lost, invalid) for NeighbourObstacle items or plain (x, y) positions (age 0, no reference).

        lost: names of neighbours older than lost_timeout (dropped); invalid: names dropped for a non-finite value.
        """
        capsules, lost, invalid = [], [], []
        for k, nb in enumerate(neighbours):
            if not isinstance(nb, NeighbourObstacle):
                nb = NeighbourObstacle("neighbour %d" % k, nb)
            start = nb.position
            end = start if nb.reference is None else nb.reference
            if not (np.all(np.isfinite(start)) and np.all(np.isfinite(end)) and math.isfinite(nb.age)):
                invalid.append(nb.name)
            elif nb.age > self.lost_timeout:
                lost.append(nb.name)
            else:
                capsules.append(ProtectedCapsule(nb.name, start, end, self.radius(nb.age)))
        return capsules, lost, invalid

    @staticmethod
    def step_limit(start, end, capsules):
        """(t, name): the largest fraction of start -> end respecting every capsule, and the one limiting it.

        Outside a capsule the path stops just before it; inside one (it happens: a neighbour came close, or its
        radius grew) the path may only move away from its core, else t = 0 (hold).
        """
        a, b = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        best, name = 1.0, ""
        for cap in capsules:
            # Aim a hair beyond the radius so that rounding cannot put the path on its border's wrong side.
            t = capsule_step_limit(a, b, cap.start, cap.end, cap.radius * (1 + 1e-9) + 1e-7)
            if t < best:
                best, name = t, cap.name
        return best, name

    @staticmethod
    def path_respects(start, end, capsules):
        """'' when the path start -> end enters no capsule it starts outside of and comes no closer (to 1 nm) to
        the core of any capsule it starts inside; else the name of the first capsule it violates."""
        a, b = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        for cap in capsules:
            here = cap.distance(a)
            nearest = segment_segment_distance(a, b, cap.start, cap.end)
            allowed = cap.radius if here > cap.radius else here - 1e-9
            if nearest < allowed:
                return cap.name
        return ""
