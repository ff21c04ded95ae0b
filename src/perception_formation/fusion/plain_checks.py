"""Input checks in plain float math for the usual input, a flat tuple or list of Python floats (what a deserialized
message holds): numpy costs several microseconds per call on a 3-vector, and every detection, odometry and
camera_info is checked (fusion.input_validation). Each function here either decides exactly as the numpy check it
stands for (the same IEEE operations) or declines (None / False) where rounding could make them differ, and then the
caller asks numpy."""

import math

import numpy as np


def plain(values, size):
    """`values` when it is a tuple or list of `size` Python floats, else None (then numpy checks it)."""
    if type(values) not in (tuple, list) or len(values) != size:
        return None
    for v in values:
        if type(v) is not float:
            return None
    return values


def finite(values):
    """np.all(np.isfinite(values)) of plain floats."""
    return all(map(math.isfinite, values))


def max_abs(values):
    """np.max(np.abs(values)) of non-empty plain floats."""
    return max(map(abs, values))


def norm(values, *bounds):
    """np.linalg.norm of plain floats: the plain sum of squares, or numpy's own within 1e-9 relative of one of the
    `bounds` the norm is compared with, so that the decision at a bound is numpy's."""
    result = math.sqrt(sum(v * v for v in values))
    if any(abs(result - b) <= 1e-9 * max(1.0, abs(b)) for b in bounds):
        return float(np.linalg.norm(np.asarray(values, dtype=float)))
    return result


def covariance3_within(m, lo, hi):
    """True when the 3x3 `m` (9 plain floats, row-major) certainly passes what InputBounds.problem_of_covariance
    checks with numpy: finite, no entry above `hi`, np.allclose(m, m.T, rtol=1e-6, atol=1e-12), every eigenvalue of
    0.5 (m + m.T) in [lo, hi]. False when it may not (numpy then decides and names the problem)."""
    if not finite(m) or max_abs(m) > hi:
        return False
    for i, j in ((1, 3), (2, 6), (5, 7)):  # np.isclose's |a - b| <= atol + rtol |b|, both ways
        if abs(m[i] - m[j]) > 1e-12 + 1e-6 * abs(m[j]) or abs(m[j] - m[i]) > 1e-12 + 1e-6 * abs(m[i]):
            return False
    a, b, c = m[0], 0.5 * (m[1] + m[3]), 0.5 * (m[2] + m[6])
    d, e, f = m[4], 0.5 * (m[5] + m[7]), m[8]
    size = max(abs(a), abs(b), abs(c), abs(d), abs(e), abs(f))
    return _definite(a - lo, b, c, d - lo, e, f - lo, size) and _definite(hi - a, -b, -c, hi - d, -e, hi - f, size)


def _definite(a, b, c, d, e, f, size):
    """True when the symmetric [[a, b, c], [b, d, e], [c, e, f]] (a covariance shifted by a bound; `size` the
    covariance's largest entry) is certainly positive definite (Sylvester: every leading minor > 0), each minor
    clearly: beyond 1e-9 of its scale (the largest entry, shifted or not, to that minor's power). Its smallest
    eigenvalue then exceeds 1e-10 of the scale, where numpy's eigenvalues err by about 1e-14 of the covariance and
    the minors here by about 1e-14 of their scale."""
    scale = max(abs(a), abs(b), abs(c), abs(d), abs(e), abs(f), size)
    return (
        a > 1e-9 * scale
        and a * d - b * b > 1e-9 * scale * scale
        and a * (d * f - e * e) - b * (b * f - e * c) + c * (b * e - d * c) > 1e-9 * scale**3
    )
