"""The thesis' centroid memory: a FIFO of the last filtered centroids, whose mean is the formation goal.

The memory lets a drone lose sight of the objects and still know where they were (thesis §3.6).
"""

import collections

import numpy as np


class CentroidMemory:
    def __init__(self, size=20):
        if int(size) != size or size < 1:
            raise ValueError("size must be an integer >= 1, got %r" % (size,))
        self.size = int(size)
        self._entries = collections.deque(maxlen=self.size)

    def __len__(self):
        return len(self._entries)

    def clear(self):
        self._entries.clear()

    def push(self, position, covariance):
        """Store a filtered centroid (3,) with its 3x3 covariance; the oldest one drops out when full."""
        self._entries.append(
            (np.array(position, dtype=float).reshape(3), np.array(covariance, dtype=float).reshape(3, 3))
        )

    def mean(self):
        """Goal: unweighted mean of the stored centroids (thesis); None when empty."""
        if not self._entries:
            return None
        return np.mean([p for p, _ in self._entries], axis=0)

    def covariance(self):
        """Covariance of the goal: mean stored covariance (successive filter outputs are strongly correlated, so
        averaging does not shrink it) plus the scatter of the stored centroids."""
        if not self._entries:
            return None
        positions = np.array([p for p, _ in self._entries])
        scatter = np.cov(positions.T, bias=True) if len(positions) > 1 else np.zeros((3, 3))
        return np.mean([c for _, c in self._entries], axis=0) + scatter


def frame_centroid(positions, covariances):
    """Centroid of one frame's detections (Nx3) and its covariance sum(R_i) / N^2 (independent detections)."""
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    n = len(positions)
    covariance = np.sum(np.asarray(covariances, dtype=float).reshape(-1, 3, 3), axis=0) / float(n * n)
    return np.mean(positions, axis=0), covariance
