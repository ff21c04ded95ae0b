"""Mission report from a rosbag alone: `report BAG OUT [--safety-distance X]` writes report.md, PNGs, metrics.json.

The bag holds the drones' odometry, detections, fused estimates, goals, motion states, claims and references, the
stub simulator's ground truth and the mission runner's JSON events (`/mission/events`). This module turns the bag
into time series, hands them to `perception_formation.tools.metrics` and draws the thesis' figures (Fig. 5.5-5.8,
Tables 5.1-5.4) plus the ground-truth ones (centroid error, formation error, pairwise distances).
"""

import argparse
import json
import math
import os
import re
import sys

import numpy as np

from perception_formation.safety_area import SafetyArea
from perception_formation.tools import metrics

#: Safety distance [m] when neither the command line nor the start event gives one.
DEFAULT_SAFETY_DISTANCE = 1.5

#: Per-drone topics: suffix -> kind.
DRONE_TOPICS = {
    "odometry/odom_main": "odom",
    "estimation_manager/odom_main": "odom",
    "blob_det/detections": "detections",
    "sens_fuse/estimate": "estimate",
    "sens_fuse/goal": "goal",
    "motion_optimizer/state": "state",
    "motion_optimizer/claim": "claim",
    "motion_optimizer/reference": "reference",
}
_DRONE_TOPIC_RE = re.compile(r"^/([^/]+)/(%s)$" % "|".join(re.escape(k) for k in DRONE_TOPICS))

EVENTS_TOPIC = "/mission/events"
TRUTH_OBJECTS_TOPIC = "/stub_sim/ground_truth/objects"
TRUTH_WORLD_TOPIC = "/stub_sim/ground_truth/world"
COLLISIONS_TOPIC = "/stub_sim/collisions"
RTF_TOPIC = "/stub_sim/real_time_factor"

GLOBAL_TOPICS = (EVENTS_TOPIC, TRUTH_OBJECTS_TOPIC, TRUTH_WORLD_TOPIC, COLLISIONS_TOPIC, RTF_TOPIC)

#: Marker namespace of the simulator's objects that no colour class accepts.
UNDETECTABLE_NS = "undetectable"

COV_LABELS = ("x", "y", "z", "vx", "vy", "vz")


# -- reading the bag --------------------------------------------------------------------------------------------


class DroneRecord:
    """Everything one drone published, as lists of plain values (times in sim seconds)."""

    def __init__(self):
        self.odom_t, self.odom_p = [], []
        self.det_t, self.det_count, self.det_points, self.det_colors = [], [], [], []
        self.est_t, self.est_p, self.est_cov, self.est_valid = [], [], [], []
        self.goal_t, self.goal_c, self.goal_r, self.goal_valid = [], [], [], []
        self.state_t, self.state_cost, self.state_mode = [], [], []
        self.claim_t, self.claim_slot, self.claim_index = [], [], []
        self.ref_receive_t, self.ref_stamp, self.ref_p, self.ref_frame = [], [], [], []


class BagData:
    """The bag's content grouped by drone, plus events, ground truth and collisions."""

    def __init__(self):
        self.drones = {}
        self.events = []
        self.truth_objects = None
        self.world = {}
        self.collisions = []
        self.last_rtf = None
        self.bag_start = None
        self.bag_end = None

    def drone(self, name):
        if name not in self.drones:
            self.drones[name] = DroneRecord()
        return self.drones[name]


def _stamp_or(header, fallback):
    """Header stamp [s], or the bag time when the stamp is zero."""
    s = header.stamp.to_sec()
    return s if s > 0 else fallback


def _xyz(point):
    return [point.x, point.y, point.z]


def _marker_objects(msg):
    """Detectable objects of the simulator's ground-truth MarkerArray (namespace = colour class)."""
    return [
        {"color": mk.ns, "position": _xyz(mk.pose.position)} for mk in msg.markers if mk.ns and mk.ns != UNDETECTABLE_NS
    ]


def _world_objects(world):
    """Detectable objects of the simulator's world description (objects with a colour class)."""
    return [
        {"color": o["color_class"], "position": list(o["position"])}
        for o in world.get("objects", [])
        if isinstance(o, dict) and o.get("color_class") and "position" in o
    ]


