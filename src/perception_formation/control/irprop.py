"""iRPROP+ (Igel & Huesken 2000): sign-based descent with one adaptive step size per coordinate.

Only the signs of the partial derivatives and one cost comparison are used, so the method is insensitive to the
scale of the cost, which is why the original controller chose it. The per-coordinate step sizes persist between
calls (as in the original controller, where one call is one control tick): a formation that has converged keeps
small steps, a moving goal lets them grow again by eta_plus per iteration.
"""

import math

import numpy as np


class IRpropPlus:
    """iRPROP+ over a vector of fixed length; `minimize` may be called repeatedly, step sizes persist."""

    def __init__(self, size, eta_plus=1.2, eta_minus=0.5, delta_max=1.0, delta_min=1e-6, delta0=0.5):
        if not (isinstance(size, int) and size > 0):
            raise ValueError("size must be a positive int, got %r" % (size,))
        if not (math.isfinite(eta_plus) and eta_plus > 1.0):
            raise ValueError("eta_plus must be > 1, got %r" % (eta_plus,))
        if not (math.isfinite(eta_minus) and 0.0 < eta_minus < 1.0):
            raise ValueError("eta_minus must be in (0, 1), got %r" % (eta_minus,))
        if not (math.isfinite(delta_max) and math.isfinite(delta_min) and 0.0 <= delta_min <= delta_max):
            raise ValueError("need 0 <= delta_min <= delta_max, got %r, %r" % (delta_min, delta_max))
        if not (math.isfinite(delta0) and delta_min <= delta0 <= delta_max):
            raise ValueError("delta0 must lie in [delta_min, delta_max], got %r" % (delta0,))
        self.size = size
        self.eta_plus, self.eta_minus = float(eta_plus), float(eta_minus)
        self.delta_max, self.delta_min, self.delta0 = float(delta_max), float(delta_min), float(delta0)
        self.deltas = np.full(size, self.delta0)

    def reset(self):
        """Forget the adapted step sizes (a new object to follow)."""
        self.deltas = np.full(self.size, self.delta0)

    def minimize(self, fun, x0, iterations):
        """Run `iterations` iRPROP+ iterations from x0; `fun(x)` returns (cost, gradient). Returns the last iterate.

        The gradient memory starts at zero in every call (the cost of a new tick is a new function), so the first
        iteration steps along -sign(gradient) with the persisting step sizes.
        """
        x = [float(v) for v in np.asarray(x0, dtype=float).reshape(self.size)]
        deltas = [float(d) for d in self.deltas]
        n = self.size
        grad_prev = [0.0] * n
        step_prev = [0.0] * n
        cost_prev = math.inf
        # plain floats per coordinate: the controller's problem has two, where numpy's per-call overhead on
        # 2-vectors would cost more than the cost function itself
        for _ in range(int(iterations)):
            cost, grad = fun(np.array(x))
            grad = [float(g) for g in np.asarray(grad, dtype=float).reshape(n)]
            rose = cost > cost_prev
            step = [0.0] * n
            for i in range(n):
                product = grad_prev[i] * grad[i]
                if product < 0:
                    deltas[i] = max(deltas[i] * self.eta_minus, self.delta_min)
                    # the cost rose after a sign change: undo the last step of this coordinate (back-tracking)
                    step[i] = -step_prev[i] if rose else 0.0
                    x[i] += step[i]
                    step_prev[i] = 0.0
                    grad_prev[i] = 0.0
                    continue
                if product > 0:
                    deltas[i] = min(deltas[i] * self.eta_plus, self.delta_max)
                g = grad[i]
                step[i] = -deltas[i] if g > 0 else deltas[i] if g < 0 else 0.0
                x[i] += step[i]
                step_prev[i] = step[i]
                grad_prev[i] = g
            cost_prev = cost
        self.deltas = np.array(deltas)
        return np.array(x)
