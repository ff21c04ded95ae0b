"""Scripted, ROS-free multi-drone simulation that measures the fusion choices (numbers for docs/fusion.md).

`python3 -m perception_formation.fusion.evaluation` prints, for each mode and averaging, the goal error against the
true centroid of the detectable objects, the NEES of the shared estimate (in every mode) and the disagreement
between drones; for object_map also the NEES of the network filter's measurement (the merged map's centroid), with
the filter's Kalman and covariance-intersection corrections side by side.
Scenario: objects on the ground, drones hovering on small circles at 5 m with a downward camera whose footprint
covers only part of the objects, 30 Hz camera with jitter, estimates exchanged at 10 Hz with 50 ms latency, and a
burst of false positives (a part of the drone hanging in front of the camera, thesis Fig. 5.14).
"""

import numpy as np

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, MODES, OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.network_filter import AVERAGINGS, CORRECTIONS, INFORMATION, SharedEstimate
from perception_formation.fusion.object_map import map_centroid

OBJECTS = (
    ("red", (-4.0, -1.5, 0.0)),
    ("blue", (-2.5, 2.0, 0.0)),
    ("purple", (0.0, -2.5, 0.0)),
    ("red", (1.5, 1.5, 0.0)),
    ("blue", (4.0, -1.0, 0.0)),
    ("purple", (4.5, 2.5, 0.0)),
)
DRONE_CENTRES = ((-3.0, 0.0), (0.5, 0.0), (4.0, 0.5))
ALTITUDE = 5.0
FOOTPRINT = 3.2  # [m] horizontal radius seen by the camera
CAMERA_DT = 1.0 / 30.0
EXCHANGE_DT = 0.1
LATENCY = 0.05


def drone_position(i, t):
    cx, cy = DRONE_CENTRES[i % len(DRONE_CENTRES)]
    a = 2.0 * np.pi * t / 20.0 + i
    return np.array([cx + np.cos(a), cy + np.sin(a), ALTITUDE])


def detection_covariance(range_m):
    s = 0.03 + 0.01 * range_m
    return np.diag([s * s, s * s, (2.0 * s) ** 2])


def visible(i, t):
    p = drone_position(i, t)
    return [(c, np.array(o)) for c, o in OBJECTS if np.hypot(o[0] - p[0], o[1] - p[1]) <= FOOTPRINT]


ONE_TARGET = ("red", np.array([1.0, 2.0, 0.0]))


def one_target_visible(i, t):
    if i == 0 or (i == 1 and int(t / 5.0) % 2 == 0):
        return [ONE_TARGET]
    return []


def detectable_centroid(num_drones, duration):
    seen = set()
    for t in np.arange(0.0, duration, 0.5):
        for i in range(num_drones):
            seen.update(tuple(o) for _, o in visible(i, t))
    return np.mean(np.array(sorted(seen)), axis=0)


