"""Cost of one network-filter update (prediction from the fresh estimates of N drones + own correction).

Every drone holds a fresh estimate of each of the other N - 1 drones; one update is NetworkFilter.correct with the
default (information) averaging and the gate on: N estimates aligned to the measurement time, averaged, process
noise added, gated and corrected. update_us_n3 / update_us_n25 are the mean times in microseconds.
"""

import time

import numpy as np

from perception_formation.fusion.gating import JumpConfirmingGate
from perception_formation.fusion.network_filter import INFORMATION, NetworkFilter, SharedEstimate

UPDATES = 2000


def _update_us(n):
    names = ["uav%d" % (i + 1) for i in range(n)]
    rng = np.random.RandomState(0)
    f = NetworkFilter(
        names[0],
        names,
        q=1e-3,
        r=1e-3,
        p0=1.0,
        averaging=INFORMATION,
        neighbour_timeout=2.0,
        max_extrapolation=1.0,
        gate=JumpConfirmingGate(16.27, 10),
    )
    truth = np.array([2.0, 1.0, 0.0])
    r = 0.02**2 * np.eye(3)
    f.correct(truth, r, 0.0)
    times = []
    for k in range(1, UPDATES + 1):
        t = k / 30.0
        for name in names[1:]:
            p = 0.01 * np.eye(6)
            f.set_neighbour(SharedEstimate(name, t - 0.05, np.r_[truth + rng.normal(0.0, 0.02, 3), 0, 0, 0], p))
        z = truth + rng.normal(0.0, 0.02, 3)
        t0 = time.perf_counter()
        f.correct(z, r, t)
        times.append(time.perf_counter() - t0)
    return 1e6 * float(np.mean(times))


def run():
    return {"update_us_n3": _update_us(3), "update_us_n25": _update_us(25)}


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.1f" % (key, value))
