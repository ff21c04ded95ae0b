"""bench/mission_variants.py's per-drone approach metrics on a hand-made mission: numbers that can be checked."""

import importlib.util
import os
from types import SimpleNamespace

import numpy as np

from perception_formation.tools.metrics import Track

HERE = os.path.dirname(os.path.abspath(__file__))
SPEC = importlib.util.spec_from_file_location(
    "mission_variants", os.path.join(HERE, "..", "..", "bench", "mission_variants.py")
)
mission_variants = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(mission_variants)


def analysis():
    """Command at t = 10 s, hold ends at 30 s. uav1 flies 4 m east at 1 m/s to its slot (14, 0), passes it by
    0.2 m and comes back; uav2 starts in its slot, is 0.3 m off it (inside), then 0.6 m off (outside) at 12 s."""
    grid = np.round(np.arange(0.0, 40.0 + 1e-9, 0.05), 10)
    x1 = np.interp(grid, [0, 10, 14.2, 15, 40], [10, 10, 14.2, 14, 14])
    y2 = np.interp(grid, [0, 11, 12, 12.5, 13, 40], [0, 0.3, 0.6, 0.6, 0.0, 0.0])
    paths = {
        "uav1": Track(grid, np.c_[x1, np.zeros_like(grid), np.full_like(grid, 5.0)]),
        "uav2": Track(grid, np.c_[np.full_like(grid, 20.0), y2, np.full_like(grid, 5.0)]),
    }
    slots = {"uav1": Track([0.0], [[14.0, 0.0, 5.0]]), "uav2": Track([0.0], [[20.0, 0.0, 5.0]])}
    slot_err = {u: np.hypot(*(paths[u].interpolate(grid)[:, :2] - slots[u].p[0, :2]).T) for u in paths}
    timeline = SimpleNamespace(command=10.0, hold_end=30.0)
    return SimpleNamespace(
        timeline=timeline, grid=grid, uavs=["uav1", "uav2"], paths=paths, slot_tracks=slots, slot_err=slot_err
    )


def test_settling_time_peak_speed_overshoot_and_steady_error():
    m = mission_variants.approach_metrics(analysis())
    # uav1 enters 0.5 m at 13.5 s (3.5 s after the command) and stays inside; the overshoot is 0.2 m
    assert abs(m["uav1"]["time_to_slot_s"] - 3.5) < 0.051
    assert abs(m["uav1"]["peak_speed_mps"] - 1.0) < 1e-6
    assert abs(m["uav1"]["overshoot_m"] - 0.2) < 1e-6
    assert m["uav1"]["steady_rms_m"] < 1e-9  # from 20 s on it is in its slot
    # uav2 is outside the tolerance from 11.67 s to 12.58 s: settled at the next sample, 2.6 s after the command
    assert abs(m["uav2"]["time_to_slot_s"] - 2.6) < 0.051
    assert m["uav2"]["overshoot_m"] is None  # it started in its slot
    assert abs(m["uav2"]["peak_speed_mps"] - 1.2) < 1e-6
