"""The safety area: a horizontal simple polygon with a height band, as in the MRS world config.

Shared by the stub simulator (which refuses references outside it, as the MRS control manager does) and by the
MotionOptimizer's safety filter (which never sends such a reference, nor one whose straight path leaves it).

Everything here is exact for any simple polygon, convex or not. The region "inside with a margin m" is the polygon
inset by m: the points inside at distance >= m from every edge. Its border is made of the edges shifted inwards by m
and of circles of radius m around the vertices, so the nearest admissible point of a query is found among the
projections onto those pieces and their mutual intersections (see `project_xy`).
"""

import math

import numpy as np

from perception_formation.planar_geometry import (
    capsule_step_limit,
    cross,
    segment_segment_distance,
    segments_intersect,
)

#: [m] the projection and the step limit aim this much beyond the requested margin, so that rounding never puts
#: their results on the wrong side of it.
SLACK = 1e-7
#: A start at least margin + INSET_START * SLACK from the border counts as inside the inset (see step_limit_xy).
INSET_START = 0.125


class SafetyArea:
    """A simple polygon (counter-clockwise or clockwise) in the world frame with min and max height [m]."""

    def __init__(self, polygon, min_z, max_z):
        pts = np.asarray(polygon, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 3 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
            raise ValueError("safety area polygon must be >= 3 finite [x, y] points, got %r" % (polygon,))
        if not (math.isfinite(min_z) and math.isfinite(max_z) and min_z < max_z):
            raise ValueError("safety area needs finite min_z < max_z, got %r, %r" % (min_z, max_z))
        # A repeated closing point or a repeated vertex is harmless in a config; drop it.
        keep = [i for i in range(len(pts)) if not np.array_equal(pts[i], pts[(i + 1) % len(pts)])]
        pts = pts[keep]
        if len(pts) < 3:
            raise ValueError("safety area polygon needs >= 3 distinct vertices, got %r" % (polygon,))
        problem = _simplicity_problem(pts)
        if problem:
            raise ValueError("safety area polygon %r is not a simple polygon: %s" % (polygon, problem))
        self.polygon = pts
        self.min_z, self.max_z = float(min_z), float(max_z)
        self._a = pts
        self._b = np.roll(pts, -1, axis=0)
        self._edges = [(float(x1), float(y1), float(x2), float(y2)) for (x1, y1), (x2, y2) in zip(self._a, self._b)]
        edges = self._b - self._a
        unit = edges / np.linalg.norm(edges, axis=1)[:, None]
        signed_area = 0.5 * float(np.sum(self._a[:, 0] * self._b[:, 1] - self._b[:, 0] * self._a[:, 1]))
        side = 1.0 if signed_area > 0 else -1.0
        self._inward = side * np.stack([-unit[:, 1], unit[:, 0]], axis=1)

    # -- points ----------------------------------------------------------------------------------------------
    def contains_xy(self, x, y, on_border=1e-9):
        """True when (x, y) is inside the polygon (even-odd rule) or within `on_border` [m] of its border."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        if _even_odd_point(float(x), float(y), self._edges):
            return True
        return self.distance_to_border_xy(x, y) <= on_border

    def contains(self, point):
        """True when the 3D point is inside the polygon and the height band."""
        x, y, z = (float(c) for c in point)
        return math.isfinite(z) and self.min_z <= z <= self.max_z and self.contains_xy(x, y)

    def near_xy(self, points, margin):
        """(K,) True where the finite (x, y) rows of `points` lie inside the polygon or within `margin` [m] of its
        border: contains_xy or distance_to_border_xy <= margin, for many points at once."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        near = _even_odd(pts, self._a, self._b)
        if not np.all(near):  # the distances only for the points outside: most lie inside
            outside = ~near
            near[outside] = _distances(pts[outside], self._a, self._b).min(axis=1) <= max(float(margin), 1e-9)
        return near

    def distance_to_border_xy(self, x, y):
        """Horizontal distance [m] from (x, y) to the nearest polygon edge."""
        return float(_distances(np.array([[x, y]], dtype=float), self._a, self._b)[0].min())

    def admissible_xy(self, x, y, margin=0.0):
        """True when (x, y) is inside the polygon and at least `margin` [m] from its border."""
        return self.contains_xy(x, y) and self.distance_to_border_xy(x, y) >= margin

    def starts_inside_inset_xy(self, x, y, margin=0.0):
        """True when a path from (x, y) is held to the margin by step_limit_xy (it is inside the inset, with the
        rounding slack); False when it is only held inside the polygon."""
        return self.admissible_xy(x, y, max(0.0, float(margin)) + INSET_START * SLACK)

    def project_xy(self, x, y, margin=0.0):
        """The nearest point to (x, y) inside the polygon and at least `margin` from its border; None if none is.

        An admissible point is returned unchanged. Otherwise the answer lies on the border of the inset polygon:
        either the foot of (x, y) on one of its pieces (an inward-shifted edge or a vertex circle) or a corner where
        two pieces meet. All such candidates are computed, the admissible ones kept, and the nearest returned.
        """
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        if self.admissible_xy(x, y, margin):
            return float(x), float(y)
        radius = max(0.0, float(margin)) + SLACK
        q = np.array([x, y], dtype=float)
        cand = self._inset_candidates(q, radius)
        dist = _distances(cand, self._a, self._b).min(axis=1)
        ok = (dist >= radius - 0.5 * SLACK) & _even_odd(cand, self._a, self._b)
        if not np.any(ok):
            return None
        cand = cand[ok]
        best = cand[int(np.argmin(np.sum((cand - q) ** 2, axis=1)))]
        return float(best[0]), float(best[1])

    # -- straight paths --------------------------------------------------------------------------------------
    def path_clearance_xy(self, start, end):
        """Smallest distance [m] from the segment start -> end to the polygon's border (0 when it touches it)."""
        a, b = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        return min(segment_segment_distance(a, b, p, q) for p, q in zip(self._a, self._b))

    def path_inside_xy(self, start, end, margin=0.0):
        """True when the whole segment start -> end is inside the polygon and at least `margin` from its border."""
        a, b = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and self.contains_xy(a[0], a[1])):
            return False
        if margin > 0.0:
            return self.path_clearance_xy(a, b) >= margin
        return self._exit_fraction(a, b) is None

    def step_limit_xy(self, start, end, margin=0.0, backoff=1e-6):
        """The largest fraction t in [0, 1] of start -> end whose path stays admissible; None if start is outside.

        From a start at least `margin` inside, the path stays at least `margin` inside (each edge, inflated by the
        margin, is a capsule the path may not enter, or, if it starts within its slack, may not approach). From a
        start inside but closer than `margin` to the border, the path only has to stay inside the polygon.
        """
        a, b = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        if not self.contains_xy(a[0], a[1]):
            return None
        margin = max(0.0, float(margin))
        if self.starts_inside_inset_xy(a[0], a[1], margin):
            radius = margin + 0.25 * SLACK  # below the projection's 0.5 SLACK: a projected end is never cut
            return min(capsule_step_limit(a, b, p, q, radius, backoff) for p, q in zip(self._a, self._b))
        exit_t = self._exit_fraction(a, b)
        if exit_t is None:
            return 1.0
        length = float(np.linalg.norm(b - a))
        return max(0.0, exit_t - backoff / length)

    def _exit_fraction(self, a, b):
        """The first t where a + t (b - a) leaves the polygon, None if it never does (a is inside).

        The segment is cut where it meets an edge; between two cuts it is wholly inside or wholly outside, so the
        midpoint of each piece decides.
        """
        d = b - a
        dd = float(d @ d)
        if dd == 0.0:
            return None
        cuts = {0.0, 1.0}
        for p, q in zip(self._a, self._b):
            e = q - p
            denom = cross(d, e)
            if abs(denom) > 1e-12 * math.sqrt(dd * float(e @ e)):
                t, s = cross(p - a, e) / denom, cross(p - a, d) / denom
                if -1e-12 <= s <= 1.0 + 1e-12 and 0.0 <= t <= 1.0:
                    cuts.add(t)
            elif abs(cross(p - a, d)) <= 1e-12 * dd:
                for v in (p, q):
                    cuts.add(min(1.0, max(0.0, float((v - a) @ d) / dd)))
        cuts = sorted(cuts)
        for t0, t1 in zip(cuts[:-1], cuts[1:]):
            mid = a + 0.5 * (t0 + t1) * d
            # Nearly on the border means rounding, not a touch: judge it strictly, so that a path cannot leave
            # through a corner by a nanometre.
            if not self.contains_xy(mid[0], mid[1], on_border=1e-11):
                return t0
        end_ok = self.contains_xy(b[0], b[1])
        return None if end_ok else 1.0

    def _inset_candidates(self, q, r):
        """Feet of q on the inset's pieces, the pieces' end points and their pairwise intersections."""
        a0, b0 = self._a + r * self._inward, self._b + r * self._inward  # the edges shifted inwards by r
        verts = self._a
        out = [a0, b0, _feet_on_segments(q, a0, b0)]
        away = q - verts
        norm = np.linalg.norm(away, axis=1)
        nz = norm > 0
        out.append(verts[nz] + r * away[nz] / norm[nz, None])
        out.append(_segment_segment_points(a0, b0))
        out.append(_segment_circle_points(a0, b0, verts, r))
        out.append(_circle_circle_points(verts, r))
        return np.concatenate([c.reshape(-1, 2) for c in out], axis=0)