def read_bag(path):
    """Read every known topic of a mission bag into a BagData."""
    import rosbag

    data = BagData()
    with rosbag.Bag(path) as bag:
        data.bag_start, data.bag_end = bag.get_start_time(), bag.get_end_time()
        topics = [
            name
            for name in bag.get_type_and_topic_info().topics
            if _DRONE_TOPIC_RE.match(name) or name in GLOBAL_TOPICS
        ]
        for topic, msg, t in bag.read_messages(topics=topics):
            bag_t = t.to_sec()
            m = _DRONE_TOPIC_RE.match(topic)
            if m:
                _add_drone_message(data.drone(m.group(1)), m.group(1), DRONE_TOPICS[m.group(2)], msg, bag_t)
            elif topic == EVENTS_TOPIC:
                try:
                    event = json.loads(msg.data)
                except ValueError:
                    continue
                if isinstance(event, dict):
                    event["_bag_time"] = bag_t
                    data.events.append(event)
            elif topic == TRUTH_OBJECTS_TOPIC:
                data.truth_objects = _marker_objects(msg)
            elif topic == TRUTH_WORLD_TOPIC:
                try:
                    data.world = json.loads(msg.data)
                except ValueError:
                    continue
            elif topic == RTF_TOPIC:
                data.last_rtf = msg.data
            elif topic == COLLISIONS_TOPIC:
                try:
                    data.collisions.append(json.loads(msg.data))
                except ValueError:
                    data.collisions.append({"raw": msg.data})
    return data


def _add_drone_message(rec, uav, kind, msg, bag_t):
    if kind == "odom":
        rec.odom_t.append(_stamp_or(msg.header, bag_t))
        rec.odom_p.append(_xyz(msg.pose.pose.position))
    elif kind == "detections":
        rec.det_t.append(_stamp_or(msg.header, bag_t))
        rec.det_count.append(len(msg.detections))
        for d in msg.detections:
            rec.det_points.append(_xyz(d.position))
            rec.det_colors.append(d.color)
    elif kind == "estimate":
        if msg.uav_name and msg.uav_name != uav:
            return  # only the drone's own estimate counts
        rec.est_t.append(_stamp_or(msg.header, bag_t))
        rec.est_p.append(_xyz(msg.position))
        rec.est_cov.append(list(msg.covariance))
        rec.est_valid.append(bool(msg.valid))
    elif kind == "goal":
        rec.goal_t.append(_stamp_or(msg.header, bag_t))
        rec.goal_c.append(_xyz(msg.centroid))
        rec.goal_r.append(msg.formation_radius)
        rec.goal_valid.append(bool(msg.valid))
    elif kind == "state":
        rec.state_t.append(_stamp_or(msg.header, bag_t))
        rec.state_cost.append(msg.cost)
        rec.state_mode.append(msg.mode)
    elif kind == "claim":
        rec.claim_t.append(_stamp_or(msg.header, bag_t))
        rec.claim_slot.append(_xyz(msg.slot_position))
        rec.claim_index.append(msg.slot_index)
    elif kind == "reference":
        rec.ref_receive_t.append(bag_t)
        rec.ref_stamp.append(msg.header.stamp.to_sec())
        rec.ref_p.append(_xyz(msg.reference.position))
        rec.ref_frame.append(msg.header.frame_id)


# -- mission timeline ----------------------------------------------------------------------------------------


