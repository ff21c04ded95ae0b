"""One control tick of the formation controller: where this drone should go next, given goal and neighbours.

Two variants:
- "irprop_plus" (default): iRPROP+ (irprop.IRpropPlus) on the FormationCost of the tick. The smoothness term is
  anchored at the drone's position at the start of the tick, so each tick minimises one fixed function (which is
  what makes a comparison with another solver meaningful); every neighbour repels with the same bump; an optional
  observation term (observation.ObservationTerm) is added.
- "legacy_v2": the original Optimiser.cpp loop reproduced exactly, defects included (docs/control.md lists them):
  the first gradient with swapped arguments, the back-tracking step in the wrong direction, the zero-product
  branch stepping along the previous gradient with sign(0) = +1, the smoothness anchored at the previous iterate,
  two obstacles only, the second with weight 1 in the cost but 25 in the gradient, and the original constants.
"""

import math

import numpy as np

from perception_formation.control.cost import ORIGINAL_WEIGHTS, CostWeights, FormationCost
from perception_formation.control.irprop import IRpropPlus

VARIANTS = ("irprop_plus", "legacy_v2")


class FormationOptimizer:
    """Per-drone optimiser; keeps its step sizes (`deltas`) from one tick to the next."""

    def __init__(
        self,
        variant="irprop_plus",
        iterations=25,
        weights=None,
        eta_plus=1.2,
        eta_minus=0.5,
        delta_max=1.0,
        delta_min=0.005,
        delta0=0.5,
    ):
        if variant not in VARIANTS:
            raise ValueError("variant must be one of %s, got %r" % (VARIANTS, variant))
        if not (isinstance(iterations, int) and iterations > 0):
            raise ValueError("iterations must be a positive int, got %r" % (iterations,))
        self.variant = variant
        self.iterations = iterations
        if variant == "legacy_v2":
            self._legacy = LegacyV2Optimiser()
            self.weights = CostWeights(**ORIGINAL_WEIGHTS)
        else:
            self.weights = weights if weights is not None else CostWeights()
            self._rprop = IRpropPlus(2, eta_plus, eta_minus, delta_max, delta_min, delta0)
        self.last_cost = None

    @property
    def deltas(self):
        """Current per-axis step sizes (x, y)."""
        return (self._legacy.delta if self.variant == "legacy_v2" else self._rprop.deltas).copy()

    def reset(self):
        """Start again from the initial step sizes (e.g. when the goal jumps to a new object)."""
        if self.variant == "legacy_v2":
            self._legacy.delta = np.array([0.5, 0.5])
        else:
            self._rprop.reset()

    def cost(self, own, neighbours, goal, observation=None):
        """The FormationCost of the tick (for legacy_v2 the corrected cost, used for publishing only)."""
        return FormationCost(self.weights, own, goal, neighbours, observation)

    def step(self, own, neighbours, goal, observation=None):
        """New (x, y) for this drone; `neighbours` is a sequence of (x, y), `observation` an ObservationTerm."""
        own = np.asarray(own, dtype=float).reshape(-1)[:2]
        goal = np.asarray(goal, dtype=float).reshape(-1)[:2]
        obs = np.asarray(neighbours, dtype=float).reshape(-1, 2)
        cost = self.cost(own, obs, goal, observation)
        if self.variant == "legacy_v2":
            result = self._legacy.step(own, obs, goal, self.iterations)
        else:
            lowest = _LowestCost(cost)
            lowest(self._rprop.minimize(lowest, own, self.iterations))
            result = lowest.x
        self.last_cost = cost
        return float(result[0]), float(result[1])


class _LowestCost:
    """A tick's cost that remembers the point of lowest cost it was evaluated at (ties: the later one).

    iRPROP+ is not monotone: near the minimum it steps back and forth by its step sizes (at least delta_min), so
    its last iterate can be worse than one it passed. The tick returns the best point evaluated, the last iterate
    included (one evaluation more than the iterations); at worst that is the start, which is evaluated first.
    """

    def __init__(self, fun):
        self.fun = fun
        self.cost = math.inf
        self.x = None

    def __call__(self, x):
        cost, grad = self.fun(x)
        ranked = cost if cost == cost else math.inf  # a NaN cost ranks last
        if self.x is None or ranked <= self.cost:
            self.cost, self.x = ranked, np.array(x, dtype=float)
        return cost, grad


