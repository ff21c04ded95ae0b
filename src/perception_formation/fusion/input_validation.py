"""Checks on what arrives from the network and the camera: finite numbers, plausible stamps, clock jumps."""

import numpy as np


def all_finite(*values):
    return all(np.all(np.isfinite(np.asarray(v, dtype=float))) for v in values)


def is_covariance(matrix):
    """Finite, symmetric and positive definite."""
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or not np.all(np.isfinite(m)):
        return False
    if not np.allclose(m, m.T, rtol=1e-6, atol=1e-12):
        return False
    try:
        np.linalg.cholesky(m)
    except np.linalg.LinAlgError:
        return False
    return True


class StampPolicy:
    """A stamp is usable when it is neither more than max_future ahead of now nor more than max_age behind it."""

    def __init__(self, max_future, max_age):
        if not (max_future >= 0.0 and max_age > 0.0):
            raise ValueError("max_future must be >= 0 and max_age > 0")
        self.max_future = float(max_future)
        self.max_age = float(max_age)

    def problem(self, stamp, now):
        """None if usable, else why not."""
        if not np.isfinite(stamp):
            return "non-finite stamp"
        if stamp > now + self.max_future:
            return "stamp %.3f s in the future" % (stamp - now)
        if stamp < now - self.max_age:
            return "stamp %.3f s old" % (now - stamp)
        return None


class ClockWatch:
    """Detects the clock jumping backwards (simulation restart, bag loop), after which all state must be reset."""

    def __init__(self, tolerance):
        if not tolerance >= 0.0:
            raise ValueError("tolerance must be >= 0")
        self.tolerance = float(tolerance)
        self.last = None

    def jumped_back(self, now):
        jumped = self.last is not None and now < self.last - self.tolerance
        self.last = now if self.last is None or jumped else max(self.last, now)
        return jumped
