"""Mission metrics on hand-made time series whose answers are known in closed form."""

import math

import numpy as np
import pytest

from perception_formation.safety_area import SafetyArea
from perception_formation.tools import metrics


def _line(t0, t1, p0, p1, rate=10.0):
    t = np.arange(t0, t1 + 1e-9, 1.0 / rate)
    f = (t - t0) / (t1 - t0)
    return t, np.outer(1 - f, p0) + np.outer(f, p1)


def test_track_sorts_and_drops_repeated_times():
    tr = metrics.Track([2.0, 1.0, 1.0, 3.0], [[2, 0, 0], [1, 0, 0], [9, 9, 9], [3, 0, 0]])
    assert list(tr.t) == [1.0, 2.0, 3.0]
    assert tr.p[:, 0].tolist() == [1.0, 2.0, 3.0]


def test_interpolate_is_linear_and_nan_outside():
    tr = metrics.Track([0.0, 10.0], [[0, 0, 0], [10, 20, 30]])
    out = tr.interpolate([-1.0, 2.5, 10.0, 11.0])
    assert np.all(np.isnan(out[0])) and np.all(np.isnan(out[3]))
    assert out[1].tolist() == pytest.approx([2.5, 5.0, 7.5])
    assert out[2].tolist() == pytest.approx([10, 20, 30])


def test_hold_gives_latest_sample_and_nan_before_first():
    tr = metrics.Track([1.0, 2.0], [[1, 1, 1], [2, 2, 2]])
    out = tr.hold([0.5, 1.0, 1.9, 5.0])
    assert np.all(np.isnan(out[0]))
    assert out[1:, 0].tolist() == [1.0, 1.0, 2.0]


def test_time_grid_covers_the_common_span_only():
    a = metrics.Track([0.0, 10.0], [[0, 0, 0]] * 2)
    b = metrics.Track([2.0, 8.0], [[0, 0, 0]] * 2)
    grid = metrics.time_grid([a, b], step=0.5)
    assert grid[0] == 2.0 and grid[-1] == pytest.approx(8.0) and len(grid) == 13
    assert len(metrics.time_grid([a, b], start=9.0)) == 0


def test_min_pairwise_distance_finds_closest_approach_in_3d():
    grid = np.linspace(0.0, 10.0, 101)
    a = metrics.Track(*_line(0, 10, [0, 0, 2], [0, 0, 2]))
    # b passes a at t = 5 with 1.5 m horizontal and 2 m vertical offset: 2.5 m in 3D.
    b = metrics.Track(*_line(0, 10, [-5, 1.5, 4], [5, 1.5, 4]))
    c = metrics.Track(*_line(0, 10, [20, 20, 2], [20, 20, 2]))
    pairs = metrics.pairwise_distances({"uav1": a, "uav2": b, "uav3": c}, grid)
    assert sorted(pairs) == ["uav1-uav2", "uav1-uav3", "uav2-uav3"]
    d, pair, t = metrics.min_pairwise_distance(pairs, grid)
    assert d == pytest.approx(2.5) and pair == "uav1-uav2" and t == pytest.approx(5.0)


def test_time_to_formation_waits_for_the_last_drone():
    grid = np.arange(0.0, 40.0, 0.05)
    slots = metrics.Track([10.0], [[0, 0, 3]])
    # uav1 reaches 0.5 m at t = 19.5 (10 m in 10 s), uav2 at t = 24.25 (10 m in 15 s: 0.75 s before its end).
    p1 = metrics.Track(*_line(10, 20, [0, -10, 3], [0, 0, 3]))
    p2 = metrics.Track(*_line(10, 25, [10, 0, 3], [0, 0, 3]))
    ext = np.array([[0, 0, 3]] * 2)
    p1 = metrics.Track(np.concatenate([p1.t, [30.0, 40.0]]), np.vstack([p1.p, ext]))
    p2 = metrics.Track(np.concatenate([p2.t, [30.0, 40.0]]), np.vstack([p2.p, ext]))
    errs = {"uav1": metrics.slot_errors(p1, slots, grid), "uav2": metrics.slot_errors(p2, slots, grid)}
    assert np.all(np.isnan(errs["uav1"][grid < 10.0]))
    assert metrics.time_to_formation(grid, errs, 10.0) == pytest.approx(14.25, abs=0.06)
    assert metrics.time_to_formation(grid, errs, None) is None
    never = {"uav1": np.full(len(grid), 0.6)}
    assert metrics.time_to_formation(grid, never, 0.0) is None


