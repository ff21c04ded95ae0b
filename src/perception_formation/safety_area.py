"""The safety area: a horizontal polygon with a height band, as in the MRS world config.

Shared by the stub simulator (which refuses references outside it, as the MRS control manager does) and by the
MotionOptimizer's safety filter (which never sends such a reference).
"""

import math

import numpy as np


class SafetyArea:
    """A simple polygon (counter-clockwise or clockwise) in the world frame with min and max height [m]."""

    def __init__(self, polygon, min_z, max_z):
        pts = np.asarray(polygon, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 3 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
            raise ValueError("safety area polygon must be >= 3 finite [x, y] points, got %r" % (polygon,))
        if not (math.isfinite(min_z) and math.isfinite(max_z) and min_z < max_z):
            raise ValueError("safety area needs finite min_z < max_z, got %r, %r" % (min_z, max_z))
        self.polygon = pts
        self.min_z, self.max_z = float(min_z), float(max_z)

    def contains_xy(self, x, y):
        """True when (x, y) is inside the polygon or on its border (even-odd rule)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        inside = False
        pts = self.polygon
        n = len(pts)
        for i in range(n):
            x1, y1 = pts[i]
            x2, y2 = pts[(i + 1) % n]
            if _on_segment(x, y, x1, y1, x2, y2):
                return True
            if (y1 > y) != (y2 > y):
                x_cross = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
                if x < x_cross:
                    inside = not inside
        return inside

    def contains(self, point):
        """True when the 3D point is inside the polygon and the height band."""
        x, y, z = (float(c) for c in point)
        return math.isfinite(z) and self.min_z <= z <= self.max_z and self.contains_xy(x, y)

    def distance_to_border_xy(self, x, y):
        """Horizontal distance [m] from (x, y) to the nearest polygon edge."""
        best = float("inf")
        n = len(self.polygon)
        for i in range(n):
            a = self.polygon[i]
            b = self.polygon[(i + 1) % n]
            best = min(best, _segment_distance(np.array([x, y]), a, b))
        return best

    def project_xy(self, x, y, margin=0.0):
        """The nearest point to (x, y) that is inside the polygon and at least `margin` from its border."""
        if self.contains_xy(x, y) and self.distance_to_border_xy(x, y) >= margin:
            return float(x), float(y)
        centroid = self.polygon.mean(axis=0)
        # Walk from the polygon's centroid towards the point: the last admissible point on that line.
        lo, hi = 0.0, 1.0
        target = np.array([x, y], dtype=float)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            p = centroid + mid * (target - centroid)
            if self.contains_xy(p[0], p[1]) and self.distance_to_border_xy(p[0], p[1]) >= margin:
                lo = mid
            else:
                hi = mid
        p = centroid + lo * (target - centroid)
        return float(p[0]), float(p[1])


def _segment_distance(p, a, b):
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0 else min(1.0, max(0.0, float((p - a) @ ab) / denom))
    return float(np.linalg.norm(p - (a + t * ab)))


def _on_segment(x, y, x1, y1, x2, y2, eps=1e-9):
    cross = (x - x1) * (y2 - y1) - (y - y1) * (x2 - x1)
    if abs(cross) > eps * max(1.0, abs(x2 - x1) + abs(y2 - y1)):
        return False
    return min(x1, x2) - eps <= x <= max(x1, x2) + eps and min(y1, y2) - eps <= y <= max(y1, y2) + eps
