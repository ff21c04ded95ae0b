"""The report judged against ground truth (tools.truth_metrics via Analysis) on synthetic missions, without ROS.

Three drones around objects whose true centroid is C. Each drone has a localisation bias b (its odometry, estimate,
goal and claims are in its own frame, shifted by b) and a fusion error e (its goal is C + b + e in its own frame).
It flies to its slot goal + 4 m * direction exactly, so in truth it ends at C + e + 4 m * direction. Search 5-20 s,
form-formation command at 20 s, slots reached at 30 s, hold 40-50 s, land at 50 s.
"""

import json
import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from synthetic_mission import header, mission_timeline, point

from perception_formation.tools.analysis import Analysis
from perception_formation.tools.metrics import Track
from perception_formation.tools.truth_metrics import bias_at, bias_track, duplicate_objects, in_true_frame

UAVS = ["uav1", "uav2", "uav3"]
OBJECTS = [
    {"color": "red", "position": [4.0, 4.0, 0.0]},
    {"color": "blue", "position": [6.0, 4.0, 0.0]},
    {"color": "red", "position": [5.0, 7.0, 0.0]},
]
C = np.array([5.0, 5.0])
RADIUS = 4.0
ANGLES = {u: 2.0 * math.pi * k / 3 for k, u in enumerate(UAVS)}
START = {u: C + 2.0 * RADIUS * np.array([math.cos(a), math.sin(a)]) for u, a in ANGLES.items()}
ZERO = {u: np.zeros(2) for u in UAVS}


def direction(u):
    return np.array([math.cos(ANGLES[u]), math.sin(ANGLES[u])])


def true_position(u, t, fusion_error):
    """Hover at the start, fly 20-30 s to the slot around C + e (in truth), stay."""
    slot = C + fusion_error[u] + RADIUS * direction(u)
    f = min(1.0, max(0.0, (t - 20.0) / 10.0))
    xy = START[u] + f * (slot - START[u])
    return [xy[0], xy[1], 3.0]


def mission(bias, fusion_error, map_sizes=None):
    """BagData of the synthetic mission; map_sizes(uav, t) = the merged map's object count (default: the truth)."""
    data = mission_timeline(UAVS, detectable_objects=OBJECTS)
    data.add("/stub_sim/ground_truth/world", NS(data=json.dumps({"uav_names": UAVS})), 0.0)
    for t in np.arange(0.0, 55.0, 0.05):
        # the truth is stamped 0.01 s after the odometry: the bias must not depend on the two lining up
        poses = [NS(position=point(true_position(u, t + 0.01, fusion_error))) for u in UAVS]
        data.add("/stub_sim/ground_truth/uav_poses", NS(header=header(t + 0.01), poses=poses), t + 0.01)
    for u in UAVS:
        b, goal = bias[u], C + bias[u] + fusion_error[u]
        for t in np.arange(0.0, 55.0, 0.1):
            p = np.array(true_position(u, t, fusion_error))
            p[:2] += b
            data.add("/%s/odometry/odom_main" % u, NS(header=header(t), pose=NS(pose=NS(position=point(p)))), t)
        for t in np.arange(5.0, 55.0, 0.5):
            valid = t >= 10.0
            n = (map_sizes(u, t) if map_sizes else len(OBJECTS)) if valid else 0
            est = NS(
                header=header(t),
                uav_name=u,
                position=point([goal[0], goal[1], 0.0]),
                covariance=list(np.eye(6).reshape(-1) * 0.01),
                valid=valid,
                num_objects=n,
            )
            data.add("/%s/sens_fuse/estimate" % u, est, t)
            msg = NS(header=header(t), centroid=est.position, formation_radius=RADIUS, valid=valid)
            data.add("/%s/sens_fuse/goal" % u, msg, t)
            claimed = t >= 20.0
            slot = goal + RADIUS * direction(u)
            claim = NS(header=header(t), slot_position=point(slot), slot_index=UAVS.index(u) if claimed else -1)
            data.add("/%s/motion_optimizer/claim" % u, claim, t)
    return data


BIAS = {"uav1": np.array([0.6, 0.85]), "uav2": np.array([0.05, 2.46]), "uav3": np.array([0.35, -0.8])}