def run(
    mode,
    averaging,
    num_drones=3,
    duration=60.0,
    seed=1,
    settle=10.0,
    false_positive=(30.0, 31.0),
    filter_values=None,
    localisation_sigma=0.1,
    scenario="objects",
    correction=None,
    localisation_noise=None,
):
    """Simulate and return metrics: goal_rmse [m], estimate_rmse [m], nees (3 = consistent), disagreement [m],
    measurement_nees (object_map: of the merged map's centroid with the covariance the filter is given; else nan).

    scenario "objects": the six objects above, each drone sees a changing subset. scenario "one_target": a single
    object that drone 1 sees well, drone 2 sees with 5x the noise half of the time, the others never (this is where
    the averaging of the network filter matters). filter_values: optional (q, r) instead of the mode's defaults, r the
    mode's measurement (centroid_memory) or added (object_map) noise; localisation_sigma [m]: per-drone constant
    offset of everything the drone measures (localisation error). correction: the network filter's correction
    instead of the mode's (network_filter.CORRECTIONS); localisation_noise: object_map/localisation_noise [m^2]
    instead of the default."""
    rng = np.random.RandomState(seed)
    offsets = [rng.normal(0.0, localisation_sigma, 3) * np.array([1.0, 1.0, 0.5]) for _ in range(num_drones)]
    names = ["uav%d" % (i + 1) for i in range(num_drones)]
    values = dict(mode=mode, averaging=averaging)
    if filter_values is not None:  # r stands for the noise of either mode: each mode uses only its own
        q, r = filter_values
        values.update(q=q, measurement_noise=r, added_noise=r)
    if localisation_noise is not None:
        values.update(localisation_noise=localisation_noise)
    cfg = FusionConfig(**values)
    fusions = [CentroidFusion(n, names, cfg) for n in names]
    if correction is not None:
        if correction not in CORRECTIONS:
            raise ValueError("correction must be one of %s, got %r" % (CORRECTIONS, correction))
        for f in fusions:
            f.filter.correction = correction
    truth = detectable_centroid(num_drones, duration) if scenario == "objects" else ONE_TARGET[1]
    in_flight = []  # (arrival time, receiver index, SharedEstimate, objects)
    next_frame = [0.01 * i for i in range(num_drones)]
    next_exchange = 0.0
    goal_err, est_err, nees, spread, measurement_nees = [], [], [], [], []
    t = 0.0
    while t < duration:
        t = min(min(next_frame), next_exchange)
        for item in [m for m in in_flight if m[0] <= t]:
            in_flight.remove(item)
            fusions[item[1]].add_neighbour(item[2], item[3])
        if t == next_exchange:
            for i, f in enumerate(fusions):
                f.tick(t)
                e = f.estimate()
                if e.valid:
                    for j in range(num_drones):
                        if j != i:
                            copy = SharedEstimate(e.name, e.stamp, e.x, e.P, e.valid, e.spread, e.num_objects)
                            in_flight.append((t + LATENCY, j, copy, f.shared_objects()))
            if t >= settle:
                goals = []
                for f in fusions:
                    g, e = f.goal(), f.estimate()
                    if not (g.valid and e.valid):
                        continue
                    goals.append(g.centroid)
                    goal_err.append(np.linalg.norm(g.centroid - truth))
                    d = e.x[:3] - truth
                    est_err.append(np.linalg.norm(d))
                    nees.append(float(d.dot(np.linalg.solve(e.P[:3, :3], d))))
                    if mode == OBJECT_MAP:
                        z, cov = map_centroid(f.merged_map())
                        if z is not None:
                            dz = z - truth
                            cov = cov + f.extra_noise * np.eye(3)
                            measurement_nees.append(float(dz.dot(np.linalg.solve(cov, dz))))
                if len(goals) > 1:
                    spread.append(max(np.linalg.norm(a - b) for a in goals for b in goals))
            next_exchange += EXCHANGE_DT
            continue
        i = int(np.argmin(next_frame))
        next_frame[i] += CAMERA_DT * (1.0 + 0.1 * rng.uniform(-1.0, 1.0))
        p = drone_position(i, t)
        detections = []
        seen = visible(i, t) if scenario == "objects" else one_target_visible(i, t)
        for color, o in seen:
            cov = detection_covariance(np.linalg.norm(o - p)) * (25.0 if i == 1 and scenario != "objects" else 1.0)
            detections.append((color, o + rng.normal(0.0, np.sqrt(np.diag(cov))) + offsets[i], cov))
        if i == 0 and false_positive[0] <= t < false_positive[1] and rng.uniform() < 0.7:
            cov = detection_covariance(0.3)
            detections.append(("red", p - np.array([0.2, 0.0, 0.3]) + rng.normal(0.0, 0.02, 3), cov))
        fusions[i].add_detections(detections, t)
    return {
        "goal_rmse": float(np.sqrt(np.mean(np.square(goal_err)))),
        "estimate_rmse": float(np.sqrt(np.mean(np.square(est_err)))),
        "nees": float(np.mean(nees)),
        "disagreement": float(np.max(spread)) if spread else float("nan"),
        "measurement_nees": float(np.mean(measurement_nees)) if measurement_nees else float("nan"),
    }


