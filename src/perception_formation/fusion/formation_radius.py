"""Formation radius from the objects' horizontal spread, continuous, never below a minimum.

The original jumps: spread < 4 m gives 4 m, spread 4.1 m gives 2.05 m (half the spread). Here
radius = max(min_radius, radius_scale * spread); with min_radius 4 and scale 0.5 it equals the original wherever
the original is at least the minimum, and is continuous everywhere.
"""

import numpy as np


def spread_radius(positions, centre):
    """Largest horizontal distance of the positions (Nx3) from the centre (3,); 0 for no positions."""
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    if len(positions) == 0:
        return 0.0
    return float(np.max(np.hypot(positions[:, 0] - centre[0], positions[:, 1] - centre[1])))


class FormationRadius:
    def __init__(self, min_radius, radius_scale):
        if not (np.isfinite(min_radius) and min_radius > 0.0 and np.isfinite(radius_scale) and radius_scale >= 0.0):
            raise ValueError("min_radius must be > 0 and radius_scale >= 0")
        self.min_radius = float(min_radius)
        self.radius_scale = float(radius_scale)

    def __call__(self, spread):
        return max(self.min_radius, self.radius_scale * float(spread))