def test_with_perfect_localisation_the_truth_figures_equal_the_odometry_ones():
    m = Analysis(mission(ZERO, ZERO)).m
    assert m["ground_truth_poses"] == "recorded"
    assert m["centroid_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["centroid_error_truth_m"] == pytest.approx(m["centroid_error_m"], abs=1e-9)
    assert m["centroid_error_truth_max_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["time_to_formation_s"] == pytest.approx(10.0 * (1.0 - 0.5 / RADIUS), abs=0.06)  # 4 m in 10 s
    assert m["time_to_formation_truth_s"] == pytest.approx(m["time_to_formation_s"], abs=0.06)
    assert m["formation_rms_error_truth_m"] == pytest.approx(m["formation_rms_error_m"], abs=1e-3)
    assert m["min_pairwise_distance_truth_m"] == pytest.approx(m["min_pairwise_distance_m"], abs=1e-3)
    assert m["localisation_bias_m"] == {u: pytest.approx(0.0, abs=1e-9) for u in UAVS}
    assert m["duplicate_objects"] == 0 and m["merged_map_objects"] == {u: 3 for u in UAVS}


def test_offsets_that_the_odometry_hides_are_judged_in_the_true_frame():
    """Every drone's view is consistent in its own frame: odometry says its slot is reached and, judged against the
    true centroid, the estimates are off by the mean bias; in truth the formation is perfect."""
    m = Analysis(mission(BIAS, ZERO)).m
    mean_bias = np.mean([BIAS[u] for u in UAVS], axis=0)
    assert m["centroid_error_m"] == pytest.approx(float(np.linalg.norm(mean_bias)), abs=1e-6)
    assert m["centroid_error_truth_m"] == pytest.approx(0.0, abs=1e-3)
    assert m["centroid_error_truth_max_m"] == pytest.approx(0.0, abs=1e-3)
    for u in UAVS:
        assert m["localisation_bias_m"][u] == pytest.approx(float(np.linalg.norm(BIAS[u])), abs=2e-3)
    assert m["formation_rms_error_m"] == pytest.approx(0.0, abs=1e-3)
    assert m["formation_rms_error_truth_m"] == pytest.approx(0.0, abs=2e-3)
    true_side = RADIUS * math.sqrt(3.0)  # the equilateral formation's side
    assert m["min_pairwise_distance_truth_m"] == pytest.approx(true_side, abs=1e-3)
    assert m["min_pairwise_distance_m"] != pytest.approx(true_side, abs=0.1)


def test_a_goal_truly_off_the_objects_counts_in_the_centroid_and_the_formation_error():
    error = {"uav1": np.array([0.3, 0.0]), "uav2": 0.6 * direction("uav2"), "uav3": np.zeros(2)}
    m = Analysis(mission(BIAS, error)).m
    assert m["centroid_error_truth_m"] == pytest.approx(float(np.linalg.norm(np.mean(list(error.values()), 0))), 2e-3)
    assert m["centroid_error_truth_max_m"] == pytest.approx(0.6, abs=2e-3)
    assert m["centroid_error_truth_per_uav_m"]["uav1"] == pytest.approx(0.3, abs=2e-3)
    # in the hold every drone sits on its own slot (odometry 0), truly |e| off the slot around the true centroid
    assert m["formation_rms_error_m"] == pytest.approx(0.0, abs=1e-3)
    assert m["formation_rms_error_truth_m"] == pytest.approx(math.sqrt((0.3**2 + 0.6**2) / 3.0), abs=2e-3)
    # uav2 stops truly 0.6 m short of its slot (on its way in, radially): within the 0.5 m tolerance never
    assert m["time_to_formation_truth_s"] is None and m["time_to_formation_s"] is not None


def test_duplicates_are_the_merged_map_beyond_the_true_objects_during_the_hold():
    def sizes(uav, t):
        return 4 if uav == "uav2" and 42.0 <= t <= 45.0 else 3

    m = Analysis(mission(ZERO, ZERO, sizes)).m
    assert m["duplicate_objects"] == 1
    assert m["merged_map_objects"]["uav2"] == 3


def test_a_bag_without_truth_poses_gives_none():
    data = mission(ZERO, ZERO)
    data.truth_pose_t, data.truth_pose_p = [], []
    m = Analysis(data).m
    assert m["ground_truth_poses"] == "not recorded"
    assert m["centroid_error_truth_m"] is None and m["min_pairwise_distance_truth_m"] is None
    assert m["duplicate_objects"] == 0  # from the estimates alone


def test_bias_follows_a_drift_between_samples_and_holds_at_the_ends():
    t = np.arange(0.0, 10.0, 0.1)
    truth = Track(t, np.column_stack([t, np.zeros_like(t), np.ones_like(t)]))
    odom_t = t + 0.03  # odometry stamped between the truth samples
    odom = Track(odom_t, np.column_stack([odom_t + 1.0, 0.1 * odom_t, np.ones_like(t)]))
    b = bias_track(odom, truth)
    assert b.p[:, 0] == pytest.approx(np.ones(len(b)), abs=1e-9)
    assert b.p[:, 1] == pytest.approx(0.1 * b.t, abs=1e-9)
    assert bias_at(b, [5.0])[0] == pytest.approx([1.0, 0.5], abs=1e-9)
    assert bias_at(b, [100.0])[0] == pytest.approx([1.0, 0.1 * b.t[-1]], abs=1e-9)
    assert in_true_frame([[3.0, 4.0, 0.0]], [5.0], b)[0] == pytest.approx([2.0, 3.5], abs=1e-9)
    assert np.all(np.isnan(bias_at(Track([], np.zeros((0, 2))), [1.0])))


def test_duplicate_count():
    assert duplicate_objects([], 11) is None
    assert duplicate_objects([10, 11], 11) == 0
    assert duplicate_objects([11, 13, 12], 11) == 2
