"""The report generator on a synthetic mission bag whose metrics are known in closed form.

Two drones, sim time from T0: takeoff 0-5 s, search 5-20 s (uav2 passes uav1 at 2.0 m at t = 10 s), form-formation
command at 20 s, both fly 10 m straight to their slots in 10 s (within 0.5 m at 29.5 s), hold 40-50 s with
uav1 0.1 m and uav2 0.2 m off their slots, land at 50 s.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
rospy = pytest.importorskip("rospy")

from mrs_msgs.msg import ReferenceStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from perception_formation.msg import (  # noqa: E402
    CentroidEstimate,
    Detection,
    DetectionArray,
    FormationClaim,
    FormationGoal,
    MotionState,
)
from perception_formation.tools import report  # noqa: E402

T0 = 100.0
TRUE_CENTROID = [1.0, 2.0]
OBJECTS = [{"color": "red", "position": [0.0, 1.0, 0.1]}, {"color": "blue", "position": [2.0, 3.0, 0.1]}]
SLOTS = {"uav1": [4.0, 2.0, 3.0], "uav2": [-2.0, 2.0, 3.0]}
WAYPOINTS = {
    "uav1": [
        (0, [4, -8, 0]),
        (5, [4, -8, 3]),
        (20, [4, -8, 3]),
        (30, [4, 2, 3]),
        (35, [4, 2, 3]),
        (36, [4.1, 2, 3]),
        (55, [4.1, 2, 3]),
        (60, [4.1, 2, 0.2]),
    ],
    "uav2": [
        (0, [3, -8, 0]),
        (5, [-2, -8, 3]),
        (10, [2, -8, 3]),
        (12, [-2, -8, 3]),
        (20, [-2, 12, 3]),
        (30, [-2, 2, 3]),
        (35, [-2, 2, 3]),
        (36, [-2, 2.2, 3]),
        (55, [-2, 2.2, 3]),
        (60, [-2, 2.2, 0.2]),
    ],
}
FINAL_ESTIMATE = {"uav1": [1.1, 2.0, 0.1], "uav2": [1.0, 1.9, 0.1]}
FINAL_COV_DIAG = {"uav1": [0.04, 0.04, 0.09, 1, 1, 1], "uav2": [0.02, 0.02, 0.06, 1, 1, 1]}
LATENCY = {"uav1": 0.08, "uav2": 0.12}


def _pos(uav, t):
    wp = WAYPOINTS[uav]
    ts = [w[0] for w in wp]
    return [float(np.interp(t, ts, [w[1][k] for w in wp])) for k in range(3)]


def _stamp(t):
    return rospy.Time.from_sec(T0 + t)


def _event(bag, t, **fields):
    bag.write("/mission/events", String(data=json.dumps(fields)), _stamp(t))


def _times(rate, start=0.0, end=60.0):
    return np.round(np.arange(start, end + 1e-9, 1.0 / rate), 6)


def write_bag(path, with_start_truth=True):
    with rosbag.Bag(path, "w") as bag:
        start = {
            "event": "start",
            "uavs": ["uav1", "uav2"],
            "world": "synthetic",
            "seed": 7,
            "rtf": 1.0,
            "safety_area": {"polygon": [[-20, -20], [20, -20], [20, 20], [-20, 20]], "min_z": 0.0, "max_z": 10.0},
            "safety_distance": 1.5,
            "wall_time": 1.0,
        }
        if with_start_truth:
            start.update(true_centroid=TRUE_CENTROID, detectable_objects=OBJECTS)
        _event(bag, 0.0, **start)
        for name, t in (("takeoff", 0.0), ("search", 5.0), ("form_formation", 20.0), ("hold", 40.0), ("land", 50.0)):
            _event(bag, t, event="phase", phase=name, time=T0 + t)
        _event(bag, 20.0, event="form_formation_command", time=T0 + 20.0)
        _event(bag, 40.0, event="hold_start", time=T0 + 40.0)
        _event(bag, 50.0, event="hold_end", time=T0 + 50.0)
        markers = MarkerArray()
        for i, o in enumerate(OBJECTS + [{"color": "undetectable", "position": [15.0, 15.0, 0.1]}]):
            m = Marker(ns=o["color"], id=i)
            m.pose.position.x, m.pose.position.y, m.pose.position.z = o["position"]
            markers.markers.append(m)
        bag.write("/stub_sim/ground_truth/objects", markers, _stamp(0.0))
        bag.write(
            "/stub_sim/collisions",
            String(data=json.dumps({"time": T0 + 10, "uavs": ["uav1", "uav2"], "distance": 2.0})),
            _stamp(10.0),
        )
        for uav in ("uav1", "uav2"):
            _write_drone(bag, uav)
        _event(
            bag,
            60.0,
            event="result",
            mission_success=True,
            reason="landed",
            achieved_real_time_factor=0.8,
            wall_duration_s=75.0,
            sim_duration_s=60.0,
        )


def _write_drone(bag, uav):
    for t in _times(20):
        msg = Odometry()
        msg.header.stamp = _stamp(t)
        msg.header.frame_id = uav + "/gps_origin"
        msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = _pos(uav, t)
        bag.write("/%s/odometry/odom_main" % uav, msg, _stamp(t))
    first_det = 8.0 if uav == "uav1" else 9.0
    for t in _times(5, 5.0, 50.0):
        msg = DetectionArray(uav_name=uav)
        msg.header.stamp = _stamp(t)
        if t >= first_det:
            for o in OBJECTS:
                d = Detection(color=o["color"])
                d.position.x, d.position.y, d.position.z = o["position"]
                msg.detections.append(d)
        bag.write("/%s/blob_det/detections" % uav, msg, _stamp(t))
    for t in _times(2):
        msg = CentroidEstimate(uav_name=uav, valid=bool(t >= 12.0), num_objects=2)
        msg.header.stamp = _stamp(t)
        f = min(1.0, max(0.0, (t - 12.0) / 28.0))
        final = FINAL_ESTIMATE[uav]
        msg.position.x, msg.position.y, msg.position.z = [(1 - f) * (c + 2.0) + f * c for c in final]
        diag = [(1 - f) * 10 * v + f * v for v in FINAL_COV_DIAG[uav]]
        msg.covariance = list(np.diag(diag).reshape(-1))
        bag.write("/%s/sens_fuse/estimate" % uav, msg, _stamp(t))
        goal = FormationGoal(valid=bool(t >= 12.0), formation_radius=3.0, num_objects=2)
        goal.header.stamp = _stamp(t)
        goal.centroid = msg.position
        bag.write("/%s/sens_fuse/goal" % uav, goal, _stamp(t))
    for t in _times(1):
        st = MotionState(
            uav_name=uav,
            mode=int(t >= 20.0),
            motion_enabled=True,
            cost=100.0 / (1.0 + t),
            cost_term_names=["formation"],
            cost_terms=[100.0 / (1.0 + t)],
        )
        st.header.stamp = _stamp(t)
        bag.write("/%s/motion_optimizer/state" % uav, st, _stamp(t))
    for t in _times(10, 5.0):
        claim = FormationClaim(
            uav_name=uav, slot_index=(0 if uav == "uav1" else 1) if t >= 20.0 else -1, num_slots=2, formation_radius=3.0
        )
        claim.header.stamp = _stamp(t)
        if t >= 20.0:
            claim.slot_position.x, claim.slot_position.y, claim.slot_position.z = SLOTS[uav]
        claim.position.x, claim.position.y, claim.position.z = _pos(uav, t)
        bag.write("/%s/motion_optimizer/claim" % uav, claim, _stamp(t))
    ref_times = _times(5, 5.0, 50.0)
    for i, t in enumerate(ref_times):
        ref = ReferenceStamped()
        ref.header.frame_id = ""
        ref.header.stamp = rospy.Time(0) if i == 0 else _stamp(t - LATENCY[uav])
        p = _pos(uav, t)
        if uav == "uav1" and i == 10:
            p[0] = 25.0  # outside the safety area
        if uav == "uav2" and i == 11:
            p[1] = float("nan")
        ref.reference.position.x, ref.reference.position.y, ref.reference.position.z = p
        bag.write("/%s/motion_optimizer/reference" % uav, ref, _stamp(t))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    bag_path = str(folder / "mission.bag")
    write_bag(bag_path)
    out = str(folder / "out")
    assert report.main([bag_path, out]) == 0
    with open(os.path.join(out, "metrics.json")) as f:
        return out, json.load(f)


def test_metrics_match_the_scripted_mission(generated):
    _, m = generated
    assert m["uavs"] == ["uav1", "uav2"] and m["world"] == "synthetic" and m["seed"] == 7
    assert m["mission_success"] is True
    assert m["true_centroid"] == pytest.approx(TRUE_CENTROID)
    assert m["estimated_centroid"] == pytest.approx([1.05, 1.95])
    assert m["centroid_error_m"] == pytest.approx(math.hypot(0.05, 0.05), abs=1e-6)
    assert m["time_to_first_detection_s"] == pytest.approx(3.0, abs=1e-6)
    assert m["time_to_formation_s"] == pytest.approx(9.5, abs=0.06)
    assert m["formation_rms_error_m"] == pytest.approx(math.sqrt((0.1**2 + 0.2**2) / 2), abs=1e-6)
    # The 1 m apart on the ground during take-off is outside the flight window; the pass at t = 10 s counts.
    assert m["min_pairwise_distance_m"] == pytest.approx(2.0, abs=1e-6)
    assert m["min_pairwise_time_s"] == pytest.approx(T0 + 10.0, abs=0.06)
    assert m["references_outside_safety_area"] == 1
    assert m["nonfinite_references"] == 1
    assert m["fused_position_cov_trace_m2"] == pytest.approx((0.17 + 0.10) / 2)
    assert m["achieved_real_time_factor"] == pytest.approx(0.8)
    # Equal counts at 80 ms and 120 ms: the median lies between them.
    assert m["information_age_ms"]["p50"] == pytest.approx(100.0, abs=0.5)
    assert m["information_age_ms"]["p99"] == pytest.approx(120.0, abs=0.5)
    assert m["information_age_ms"]["count"] == 2 * 225
    assert m["collisions"] == 1
    assert m["per_uav"]["uav1"]["final_slot_error_m"] == pytest.approx(0.1, abs=1e-6)
    assert m["per_uav"]["uav2"]["final_slot_index"] == 1
    assert m["centroid_error_over_time"]["uav1"]["final"] == pytest.approx(0.1, abs=1e-6)


def test_figures_exist_and_show_data(generated):
    out, m = generated
    expected = {
        "paths_3d.png",
        "top_view.png",
        "cost.png",
        "distance_to_centroid.png",
        "centroid_error.png",
        "formation_error.png",
        "pairwise_distance.png",
    }
    assert expected <= set(m["figures"])
    import matplotlib.image

    for name in expected:
        path = os.path.join(out, name)
        assert os.path.getsize(path) > 10000, name
        img = matplotlib.image.imread(path)
        # Non-trivial: many distinct colours (lines of several drones, not just white axes).
        colors = np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
        assert len(colors) > 50, name


def test_markdown_embeds_figures_metrics_and_covariance_tables(generated):
    out, _ = generated
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    assert "![" in text and "(paths_3d.png)" in text and "(pairwise_distance.png)" in text
    assert "| centroid_error_m |" in text and "| time_to_formation_s |" in text
    assert text.count("| **vz** |") == 4  # first valid and final, two drones
    assert "search phase start" in text


def test_truth_falls_back_to_ground_truth_markers_and_cli_runs(tmp_path):
    bag_path = str(tmp_path / "no_truth_in_start.bag")
    write_bag(bag_path, with_start_truth=False)
    out = str(tmp_path / "out")
    script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "report")
    proc = subprocess.run(
        [sys.executable, script, bag_path, out, "--safety-distance", "2.5"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    assert proc.returncode == 0, proc.stdout.decode()
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    assert m["truth_source"] == "/stub_sim/ground_truth/objects"
    assert m["true_centroid"] == pytest.approx(TRUE_CENTROID)
    assert m["safety_distance_m"] == 2.5


def test_bag_without_odometry_fails_cleanly(tmp_path):
    bag_path = str(tmp_path / "empty.bag")
    with rosbag.Bag(bag_path, "w") as bag:
        bag.write("/mission/events", String(data="{}"), rospy.Time.from_sec(1.0))
    assert report.main([bag_path, str(tmp_path / "out")]) == 1
    assert report.main([str(tmp_path / "missing.bag"), str(tmp_path / "out")]) == 1
