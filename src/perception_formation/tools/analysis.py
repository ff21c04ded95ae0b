"""The mission's analysis: phases from the events, and every metric and series of the report, from a BagData.

Bag data in (see `bag`), numbers out: the formulas live in `metrics`, this module chooses what they are applied
to (which drones, which time window, which ground truth) and names the results as metrics.json has them.
"""

import os

import numpy as np

from perception_formation.safety_area import SafetyArea
from perception_formation.tools import metrics, search_metrics, truth_metrics
from perception_formation.tools.bag import TRUTH_OBJECTS_TOPIC, TRUTH_WORLD_TOPIC, world_objects

#: Safety distance [m] when neither the command line nor the start event gives one.
DEFAULT_SAFETY_DISTANCE = 1.5
#: [s] a drone that died and whose odometry ended this long before the others' is left out of the common time grids
DEAD_TRACK_S = 5.0

#: MotionState.MODE_FORM_FORMATION (msg/MotionState.msg), without importing the built message.
MODE_FORM_FORMATION = 1


class Timeline:
    """Phases and key instants of the mission from its events (with fall-backs when events are missing)."""

    def __init__(self, data):
        self.start = next((e for e in data.events if e.get("event") == "start"), {})
        self.result = next((e for e in reversed(data.events) if e.get("event") == "result"), {})
        self.phases = [(e.get("phase"), float(e["time"])) for e in data.events if e.get("event") == "phase"]
        self.deaths = [(e.get("uav"), float(e["time"])) for e in data.events if e.get("event") == "drone_died"]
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
    times = [t for rec in data.drones.values() for t, m in zip(rec.state_t, rec.state_mode) if m == MODE_FORM_FORMATION]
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
    if world_objects(data.world):
        return world_objects(data.world), TRUTH_WORLD_TOPIC
    if data.truth_objects:
        return data.truth_objects, TRUTH_OBJECTS_TOPIC
    return [], "none"


#: The metrics judged against ground truth (Analysis._truth_metrics); the odometry-based ones keep their names.
TRUTH_KEYS = (
    "ground_truth_poses",
    "localisation_bias_m",
    "estimated_centroid_truth",
    "centroid_error_truth_m",
    "centroid_error_truth_max_m",
    "centroid_error_truth_per_uav_m",
    "duplicate_objects",
    "merged_map_objects",
    "time_to_formation_truth_s",
    "formation_rms_error_truth_m",
    "min_pairwise_distance_truth_m",
    "min_pairwise_truth_pair",
)


