#!/usr/bin/python3
"""Fusion under GPS offsets between drones: centroid error, duplicate objects, disagreement (ROS-free sweep).

Three drones fly circles of growing radius over a world's objects at 5 m (a downward camera seeing 3.2 m around
the drone, 5 Hz, detection noise as fusion.evaluation), each with the stub simulator's localisation error
(sim.localisation: constant offset N(0, sigma^2) per axis plus a 0.01 m/sqrt(s) drift, seeded): its detections
are in its own estimated frame. Estimates and maps are exchanged at 5 Hz. Over the last 8 s of 45 s:
- centroid_err: |goal - own bias - true centroid| [m], mean over drones and samples: the error in the frame the drone
  flies in (its references are in its estimated frame, so this is how far its formation truly is off the objects);
- duplicates: objects of the merged map beyond the true detectable ones, mean over drones and samples;
- disagreement: the largest distance between two drones' goals, each less its own bias [m].
Formation error needs flight; it is not measured here (see docs/fusion.md).

`make bench` (run()) reports sigma = 1 m on the default world with the field configuration (config/uav.yaml's
alignment keys), also with heading offsets of sigma HEADING: a drone maps what it sees with its estimated position
plus the camera's vector turned by its heading offset (sim.localisation.observed_position).
`bench/bench_field.py --sweep [FIGURE]` prints the whole table of docs/fusion.md (both worlds, sigma 0..3 m, 3 seeds,
alignment off and on) and draws its figure (default docs/figures/fusion_offsets_sweep.png).
"""

import os
import sys

import perception_formation.blas_threads  # noqa: F401  (before numpy: one BLAS thread)

# isort: split
import numpy as np
import yaml

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.evaluation import detection_covariance
from perception_formation.fusion.network_filter import SharedEstimate
from perception_formation.sim.simulation import Localisation
from perception_formation.sim.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORLDS = ("grass_plane_color_boxes", "plates_field")
SIGMAS = (0.0, 0.5, 1.0, 2.0, 3.0)
SEEDS = (1, 2, 3)
DRONES = 3
ALTITUDE = 5.0
FOOTPRINT = 3.2
CAMERA_DT = 0.2
EXCHANGE_DT = 0.2
DURATION = 45.0
MEASURE_FROM = 37.0
DRIFT = 0.01
#: [rad] heading offset sigma of the heading runs (a compass a few degrees off)
HEADING = 0.05
#: the figures are errors of a seeded, ROS-free run, the same under load: run once (bench/run_all.py)
LOADED = False


def field_alignment(enabled=True):
    """The FusionConfig alignment fields of the field configuration (config/uav.yaml), switched on or off."""
    with open(os.path.join(ROOT, "config", "uav.yaml")) as handle:
        keys = yaml.safe_load(handle)["sens_fuse"]["object_map"]["alignment"]
    fields = {"align_" + k: v for k, v in keys.items() if k != "enabled"}
    return dict(fields, alignment=enabled)


def _world(name):
    world = load_world(os.path.join(ROOT, "config", "worlds", name + ".yaml"))
    return [(c, np.array(o.position, dtype=float)) for o, c in world.detectable_objects()]


def _position(k, t, centre, max_radius):
    """Drone k on a circle whose radius grows from 1 m to max_radius over the first 30 s."""
    radius = 1.0 + (max_radius - 1.0) * min(1.0, t / 30.0)
    angle = 2.0 * np.pi * t / 30.0 + 2.0 * np.pi * k / DRONES
    return np.array([centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle), ALTITUDE])


def run_one(world, sigma, seed, alignment, heading=0.0):
    """{centroid_err, duplicates, disagreement} of one world, offset sigma, seed, alignment on or off (the field
    configuration's), heading offset sigma [rad]."""
    objects = _world(world)
    truth = np.mean([p for _, p in objects], axis=0)
    centre = truth[:2]
    max_radius = max(float(np.linalg.norm(p[:2] - centre)) for _, p in objects) + 1.0
    names = ["uav%d" % (k + 1) for k in range(DRONES)]
    cfg = FusionConfig(**field_alignment(alignment))
    fusions = [CentroidFusion(n, names, cfg) for n in names]
    errors = [Localisation(sigma, DRIFT, heading).for_drone(seed, k) for k in range(DRONES)]
    rng = np.random.default_rng(seed)
    seen = set()
    err, dup, spread = [], [], []
    steps = int(round(DURATION / CAMERA_DT))
    per_exchange = int(round(EXCHANGE_DT / CAMERA_DT))
    for step in range(1, steps + 1):
        t = step * CAMERA_DT
        for k, f in enumerate(fusions):
            errors[k].step(CAMERA_DT)
            p = _position(k, t, centre, max_radius)
            detections = []
            for i, (color, o) in enumerate(objects):
                if np.hypot(*(o[:2] - p[:2])) <= FOOTPRINT:
                    seen.add(i)
                    cov = detection_covariance(float(np.linalg.norm(o - p)))
                    z = errors[k].observed_position(o + rng.normal(0.0, np.sqrt(np.diag(cov))), p)
                    detections.append((color, z, cov))
            f.add_detections(detections, t)
        if step % per_exchange:
            continue
        shared = []
        for f in fusions:
            f.tick(t)
            e = f.estimate()
            shared.append(
                (SharedEstimate(e.name, e.stamp, e.x, e.P, e.valid, e.spread, e.num_objects), f.shared_objects())
            )
        for j, f in enumerate(fusions):
            for k, (estimate, objs) in enumerate(shared):
                if k != j and estimate.valid:
                    f.add_neighbour(estimate, objs)
        if t < MEASURE_FROM:
            continue
        goals = []
        for k, f in enumerate(fusions):
            g = f.goal()
            if not g.valid:
                continue
            true_goal = g.centroid[:2] - errors[k].bias
            goals.append(true_goal)
            err.append(float(np.linalg.norm(true_goal - truth[:2])))
            dup.append(max(0, len(f.merged_map()) - len(seen)))
        if len(goals) > 1:
            spread.append(max(float(np.linalg.norm(a - b)) for a in goals for b in goals))
    return {
        "centroid_err": float(np.mean(err)) if err else float("nan"),
        "duplicates": float(np.mean(dup)) if dup else float("nan"),
        "disagreement": float(np.mean(spread)) if spread else float("nan"),
    }