def test_slot_error_is_horizontal_and_follows_the_latest_claim():
    grid = np.array([1.0, 3.0])
    path = metrics.Track([0.0, 5.0], [[1, 0, 3], [1, 0, 3]])
    slots = metrics.Track([0.0, 2.0], [[0, 0, 0], [1, 2, 10]])
    assert metrics.slot_errors(path, slots, grid).tolist() == pytest.approx([1.0, 2.0])


def test_rms_in_window_over_drones_and_samples():
    grid = np.arange(0.0, 10.0, 1.0)
    errs = {"a": np.where(grid < 5, 9.0, 0.1), "b": np.where(grid < 5, np.nan, 0.2)}
    assert metrics.rms_in_window(grid, errs, 5.0, 9.0) == pytest.approx(math.sqrt((0.01 + 0.04) / 2))
    assert metrics.rms_in_window(grid, errs, None, 9.0) is None
    assert metrics.rms_in_window(grid, errs, 20.0, 30.0) is None


def test_first_detection_time_counts_from_reference_and_skips_empty_frames():
    t = [1.0, 6.0, 7.0, 8.0]
    n = [3, 0, 0, 2]
    assert metrics.first_detection_time(t, n, 5.0) == pytest.approx(3.0)
    assert metrics.first_detection_time(t, [0, 0, 0, 0], 5.0) is None


def test_reference_violations_counts_outside_and_nonfinite_separately():
    area = SafetyArea([[-10, -10], [10, -10], [10, 10], [-10, 10]], 0.5, 8.0)
    refs = [[0, 0, 3], [11, 0, 3], [0, 0, 9], [float("nan"), 0, 3], [0, float("inf"), 3], [9.9, 9.9, 0.5]]
    assert metrics.reference_violations(refs, area) == (2, 2)
    assert metrics.reference_violations(refs, None) == (None, 2)


def test_no_references_is_said_and_not_counted_as_zero():
    area = SafetyArea([[-10, -10], [10, -10], [10, 10], [-10, 10]], 0.5, 8.0)
    for safety_area in (area, None):
        outside, nonfinite = metrics.reference_violations([], safety_area)
        assert outside == nonfinite == "no references"


def test_latency_percentiles_skip_zero_stamps():
    receive = [10.08, 11.12, 12.0, 13.08, 14.12]
    stamps = [10.0, 11.0, 0.0, 13.0, 14.0]
    lat = metrics.latency_percentiles_ms(receive, stamps)
    assert lat["count"] == 4
    assert lat["p50"] == pytest.approx(100.0, abs=1e-6)
    assert lat["p99"] == pytest.approx(120.0, abs=0.1)
    assert metrics.latency_percentiles_ms([1.0], [0.0]) == {"p50": None, "p99": None, "count": 0}


def test_covariance_trace_uses_the_position_block():
    cov = np.diag([0.04, 0.04, 0.09, 5.0, 5.0, 5.0]).reshape(-1)
    assert metrics.position_covariance_trace(cov) == pytest.approx(0.17)


def test_centroid_mean_and_planar_error():
    est = metrics.mean_point([[1.1, 2.0, 0.3], [1.0, 1.9, 0.1], None])
    assert est == pytest.approx([1.05, 1.95])
    assert metrics.planar_error(est, [1.0, 2.0]) == pytest.approx(math.hypot(0.05, 0.05))
    assert metrics.mean_point([]) is None and metrics.planar_error(None, [0, 0]) is None


def test_series_summary_ignores_nonfinite():
    s = metrics.series_summary([0, 1, 2, 3], [np.nan, 3.0, 1.0, 2.0])
    assert s == {"first": 3.0, "first_time": 1.0, "final": 2.0, "final_time": 3.0, "min": 1.0, "max": 3.0, "mean": 2.0}
    assert metrics.series_summary([0], [np.nan]) is None