class Timeline:
    """Phases and key instants of the mission from its events (with fall-backs when events are missing)."""

    def __init__(self, data):
        self.start = next((e for e in data.events if e.get("event") == "start"), {})
        self.result = next((e for e in reversed(data.events) if e.get("event") == "result"), {})
        self.phases = [(e.get("phase"), float(e["time"])) for e in data.events if e.get("event") == "phase"]
        self.bag_start, self.bag_end = data.bag_start, data.bag_end

        self.command, self.command_source = self._event_time(data, "form_formation_command"), "event"
        if self.command is None:
            self.command, self.command_source = self.phase_start("form_formation"), "phase form_formation"
        if self.command is None:
            self.command, self.command_source = _first_mode_switch(data), "first MotionState in form-formation mode"
        if self.command is None:
            self.command_source = "none"

        self.hold_start = self._event_time(data, "hold_start")
        self.hold_end = self._event_time(data, "hold_end")
        if self.hold_start is None:
            self.hold_start = self.phase_start("hold")
        if self.hold_end is None and self.hold_start is not None:
            self.hold_end = self.phase_end("hold")

        search = self.phase_start("search")
        self.detection_reference = search if search is not None else self.bag_start
        self.detection_reference_name = "search phase start" if search is not None else "bag start (no search phase)"
        self.flight_start = search
        self.flight_end = self.phase_start("land")

    @staticmethod
    def _event_time(data, name):
        times = [float(e["time"]) for e in data.events if e.get("event") == name and "time" in e]
        return times[0] if times else None

    def phase_start(self, name):
        return next((t for p, t in self.phases if p == name), None)

    def phase_end(self, name):
        """Start of the phase after `name`, or the bag end."""
        for i, (p, _) in enumerate(self.phases):
            if p == name:
                return self.phases[i + 1][1] if i + 1 < len(self.phases) else self.bag_end
        return None


def _first_mode_switch(data):
    times = [t for rec in data.drones.values() for t, m in zip(rec.state_t, rec.state_mode) if m == 1]
    return min(times) if times else None


def _safety_area(start, world):
    """SafetyArea from the start event, the simulator's world description or the world file; None without any."""
    area = start.get("safety_area") or world.get("safety_area")
    try:
        if isinstance(area, dict) and "polygon" in area:
            lo = area.get("min_z", area.get("min_height"))
            hi = area.get("max_z", area.get("max_height"))
            return SafetyArea(area["polygon"], float(lo), float(hi))
        if start.get("world_file") and os.path.exists(start["world_file"]):
            from perception_formation.sim.world import load_world

            return load_world(start["world_file"]).safety_area
    except (ValueError, TypeError, KeyError):
        return None
    return None


def _true_objects(data, start):
    """(objects, source): the detectable objects from the start event, else the simulator's ground truth."""
    objects = start.get("detectable_objects")
    if objects:
        return objects, "start event"
    if _world_objects(data.world):
        return _world_objects(data.world), TRUTH_WORLD_TOPIC
    if data.truth_objects:
        return data.truth_objects, TRUTH_OBJECTS_TOPIC
    return [], "none"


# -- metrics ---------------------------------------------------------------------------------------------------


