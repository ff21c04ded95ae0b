"""SensFuse: one network-filter update, and the whole per-frame path of the default object_map mode.

update_us_n3 / update_us_n25: NetworkFilter.correct alone, with a fresh estimate of each of the other N - 1
drones (information averaging, gate on): estimates aligned to the measurement time, averaged, process noise
added, gated and corrected.

frame_us_n3 / n10 / n25: CentroidFusion.add_detections of one own camera frame (three detections of objects in
the own map) while every neighbour has shared a map of 10 confirmed objects: association into the own map, the
merge of all maps, the map centroid and the filter correction. Mean times in microseconds.
"""

import time

import numpy as np

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.gating import JumpConfirmingGate
from perception_formation.fusion.network_filter import INFORMATION, NetworkFilter, SharedEstimate
from perception_formation.fusion.object_map import MapObject

UPDATES = 2000
FRAMES = 600
OBJECTS = 10
COLORS = ("red", "blue", "green", "yellow", "cyan")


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


def _world(rng):
    return [(COLORS[k % len(COLORS)], np.array([rng.uniform(0, 10), rng.uniform(0, 10), 0.15])) for k in range(OBJECTS)]


def _frame_us(n):
    names = ["uav%d" % (i + 1) for i in range(n)]
    rng = np.random.RandomState(1)
    world = _world(rng)
    fusion = CentroidFusion(names[0], names, FusionConfig())
    r = 0.03**2 * np.eye(3)

    def frame(indices, t):
        return [(world[k][0], world[k][1] + rng.normal(0.0, 0.03, 3), r) for k in indices]

    for k in range(60):  # build and confirm the own map of all objects
        fusion.add_detections(frame(range(OBJECTS), 0.05 * k), 0.05 * k)
    neighbour_maps = {
        name: [MapObject(k, c, p + rng.normal(0.0, 0.05, 3), 0.02**2 * np.eye(3), 40, True) for k, (c, p) in
               enumerate(world)]
        for name in names[1:]
    }  # fmt: skip
    t0_sim = 3.0
    times = []
    for k in range(FRAMES):
        t = t0_sim + k / 30.0
        estimate = fusion.estimate()
        for name in names[1:]:
            shared = SharedEstimate(name, t - 0.05, estimate.x, estimate.P + 1e-4 * np.eye(6), num_objects=OBJECTS)
            fusion.add_neighbour(shared, neighbour_maps[name])
        detections = frame(rng.choice(OBJECTS, 3, replace=False), t)
        start = time.perf_counter()
        fusion.add_detections(detections, t)
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.mean(times))


def run():
    out = {"update_us_n3": _update_us(3), "update_us_n25": _update_us(25)}
    for n in (3, 10, 25):
        out["frame_us_n%d" % n] = _frame_us(n)
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.1f" % (key, value))
