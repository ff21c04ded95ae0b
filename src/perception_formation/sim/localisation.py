"""A drone's localisation error: where its estimator believes it is, against where it is.

Real drones localise with GPS, whose error between two receivers is a bias of 1-3 m that wanders slowly, and with a
compass that can be off by a few degrees. Per drone this model draws, from its own seeded generator:
- a constant horizontal offset, N(0, offset_sigma^2) per axis (the GPS bias);
- a random walk added to it, whose increment over dt is N(0, drift_sigma^2 dt) per axis (drift_sigma [m/sqrt(s)]:
  the standard deviation of one second's drift);
- optionally a heading offset N(0, heading_sigma^2) [rad].

The flight model runs in the estimated frame, as the MRS controller does: it brings the *estimated* position to
the reference. The true pose is the estimate less the error: true position = estimated - bias (horizontal), true
rotation = Rz(-heading_offset) @ estimated rotation; the velocity is the estimated one (the drift is a slow walk
whose own velocity is not modelled). With every sigma 0 the two are the same.
"""

import math

import numpy as np


def _rz(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class LocalisationError:
    """The localisation error of one drone; `step(dt)` advances its drift."""

    def __init__(self, offset_sigma=0.0, drift_sigma=0.0, heading_sigma=0.0, rng=None):
        for name, value in (
            ("offset_sigma", offset_sigma),
            ("drift_sigma", drift_sigma),
            ("heading_sigma", heading_sigma),
        ):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise ValueError("localisation %s must be a finite number >= 0, got %r" % (name, value))
        if heading_sigma > math.pi / 4:
            raise ValueError("localisation heading_sigma must be <= pi/4 rad, got %r" % (heading_sigma,))
        self.drift_sigma = float(drift_sigma)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        # every draw happens, whatever the sigmas, so one drone's numbers do not depend on another setting
        self.offset = self.rng.normal(0.0, 1.0, 2) * float(offset_sigma)
        self.heading_offset = float(self.rng.normal(0.0, 1.0)) * float(heading_sigma)
        self.drift = np.zeros(2)
        self._heading_rotation = _rz(-self.heading_offset)

    @property
    def bias(self):
        """Horizontal estimate-minus-truth [m] now: offset + drift."""
        return self.offset + self.drift

    def step(self, dt):
        if self.drift_sigma > 0.0 and dt > 0.0:
            self.drift += self.rng.normal(0.0, self.drift_sigma * math.sqrt(dt), 2)

    def estimated_position(self, true_position):
        """Where the estimator puts a body that truly is at `true_position`."""
        p = np.array(true_position, dtype=float)
        p[:2] += self.bias
        return p

    def true_position(self, estimated_position):
        p = np.array(estimated_position, dtype=float)
        p[:2] -= self.bias
        return p

    def observed_position(self, true_point, true_drone_position):
        """Where a drone truly at `true_drone_position` maps a point truly at `true_point` (its camera's relative
        vector, turned by the heading offset, added to its estimated position): the bias plus the heading error
        times the horizontal distance, which changes with the view."""
        point, drone = np.asarray(true_point, dtype=float), np.asarray(true_drone_position, dtype=float)
        return self.estimated_position(drone) + _rz(self.heading_offset) @ (point - drone)

    def true_rotation(self, estimated_rotation):
        return self._heading_rotation @ np.asarray(estimated_rotation, dtype=float)
