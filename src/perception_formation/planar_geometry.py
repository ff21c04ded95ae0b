"""Exact planar primitives behind the safety checks: distances between points and segments, and how far a straight
path may go before it enters a capsule (a disc swept along a segment).

Shared by the safety area (its edges, inflated by the margin, are capsules) and the separation check (a neighbour's
protected region is the capsule around its claimed position and its reference). Points are numpy arrays of 2.
"""

import math

import numpy as np


def cross(u, v):
    """z of the cross product of two plane vectors."""
    return float(u[0] * v[1] - u[1] * v[0])


def closest_on_segment(p, a, b):
    """The point of segment [a, b] nearest to p."""
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / denom))
    return a + t * ab


def point_segment_distance(p, a, b):
    return float(np.linalg.norm(p - closest_on_segment(p, a, b)))


def segments_intersect(a, b, p, q):
    """True when the closed segments [a, b] and [p, q] share a point (touching and overlapping count)."""
    d1, d2 = cross(q - p, a - p), cross(q - p, b - p)
    d3, d4 = cross(b - a, p - a), cross(b - a, q - a)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return (
        (d1 == 0 and _within_box(a, p, q))
        or (d2 == 0 and _within_box(b, p, q))
        or (d3 == 0 and _within_box(p, a, b))
        or (d4 == 0 and _within_box(q, a, b))
    )


def segment_segment_distance(a, b, p, q):
    """Smallest distance between the closed segments [a, b] and [p, q] (0 when they meet)."""
    if segments_intersect(a, b, p, q):
        return 0.0
    return min(
        point_segment_distance(a, p, q),
        point_segment_distance(b, p, q),
        point_segment_distance(p, a, b),
        point_segment_distance(q, a, b),
    )


def capsule_interval(a, d, p, q, radius):
    """(lo, hi): the parameters t for which a + t d lies in the closed capsule of `radius` around [p, q], or None.

    The capsule is convex, so its intersection with the line is one interval: the union of the intervals of the
    two end discs and of the rectangle between them.
    """
    intervals = [_disc_interval(a, d, p, radius), _disc_interval(a, d, q, radius)]
    length = float(np.linalg.norm(q - p))
    if length > 0.0:
        u = (q - p) / length
        n = np.array([-u[1], u[0]])
        along = _slab_interval(float((a - p) @ u), float(d @ u), 0.0, length)
        across = _slab_interval(float((a - p) @ n), float(d @ n), -radius, radius)
        if along is not None and across is not None:
            lo, hi = max(along[0], across[0]), min(along[1], across[1])
            intervals.append((lo, hi) if lo <= hi else None)
    intervals = [iv for iv in intervals if iv is not None]
    if not intervals:
        return None
    return min(iv[0] for iv in intervals), max(iv[1] for iv in intervals)


def capsule_step_limit(a, b, p, q, radius, backoff=1e-6):
    """The largest fraction t in [0, 1] of the path a -> b that respects the capsule of `radius` around [p, q].

    A path starting outside the closed capsule stops `backoff` [m] before it would enter it. A path starting inside
    (or on its border) may go only where it never comes closer to [p, q]: the distance to a segment is convex along
    a line, so that holds for the whole path when it does not decrease at the start; otherwise t = 0 (hold).
    """
    d = b - a
    length = float(np.linalg.norm(d))
    if length == 0.0:
        return 1.0
    interval = capsule_interval(a, d, p, q, radius)
    if interval is None or interval[1] < 0.0 or interval[0] > 1.0:
        return 1.0
    if interval[0] > 0.0:
        return max(0.0, interval[0] - backoff / length)
    away = _away_from_segment(a, p, q)
    if float(np.linalg.norm(away)) <= 1e-12:
        # On the core itself: any direction keeps the distance >= 0; do not head towards the claimed position p.
        away = a - p
    return 1.0 if float(d @ away) >= 0.0 else 0.0


def _away_from_segment(x, a, b):
    """x minus its nearest point on [a, b]; beside the segment, only the exactly computed normal part (the foot's
    rounding along a long segment would otherwise swamp a tiny distance)."""
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0.0 else float((x - a) @ ab) / denom
    if t <= 0.0:
        return x - a
    if t >= 1.0:
        return x - b
    n = np.array([-ab[1], ab[0]]) / math.sqrt(denom)
    return float((x - a) @ n) * n


def _within_box(x, a, b):
    return min(a[0], b[0]) <= x[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= x[1] <= max(a[1], b[1])


def _disc_interval(a, d, c, radius):
    ac = a - c
    aa = float(d @ d)
    bb = float(d @ ac)
    cc = float(ac @ ac) - radius * radius
    if aa == 0.0:
        return (-math.inf, math.inf) if cc <= 0.0 else None
    disc = bb * bb - aa * cc
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    return (-bb - root) / aa, (-bb + root) / aa


def _slab_interval(x0, v, lo, hi):
    """The t for which lo <= x0 + t v <= hi, or None."""
    if v == 0.0:
        return (-math.inf, math.inf) if lo <= x0 <= hi else None
    t1, t2 = (lo - x0) / v, (hi - x0) / v
    return (t1, t2) if t1 <= t2 else (t2, t1)