def _truth_tracks(data, order, uavs):
    """{drone: Track of its true positions} from the recorded truth poses, whose entries follow `order` (the
    simulator's drones); messages of another length are skipped; {} without any."""
    rows = [(t, poses) for t, poses in zip(data.truth_pose_t, data.truth_pose_p) if len(poses) == len(order) > 0]
    if not rows:
        return {}
    t = [row[0] for row in rows]
    p = np.array([row[1] for row in rows], dtype=float)  # (n, drones, 3)
    return {u: metrics.Track(t, p[:, order.index(u), :]) for u in uavs if u in order}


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
        self.grid = metrics.time_grid(list(self.flying_paths().values()))
        self.m = self._compute(recs)

    def flying_paths(self):
        """The odometry paths of every drone but one the mission saw die whose odometry ended before the others'
        (a dead drone's short track would cut the common time grid of the formation and separation measures to the
        time of its death)."""
        ends = [p.t[-1] for p in self.paths.values() if len(p)]
        if not ends:
            return dict(self.paths)
        dead = {u for u, _ in self.timeline.deaths}
        last = max(ends)
        return {
            u: p for u, p in self.paths.items() if not (u in dead and (not len(p) or p.t[-1] < last - DEAD_TRACK_S))
        }

    def formation_members(self, errors, tl):
        """The slot errors of the drones in the formation: all but those the mission saw die before the
        form-formation command that claimed no slot after it (a failed drone must not hold up the measures; a drone
        wrongly thought dead under load that claims again still counts)."""
        if tl.command is None:
            return errors
        gone = {u for u, t in tl.deaths if t <= tl.command}
        gone = {u for u in gone if not (len(self.slot_tracks[u]) and self.slot_tracks[u].t[-1] >= tl.command)}
        return {u: e for u, e in errors.items() if u not in gone}

    def _search_metrics(self, recs):
        """The search phase (search to form_formation): its mode and duration, time until every true object was
        detected, the area the cameras swept (both modes), and in coverage mode the drones' own coverage."""
        tl = self.timeline
        begin = tl.phase_start("search")
        end = tl.phase_start("form_formation") or tl.flight_end or tl.bag_end
        mode = next((e.get("mode") for e in self.data.events if e.get("event") == "search_start"), None)
        det_t = np.concatenate([np.repeat(r.det_t, r.det_count) for r in recs.values()] or [np.zeros(0)])
        det_p = [p for r in recs.values() for p in r.det_points]
        self.swept = search_metrics.swept_map(list(self.paths.values()), begin, end)
        discs = [(e["center"], float(e["radius"])) for e in self.data.events if e.get("event") == "coverage_region"]
        self.coverage_union = search_metrics.union_of_summaries(
            [s for r in recs.values() for s in r.cov_summaries], discs
        )
        finals = [r.cov_fraction[-1] for r in recs.values() if r.cov_fraction]
        areas = [r.cov_region_area[-1] for r in recs.values() if r.cov_region_area]
        return {
            "search_mode": mode or "circle",
            "search_duration_s": None if begin is None or tl.phase_start("form_formation") is None else end - begin,
            "time_to_all_detected_s": search_metrics.time_to_all_detected(
                [o["position"] for o in self.true_objects], det_t, det_p, begin
            ),
            "searched_area_m2": None if self.swept is None else self.swept.seen_area_m2,
            "coverage_fraction": max(finals) if finals else None,
            "coverage_region_area_m2": max(areas) if areas else None,
            "coverage_seen_area_m2": None if self.coverage_union is None else self.coverage_union.seen_area_m2,
        }

    def _truth_metrics(self, recs):
        """The figures judged against the simulator's true poses (formulas in truth_metrics): the drones' centroid
        estimates taken into the true frame, the formation error and the distances of their true positions, and the
        duplicate objects of their merged maps (from the estimates alone). None where the bag cannot give them."""
        tl = self.timeline
        order = self.data.world.get("uav_names") or tl.start.get("uavs") or []
        self.truth_paths = _truth_tracks(self.data, order, self.uavs)
        out = dict.fromkeys(TRUTH_KEYS)
        out["ground_truth_poses"] = "recorded" if self.truth_paths else "not recorded"
        out["duplicate_objects"], out["merged_map_objects"] = self._duplicates(recs)
        if not self.truth_paths:
            return out
        bias = {u: truth_metrics.bias_track(self.paths[u], self.truth_paths[u]) for u in self.truth_paths}
        out["localisation_bias_m"] = {u: float(np.linalg.norm(np.mean(b.p, axis=0))) for u, b in bias.items() if len(b)}
        per_uav, finals = {}, []
        for u, idx in self.valid_est.items():
            if idx and u in bias:
                t = recs[u].est_t[idx[-1]]
                point = truth_metrics.in_true_frame([recs[u].est_p[idx[-1]]], [t], bias[u])[0]
                finals.append(point)
                per_uav[u] = metrics.planar_error(point, self.true_centroid)
        out["estimated_centroid_truth"] = metrics.mean_point(finals)
        out["centroid_error_truth_m"] = metrics.planar_error(out["estimated_centroid_truth"], self.true_centroid)
        out["centroid_error_truth_per_uav_m"] = per_uav
        errors = [e for e in per_uav.values() if e is not None]
        out["centroid_error_truth_max_m"] = max(errors) if errors else None
        if self.true_centroid is not None:
            grid = metrics.time_grid(list(self.truth_paths.values()))
            goals = {
                u: metrics.Track(
                    [t for t, v in zip(r.goal_t, r.goal_valid) if v], [c for c, v in zip(r.goal_c, r.goal_valid) if v]
                )
                for u, r in recs.items()
            }
            self.truth_slot_err = {
                u: truth_metrics.ideal_slot_errors(path, self.slot_tracks[u], goals[u], self.true_centroid, grid)
                for u, path in self.truth_paths.items()
            }
            members = self.formation_members(self.truth_slot_err, tl)
            out["time_to_formation_truth_s"] = metrics.time_to_formation(grid, members, tl.command)
            out["formation_rms_error_truth_m"] = metrics.rms_in_window(grid, members, tl.hold_start, tl.hold_end)
        flight_grid = metrics.time_grid(list(self.truth_paths.values()), tl.flight_start, tl.flight_end)
        pairs = metrics.pairwise_distances(self.truth_paths, flight_grid)
        d_min, pair, _ = metrics.min_pairwise_distance(pairs, flight_grid)
        out["min_pairwise_distance_truth_m"], out["min_pairwise_truth_pair"] = d_min, pair
        return out

    def _duplicates(self, recs):
        """(objects beyond the true ones in the largest merged map a drone had during the hold or at its last
        estimate, {drone: objects of its last merged map}); the first is None without true objects or estimates."""
        tl, sizes, finals = self.timeline, [], {}
        for u, idx in self.valid_est.items():
            r = recs[u]
            if not idx:
                continue
            finals[u] = r.est_num_objects[idx[-1]]
            sizes.append(finals[u])
            if tl.hold_start is not None and tl.hold_end is not None:
                sizes += [r.est_num_objects[i] for i in idx if tl.hold_start <= r.est_t[i] <= tl.hold_end]
        if not self.true_objects:
            return None, finals
        return truth_metrics.duplicate_objects(sizes, len(self.true_objects)), finals

    def _compute(self, recs):
        tl, grid = self.timeline, self.grid
        m = {
            "uavs": self.uavs,
            "world": tl.start.get("world"),
            "seed": tl.start.get("seed"),
            "mission_success": tl.result.get("mission_success"),
            "result_reason": tl.result.get("reason"),
            "drones_died": ", ".join("%s at t=%.1f s" % death for death in tl.deaths) or "none",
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
        members = self.formation_members(self.slot_err, tl)
        m["formation_members"] = sorted(members)
        m["time_to_formation_s"] = metrics.time_to_formation(grid, members, tl.command)
        m["hold_window_s"] = [tl.hold_start, tl.hold_end]
        m["formation_rms_error_m"] = metrics.rms_in_window(grid, members, tl.hold_start, tl.hold_end)

        flying = self.flying_paths()
        flight_grid = metrics.time_grid(list(flying.values()), tl.flight_start, tl.flight_end)
        self.flight_grid = flight_grid
        self.pairs = metrics.pairwise_distances(flying, flight_grid)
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
        m["information_age_ms"] = metrics.latency_percentiles_ms(
            [t for r in recs.values() for t in r.ref_receive_t], [s for r in recs.values() for s in r.ref_stamp]
        )
        inputs = {u: _pipeline_inputs(recs[u]) for u in self.uavs}
        split = {u: metrics.acquisition_split(images, *stages["goal"]) for u, (images, stages) in inputs.items()}
        delays = {u: metrics.pipeline_delays(split[u][0], inputs[u][1]) for u in self.uavs}
        m["pipeline_latency_ms"] = metrics.pooled_latency_ms(delays.values())
        m["pipeline_latency_ms_with_acquisition"] = metrics.pooled_latency_ms(
            metrics.pipeline_delays(*inputs[u]) for u in self.uavs
        )
        m["acquisition_s"] = {u: split[u][1] for u in self.uavs}
        m.update(self._search_metrics(recs))
        m["localisation"] = tl.start.get("localisation")
        m.update(self._truth_metrics(recs))
        m["collisions"] = len(self.data.collisions)
        m["collision_events"] = self.data.collisions

        self.centroid_err = {}
        if self.true_centroid is not None:
            for u in self.uavs:
                tr = self.est_tracks[u]
                self.centroid_err[u] = (tr.t, metrics.horizontal_distance(tr.p, np.array([self.true_centroid])))
        m["centroid_error_over_time"] = {u: metrics.series_summary(t, e) for u, (t, e) in self.centroid_err.items()}
        self.distance_to_estimate = {
            u: metrics.horizontal_distance(self.paths[u].interpolate(grid), self.est_tracks[u].hold(grid))
            for u in self.uavs
            if len(self.est_tracks[u]) and len(grid)
        }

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
                "information_age_ms": metrics.latency_percentiles_ms(r.ref_receive_t, r.ref_stamp),
                "pipeline_latency_ms": {k: metrics.percentiles_ms(v) for k, v in delays[u].items()},
            }
        m["per_uav"] = per_uav
        return m


def _pipeline_inputs(r):
    """metrics.pipeline_delays' arguments from one drone's record: its images with objects and each stage."""
    images = [t for t, n in zip(r.det_t, r.det_count) if n > 0]
    stages = {
        "detection": (r.det_t, r.det_receive_t),
        "estimate": _valid(r.est_t, r.est_receive_t, r.est_valid),
        "goal": _valid(r.goal_t, r.goal_receive_t, r.goal_valid),
        "reference": (r.ref_stamp, r.ref_receive_t),
    }
    return images, stages


def _valid(stamps, receive, valid):
    """(stamps, receive times) of the valid messages only: an invalid estimate or goal is stamped now and carries
    no image."""
    keep = [i for i, v in enumerate(valid) if v]
    return [stamps[i] for i in keep], [receive[i] for i in keep]