def mean_over_seeds(world, sigma, alignment, seeds=SEEDS, heading=0.0):
    runs = [run_one(world, sigma, seed, alignment, heading) for seed in seeds]
    return {key: float(np.mean([r[key] for r in runs])) for key in runs[0]}


def run():
    """`make bench`: sigma = 1 m on the default world, 3 seeds, the field configuration (alignment on)."""
    on = mean_over_seeds(WORLDS[0], 1.0, True)
    off = mean_over_seeds(WORLDS[0], 1.0, False)
    turned = mean_over_seeds(WORLDS[0], 1.0, True, heading=HEADING)
    return {
        "centroid_err_m_sigma1": round(on["centroid_err"], 3),
        "duplicates_sigma1": round(on["duplicates"], 2),
        "disagreement_m_sigma1": round(on["disagreement"], 3),
        "centroid_err_m_sigma1_unaligned": round(off["centroid_err"], 3),
        "duplicates_sigma1_unaligned": round(off["duplicates"], 2),
        "centroid_err_m_sigma1_heading": round(turned["centroid_err"], 3),
        "duplicates_sigma1_heading": round(turned["duplicates"], 2),
    }


def sweep():
    """The markdown table of docs/fusion.md, printed row by row; {(world, sigma, alignment): figures}."""
    print("| world | sigma [m] | centroid error [m] off / on | duplicates off / on | disagreement [m] off / on |")
    print("|---|---|---|---|---|")
    results = {}
    for world in WORLDS:
        for sigma in SIGMAS:
            off, on = mean_over_seeds(world, sigma, False), mean_over_seeds(world, sigma, True)
            results[(world, sigma, False)], results[(world, sigma, True)] = off, on
            row = (world, sigma, off["centroid_err"], on["centroid_err"], off["duplicates"], on["duplicates"])
            row += (off["disagreement"], on["disagreement"])
            print("| %s | %.1f | %.3f / %.3f | %.2f / %.2f | %.3f / %.3f |" % row, flush=True)
    return results


def plot_sweep(results, path):
    """docs/fusion.md's figure: centroid error and duplicates against sigma, per world, alignment off and on."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_err, ax_dup) = plt.subplots(1, 2, figsize=(10, 4))
    for world, colour in zip(WORLDS, ("tab:green", "tab:blue")):
        for alignment, style in ((False, "--"), (True, "-")):
            label = "%s, alignment %s" % (world, "on" if alignment else "off")
            rows = [results[(world, sigma, alignment)] for sigma in SIGMAS]
            ax_err.plot(SIGMAS, [r["centroid_err"] for r in rows], style, color=colour, marker="o", label=label)
            ax_dup.plot(SIGMAS, [r["duplicates"] for r in rows], style, color=colour, marker="o", label=label)
    ax_err.axhline(0.3, color="grey", linewidth=0.8)
    ax_err.axhline(0.5, color="grey", linewidth=0.8, linestyle=":")
    ax_err.set_ylabel("centroid error against truth [m]")
    ax_dup.set_ylabel("duplicate objects (mean)")
    for ax in (ax_err, ax_dup):
        ax.set_xlabel("localisation offset sigma per axis [m]")
        ax.grid(True, alpha=0.3)
    ax_dup.legend(fontsize=7)
    fig.suptitle("GPS offsets between 3 drones (bench/bench_field.py --sweep, seeds %s)" % ", ".join(map(str, SEEDS)))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print("figure: %s" % path)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--sweep"]:
        figure = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "docs", "figures", "fusion_offsets_sweep.png")
        plot_sweep(sweep(), figure)
    else:
        for figure, value in run().items():
            print("%-34s %s" % (figure, value))
