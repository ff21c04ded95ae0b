"""The report's analysis, figures and markdown on a synthetic mission, without ROS (messages are plain stand-ins).

Two drones from sim time 0: search 5-20 s, form-formation command at 20 s, both reach their slots at 30 s, hold
40-50 s, land at 50 s. Every figure (the 3-D one too, which matplotlib 3.1 only draws after importing mpl_toolkits
.mplot3d) must be written with content, and report.md must list the metrics and embed every figure.
"""

import os
from types import SimpleNamespace as NS

import numpy as np
import pytest
from synthetic_mission import event, header, mission_timeline, point

from perception_formation.tools.analysis import Analysis
from perception_formation.tools.figures import FIGURES, draw_figures
from perception_formation.tools.markdown import write_markdown
from perception_formation.tools.report import json_clean

OBJECTS = [{"color": "red", "position": [0.0, 1.0, 0.1]}, {"color": "blue", "position": [2.0, 3.0, 0.1]}]
SLOTS = {"uav1": [4.0, 2.0, 3.0], "uav2": [-2.0, 2.0, 3.0]}
START = {"uav1": [4.0, -8.0], "uav2": [-2.0, -8.0]}


def position(uav, t):
    """Take off to 3 m by 5 s, wait, fly to the slot 20-30 s, stay; land 50-55 s."""
    x0, y0 = START[uav]
    f = min(1.0, max(0.0, (t - 20.0) / 10.0))
    x, y = x0 + f * (SLOTS[uav][0] - x0), y0 + f * (SLOTS[uav][1] - y0)
    z = 3.0 * min(1.0, t / 5.0) if t < 50.0 else max(0.2, 3.0 - (t - 50.0) * 0.6)
    return [x, y, z]


def synthetic_bag(with_references=True, uav2_claims_until=None, uav2_died_at=None, uav2_odometry_until=None):
    data = mission_timeline(["uav1", "uav2"], seed=3)
    if uav2_died_at is not None:
        event(data, uav2_died_at, event="drone_died", uav="uav2")
    markers = [NS(ns=o["color"], pose=NS(position=point(o["position"]))) for o in OBJECTS]
    data.add("/stub_sim/ground_truth/objects", NS(markers=markers), 0.0)
    for uav in ("uav1", "uav2"):
        for t in np.arange(0.0, 55.0, 0.1):
            if uav == "uav2" and uav2_odometry_until is not None and t > uav2_odometry_until:
                break
            odom = NS(header=header(t), pose=NS(pose=NS(position=point(position(uav, t)))))
            data.add("/%s/odometry/odom_main" % uav, odom, t)
        for t in np.arange(5.0, 50.0, 0.5):
            seen = [NS(position=point(o["position"]), color=o["color"]) for o in OBJECTS] if t >= 8.0 else []
            data.add("/%s/blob_det/detections" % uav, NS(header=header(t), detections=seen), t)
            est = NS(
                header=header(t),
                uav_name=uav,
                position=point([1.0 + 0.5 / (t - 4.0), 2.0, 0.1]),
                covariance=list(np.diag([0.1, 0.1, 0.2, 1, 1, 1]).reshape(-1) / (t - 4.0)),
                valid=t >= 10.0,
                num_objects=len(OBJECTS) if t >= 10.0 else 0,
            )
            data.add("/%s/sens_fuse/estimate" % uav, est, t)
            goal = NS(header=header(t), centroid=est.position, formation_radius=3.0, valid=t >= 10.0)
            data.add("/%s/sens_fuse/goal" % uav, goal, t)
            state = NS(header=header(t), cost=100.0 / t, mode=int(t >= 20.0))
            data.add("/%s/motion_optimizer/state" % uav, state, t)
            claimed = t >= 20.0
            claim = NS(header=header(t), slot_position=point(SLOTS[uav] if claimed else [0, 0, 0]), slot_index=-1)
            claim.slot_index = (0 if uav == "uav1" else 1) if claimed else -1
            if uav != "uav2" or uav2_claims_until is None or t <= uav2_claims_until:
                data.add("/%s/motion_optimizer/claim" % uav, claim, t)
            if with_references:
                ref = NS(header=header(t - 0.1), reference=NS(position=point(position(uav, t + 0.5))))
                data.add("/%s/motion_optimizer/reference" % uav, ref, t)
    return data


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("figures"))
    a = Analysis(synthetic_bag())
    figs = draw_figures(a, out)
    write_markdown(a, figs, out)
    return out, a, figs