def _legacy_sign(value):
    """The original's sign(): +1 for zero."""
    return 1.0 if value >= 0 else -1.0


class LegacyV2Optimiser:
    """Optimiser.cpp calculateFormation()/costFunction()/gradient() with the original constants (L958-1043)."""

    eta_plus, eta_minus, delta_max, delta_min = 1.2, 0.5, 1.0, 0.0

    def __init__(self):
        self.delta = np.array([0.5, 0.5])

    @staticmethod
    def cost(x, y, xp, yp, o1, o2, goal):
        """J as coded: the second obstacle has weight 1 (an absent obstacle, None, adds nothing)."""
        e1 = 0.0 if o1 is None else math.exp(-((x - o1[0]) ** 2 + (y - o1[1]) ** 2) / 4.0)
        e2 = 0.0 if o2 is None else math.exp(-((x - o2[0]) ** 2 + (y - o2[1]) ** 2) / 4.0)
        g = math.exp(-((x - goal[0]) ** 2 + (y - goal[1]) ** 2) / 25.0)
        return (
            8 * (x - xp) ** 2
            + 8 * (y - yp) ** 2
            + (x - goal[0]) ** 2
            + (y - goal[1]) ** 2
            + 5
            + 25 * e1
            + 1 * e2
            - 5 * g
        )

    @staticmethod
    def gradient(x, y, xp, yp, o1, o2, goal):
        """The coded gradient: both obstacles with weight 25."""
        gx = 16 * (x - xp) + 2 * (x - goal[0])
        gy = 16 * (y - yp) + 2 * (y - goal[1])
        for o in (o1, o2):
            if o is not None:
                e = math.exp(-((x - o[0]) ** 2 + (y - o[1]) ** 2) / 4.0)
                gx -= 25 * e * 2 * (x - o[0]) / 4
                gy -= 25 * e * 2 * (y - o[1]) / 4
        g = math.exp(-((x - goal[0]) ** 2 + (y - goal[1]) ** 2) / 25.0)
        gx += 5 * g * 2 * (x - goal[0]) / 25
        gy += 5 * g * 2 * (y - goal[1]) / 25
        return np.array([gx, gy])

    def step(self, own, obstacles, goal, iterations=25, record=None):
        """One tick from `own`. The original knows two obstacles: further ones are not seen, absent ones add nothing.

        With a list as `record`, every iteration appends (cost, cost_prev, g_prev, g_cur, w_before, w_after, branch)
        with branch per axis "grow", "shrink" or "zero", to trace the original's behaviour.
        """
        o1, o2 = [obstacles[k] if k < len(obstacles) else None for k in range(2)]
        w = own.astype(float).copy()
        w_prev = own.astype(float).copy()
        cost_prev = self.cost(w[0], w[1], w_prev[0], w_prev[1], o1, o2, goal)
        # L967-968: gradient(x, x_prev, y_prev, y) where gradient(x, y, x_prev, y_prev) was meant.
        g_prev = self.gradient(w[0], w_prev[0], w_prev[1], w[1], o1, o2, goal)
        for _ in range(iterations):
            c = self.cost(w[0], w[1], w_prev[0], w_prev[1], o1, o2, goal)
            g_cur = self.gradient(w[0], w[1], w_prev[0], w_prev[1], o1, o2, goal)
            delta_prev = self.delta.copy()
            w_before, g_before, branches = w.copy(), g_prev.copy(), []
            for i in range(2):
                product = g_prev[i] * g_cur[i]
                branches.append("grow" if product > 0 else "shrink" if product < 0 else "zero")
                if product > 0:
                    self.delta[i] = min(delta_prev[i] * self.eta_plus, self.delta_max)
                    w_prev[i] = w[i]
                    w[i] -= _legacy_sign(g_cur[i]) * self.delta[i]
                    g_prev[i] = g_cur[i]
                elif product < 0:
                    self.delta[i] = max(delta_prev[i] * self.eta_minus, self.delta_min)
                    if c > cost_prev:
                        w_prev[i] = w[i]
                        w[i] -= _legacy_sign(g_prev[i]) * delta_prev[i]
                    g_prev[i] = 0.0
                else:
                    w_prev[i] = w[i]
                    w[i] -= _legacy_sign(g_prev[i]) * self.delta[i]
                    g_prev[i] = g_cur[i]
            if record is not None:
                record.append((c, cost_prev, g_before, g_cur, w_before, w.copy(), branches))
            cost_prev = c
        return w
