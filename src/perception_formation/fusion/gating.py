"""Mahalanobis gate that rejects outliers but lets a real jump through once it is confirmed.

A single false positive (thesis Fig. 5.14: a part of the drone hanging in front of the camera) lies far outside the
predicted distribution and is rejected. If the objects really moved, every following measurement is out of the
gate as well, but they agree with each other: after `confirm_count` consecutive out-of-gate measurements that are
mutually consistent, the gate reports a confirmed jump so the caller can re-initialise at the new place.
"""

import numpy as np

ACCEPT = "accept"
REJECT = "reject"
JUMP = "jump"


def mahalanobis_squared(residual, covariance):
    residual = np.asarray(residual, dtype=float)
    return float(residual.dot(np.linalg.solve(covariance, residual)))


class JumpConfirmingGate:
    """chi2: gate threshold on the squared Mahalanobis distance; confirm_count: out-of-gate streak that is a jump."""

    def __init__(self, chi2, confirm_count):
        if not (np.isfinite(chi2) and chi2 > 0.0):
            raise ValueError("chi2 must be finite and > 0, got %r" % (chi2,))
        if int(confirm_count) != confirm_count or confirm_count < 1:
            raise ValueError("confirm_count must be an integer >= 1, got %r" % (confirm_count,))
        self.chi2 = float(chi2)
        self.confirm_count = int(confirm_count)
        self._streak = []  # out-of-gate measurements (z, R) that agree with each other
        self.last_distance = None  # squared Mahalanobis distance of the last test (NIS: a NEES proxy, diagnostics)

    def reset(self):
        self._streak = []

    @property
    def streak_length(self):
        return len(self._streak)

    def streak_mean(self):
        """Mean of the consistent out-of-gate measurements (where the objects jumped to)."""
        return np.mean([z for z, _ in self._streak], axis=0)

    def test(self, z, predicted, S, R):
        """Decide on measurement z (3,) of covariance R against the prediction (3,) with innovation covariance S."""
        z = np.asarray(z, dtype=float)
        self.last_distance = mahalanobis_squared(z - predicted, S)
        if self.last_distance <= self.chi2:
            self._streak = []
            return ACCEPT
        if self._streak:
            first_z, first_r = self._streak[0]
            if mahalanobis_squared(z - first_z, first_r + R) > self.chi2:
                self._streak = []
        self._streak.append((z, np.asarray(R, dtype=float)))
        if len(self._streak) >= self.confirm_count:
            return JUMP
        return REJECT