class Analysis:
    """All metrics and the series the figures draw."""

    def __init__(self, data, safety_distance=None):
        self.data = data
        self.timeline = tl = Timeline(data)
        start = tl.start
        listed = start.get("uavs") or data.world.get("uav_names") or []
        names = [u for u in listed if u in data.drones] or sorted(n for n, r in data.drones.items() if r.odom_t)
        self.uavs = names
        self.safety_distance = (
            safety_distance
            if safety_distance is not None
            else float(start.get("safety_distance", DEFAULT_SAFETY_DISTANCE))
        )
        self.safety_area = _safety_area(start, data.world)
        self.true_objects, self.truth_source = _true_objects(data, start)
        if start.get("true_centroid") is not None:
            self.true_centroid = [float(v) for v in start["true_centroid"][:2]]
        else:
            self.true_centroid = metrics.mean_point([o["position"] for o in self.true_objects])

        recs = {u: data.drones[u] for u in names}
        self.paths = {u: metrics.Track(r.odom_t, r.odom_p) for u, r in recs.items()}
        self.valid_est = {}
        for u, r in recs.items():
            idx = [i for i, v in enumerate(r.est_valid) if v]
            self.valid_est[u] = idx
        self.est_tracks = {
            u: metrics.Track([recs[u].est_t[i] for i in idx], [recs[u].est_p[i] for i in idx])
            for u, idx in self.valid_est.items()
        }
        self.slot_tracks = {
            u: metrics.Track(
                [t for t, i in zip(r.claim_t, r.claim_index) if i >= 0],
                [p for p, i in zip(r.claim_slot, r.claim_index) if i >= 0],
            )
            for u, r in recs.items()
        }
        self.grid = metrics.time_grid(list(self.paths.values()))
        self.m = self._compute(recs)

    def _compute(self, recs):
        tl, grid = self.timeline, self.grid
        m = {
            "uavs": self.uavs,
            "world": tl.start.get("world"),
            "seed": tl.start.get("seed"),
            "mission_success": tl.result.get("mission_success"),
            "result_reason": tl.result.get("reason"),
            "true_centroid": self.true_centroid,
            "truth_source": self.truth_source,
        }

        finals = {u: recs[u].est_p[idx[-1]] for u, idx in self.valid_est.items() if idx}
        m["estimated_centroid"] = metrics.mean_point(list(finals.values()))
        m["centroid_error_m"] = metrics.planar_error(m["estimated_centroid"], self.true_centroid)

        det_t = [t for r in recs.values() for t in r.det_t]
        det_n = [n for r in recs.values() for n in r.det_count]
        m["time_to_first_detection_s"] = metrics.first_detection_time(det_t, det_n, tl.detection_reference)
        m["time_to_first_detection_from"] = tl.detection_reference_name

        self.slot_err = {u: metrics.slot_errors(self.paths[u], self.slot_tracks[u], grid) for u in self.uavs}
        m["form_formation_command_time_s"] = tl.command
        m["form_formation_command_source"] = tl.command_source
        m["time_to_formation_s"] = metrics.time_to_formation(grid, self.slot_err, tl.command)
        m["hold_window_s"] = [tl.hold_start, tl.hold_end]
        m["formation_rms_error_m"] = metrics.rms_in_window(grid, self.slot_err, tl.hold_start, tl.hold_end)

        flight_grid = metrics.time_grid(list(self.paths.values()), tl.flight_start, tl.flight_end)
        self.flight_grid = flight_grid
        self.pairs = metrics.pairwise_distances(self.paths, flight_grid)
        d_min, pair, t_min = metrics.min_pairwise_distance(self.pairs, flight_grid)
        m["min_pairwise_distance_m"] = d_min
        m["min_pairwise_pair"] = pair
        m["min_pairwise_time_s"] = t_min
        m["min_pairwise_window"] = "search phase start .. land phase start" if tl.flight_start else "whole bag"
        m["safety_distance_m"] = self.safety_distance

        refs = [p for r in recs.values() for p in r.ref_p]
        m["references_total"] = len(refs)
        m["references_outside_safety_area"], m["nonfinite_references"] = metrics.reference_violations(
            refs, self.safety_area
        )
        traces = [
            metrics.position_covariance_trace(recs[u].est_cov[idx[-1]]) for u, idx in self.valid_est.items() if idx
        ]
        m["fused_position_cov_trace_m2"] = float(np.mean(traces)) if traces else None
        m["achieved_real_time_factor"] = tl.result.get("achieved_real_time_factor", self.data.last_rtf)
        m["wall_duration_s"] = tl.result.get("wall_duration_s")
        m["sim_duration_s"] = tl.result.get("sim_duration_s")
        m["e2e_latency_ms"] = metrics.latency_percentiles_ms(
            [t for r in recs.values() for t in r.ref_receive_t], [s for r in recs.values() for s in r.ref_stamp]
        )
        m["collisions"] = len(self.data.collisions)
        m["collision_events"] = self.data.collisions

        self.centroid_err = {}
        if self.true_centroid is not None:
            for u in self.uavs:
                tr = self.est_tracks[u]
                self.centroid_err[u] = (tr.t, metrics.horizontal_distance(tr.p, np.array([self.true_centroid])))
        m["centroid_error_over_time"] = {u: metrics.series_summary(t, e) for u, (t, e) in self.centroid_err.items()}

        per_uav = {}
        for u in self.uavs:
            r, idx = recs[u], self.valid_est[u]
            final_err = self.slot_err[u][np.isfinite(self.slot_err[u])]
            per_uav[u] = {
                "final_slot_error_m": float(final_err[-1]) if len(final_err) else None,
                "final_slot_index": int(r.claim_index[-1]) if r.claim_index else None,
                "detection_frames": len(r.det_t),
                "detection_frames_with_objects": int(sum(1 for n in r.det_count if n > 0)),
                "detections": int(sum(r.det_count)),
                "references": len(r.ref_p),
                "final_estimate": r.est_p[idx[-1]] if idx else None,
                "final_position_cov_trace_m2": metrics.position_covariance_trace(r.est_cov[idx[-1]]) if idx else None,
                "e2e_latency_ms": metrics.latency_percentiles_ms(r.ref_receive_t, r.ref_stamp),
            }
        m["per_uav"] = per_uav
        return m


