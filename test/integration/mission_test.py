#!/usr/bin/python3
"""The default mission flown on the stub simulator, judged from its metrics.json (issue 8's acceptance numbers)."""

import json
import os
import sys
import tempfile
import unittest

import rospy
import rostest

from perception_formation.tools import mission_cli as mission

WORLD = None  # from the .test file's args


class MissionTest(unittest.TestCase):
    def test_mission_meets_the_acceptance_numbers(self):
        uavs = rospy.get_param("/uav_names")
        world = WORLD
        out = tempfile.mkdtemp(prefix="pf_mission_%d_" % len(uavs))
        code = mission.main(["--attach", "--search", "circle", "--uavs"] + uavs + ["--world", world, "--out", out])
        with open(os.path.join(out, "metrics.json")) as handle:
            metrics = json.load(handle)
        summary = {
            k: metrics.get(k)
            for k in (
                "mission_success",
                "centroid_error_m",
                "time_to_formation_s",
                "formation_rms_error_m",
                "min_pairwise_distance_m",
                "references_outside_safety_area",
                "nonfinite_references",
                "achieved_real_time_factor",
                "information_age_ms",
                "pipeline_latency_ms",
            )
        }
        sys.stderr.write("mission metrics (%s): %s\n" % (out, json.dumps(summary)))
        safety_distance = rospy.get_param("/%s/motion_optimizer/safety_distance" % uavs[0])
        self.assertEqual(code, 0)
        self.assertTrue(metrics["mission_success"])
        self.assertEqual(metrics["uavs"], uavs)
        self.assertLess(metrics["centroid_error_m"], 0.3)
        self.assertIsNotNone(metrics["time_to_formation_s"])
        self.assertLessEqual(metrics["time_to_formation_s"], 30.0)
        self.assertLess(metrics["formation_rms_error_m"], 0.3)
        self.assertGreaterEqual(metrics["min_pairwise_distance_m"], safety_distance)
        self.assertEqual(metrics["references_outside_safety_area"], 0)
        self.assertEqual(metrics["nonfinite_references"], 0)
        for figure in ("paths_3d.png", "cost.png", "distance_to_centroid.png", "centroid_error.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, figure)), 10000)


if __name__ == "__main__":
    WORLD = rospy.myargv()[1]
    rostest.rosrun("perception_formation", "mission", MissionTest)
