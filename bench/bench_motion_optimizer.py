"""Solve time of one control tick (25 iRPROP+ iterations) for 3, 10 and 25 drones, and how close the result is
to scipy's L-BFGS-B minimum of the same cost.

Each formation starts on a line and converges in closed loop (perfect tracking) onto a circle whose radius grows
with N so that slots stay 4.2 m apart; every tick every drone solves its own problem with all others as
neighbours. tick_ms_n* is the mean time of one drone's solve. For N = 3 the same tick costs (FormationCost,
analytic gradient) are also minimised by L-BFGS-B from the same start point: lbfgsb_ms_n3 is its mean time and
distance_to_lbfgsb_m the mean distance between the two solutions over the run.
"""

import math
import time

import numpy as np
from scipy.optimize import minimize

from perception_formation.control.formation import hungarian_assignment, slot_positions
from perception_formation.control.optimizer import FormationOptimizer

TICKS = 60
GOAL = np.array([10.0, 5.0])


def _run_formation(n, compare=False):
    radius = max(4.0, 4.2 / (2.0 * math.sin(math.pi / n)))
    slots = slot_positions(GOAL, radius, n)
    pos = np.column_stack([np.linspace(-2.0 * n, 2.0 * n, n), np.zeros(n)])
    names = ["uav%02d" % k for k in range(n)]
    optimizers = [FormationOptimizer() for _ in range(n)]
    solve_times, lbfgsb_times, distances = [], [], []
    for _ in range(TICKS):
        assignment = hungarian_assignment(dict(zip(names, pos)), slots)
        new = pos.copy()
        for k in range(n):
            neighbours = np.delete(pos, k, axis=0)
            goal = slots[assignment[names[k]]]
            t0 = time.perf_counter()
            new[k] = optimizers[k].step(pos[k], neighbours, goal)
            solve_times.append(time.perf_counter() - t0)
            if compare:
                cost = optimizers[k].cost(pos[k], neighbours, goal)
                t0 = time.perf_counter()
                best = minimize(cost, pos[k], jac=True, method="L-BFGS-B")
                lbfgsb_times.append(time.perf_counter() - t0)
                distances.append(float(np.linalg.norm(best.x - new[k])))
        pos = new
    return solve_times, lbfgsb_times, distances


def run():
    out = {}
    for n in (3, 10, 25):
        solve, lbfgsb, dist = _run_formation(n, compare=(n == 3))
        out["tick_ms_n%d" % n] = 1000.0 * float(np.mean(solve))
        if n == 3:
            out["lbfgsb_ms_n3"] = 1000.0 * float(np.mean(lbfgsb))
            out["distance_to_lbfgsb_m"] = float(np.mean(dist))
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.6g" % (key, value))