def test_pipeline_delays_follow_each_image_to_the_first_message_that_carries_it():
    # images at 1.0 and 1.1 s with objects; BlobDet answers 20 ms later, SensFuse 30 ms after that, the goal
    # 10 ms later and the control tick (5 Hz, at 1.2 s and 1.4 s) sends the reference
    images = [1.00, 1.10]
    stages = {
        "detection": ([1.00, 1.10], [1.02, 1.12]),
        "estimate": ([1.00, 1.10], [1.05, 1.15]),
        "goal": ([1.00, 1.10], [1.06, 1.16]),
        "reference": ([1.10, 1.10], [1.20, 1.40]),
    }
    delays = metrics.pipeline_delays(images, stages)
    assert delays["detection"] == pytest.approx([0.02, 0.02])
    assert delays["estimate"] == pytest.approx([0.05, 0.05])
    assert delays["goal"] == pytest.approx([0.06, 0.06])
    # the reference at 1.2 s rests on the goal stamped 1.1, which carries both images
    assert delays["reference"] == pytest.approx([0.2, 0.1])
    lat = metrics.pipeline_latency_ms(images, stages)
    assert lat["reference"]["count"] == 2 and lat["reference"]["p50"] == pytest.approx(150.0)


def test_the_goal_follows_the_detection_not_the_shared_estimate():
    # SensFuse publishes the goal of each frame at once and shares the estimate at most at 10 Hz: the estimate that
    # carries the second image leaves 80 ms after its goal, and neither the goal nor the reference waits for it
    images = [1.00, 1.033]
    stages = {
        "detection": ([1.00, 1.033], [1.02, 1.053]),
        "estimate": ([1.00, 1.10], [1.03, 1.14]),
        "goal": ([1.00, 1.033], [1.03, 1.063]),
        "reference": ([1.033], [1.20]),
    }
    delays = metrics.pipeline_delays(images, stages)
    assert delays["estimate"] == pytest.approx([0.03, 0.107])
    assert delays["goal"] == pytest.approx([0.03, 0.03])
    assert delays["reference"] == pytest.approx([0.2, 0.167])


def test_pipeline_delays_leave_out_an_image_no_later_message_carries():
    # the estimate never catches up with the second image (its stamps stay at 1.0): that image is left out of
    # the estimate stage and every stage after it, not counted with a made-up delay
    stages = {
        "detection": ([1.00, 1.10], [1.02, 1.12]),
        "estimate": ([1.00, 1.00], [1.05, 1.15]),
        "goal": ([1.00, 1.00], [1.06, 1.16]),
        "reference": ([1.00, 1.00], [1.20, 1.40]),
    }
    delays = metrics.pipeline_delays([1.00, 1.10], stages)
    assert len(delays["detection"]) == 2
    assert delays["estimate"] == pytest.approx([0.05])
    assert delays["reference"] == pytest.approx([0.2])


def test_acquisition_split_keeps_the_images_before_the_first_goal_apart():
    # objects in view from 5.0 s; the first object is confirmed (5 hits over 1 s) and the first valid goal, stamped
    # with the image of 6.0 s, arrives at 6.04 s: the images up to 6.0 s are the acquisition (1.04 s), the others
    # the pipeline's
    images = [5.0, 5.5, 6.0, 6.1, 6.2]
    kept, acquisition = metrics.acquisition_split(images, [6.0, 6.1], [6.04, 6.14])
    assert list(kept) == [6.1, 6.2] and acquisition == pytest.approx(1.04)
    # a drone whose first goal rests on a neighbour's map, before its own first image: no acquisition of its own
    kept, acquisition = metrics.acquisition_split([7.0, 7.1], [6.5], [6.55])
    assert list(kept) == [7.0, 7.1] and acquisition is None
    # no goal yet: nothing is the pipeline's
    kept, acquisition = metrics.acquisition_split([5.0], [], [])
    assert len(kept) == 0 and acquisition is None
