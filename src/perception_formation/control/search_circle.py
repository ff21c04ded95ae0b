"""The searching circle: a virtual point moving on a circle, the centre of the searching formation.

The drones agree on the phase of the virtual point by a circular mean of their own and their neighbours' phases
(each neighbour's phase predicted to now from its claim time), which has no wrap-around jump at 2 pi, unlike the
original's arithmetic mean with a 4 rad exclusion threshold. In automatic mode the point advances at a constant
linear speed (the phase rate is speed / radius), and only in automatic mode (the original advanced a lone drone's
phase also in manual mode).
"""

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_phase(phase):
    """phase in [0, 2 pi)."""
    wrapped = math.fmod(phase, TWO_PI)
    if wrapped < 0:
        wrapped += TWO_PI
    return 0.0 if wrapped >= TWO_PI else wrapped


def circular_mean(phases):
    """Mean direction of the angles in [0, 2 pi); the first angle when they cancel out exactly."""
    phases = [float(p) for p in phases]
    if not phases:
        raise ValueError("circular mean of no angles")
    s = sum(math.sin(p) for p in phases)
    c = sum(math.cos(p) for p in phases)
    if math.hypot(s, c) < 1e-12:
        return wrap_phase(phases[0])
    return wrap_phase(math.atan2(s, c))


class SearchCircle:
    """Phase agreement and constant-speed advance of the virtual point."""

    def __init__(self, linear_speed=0.222):
        if not (math.isfinite(linear_speed) and linear_speed >= 0):
            raise ValueError("linear_speed must be finite and >= 0, got %r" % (linear_speed,))
        self.linear_speed = float(linear_speed)

    def advance(self, phase, radius, dt):
        """The phase after moving for dt seconds at the linear speed on a circle of `radius`."""
        if radius <= 0 or dt <= 0:
            return wrap_phase(phase)
        return wrap_phase(phase + self.linear_speed * dt / radius)

    def agree(self, own_phase, neighbour_phases, radius, dt, automatic):
        """New own phase: circular mean of own and neighbours' phases, advanced by dt when automatic.

        `neighbour_phases` are (phase, age [s]) pairs; in automatic mode each is first predicted forward by its age.
        """
        predicted = [self.advance(p, radius, age) if automatic else p for p, age in neighbour_phases]
        mean = circular_mean([own_phase] + predicted)
        return self.advance(mean, radius, dt) if automatic else mean

    @staticmethod
    def virtual_point(center, radius, phase):
        """Position of the virtual point: centre + radius (cos phase, sin phase)."""
        c = np.asarray(center, dtype=float).reshape(-1)[:2]
        return c + radius * np.array([math.cos(phase), math.sin(phase)])
