"""The report's figures (thesis Fig. 5.5-5.8 plus the ground-truth ones), drawn from an `analysis.Analysis`.

Each figure is a PNG in the output folder; a figure without data is left out (the markdown then says so). The
time figures share one layout: a line per drone or pair, the form-formation command and the hold window.
"""

import os

import numpy as np

from perception_formation.tools import metrics

#: Figure key -> (file name, title in the report), in the order of the report.
FIGURES = (
    ("paths", "paths_3d.png", "Flown paths, start/end points and observations (thesis Fig. 5.5/5.6)"),
    ("top_view", "top_view.png", "Top view with slots, objects and safety area"),
    ("coverage", "coverage.png", "Search coverage: the ground the cameras swept during the search phase (shaded)"),
    ("cost", "cost.png", "Cost over time (thesis Fig. 5.7)"),
    ("distance_to_centroid", "distance_to_centroid.png", "Distance to the fused centroid (thesis Fig. 5.8)"),
    ("centroid_error", "centroid_error.png", "Centroid error over time (ground truth)"),
    ("formation_error", "formation_error.png", "Formation error over time (ground truth)"),
    ("pairwise_distance", "pairwise_distance.png", "Pairwise distances with the safety distance"),
)
FILE_NAMES = {key: name for key, name, _ in FIGURES}


