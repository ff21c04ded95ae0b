"""Constant-velocity Kalman filter of a 3-D point (the thesis' SensFuse filter, eq. 3.7-3.9).

State x = (x, y, z, vx, vy, vz). The process noise is added once per prediction step (Q = q I6, as in the original
code), not scaled by dt: this is what makes the original's logged covariances (thesis Tables 5.1-5.4) reproducible.
The correction uses the Joseph form and symmetrises P, so P stays symmetric positive definite.

`update_intersection` is the correction for a measurement that is not independent of the prior (it already holds
information the prior was built from): covariance intersection, consistent for any correlation between the two.
"""

import numpy as np

H = np.hstack((np.eye(3), np.zeros((3, 3))))
I6 = np.eye(6)


def transition(dt):
    """A(dt) of the constant-velocity model."""
    a = np.eye(6)
    a[0, 3] = a[1, 4] = a[2, 5] = dt
    return a


def symmetrise(p):
    return 0.5 * (p + p.T)


class ConstantVelocityKF:
    """Small filterpy-like filter: `predict(dt)`, `update(z, R=None)`, attributes `x` (6,) and `P` (6x6)."""

    def __init__(self, q, r, p0):
        for name, value in (("q", q), ("r", r), ("p0", p0)):
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError("%s must be finite and > 0, got %r" % (name, value))
        self.q = float(q)
        self.r = float(r)
        self.p0 = float(p0)
        self.Q = self.q * I6
        self.R = self.r * np.eye(3)
        self.x = np.zeros(6)
        self.P = self.p0 * I6

    def reset(self, x=None, P=None):
        """Back to the initial state (or to the given one)."""
        self.x = np.zeros(6) if x is None else np.array(x, dtype=float).reshape(6)
        self.P = self.p0 * I6 if P is None else symmetrise(np.array(P, dtype=float).reshape(6, 6))

    def predict(self, dt):
        """x <- A x, P <- A P A^T + Q."""
        if not (np.isfinite(dt) and dt >= 0.0):
            raise ValueError("dt must be finite and >= 0, got %r" % (dt,))
        a = transition(dt)
        self.x = a.dot(self.x)
        self.P = symmetrise(a.dot(self.P).dot(a.T) + self.Q)
        return self.x, self.P

    def innovation(self, z, R=None):
        """Innovation y = z - H x and its covariance S = H P H^T + R."""
        z = np.asarray(z, dtype=float).reshape(3)
        r = self.R if R is None else np.asarray(R, dtype=float).reshape(3, 3)
        return z - H.dot(self.x), H.dot(self.P).dot(H.T) + r

    def update(self, z, R=None):
        """Correction with a position measurement z (3,) of covariance R (default r I3), Joseph form."""
        z = np.asarray(z, dtype=float).reshape(3)
        r = self.R if R is None else symmetrise(np.asarray(R, dtype=float).reshape(3, 3))
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(r))):
            raise ValueError("measurement and its covariance must be finite")
        y = z - H.dot(self.x)
        s = H.dot(self.P).dot(H.T) + r
        k = np.linalg.solve(s, H.dot(self.P)).T  # P H^T S^-1 (S and P symmetric)
        self.x = self.x + k.dot(y)
        ikh = I6 - k.dot(H)
        self.P = symmetrise(ikh.dot(self.P).dot(ikh.T) + k.dot(r).dot(k.T))
        return self.x, self.P

    def update_intersection(self, z, R, iterations=40):
        """Covariance-intersection correction with z (3,) of covariance R (3x3): the Kalman update with R / (1 - w)
        and the prior's position rows and columns scaled by 1 / sqrt(w) (position block Pp / w, velocity block kept),
        which gives the position covariance (w Pp^-1 + (1 - w) R^-1)^-1. Scaling the whole prior by 1 / w instead
        would inflate the velocity variance on every update without bound. w in [0.001, 0.999] minimises the trace
        of the position covariance (convex in w; golden-section search). Returns w."""
        z = np.asarray(z, dtype=float).reshape(3)
        r = symmetrise(np.asarray(R, dtype=float).reshape(3, 3))
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(r))):
            raise ValueError("measurement and its covariance must be finite")
        trace = intersection_trace(np.linalg.inv(self.P[:3, :3]), np.linalg.inv(r))
        w = golden_section_minimum(trace, 1e-3, 1.0 - 1e-3, iterations)
        self.apply_intersection(z, r, w)
        return w

    def apply_intersection(self, z, r, w):
        """The covariance-intersection correction with the weight w in (0, 1) already chosen."""
        scale = np.concatenate((np.full(3, 1.0 / np.sqrt(w)), np.ones(3)))
        self.P = symmetrise(self.P * np.outer(scale, scale))
        self.update(z, r / (1.0 - w))


def golden_section_minimum(f, lo, hi, iterations):
    """The minimum of f, unimodal on [lo, hi], to within (hi - lo) * 0.618**iterations; one evaluation a step."""
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = f(a), f(b)
    for _ in range(iterations):
        if fa <= fb:
            hi, b, fb = b, a, fa
            a = hi - ratio * (hi - lo)
            fa = f(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + ratio * (hi - lo)
            fb = f(b)
    return 0.5 * (lo + hi)


def intersection_trace(prior_info, measurement_info):
    """w -> trace((w A + (1 - w) B)^-1) for A = prior_info, B = measurement_info (both SPD 3x3), in plain floats.

    With B = L L^T and L^-1 A L^-T = V diag(lam) V^T, w A + (1 - w) B = L V diag(w lam + 1 - w) V^T L^T, so the
    trace is sum_i c_i / (1 + w (lam_i - 1)) with c_i the squared norm of column i of L^-T V: one Cholesky and one
    3x3 eigendecomposition instead of a matrix inverse per golden-section step (SensFuse corrects on every frame).
    Raises LinAlgError when B is not positive definite."""
    l_inv = np.linalg.inv(np.linalg.cholesky(measurement_info))
    lam, v = np.linalg.eigh(symmetrise(l_inv.dot(prior_info).dot(l_inv.T)))
    c = np.sum(l_inv.T.dot(v) ** 2, axis=0)
    terms = [(float(ci), float(li) - 1.0) for ci, li in zip(c, lam)]

    def trace(w):
        return sum(ci / (1.0 + w * di) for ci, di in terms)

    return trace
