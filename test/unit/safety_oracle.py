"""Independent reference geometry for the property tests: written differently from the code under test (winding
numbers instead of even-odd crossings, clamped closest points instead of intersection tests), so that a shared
mistake is unlikely. Plain Python on tuples."""

import math


def winding_inside(polygon, p, on_border=1e-9):
    """True when p is inside the polygon (non-zero winding number) or within `on_border` of an edge."""
    x, y = p
    n = len(polygon)
    winding = 0
    for i in range(n):
        (x1, y1), (x2, y2) = polygon[i], polygon[(i + 1) % n]
        if point_segment(p, polygon[i], polygon[(i + 1) % n]) <= on_border:
            return True
        side = (x2 - x1) * (y - y1) - (x - x1) * (y2 - y1)
        if y1 <= y < y2 and side > 0:
            winding += 1
        elif y2 <= y < y1 and side < 0:
            winding -= 1
    return winding != 0


def point_segment(p, a, b):
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    denom = dx * dx + dy * dy
    t = 0.0 if denom == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / denom))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def segment_segment(p1, q1, p2, q2):
    """Distance between segments [p1, q1] and [p2, q2] by clamped closest points (Ericson, Real-Time Collision
    Detection, 5.1.9), refined by the four end-point distances (exact when the segments do not cross)."""
    d1 = (q1[0] - p1[0], q1[1] - p1[1])
    d2 = (q2[0] - p2[0], q2[1] - p2[1])
    r = (p1[0] - p2[0], p1[1] - p2[1])
    a = d1[0] ** 2 + d1[1] ** 2
    e = d2[0] ** 2 + d2[1] ** 2
    f = d2[0] * r[0] + d2[1] * r[1]
    if a == 0 and e == 0:
        return math.hypot(*r)
    if a == 0:
        s, t = 0.0, max(0.0, min(1.0, f / e))
    else:
        c = d1[0] * r[0] + d1[1] * r[1]
        if e == 0:
            s, t = max(0.0, min(1.0, -c / a)), 0.0
        else:
            b = d1[0] * d2[0] + d1[1] * d2[1]
            denom = a * e - b * b
            s = max(0.0, min(1.0, (b * f - c * e) / denom)) if denom > 0 else 0.0
            t = (b * s + f) / e
            if t < 0:
                s, t = max(0.0, min(1.0, -c / a)), 0.0
            elif t > 1:
                s, t = max(0.0, min(1.0, (b - c) / a)), 1.0
    c1 = (p1[0] + s * d1[0], p1[1] + s * d1[1])
    c2 = (p2[0] + t * d2[0], p2[1] + t * d2[1])
    return min(
        math.hypot(c1[0] - c2[0], c1[1] - c2[1]),
        point_segment(p1, p2, q2),
        point_segment(q1, p2, q2),
        point_segment(p2, p1, q1),
        point_segment(q2, p1, q1),
    )


def path_clearance(polygon, a, b):
    """Smallest distance from the segment a -> b to the polygon's edges."""
    n = len(polygon)
    return min(segment_segment(a, b, polygon[i], polygon[(i + 1) % n]) for i in range(n))


def crosses(a, b, p, q):
    """True when the segments [a, b] and [p, q] cross at a point interior to both."""

    def orient(u, v, w):
        return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])

    # Rounding-size orientations (an end point on the other segment) are touching, not crossing.
    tol = 1e-9 * max(1.0, math.hypot(b[0] - a[0], b[1] - a[1]), math.hypot(q[0] - p[0], q[1] - p[1]))
    o = [orient(a, b, p), orient(a, b, q), orient(p, q, a), orient(p, q, b)]
    if min(abs(v) for v in o) <= tol:
        return False
    return o[0] * o[1] < 0 and o[2] * o[3] < 0


def path_inside(polygon, a, b, margin, samples=32):
    """The path a -> b is inside the polygon and at least `margin` from its border. With a margin the clearance
    decides exactly; without one, no edge may be crossed and sampled points must be inside."""
    if not (winding_inside(polygon, a) and winding_inside(polygon, b)):
        return False
    if margin > 0:
        return path_clearance(polygon, a, b) >= margin - 1e-9
    n = len(polygon)
    if any(crosses(a, b, polygon[i], polygon[(i + 1) % n]) for i in range(n)):
        return False
    return all(
        winding_inside(polygon, (a[0] + k / samples * (b[0] - a[0]), a[1] + k / samples * (b[1] - a[1])))
        for k in range(1, samples)
    )
