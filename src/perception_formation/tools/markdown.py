"""The report's markdown: the metrics table, the per-drone table, the figures and the fused covariance tables.

Written from an `analysis.Analysis` and the figures actually drawn; a value the bag cannot give shows as "n/a",
a figure without data as a note, so a missing topic is visible in the report instead of a made-up number.
"""

import os

import numpy as np

from perception_formation.tools.analysis import TRUTH_KEYS
from perception_formation.tools.figures import FIGURES

COV_LABELS = ("x", "y", "z", "vx", "vy", "vz")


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
    "drones_died",
    "world",
    "seed",
    "uavs",
    "true_centroid",
    "estimated_centroid",
    "centroid_error_m",
    "time_to_first_detection_s",
    "time_to_first_detection_from",
    "search_mode",
    "search_duration_s",
    "time_to_all_detected_s",
    "searched_area_m2",
    "coverage_fraction",
    "coverage_region_area_m2",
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
    "information_age_ms",
    "collisions",
    "truth_source",
)


def write_markdown(a, figs, out):
    """report.md in `out`; `figs` = {figure key: file name} of the figures drawn."""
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
    if m.get("drones_died", "none") != "none":
        lines[-1] += " Drones that died (their stack fell silent): %s." % m["drones_died"]
    lines += ["", "## Metrics", "", "| metric | value |", "|---|---|"]
    lines += ["| %s | %s |" % (k, _fmt(m.get(k))) for k in SUMMARY_KEYS]
    lines += [
        "",
        "Times are sim time [s]. The time to the first detection is counted from the %s; the formation "
        "error is the horizontal distance from odometry to the slot of the drone's latest claim; the minimum "
        "pairwise distance is over %s. These are the drones' own view: odometry, estimates and claims in each "
        "drone's estimated frame." % (m["time_to_first_detection_from"], m["min_pairwise_window"]),
        "",
        "## Against ground truth",
        "",
        "Localisation error of the simulator: %s." % _fmt(m.get("localisation") or "none announced"),
        "",
        "| metric | value |",
        "|---|---|",
    ]
    lines += ["| %s | %s |" % (k, _fmt(m.get(k))) for k in TRUTH_KEYS]
    lines += [
        "",
        "From the simulator's true drone poses: a drone's localisation bias is its odometry less its true "
        "position; its last centroid estimate less its bias is the centroid in the true frame; its formation "
        "error is the horizontal distance of its true position to its slot placed around the true centroid (the "
        "slot's offset from its own goal); duplicates are objects of a drone's merged map (SensFuse's "
        "num_objects) beyond the true ones, largest during the hold or at its last estimate.",
        "",
    ]
    lines += [
        "## Per drone",
        "",
        "| drone | final slot | final slot error [m] | frames with objects / frames | "
        "detections | references | cov trace [m^2] | information age p50/p99 [ms] |",
        "|---" * 8 + "|",
    ]
    for u, d in m["per_uav"].items():
        lat = d["information_age_ms"]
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
    lines += ["", "## Pipeline latency", ""]
    lines += [
        "From a camera image with detections to the first message of each stage that carries it (cumulative, "
        "all drones; sim time), for the images after each drone's first goal. The images before it wait for "
        "SensFuse to confirm a first object (confirm_hits over confirm_time): that is the acquisition, listed "
        "below, and the last column counts them in. The information age above instead runs from the newest image "
        "a reference rests on, which grows while nothing new is in view.",
        "",
        "| stage | p50 [ms] | p99 [ms] | images | p99 with the acquisition [ms] |",
        "|---|---|---|---|---|",
    ]
    with_acquisition = m.get("pipeline_latency_ms_with_acquisition", {})
    for stage, lat in m["pipeline_latency_ms"].items():
        every = with_acquisition.get(stage, {}).get("p99")
        lines.append(
            "| %s | %s | %s | %d | %s |" % (stage, _fmt(lat["p50"]), _fmt(lat["p99"]), lat["count"], _fmt(every))
        )
    acquisition = m.get("acquisition_s") or {}
    lines += [
        "",
        "Acquisition (first image with objects -> first goal): %s"
        % ", ".join("%s %s s" % (u, _fmt(v)) for u, v in sorted(acquisition.items()))
        if acquisition
        else "Acquisition: none",
    ]
    lines += ["", "## Figures", ""]
    for key, _, title in FIGURES:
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