def test_the_analysis_reads_the_synthetic_mission(report_dir):
    _, a, _ = report_dir
    m = a.m
    assert m["uavs"] == ["uav1", "uav2"]
    assert m["true_centroid"] == pytest.approx([1.0, 2.0])
    assert m["truth_source"] == "/stub_sim/ground_truth/objects"
    assert m["time_to_first_detection_s"] == pytest.approx(3.0)
    assert m["form_formation_command_time_s"] == 20.0
    # uav1 flies 10 m in 10 s and is within 0.5 m of its slot 0.5 s before arriving; uav2 the same.
    assert m["time_to_formation_s"] == pytest.approx(9.5, abs=0.06)
    assert m["formation_rms_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["min_pairwise_distance_m"] == pytest.approx(6.0) and m["min_pairwise_time_s"] == pytest.approx(5.0)
    assert m["references_total"] == 2 * 90
    assert m["information_age_ms"]["p50"] == pytest.approx(100.0)
    # images with objects from 8 s, valid goals from 10 s: the images of 8.0-10.0 s wait for the first goal (the
    # acquisition, 2 s, kept apart); each reference (stamp t - 0.1 at t) carries the image 0.5 s earlier: 500 ms,
    # not the 100 ms of the information age
    pipeline = m["pipeline_latency_ms"]
    assert pipeline["detection"]["p50"] == pytest.approx(0.0, abs=1e-6)
    assert pipeline["goal"]["p50"] == pytest.approx(0.0, abs=1e-6) and pipeline["goal"]["p99"] == pytest.approx(0.0)
    assert pipeline["reference"]["p50"] == pytest.approx(500.0, abs=1e-3)
    assert pipeline["reference"]["count"] == 2 * 78  # 10.5 .. 49.0 s: the image at 49.5 s has no reference after it
    assert m["pipeline_latency_ms_with_acquisition"]["goal"]["p99"] > 1000.0
    assert m["pipeline_latency_ms_with_acquisition"]["reference"]["count"] == 2 * 83
    assert m["acquisition_s"] == {"uav1": pytest.approx(2.0), "uav2": pytest.approx(2.0)}
    assert m["references_outside_safety_area"] == 0 and m["nonfinite_references"] == 0


def test_a_drone_dead_before_the_command_is_not_waited_for():
    m = Analysis(synthetic_bag(uav2_claims_until=15.0, uav2_died_at=18.0)).m
    assert m["formation_members"] == ["uav1"] and m["time_to_formation_s"] == pytest.approx(9.5, abs=0.06)
    # without the death, or when the drone claims again after the command, it stays in the formation
    m = Analysis(synthetic_bag(uav2_claims_until=15.0)).m
    assert m["formation_members"] == ["uav1", "uav2"] and m["time_to_formation_s"] is None
    m = Analysis(synthetic_bag(uav2_died_at=18.0)).m
    assert m["formation_members"] == ["uav1", "uav2"] and m["time_to_formation_s"] == pytest.approx(9.5, abs=0.06)


def test_a_dead_drones_short_odometry_does_not_cut_the_time_grid():
    m = Analysis(synthetic_bag(uav2_claims_until=15.0, uav2_died_at=15.0, uav2_odometry_until=15.0)).m
    assert m["formation_members"] == ["uav1"] and m["time_to_formation_s"] == pytest.approx(9.5, abs=0.06)
    assert m["formation_rms_error_m"] == pytest.approx(0.0, abs=1e-9)


def test_every_figure_is_written_with_content(report_dir):
    out, _, figs = report_dir
    import matplotlib.image

    assert sorted(figs) == sorted(key for key, _, _ in FIGURES)
    for key, name, _ in FIGURES:
        assert figs[key] == name
        path = os.path.join(out, name)
        assert os.path.getsize(path) > 10000, name
        img = matplotlib.image.imread(path)
        colors = np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
        assert len(colors) > 50, name  # lines of several drones, not only white axes


def test_the_markdown_embeds_every_figure_and_the_metrics(report_dir):
    out, _, _ = report_dir
    with open(os.path.join(out, "report.md")) as handle:
        text = handle.read()
    for _, name, title in FIGURES:
        assert "![%s](%s)" % (title, name) in text
    assert "_no data in the bag_" not in text
    assert "| time_to_formation_s | 9.5 |" in text
    assert text.count("| **vz** |") == 4  # first valid and final estimate of two drones


def test_a_bag_without_references_says_so(tmp_path):
    out = str(tmp_path)
    a = Analysis(synthetic_bag(with_references=False))
    assert a.m["references_total"] == 0
    assert a.m["references_outside_safety_area"] == "no references"
    assert a.m["nonfinite_references"] == "no references"
    write_markdown(a, {}, out)
    with open(os.path.join(out, "report.md")) as handle:
        text = handle.read()
    assert "| references_outside_safety_area | no references |" in text
    assert "| nonfinite_references | no references |" in text
    assert json_clean(a.m)["references_outside_safety_area"] == "no references"


def test_figures_without_data_are_left_out_and_the_markdown_says_so(tmp_path):
    data = synthetic_bag()
    for rec in data.drones.values():
        rec.state_t, rec.state_cost, rec.state_mode = [], [], []
    a = Analysis(data)
    figs = draw_figures(a, str(tmp_path))
    assert "cost" not in figs and not os.path.exists(str(tmp_path / "cost.png"))
    assert "paths" in figs and "pairwise_distance" in figs
    write_markdown(a, figs, str(tmp_path))
    text = (tmp_path / "report.md").read_text()
    assert "### Cost over time (thesis Fig. 5.7)\n\n_no data in the bag_" in text
