#!/usr/bin/python3
"""A mission with the cooperative coverage search (issue 14), judged from its metrics.json: the search phase within
the limit the .test file gives, every detectable object detected (ground truth), the merged coverage at its
threshold, and the mission's safety and formation numbers as for the circle search. Extra mission options after
the world and the limit (e.g. --drone-fail uav2:40)."""

import json
import os
import sys
import tempfile
import unittest

import rospy
import rostest

from perception_formation.tools import mission_cli as mission

ARGS = None  # world, search limit [s], extra mission options: from the .test file's args


class MissionCoverageTest(unittest.TestCase):
    def test_coverage_search_finds_everything_in_time(self):
        world, limit, extra = ARGS[0], float(ARGS[1]), ARGS[2:]
        uavs = rospy.get_param("/uav_names")
        out = tempfile.mkdtemp(prefix="pf_mission_coverage_%d_" % len(uavs))
        argv = ["--attach", "--search", "coverage", "--uavs"] + uavs + ["--world", world, "--out", out] + extra
        code = mission.main(argv)
        with open(os.path.join(out, "metrics.json")) as handle:
            metrics = json.load(handle)
        keys = (
            "mission_success",
            "result_reason",
            "search_mode",
            "search_duration_s",
            "time_to_all_detected_s",
            "coverage_fraction",
            "coverage_seen_area_m2",
            "searched_area_m2",
            "centroid_error_m",
            "time_to_formation_s",
            "min_pairwise_distance_m",
            "references_outside_safety_area",
            "nonfinite_references",
            "achieved_real_time_factor",
        )
        sys.stderr.write("coverage mission metrics (%s): %s\n" % (out, json.dumps({k: metrics.get(k) for k in keys})))
        threshold = rospy.get_param("/%s/motion_optimizer/coverage/threshold" % uavs[0])
        safety_distance = rospy.get_param("/%s/motion_optimizer/safety_distance" % uavs[0])
        self.assertEqual(code, 0)
        self.assertTrue(metrics["mission_success"])
        self.assertEqual(metrics["search_mode"], "coverage")
        self.assertIsNotNone(metrics["time_to_all_detected_s"], "a detectable object was never detected")
        self.assertLessEqual(metrics["search_duration_s"], limit)
        self.assertGreaterEqual(metrics["coverage_fraction"], threshold)
        self.assertLess(metrics["centroid_error_m"], 0.3)
        self.assertIsNotNone(metrics["time_to_formation_s"])
        self.assertLessEqual(metrics["time_to_formation_s"], 30.0)
        self.assertGreaterEqual(metrics["min_pairwise_distance_m"], safety_distance)
        self.assertEqual(metrics["references_outside_safety_area"], 0)
        self.assertEqual(metrics["nonfinite_references"], 0)
        self.assertGreater(os.path.getsize(os.path.join(out, "coverage.png")), 10000)


if __name__ == "__main__":
    # rostest adds --gtest_output=... (and rosunit --text): not mission options
    ARGS = [a for a in rospy.myargv()[1:] if not a.startswith("--gtest_output") and a != "--text"]
    rostest.rosrun("perception_formation", "mission_coverage", MissionCoverageTest)
