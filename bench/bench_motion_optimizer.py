"""Solve time of one control tick (25 iRPROP+ iterations) for 3, 10 and 25 drones, how close the result is to
scipy's L-BFGS-B minimum of the same cost, and the whole control tick.

Each formation starts on a line and converges in closed loop (perfect tracking) onto a circle whose radius grows
with N so that slots stay 4.2 m apart; every tick every drone solves its own problem with all others as
neighbours. tick_ms_n* is the mean time of one drone's solve. For N = 3 the same tick costs (FormationCost,
analytic gradient) are also minimised by L-BFGS-B from the same start point: lbfgsb_ms_n3 is its mean time,
distance_to_lbfgsb_m / distance_to_lbfgsb_max_m the mean / largest distance between the two solutions.

control_tick_ms_n*: FormationController.tick in form-formation mode, i.e. the Hungarian slot assignment, the
optimiser and the safety filter (plus the cost terms the nodelet publishes), mean per drone and tick.
"""

import math
import time

import numpy as np
from scipy.optimize import minimize

from perception_formation.control.formation import hungarian_assignment, slot_positions
from perception_formation.control.formation_controller import FormationController, FormationTarget, Neighbour
from perception_formation.control.motion_modes import FORM_FORMATION, MotionModes
from perception_formation.control.optimizer import FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.safety_area import SafetyArea

TICKS = 60
GOAL = np.array([10.0, 5.0])


def _radius(n):
    return max(4.0, 4.2 / (2.0 * math.sin(math.pi / n)))


def _start(n):
    return np.column_stack([np.linspace(-2.0 * n, 2.0 * n, n), np.zeros(n)])


def _run_formation(n, compare=False):
    slots = slot_positions(GOAL, _radius(n), n)
    pos = _start(n)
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


def _control_ticks(n):
    """Mean seconds of FormationController.tick, every drone in form-formation mode around GOAL."""
    names = ["uav%02d" % k for k in range(n)]
    area = SafetyArea([[-100.0, -100.0], [100.0, -100.0], [100.0, 100.0], [-100.0, 100.0]], 0.5, 10.0)
    controllers = []
    for name in names:
        modes = MotionModes()
        modes.set_mode(FORM_FORMATION)
        controllers.append(FormationController(name, names, FormationOptimizer(), SafetyFilter(area), modes=modes))
    pos = np.column_stack([_start(n), np.full(n, 5.0)])
    goal = FormationTarget([GOAL[0], GOAL[1], 0.0], _radius(n))
    times = []
    for _ in range(TICKS):
        new = pos.copy()
        for k, controller in enumerate(controllers):
            others = [Neighbour(names[j], pos[j], controllers[j].slot_index) for j in range(n) if j != k]
            t0 = time.perf_counter()
            result = controller.tick(pos[k], others, goal, np.zeros((0, 3)), 0.2)
            times.append(time.perf_counter() - t0)
            if result.reference is not None:
                new[k] = result.reference
        pos = new
    return float(np.mean(times))


def run():
    out = {}
    for n in (3, 10, 25):
        solve, lbfgsb, dist = _run_formation(n, compare=(n == 3))
        out["tick_ms_n%d" % n] = 1000.0 * float(np.mean(solve))
        if n == 3:
            out["lbfgsb_ms_n3"] = 1000.0 * float(np.mean(lbfgsb))
            out["distance_to_lbfgsb_m"] = float(np.mean(dist))
            out["distance_to_lbfgsb_max_m"] = float(np.max(dist))
    for n in (3, 10, 25):
        out["control_tick_ms_n%d" % n] = 1000.0 * _control_ticks(n)
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.6g" % (key, value))
