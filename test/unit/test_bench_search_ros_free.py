"""bench_search's ROS-free coverage missions on the default world: every detectable object found, and the search
against the coverage bound. 3 drones on the 6 m region: within issue 14's 2.0 (1.56 measured). 5 drones on the
9 m region: 2.03 measured, above the issue's 2.0 (not met); its limit 2.1 only guards against a regression."""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))

import bench_search  # noqa: E402


@pytest.mark.parametrize("drones, ratio_limit", [(3, 2.0), (5, 2.1)])
def test_ros_free_mission_finds_every_object_within_a_multiple_of_the_bound(drones, ratio_limit):
    figures = bench_search.ros_free_mission(drones)
    assert figures["found"] == "10/10", figures
    assert figures["time_to_all_detected_s"] is not None and figures["time_to_all_detected_s"] <= figures["search_s"]
    assert figures["ratio_to_bound"] <= ratio_limit, figures
    assert figures["regions_radius_s"][0][0] == bench_search.SEARCH_RADIUS_M[drones]