def _simplicity_problem(pts):
    """'' for a simple polygon, else what is wrong (zero area, crossing or touching edges)."""
    n = len(pts)
    area2 = sum(cross(pts[i], pts[(i + 1) % n]) for i in range(n))
    if abs(area2) <= 1e-12:
        return "zero area"
    for i in range(n):
        a, b = pts[i], pts[(i + 1) % n]
        for j in range(i + 1, n):
            p, q = pts[j], pts[(j + 1) % n]
            if j == i + 1 or (i == 0 and j == n - 1):
                shared, other = (b, q) if j == i + 1 else (a, p)
                far = a if j == i + 1 else b
                # Neighbouring edges meet at their shared vertex only; they must not fold back onto each other.
                if abs(cross(far - shared, other - shared)) <= 1e-12 and float((far - shared) @ (other - shared)) > 0:
                    return "edges %d and %d overlap" % (i, j)
            elif segments_intersect(a, b, p, q):
                return "edges %d and %d meet" % (i, j)
    return ""


def _even_odd(points, a, b):
    """Even-odd inside test of many points (K, 2) against the edges a -> b."""
    px, py = points[:, 0:1], points[:, 1:2]
    x1, y1, x2, y2 = a[None, :, 0], a[None, :, 1], b[None, :, 0], b[None, :, 1]
    straddle = (y1 > py) != (y2 > py)
    # Only straddling edges count, and they are not horizontal: divide by 1 elsewhere.
    x_cross = x1 + (py - y1) * (x2 - x1) / np.where(straddle, y2 - y1, 1.0)
    return (np.sum(straddle & (px < x_cross), axis=1) % 2) == 1


