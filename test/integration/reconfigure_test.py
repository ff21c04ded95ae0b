#!/usr/bin/python3
"""dynamic_reconfigure of the three components: a change takes effect, a refused value leaves the old one in
force and says why (in the answer's values, the MotionState and the log).

MotionOptimizer: 4 times the search speed makes the virtual point's phase advance 4 times faster; a safety distance
below the configured floor and a negative speed are refused. SensFuse: a neighbour_timeout (0.1 s) shorter than
uav2's 0.7 s message period turns its status on /diagnostics to WARN (stale); a negative gate and an unknown
averaging are refused. BlobDet: the active set's HSV bands and the minimum area are set; a depth window with
max_depth <= min_depth, bands that are not HSV ranges and a colour outside the active set are refused.
"""

import math
import threading
import time
import unittest

import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from dynamic_reconfigure.client import Client
from nav_msgs.msg import Odometry

from perception_formation.msg import CentroidEstimate, FormationClaim, MotionState
from perception_formation.srv import SetFlag, SetFlagRequest


class ReconfigureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("reconfigure_test", anonymous=True)
        for component in ("blob_det", "sens_fuse", "motion_optimizer"):  # three processes starting on a loaded machine
            rospy.wait_for_service("/uav1/%s/set_parameters" % component, timeout=60.0)

    def setUp(self):
        self.lock = threading.Lock()
        self.claims, self.state, self.fuse_status = [], None, None
        rospy.Subscriber("/uav1/motion_optimizer/claim", FormationClaim, self.on_claim)
        rospy.Subscriber("/uav1/motion_optimizer/state", MotionState, self.on_state)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        self.odom = rospy.Publisher("/uav1/odometry/odom_main", Odometry, queue_size=1)
        self.estimate = rospy.Publisher("/uav2/sens_fuse/estimate", CentroidEstimate, queue_size=1)
        self.timers = [
            rospy.Timer(rospy.Duration(0.1), self.publish_odometry),
            rospy.Timer(rospy.Duration(0.7), self.publish_estimate),
        ]

    def tearDown(self):
        for timer in self.timers:
            timer.shutdown()

    def publish_odometry(self, _event):
        msg = Odometry()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "uav1/gps_origin"
        msg.pose.pose.position.z = 5.0
        msg.pose.pose.orientation.w = 1.0
        self.odom.publish(msg)

    def publish_estimate(self, _event):
        msg = CentroidEstimate(uav_name="uav2", valid=False)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "uav2/gps_origin"
        self.estimate.publish(msg)

    def on_claim(self, msg):
        with self.lock:
            self.claims.append((time.monotonic(), msg.search_phase))

    def on_state(self, msg):
        with self.lock:
            self.state = msg

    def on_diagnostics(self, msg):
        with self.lock:
            for status in msg.status:
                if status.name == "uav1/sens_fuse":
                    self.fuse_status = (time.monotonic(), status)

    def phase_rate(self, seconds=3.0):
        """[rad/s] of the claims' search phase over the next `seconds`."""
        start = time.monotonic()
        time.sleep(seconds)
        with self.lock:
            phases = [(t, p) for t, p in self.claims if t >= start]
        self.assertGreater(len(phases), 5)
        (t0, p0), (t1, p1) = phases[0], phases[-1]
        return ((p1 - p0) % (2 * math.pi)) / (t1 - t0)

    def test_motion_optimizer_search_speed_and_safety_floor(self):
        client = Client("/uav1/motion_optimizer", timeout=20)
        config = client.get_configuration(timeout=10)
        self.assertAlmostEqual(config["safety_distance"], 1.5)
        self.assertAlmostEqual(config["search_radius"], 4.0)
        flag = rospy.ServiceProxy("/uav1/motion_optimizer/set_flag", SetFlag)
        self.assertTrue(flag(SetFlagRequest(flag=SetFlagRequest.FLAG_AUTOMATIC, value=True)).success)
        slow = self.phase_rate()
        self.assertAlmostEqual(slow, 0.222 / 4.0, delta=0.02)

        answer = client.update_configuration({"search_speed": 0.888})
        self.assertAlmostEqual(answer["search_speed"], 0.888)
        fast = self.phase_rate()
        self.assertAlmostEqual(fast / slow, 4.0, delta=0.8)

        answer = client.update_configuration({"safety_distance": 1.0})
        self.assertAlmostEqual(answer["safety_distance"], 1.5, msg="a distance below the floor must be refused")
        time.sleep(1.5)  # the state is published at 1 Hz
        with self.lock:
            reason = self.state.last_reconfigure
        self.assertIn("refused", reason)
        self.assertIn("floor 1.5", reason)
        answer = client.update_configuration({"safety_distance": 2.5})
        self.assertAlmostEqual(answer["safety_distance"], 2.5)
        answer = client.update_configuration({"search_speed": -1.0})
        self.assertAlmostEqual(answer["search_speed"], 0.888)
        self.assertAlmostEqual(self.phase_rate() / slow, 4.0, delta=0.8)

    def wait_fuse_level(self, level, since, timeout=6.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if self.fuse_status and self.fuse_status[0] > since and self.fuse_status[1].level == level:
                    return self.fuse_status[1]
            time.sleep(0.1)
        with self.lock:
            self.fail("SensFuse status not %d within %.0f s: %r" % (level, timeout, self.fuse_status))

    def test_sens_fuse_timeout_gate_and_averaging(self):
        client = Client("/uav1/sens_fuse", timeout=20)
        self.wait_fuse_level(DiagnosticStatus.OK, time.monotonic())
        answer = client.update_configuration({"neighbour_timeout": 0.1})
        self.assertAlmostEqual(answer["neighbour_timeout"], 0.1)
        status = self.wait_fuse_level(DiagnosticStatus.WARN, time.monotonic())
        self.assertIn("uav2 stale", status.message)
        client.update_configuration({"neighbour_timeout": 2.0})
        self.wait_fuse_level(DiagnosticStatus.OK, time.monotonic())

        answer = client.update_configuration({"gate_chi2": -1.0})
        self.assertAlmostEqual(answer["gate_chi2"], 16.27)
        answer = client.update_configuration({"averaging": "median", "gate_chi2": 9.0})
        self.assertEqual((answer["averaging"], answer["gate_chi2"]), ("information", 16.27), "all or nothing")
        answer = client.update_configuration({"averaging": "mean", "gate_chi2": 9.0})
        self.assertEqual((answer["averaging"], answer["gate_chi2"]), ("mean", 9.0))

    def test_blob_det_hsv_and_depth_window(self):
        client = Client("/uav1/blob_det", timeout=20)
        config = client.get_configuration(timeout=10)
        bands = yaml.safe_load(config["hsv_ranges"])
        self.assertEqual(sorted(bands), ["blue", "purple", "red"])
        bands["blue"] = [{"h": [80, 120], "s": [75, 255], "v": [150, 255]}]
        answer = client.update_configuration({"hsv_ranges": yaml.safe_dump(bands), "min_blob_area": 400.0})
        self.assertEqual(yaml.safe_load(answer["hsv_ranges"])["blue"], bands["blue"])
        self.assertAlmostEqual(answer["min_blob_area"], 400.0)

        answer = client.update_configuration({"min_depth": 3.0, "max_depth": 2.0})
        self.assertEqual((answer["min_depth"], answer["max_depth"]), (0.2, 15.0))
        wrong = dict(bands, red=[{"h": [0, 300], "s": [50, 255], "v": [200, 255]}])
        answer = client.update_configuration({"hsv_ranges": yaml.safe_dump(wrong)})
        self.assertEqual(yaml.safe_load(answer["hsv_ranges"]), bands)
        answer = client.update_configuration({"hsv_ranges": "{green: [{h: [35, 75], s: [0, 255], v: [0, 255]}]}"})
        self.assertEqual(yaml.safe_load(answer["hsv_ranges"]), bands, "green is not in the active set")


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "reconfigure", ReconfigureTest)