def table(scenario, modes, filter_values=None, localisation_sigma=0.1, seeds=(1, 2, 3), duration=60.0):
    """Mean metrics over the seeds for every mode and averaging: [(mode, averaging, metrics)]."""
    rows = []
    for mode in modes:
        for averaging in AVERAGINGS:
            runs = [
                run(
                    mode,
                    averaging,
                    seed=s,
                    duration=duration,
                    filter_values=filter_values,
                    scenario=scenario,
                    localisation_sigma=localisation_sigma,
                )
                for s in seeds
            ]
            rows.append((mode, averaging, {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}))
    return rows


THESIS_VALUES = (0.1, 5.0)
SMALL_VALUES = (1e-3, 1e-3)
EXPERIMENTS = (
    # (title, scenario, modes, filter values (None = the mode's defaults), localisation sigma)
    ("averaging, camera noise only, q = r = 1e-3", "one_target", (CENTROID_MEMORY,), SMALL_VALUES, 0.0),
    ("averaging, camera noise only, thesis q = 0.1, r = 5", "one_target", (CENTROID_MEMORY,), THESIS_VALUES, 0.0),
    ("averaging, + 0.1 m localisation offsets, q = r = 1e-3", "one_target", (CENTROID_MEMORY,), SMALL_VALUES, 0.1),
    ("averaging, + 0.1 m localisation offsets, thesis values", "one_target", (CENTROID_MEMORY,), THESIS_VALUES, 0.1),
    ("modes, different subsets, each mode's defaults", "objects", MODES, None, 0.1),
    ("modes, different subsets, q = r = 1e-3 for both", "objects", (CENTROID_MEMORY,), SMALL_VALUES, 0.1),
)


#: object_map's correction: (label, localisation_noise [m^2]): the default, and the one matching the simulated
#: offsets (sigma 0.1 m horizontally), with which a consistent filter has NEES 3.
CORRECTION_NOISES = (("default 0.0625", None), ("matched 0.01", 0.01))


def correction_table(seeds=(1, 2, 3), duration=60.0):
    """object_map, information averaging, 0.1 m offsets: [(correction, noise label, metrics)] for both corrections."""
    rows = []
    for correction in CORRECTIONS:
        for label, noise in CORRECTION_NOISES:
            runs = [
                run(OBJECT_MAP, INFORMATION, seed=s, duration=duration, correction=correction, localisation_noise=noise)
                for s in seeds
            ]
            rows.append((correction, label, {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}))
    return rows


def main():
    print("object_map correction, different subsets, 0.1 m localisation offsets (3 seeds x 60 s)")
    print(
        "%-13s %-15s %10s %13s %10s %17s"
        % ("correction", "loc. noise", "goal_rmse", "estimate_rmse", "nees", "measurement_nees")
    )
    for correction, label, m in correction_table():
        print(
            "%-13s %-15s %10.4f %13.4f %10.4g %17.4g"
            % (correction, label, m["goal_rmse"], m["estimate_rmse"], m["nees"], m["measurement_nees"]),
            flush=True,
        )
    for title, scenario, modes, values, sigma in EXPERIMENTS:
        print("%s (scenario %s, 3 seeds x 60 s)" % (title, scenario))
        print(
            "%-16s %-12s %10s %13s %10s %13s"
            % ("mode", "averaging", "goal_rmse", "estimate_rmse", "nees", "disagreement")
        )
        for mode, averaging, m in table(scenario, modes, values, sigma):
            print(
                "%-16s %-12s %10.4f %13.4f %10.4g %13.4f"
                % (mode, averaging, m["goal_rmse"], m["estimate_rmse"], m["nees"], m["disagreement"]),
                flush=True,
            )


if __name__ == "__main__":
    main()