def _even_odd_point(px, py, edges):
    """_even_odd of one point in plain float math (the same operations; numpy costs more on one point): the
    safety filter and every input check ask it of single points."""
    inside = False
    for x1, y1, x2, y2 in edges:
        if (y1 > py) != (y2 > py) and px < x1 + (py - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def _distances(points, a, b):
    """(K, n) distances of points (K, 2) to the segments a -> b."""
    e = b - a
    ee = np.sum(e * e, axis=1)
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * e[None, :, :], axis=2) / ee[None, :], 0.0, 1.0)
    return np.linalg.norm(rel - t[:, :, None] * e[None, :, :], axis=2)


def _feet_on_segments(q, a, b):
    e = b - a
    t = np.clip(np.sum((q - a) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
    return a + t[:, None] * e


def _segment_segment_points(a, b):
    """Intersection points of every pair of the segments a -> b (parallel pairs skipped)."""
    e = b - a
    d = a[None, :, :] - a[:, None, :]  # [i, j] = a_j - a_i
    denom = e[:, None, 0] * e[None, :, 1] - e[:, None, 1] * e[None, :, 0]
    crossing = np.abs(denom) > 1e-12
    denom = np.where(crossing, denom, 1.0)
    s = (d[:, :, 0] * e[None, :, 1] - d[:, :, 1] * e[None, :, 0]) / denom
    t = (d[:, :, 0] * e[:, None, 1] - d[:, :, 1] * e[:, None, 0]) / denom
    tol = 1e-9
    ok = crossing & (s >= -tol) & (s <= 1 + tol) & (t >= -tol) & (t <= 1 + tol)
    i, _ = np.nonzero(ok)
    return a[i] + s[ok][:, None] * e[i]


def _segment_circle_points(a, b, centres, r):
    """Intersection points of every segment a -> b with every circle of radius r around `centres`."""
    e = b - a  # (n, 2)
    f = a[:, None, :] - centres[None, :, :]  # (n, m, 2)
    aa = np.sum(e * e, axis=1)[:, None]
    bb = np.sum(f * e[:, None, :], axis=2)
    cc = np.sum(f * f, axis=2) - r * r
    disc = bb * bb - aa * cc
    out = []
    for sign in (-1.0, 1.0):
        with np.errstate(invalid="ignore"):
            s = (-bb + sign * np.sqrt(np.maximum(disc, 0.0))) / aa
        ok = (disc >= -1e-12 * aa * r * r) & (s >= 0.0) & (s <= 1.0)
        i, _ = np.nonzero(ok)
        out.append(a[i] + s[ok][:, None] * e[i])
    return np.concatenate(out, axis=0)


def _circle_circle_points(centres, r):
    """Intersection points of every pair of circles of radius r around `centres`."""
    i, j = np.triu_indices(len(centres), k=1)
    c1, c2 = centres[i], centres[j]
    delta = c2 - c1
    dist = np.linalg.norm(delta, axis=1)
    ok = (dist > 0) & (dist <= 2 * r)
    c1, delta, dist = c1[ok], delta[ok], dist[ok]
    mid = c1 + 0.5 * delta
    h = np.sqrt(np.maximum(r * r - 0.25 * dist * dist, 0.0))
    perp = np.stack([-delta[:, 1], delta[:, 0]], axis=1) / dist[:, None]
    return np.concatenate([mid + h[:, None] * perp, mid - h[:, None] * perp], axis=0)