def _pyplot():
    """pyplot on the file-only Agg backend, with the 3-D projection registered (matplotlib < 3.2 needs the
    explicit mplot3d import for projection="3d"; Ubuntu 20.04 has 3.1.2)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import mpl_toolkits.mplot3d  # noqa: F401

    return plt


def draw_figures(a, out):
    """Every figure with data, as {key: file name} (files in `out`)."""
    plt = _pyplot()
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colors = {u: cycle[i % len(cycle)] for i, u in enumerate(a.uavs)}
    truth = np.asarray([o["position"] for o in a.true_objects], dtype=float).reshape(-1, 3)
    drawn = {
        "paths": _paths_3d(plt, a, colors, truth),
        "top_view": _top_view(plt, a, colors, truth),
        "coverage": _coverage(plt, a, colors, truth),
    }
    for key, spec in _time_figures(a, colors).items():
        drawn[key] = _time_figure(plt, a.timeline, *spec)
    figs = {}
    for key, fig in drawn.items():
        if fig is not None:
            figs[key] = _save(plt, fig, out, FILE_NAMES[key])
    return figs


def _save(plt, fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


def _paths_3d(plt, a, colors, truth):
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(111, projection="3d")
    for u in a.uavs:
        p = a.paths[u].p
        if not len(p):
            continue
        step = max(1, len(p) // 2000)
        ax.plot(p[::step, 0], p[::step, 1], p[::step, 2], color=colors[u], lw=1.2, label="%s path" % u)
        ax.scatter(*p[0], color=colors[u], marker="o", s=40)
        ax.scatter(*p[-1], color=colors[u], marker="s", s=40)
        obs = np.asarray(a.data.drones[u].det_points, dtype=float).reshape(-1, 3)
        if len(obs):
            obs = obs[:: max(1, len(obs) // 1500)]
            ax.scatter(
                obs[:, 0],
                obs[:, 1],
                obs[:, 2],
                color=colors[u],
                marker=".",
                s=4,
                alpha=0.4,
                label="%s observations" % u,
            )
    if len(truth):
        ax.scatter(truth[:, 0], truth[:, 1], truth[:, 2], color="k", marker="*", s=80, label="true objects")
    est = a.m["estimated_centroid"]
    if est is not None:
        ax.scatter([est[0]], [est[1]], [0.0], color="m", marker="X", s=80, label="estimated centroid")
    ax.scatter([], [], [], color="gray", marker="o", label="start")
    ax.scatter([], [], [], color="gray", marker="s", label="end")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("Flown paths and observations (cf. thesis Fig. 5.5/5.6)")
    ax.legend(fontsize=7, loc="upper left")
    return fig


def _top_view(plt, a, colors, truth):
    fig, ax = plt.subplots(figsize=(7, 7))
    for u in a.uavs:
        p = a.paths[u].p
        if len(p):
            ax.plot(p[:, 0], p[:, 1], color=colors[u], lw=1.0, label=u)
            ax.plot(p[0, 0], p[0, 1], "o", color=colors[u])
            ax.plot(p[-1, 0], p[-1, 1], "s", color=colors[u])
        s = a.slot_tracks[u].p
        if len(s):
            ax.plot(s[-1, 0], s[-1, 1], "+", color=colors[u], ms=14, mew=2)
    if len(truth):
        ax.plot(truth[:, 0], truth[:, 1], "k*", ms=10, label="true objects")
    if a.true_centroid is not None:
        ax.plot(a.true_centroid[0], a.true_centroid[1], "kx", ms=12, mew=2, label="true centroid")
    # The view spans the flight and the objects; the safety area is drawn but does not set the scale.
    extent = [a.paths[u].p[:, :2] for u in a.uavs if len(a.paths[u].p)] + ([truth[:, :2]] if len(truth) else [])
    if a.safety_area is not None:
        poly = np.vstack([a.safety_area.polygon, a.safety_area.polygon[:1]])
        ax.plot(poly[:, 0], poly[:, 1], "k--", lw=0.8, label="safety area")
    if extent:
        pts = np.vstack(extent)
        centre, half = (pts.max(axis=0) + pts.min(axis=0)) / 2.0, (pts.max(axis=0) - pts.min(axis=0)).max() / 2.0 + 2.0
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Top view (o start, s end, + final slot)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _coverage(plt, a, colors, truth):
    """Top view of the search phase: swept cells shaded (odometry and camera footprint), paths, true objects."""
    swept = getattr(a, "swept", None)
    if swept is None:
        return None
    r = swept.region
    fig, ax = plt.subplots(figsize=(7, 7))
    extent = (r.i0 * r.cell, (r.i0 + r.shape[0]) * r.cell, r.j0 * r.cell, (r.j0 + r.shape[1]) * r.cell)
    ax.imshow(swept.seen.T, origin="lower", extent=extent, cmap="Greens", vmin=0, vmax=1.6, alpha=0.8)
    begin = a.timeline.phase_start("search")
    end = a.timeline.phase_start("form_formation") or a.timeline.flight_end
    for u in a.uavs:
        tr = a.paths[u]
        keep = (tr.t >= (begin or -np.inf)) & (tr.t <= (end or np.inf))
        if np.any(keep):
            ax.plot(tr.p[keep, 0], tr.p[keep, 1], color=colors[u], lw=1.0, label=u)
    if len(truth):
        ax.plot(truth[:, 0], truth[:, 1], "k*", ms=10, label="true objects")
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(
        "Search (%s): %.0f m^2 swept in %s s"
        % (
            a.m.get("search_mode", "?"),
            swept.seen_area_m2,
            "?" if a.m.get("search_duration_s") is None else "%.0f" % a.m["search_duration_s"],
        )
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _time_figures(a, colors):
    """key -> (title, y label, series [(label, color, t, values, style)], horizontal line, its label)."""
    recs = {u: a.data.drones[u] for u in a.uavs}
    distance = []
    for u in a.uavs:
        if u in a.distance_to_estimate:
            distance.append((u, colors[u], a.grid, a.distance_to_estimate[u], "-"))
        radii = [(t, v) for t, v, ok in zip(recs[u].goal_t, recs[u].goal_r, recs[u].goal_valid) if ok]
        if radii:
            t, v = np.array(radii).T
            distance.append(("%s formation radius" % u, colors[u], t, v, "--"))
    return {
        "cost": (
            "Cost of each drone (cf. thesis Fig. 5.7)",
            "cost [-]",
            [(u, colors[u], np.asarray(recs[u].state_t), np.asarray(recs[u].state_cost, float), "-") for u in a.uavs],
            None,
            None,
        ),
        "distance_to_centroid": (
            "Horizontal distance of each drone to its fused centroid (cf. thesis Fig. 5.8)",
            "distance [m]",
            distance,
            None,
            None,
        ),
        "centroid_error": (
            "Error of each drone's fused centroid vs. ground truth",
            "horizontal error [m]",
            [(u, colors[u], t, e, "-") for u, (t, e) in a.centroid_err.items()],
            None,
            None,
        ),
        "formation_error": (
            "Horizontal distance of each drone to its claimed slot",
            "distance to slot [m]",
            [(u, colors[u], a.grid, a.slot_err[u], "-") for u in a.uavs],
            metrics.SLOT_TOLERANCE_M,
            "%.1f m tolerance" % metrics.SLOT_TOLERANCE_M,
        ),
        "pairwise_distance": (
            "Distance between every pair of drones (3D)",
            "distance [m]",
            [(pair, None, a.flight_grid, d, "-") for pair, d in sorted(a.pairs.items())],
            a.safety_distance,
            "safety distance %.2f m" % a.safety_distance,
        ),
    }


def _time_figure(plt, timeline, title, ylabel, series, hline, hline_label):
    """One line per series with the phase lines; None when no series has a finite value."""
    series = [s for s in series if len(s[2]) and np.any(np.isfinite(s[3]))]
    if not series:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for label, color, t, v, style in series:
        ax.plot(t, v, style, color=color, label=label, lw=1.2)
    if hline is not None:
        ax.axhline(hline, color="k", lw=1.5, label=hline_label)
    if timeline.command is not None:
        ax.axvline(timeline.command, color="k", ls="--", lw=1.0, label="form-formation command")
    if timeline.hold_start is not None:
        ax.axvline(timeline.hold_start, color="g", ls=":", lw=1.2, label="hold start")
    if timeline.hold_end is not None:
        ax.axvline(timeline.hold_end, color="r", ls=":", lw=1.2, label="hold end")
    ax.set_xlabel("sim time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return fig
