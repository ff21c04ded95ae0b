"""The formation cost of one drone over its horizontal position w = (x, y), as separate terms with gradients.

Defaults are the original controller's constants (Optimiser.cpp, see docs/control.md):
    J = 8 |w - w_prev|^2 + |w - g|^2 + 5 (1 - exp(-|w - g|^2 / 25)) + sum_k 25 exp(-|w - o_k|^2 / 4) [+ observation]
The goal dip is written as depth * (1 - exp(...)) instead of the original's "+5 ... -5 exp(...)": same value
and gradient, and it makes every term non-negative and zero at its optimum. Unlike the original, every neighbour
gets the same bump in the cost and in the gradient.
"""

import math

import numpy as np

TERM_NAMES = ("smoothness", "attraction", "goal_dip", "neighbours", "observation")


def smoothness(w, anchor, weight=8.0):
    """weight * |w - anchor|^2: damps the step away from the previous point."""
    d = np.asarray(w, dtype=float) - np.asarray(anchor, dtype=float)
    return weight * float(d @ d), 2.0 * weight * d


def attraction(w, goal, weight=1.0):
    """weight * |w - goal|^2: the wide parabola that brings the drone to its goal from anywhere."""
    d = np.asarray(w, dtype=float) - np.asarray(goal, dtype=float)
    return weight * float(d @ d), 2.0 * weight * d


def goal_dip(w, goal, depth=5.0, width=25.0):
    """depth * (1 - exp(-|w - goal|^2 / width)): a Gaussian dip that sharpens the minimum at the goal."""
    d = np.asarray(w, dtype=float) - np.asarray(goal, dtype=float)
    e = math.exp(-float(d @ d) / width)
    return depth * (1.0 - e), depth * e * 2.0 * d / width


def neighbour_bumps(w, neighbours, weight=25.0, width=4.0):
    """sum_k weight * exp(-|w - o_k|^2 / width): a Gaussian bump at every neighbour (repulsion)."""
    obs = np.asarray(neighbours, dtype=float).reshape(-1, 2)
    if obs.shape[0] == 0:
        return 0.0, np.zeros(2)
    d = np.asarray(w, dtype=float)[None, :] - obs
    e = weight * np.exp(-np.sum(d * d, axis=1) / width)
    return float(np.sum(e)), -2.0 / width * (e @ d)


#: the original's weights and widths (goal_width, obstacle_width [m^2]); the observation term is off by default
DEFAULT_WEIGHTS = {
    "smoothness": 8.0,
    "attraction": 1.0,
    "goal_depth": 5.0,
    "goal_width": 25.0,
    "obstacle_weight": 25.0,
    "obstacle_width": 4.0,
    "observation": 0.0,
}


class CostWeights:
    """Weights and widths of the terms (DEFAULT_WEIGHTS unless given)."""

    def __init__(
        self,
        smoothness=DEFAULT_WEIGHTS["smoothness"],
        attraction=DEFAULT_WEIGHTS["attraction"],
        goal_depth=DEFAULT_WEIGHTS["goal_depth"],
        goal_width=DEFAULT_WEIGHTS["goal_width"],
        obstacle_weight=DEFAULT_WEIGHTS["obstacle_weight"],
        obstacle_width=DEFAULT_WEIGHTS["obstacle_width"],
        observation=DEFAULT_WEIGHTS["observation"],
    ):
        values = dict(
            smoothness=smoothness,
            attraction=attraction,
            goal_depth=goal_depth,
            goal_width=goal_width,
            obstacle_weight=obstacle_weight,
            obstacle_width=obstacle_width,
            observation=observation,
        )
        for name, value in values.items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError("cost weight %s must be finite and >= 0, got %r" % (name, value))
        for name in ("goal_width", "obstacle_width"):
            if values[name] <= 0:
                raise ValueError("cost width %s must be > 0, got %r" % (name, values[name]))
        self.smoothness, self.attraction = float(smoothness), float(attraction)
        self.goal_depth, self.goal_width = float(goal_depth), float(goal_width)
        self.obstacle_weight, self.obstacle_width = float(obstacle_weight), float(obstacle_width)
        self.observation = float(observation)


class FormationCost:
    """The cost of one tick: anchor (previous point), goal, neighbours and an optional observation term fixed."""

    def __init__(self, weights, anchor, goal, neighbours, observation=None):
        self.weights = weights
        self.anchor = np.asarray(anchor, dtype=float).reshape(2)
        self.goal = np.asarray(goal, dtype=float).reshape(2)
        self.neighbours = np.asarray(neighbours, dtype=float).reshape(-1, 2)
        self.observation = observation if (observation is not None and weights.observation > 0) else None
        # plain floats for __call__, which the optimiser evaluates 25 times per tick: on a 2-vector numpy's
        # per-call overhead is most of the cost
        self._anchor = (float(self.anchor[0]), float(self.anchor[1]))
        self._goal = (float(self.goal[0]), float(self.goal[1]))
        self._neighbours = [(float(x), float(y)) for x, y in self.neighbours]

    def terms(self, w):
        """{term name: (value, gradient)} at w; the observation term only when one is bound."""
        c = self.weights
        out = {
            "smoothness": smoothness(w, self.anchor, c.smoothness),
            "attraction": attraction(w, self.goal, c.attraction),
            "goal_dip": goal_dip(w, self.goal, c.goal_depth, c.goal_width),
            "neighbours": neighbour_bumps(w, self.neighbours, c.obstacle_weight, c.obstacle_width),
        }
        if self.observation is not None:
            value, grad = self.observation.value_and_gradient(w)
            out["observation"] = (c.observation * value, c.observation * grad)
        return out

    def __call__(self, w):
        """(total cost, gradient) at w: the function the optimiser minimises (the sum of `terms`)."""
        total, gx, gy = self.value_and_gradient(float(w[0]), float(w[1]))
        grad = np.array([gx, gy])
        if self.observation is not None:
            value, g = self.observation.value_and_gradient(np.array([w[0], w[1]], dtype=float))
            total += self.weights.observation * value
            grad = grad + self.weights.observation * g
        return total, grad

    def value_and_gradient(self, x, y):
        """(cost, d/dx, d/dy) of the smoothness, attraction, goal-dip and neighbour terms at (x, y), in floats."""
        c = self.weights
        ax, ay = x - self._anchor[0], y - self._anchor[1]
        dx, dy = x - self._goal[0], y - self._goal[1]
        goal_sq = dx * dx + dy * dy
        e = math.exp(-goal_sq / c.goal_width)
        total = c.smoothness * (ax * ax + ay * ay) + c.attraction * goal_sq + c.goal_depth * (1.0 - e)
        dip = c.goal_depth * e * 2.0 / c.goal_width
        gx = 2.0 * c.smoothness * ax + 2.0 * c.attraction * dx + dip * dx
        gy = 2.0 * c.smoothness * ay + 2.0 * c.attraction * dy + dip * dy
        bump_sum, bx, by = 0.0, 0.0, 0.0
        for ox, oy in self._neighbours:
            nx, ny = x - ox, y - oy
            b = c.obstacle_weight * math.exp(-(nx * nx + ny * ny) / c.obstacle_width)
            bump_sum += b
            bx += b * nx
            by += b * ny
        k = -2.0 / c.obstacle_width
        return total + bump_sum, gx + k * bx, gy + k * by

    def term_values(self, w):
        """(names, values) of every term in TERM_NAMES order (observation 0 when not bound), for publishing."""
        terms = self.terms(w)
        return list(TERM_NAMES), [float(terms[name][0]) if name in terms else 0.0 for name in TERM_NAMES]
