#!/usr/bin/python3
"""A mission with sigma = 1 m localisation offsets between the drones, judged against ground truth.

Issue 12's targets: the centroid the drones fly around, taken into the true frame (each drone's estimate less its
own localisation bias), within 0.3 m of the objects' true centroid; no duplicate objects in any drone's merged map;
the formation reached, its distances measured on the drones' true poses.
"""

import json
import os
import sys
import tempfile
import unittest

import rospy
import rostest

from perception_formation.tools import mission_cli as mission

WORLD = SEARCH = None  # from the .test file's args: the world and the search mode

#: the issue's targets at sigma = 1 m
MAX_CENTROID_ERROR_M = 0.3
#: [m] the seeded offsets (mission_offsets_sim.yaml) put at least one drone this far off: proof they are on
MIN_LARGEST_BIAS_M = 1.0


class MissionOffsetsTest(unittest.TestCase):
    def test_mission_meets_the_targets_against_ground_truth(self):
        uavs = rospy.get_param("/uav_names")
        out = tempfile.mkdtemp(prefix="pf_mission_offsets_%d_" % len(uavs))
        code = mission.main(["--attach", "--search", SEARCH, "--uavs"] + uavs + ["--world", WORLD, "--out", out])
        with open(os.path.join(out, "metrics.json")) as handle:
            metrics = json.load(handle)
        keys = (
            "mission_success",
            "localisation",
            "localisation_bias_m",
            "centroid_error_m",
            "centroid_error_truth_m",
            "centroid_error_truth_max_m",
            "duplicate_objects",
            "time_to_formation_s",
            "time_to_formation_truth_s",
            "formation_rms_error_m",
            "formation_rms_error_truth_m",
            "min_pairwise_distance_m",
            "min_pairwise_distance_truth_m",
            "references_outside_safety_area",
            "achieved_real_time_factor",
        )
        summary = {k: metrics.get(k) for k in keys}
        sys.stderr.write("mission_offsets metrics (%s): %s\n" % (out, json.dumps(summary)))
        safety_distance = rospy.get_param("/%s/motion_optimizer/safety_distance" % uavs[0])
        for uav in uavs:
            self.assertTrue(rospy.get_param("/%s/sens_fuse/object_map/alignment/enabled" % uav))
        self.assertEqual(metrics["localisation"]["offset_sigma"], 1.0)
        self.assertGreater(max(metrics["localisation_bias_m"].values()), MIN_LARGEST_BIAS_M)
        self.assertEqual(code, 0)
        self.assertTrue(metrics["mission_success"])
        self.assertLessEqual(metrics["centroid_error_truth_m"], MAX_CENTROID_ERROR_M)
        self.assertEqual(metrics["duplicate_objects"], 0)
        self.assertIsNotNone(metrics["time_to_formation_truth_s"])
        self.assertGreaterEqual(metrics["min_pairwise_distance_truth_m"], safety_distance)
        self.assertEqual(metrics["references_outside_safety_area"], 0)
        self.assertEqual(metrics["nonfinite_references"], 0)


if __name__ == "__main__":
    WORLD, SEARCH = rospy.myargv()[1:3]
    rostest.rosrun("perception_formation", "mission_offsets", MissionOffsetsTest)
