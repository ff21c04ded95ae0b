"""bench_search's ROS-free coverage missions on the default world: every detectable object found, and the search
against the coverage bound. 3 drones on the 6 m region: within issue 14's 2.0 (1.62 measured). 5 drones on the
9 m region: within 2.0 too since the first region's bands go by the drones' anchors (1.82 measured; 2.02 by name
order, when the limit was 2.1).
Every object is found in each of the 21 missions per team size of `bench_search.py --ros-free 20` (take-off points
moved by up to 0.5 m, seeds 0..19): with the region's 99 % alone one was missed in 6 of 21 and 1 of 21."""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))

import bench_search  # noqa: E402

SEEDS = 20


@pytest.mark.parametrize("drones, ratio_limit", [(3, 2.0), (5, 2.0)])
def test_ros_free_mission_finds_every_object_within_a_multiple_of_the_bound(drones, ratio_limit):
    figures = bench_search.ros_free_mission(drones)
    assert figures["found"] == "10/10", figures
    assert figures["time_to_all_detected_s"] is not None and figures["time_to_all_detected_s"] <= figures["search_s"]
    assert figures["ratio_to_bound"] <= ratio_limit, figures
    assert figures["regions_radius_s"][0][0] == bench_search.SEARCH_RADIUS_M[drones]


@pytest.mark.parametrize("drones", [3, 5])
def test_ros_free_missions_with_moved_take_off_points_find_every_object(drones):
    missed = {}
    for seed in range(SEEDS):
        figures = bench_search.ros_free_mission(drones, seed=seed)
        if figures["found"] != "10/10":
            missed[seed] = figures
    assert not missed, missed