# -- figures -------------------------------------------------------------------------------------------------------


def _mark_phases(ax, tl):
    """Vertical lines: form-formation command and the hold window."""
    if tl.command is not None:
        ax.axvline(tl.command, color="k", ls="--", lw=1.0, label="form-formation command")
    if tl.hold_start is not None:
        ax.axvline(tl.hold_start, color="g", ls=":", lw=1.2, label="hold start")
    if tl.hold_end is not None:
        ax.axvline(tl.hold_end, color="r", ls=":", lw=1.2, label="hold end")


def _colors(uavs):
    import matplotlib.pyplot as plt

    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {u: cycle[i % len(cycle)] for i, u in enumerate(uavs)}


def _save(fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return name


def _time_figure(a, out, name, title, ylabel, series, hline=None, hline_label=None):
    """One line per entry of `series` = [(label, color, t, values, style)] with the phase lines; None if empty."""
    import matplotlib.pyplot as plt

    series = [s for s in series if len(s[2]) and np.any(np.isfinite(s[3]))]
    if not series:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for label, color, t, v, style in series:
        ax.plot(t, v, style, color=color, label=label, lw=1.2)
    if hline is not None:
        ax.axhline(hline, color="k", lw=1.5, label=hline_label)
    _mark_phases(ax, a.timeline)
    ax.set_xlabel("sim time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return _save(fig, out, name)


def draw_figures(a, out):
    """Every figure as {key: file name}; figures without data are left out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    col = _colors(a.uavs)
    figs = {}
    recs = {u: a.data.drones[u] for u in a.uavs}

    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(111, projection="3d")
    for u in a.uavs:
        p = a.paths[u].p
        if not len(p):
            continue
        step = max(1, len(p) // 2000)
        ax.plot(p[::step, 0], p[::step, 1], p[::step, 2], color=col[u], lw=1.2, label="%s path" % u)
        ax.scatter(*p[0], color=col[u], marker="o", s=40)
        ax.scatter(*p[-1], color=col[u], marker="s", s=40)
        obs = np.asarray(recs[u].det_points, dtype=float).reshape(-1, 3)
        if len(obs):
            obs = obs[:: max(1, len(obs) // 1500)]
            ax.scatter(
                obs[:, 0], obs[:, 1], obs[:, 2], color=col[u], marker=".", s=4, alpha=0.4, label="%s observations" % u
            )
    truth = np.asarray([o["position"] for o in a.true_objects], dtype=float).reshape(-1, 3)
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
    figs["paths"] = _save(fig, out, "paths_3d.png")

    fig, ax = plt.subplots(figsize=(7, 7))
    for u in a.uavs:
        p = a.paths[u].p
        if len(p):
            ax.plot(p[:, 0], p[:, 1], color=col[u], lw=1.0, label=u)
            ax.plot(p[0, 0], p[0, 1], "o", color=col[u])
            ax.plot(p[-1, 0], p[-1, 1], "s", color=col[u])
        s = a.slot_tracks[u].p
        if len(s):
            ax.plot(s[-1, 0], s[-1, 1], "+", color=col[u], ms=14, mew=2)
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
    figs["top_view"] = _save(fig, out, "top_view.png")

    name = _time_figure(
        a,
        out,
        "cost.png",
        "Cost of each drone (cf. thesis Fig. 5.7)",
        "cost [-]",
        [(u, col[u], np.asarray(recs[u].state_t), np.asarray(recs[u].state_cost, float), "-") for u in a.uavs],
    )
    if name:
        figs["cost"] = name

    dist_series = []
    for u in a.uavs:
        if len(a.est_tracks[u]) and len(a.grid):
            d = metrics.horizontal_distance(a.paths[u].interpolate(a.grid), a.est_tracks[u].hold(a.grid))
            dist_series.append((u, col[u], a.grid, d, "-"))
        r = recs[u]
        valid_r = [(t, v) for t, v, ok in zip(r.goal_t, r.goal_r, r.goal_valid) if ok]
        if valid_r:
            dist_series.append(
                (
                    "%s formation radius" % u,
                    col[u],
                    np.array([x[0] for x in valid_r]),
                    np.array([x[1] for x in valid_r]),
                    "--",
                )
            )
    name = _time_figure(
        a,
        out,
        "distance_to_centroid.png",
        "Horizontal distance of each drone to its fused centroid (cf. thesis Fig. 5.8)",
        "distance [m]",
        dist_series,
    )
    if name:
        figs["distance_to_centroid"] = name

    name = _time_figure(
        a,
        out,
        "centroid_error.png",
        "Error of each drone's fused centroid vs. ground truth",
        "horizontal error [m]",
        [(u, col[u], t, e, "-") for u, (t, e) in a.centroid_err.items()],
    )
    if name:
        figs["centroid_error"] = name

    name = _time_figure(
        a,
        out,
        "formation_error.png",
        "Horizontal distance of each drone to its claimed slot",
        "distance to slot [m]",
        [(u, col[u], a.grid, a.slot_err[u], "-") for u in a.uavs],
        hline=metrics.SLOT_TOLERANCE_M,
        hline_label="%.1f m tolerance" % metrics.SLOT_TOLERANCE_M,
    )
    if name:
        figs["formation_error"] = name

    name = _time_figure(
        a,
        out,
        "pairwise_distance.png",
        "Distance between every pair of drones (3D)",
        "distance [m]",
        [(pair, None, a.flight_grid, d, "-") for pair, d in sorted(a.pairs.items())],
        hline=a.safety_distance,
        hline_label="safety distance %.2f m" % a.safety_distance,
    )
    if name:
        figs["pairwise_distance"] = name
    return figs


# -- report ------------------------------------------------------------------------------------------------------


def _fmt(v):
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "%.4g" % v
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, dict):
        return ", ".join("%s %s" % (k, _fmt(x)) for k, x in v.items())
    return str(v)


def covariance_table(cov36):
    """A 6x6 covariance as a markdown table with the state labels."""
    cov = np.asarray(cov36, dtype=float).reshape(6, 6)
    lines = ["| | " + " | ".join(COV_LABELS) + " |", "|---" * 7 + "|"]
    for i, label in enumerate(COV_LABELS):
        lines.append("| **%s** | " % label + " | ".join("%.3g" % v for v in cov[i]) + " |")
    return "\n".join(lines)


SUMMARY_KEYS = (
    "mission_success",
    "result_reason",
    "world",
    "seed",
    "uavs",
    "true_centroid",
    "estimated_centroid",
    "centroid_error_m",
    "time_to_first_detection_s",
    "time_to_first_detection_from",
    "form_formation_command_time_s",
    "time_to_formation_s",
    "hold_window_s",
    "formation_rms_error_m",
    "min_pairwise_distance_m",
    "min_pairwise_pair",
    "min_pairwise_time_s",
    "min_pairwise_window",
    "safety_distance_m",
    "references_total",
    "references_outside_safety_area",
    "nonfinite_references",
    "fused_position_cov_trace_m2",
    "achieved_real_time_factor",
    "wall_duration_s",
    "sim_duration_s",
    "e2e_latency_ms",
    "collisions",
    "truth_source",
)


def write_markdown(a, figs, out):
    m = a.m
    lines = ["# Mission report", ""]
    lines.append(
        "World `%s`, seed %s, drones %s. Mission success: **%s**%s."
        % (
            m["world"],
            m["seed"],
            ", ".join(m["uavs"]),
            _fmt(m["mission_success"]),
            " (%s)" % m["result_reason"] if m.get("result_reason") else "",
        )
    )
    lines += ["", "## Metrics", "", "| metric | value |", "|---|---|"]
    lines += ["| %s | %s |" % (k, _fmt(m.get(k))) for k in SUMMARY_KEYS]
    lines += [
        "",
        "Times are sim time [s]. The time to the first detection is counted from the %s; the formation "
        "error is the horizontal distance from odometry to the slot of the drone's latest claim; the minimum "
        "pairwise distance is over %s." % (m["time_to_first_detection_from"], m["min_pairwise_window"]),
        "",
    ]
    lines += [
        "## Per drone",
        "",
        "| drone | final slot | final slot error [m] | frames with objects / frames | "
        "detections | references | cov trace [m^2] | latency p50/p99 [ms] |",
        "|---" * 8 + "|",
    ]
    for u, d in m["per_uav"].items():
        lat = d["e2e_latency_ms"]
        lines.append(
            "| %s | %s | %s | %d / %d | %d | %d | %s | %s / %s |"
            % (
                u,
                _fmt(d["final_slot_index"]),
                _fmt(d["final_slot_error_m"]),
                d["detection_frames_with_objects"],
                d["detection_frames"],
                d["detections"],
                d["references"],
                _fmt(d["final_position_cov_trace_m2"]),
                _fmt(lat["p50"]),
                _fmt(lat["p99"]),
            )
        )
    titles = [
        ("paths", "Flown paths, start/end points and observations (thesis Fig. 5.5/5.6)"),
        ("top_view", "Top view with slots, objects and safety area"),
        ("cost", "Cost over time (thesis Fig. 5.7)"),
        ("distance_to_centroid", "Distance to the fused centroid (thesis Fig. 5.8)"),
        ("centroid_error", "Centroid error over time (ground truth)"),
        ("formation_error", "Formation error over time (ground truth)"),
        ("pairwise_distance", "Pairwise distances with the safety distance"),
    ]
    lines += ["", "## Figures", ""]
    for key, title in titles:
        if key in figs:
            lines += ["### " + title, "", "![%s](%s)" % (title, figs[key]), ""]
        else:
            lines += ["### " + title, "", "_no data in the bag_", ""]
    lines += [
        "## Fused covariance (thesis Tables 5.1-5.4)",
        "",
        "Own estimate of each drone, state (x, y, z, vx, vy, vz), units m^2, m^2/s, m^2/s^2.",
        "",
    ]
    for u in a.uavs:
        rec, idx = a.data.drones[u], a.valid_est[u]
        if not idx:
            lines += ["### %s" % u, "", "_no valid estimate_", ""]
            continue
        for label, i in (("first valid", idx[0]), ("final", idx[-1])):
            lines += [
                "### %s, %s estimate (t = %.2f s)" % (u, label, rec.est_t[i]),
                "",
                covariance_table(rec.est_cov[i]),
                "",
            ]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def _json_clean(v):
    if isinstance(v, dict):
        return {str(k): _json_clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_clean(x) for x in v]
    if isinstance(v, (np.floating, float)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def generate(bag_path, out, safety_distance=None):
    """Read the bag, write report.md, the PNGs and metrics.json into `out`; returns the metrics dict."""
    data = read_bag(bag_path)
    if not any(r.odom_t for r in data.drones.values()):
        raise ValueError(
            "bag %s has no drone odometry (/<uav>/odometry/odom_main or estimation_manager/odom_main)" % bag_path
        )
    os.makedirs(out, exist_ok=True)
    a = Analysis(data, safety_distance)
    figs = draw_figures(a, out)
    a.m["figures"] = sorted(figs.values())
    metrics_json = _json_clean(a.m)
    with open(os.path.join(out, "metrics.json"), "w") as f:
        json.dump(metrics_json, f, indent=2, sort_keys=True)
    write_markdown(a, figs, out)
    return metrics_json


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="rosbag of a mission")
    parser.add_argument("out", help="output folder (created)")
    parser.add_argument(
        "--safety-distance",
        type=float,
        default=None,
        help="[m] line in the pairwise figure (default: start event, else %.1f)" % DEFAULT_SAFETY_DISTANCE,
    )
    args = parser.parse_args(argv)
    from rosbag import ROSBagException

    try:
        generate(args.bag, args.out, args.safety_distance)
    except (OSError, ValueError, ROSBagException) as err:
        print("report: %s" % err, file=sys.stderr)
        return 1
    print("report: %s" % os.path.join(args.out, "report.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
