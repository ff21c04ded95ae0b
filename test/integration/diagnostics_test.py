#!/usr/bin/python3
"""SensFuse's status on /diagnostics and /diagnostics_agg: OK while uav2's estimates arrive, WARN naming uav2 once
they stop for longer than neighbour_timeout (1 s), OK again when they resume; the aggregator shows it in uav1's
group as /uav1/sens_fuse, and its Team group (every drone's components) takes the worst level."""

import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from perception_formation.msg import CentroidEstimate

NAME = "uav1/sens_fuse"
AGG_NAME = "/uav1/sens_fuse"
TEAM_NAME = "/Team"  # config/diagnostics_aggregator.yaml: every drone's components


class DiagnosticsTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("diagnostics_test", anonymous=True)
        self.lock = threading.Lock()
        self.raw, self.agg, self.team = [], [], []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_raw)
        rospy.Subscriber("/diagnostics_agg", DiagnosticArray, self.on_agg)
        self.pub = rospy.Publisher("/uav2/sens_fuse/estimate", CentroidEstimate, queue_size=1)
        self.streaming = True
        self.timer = rospy.Timer(rospy.Duration(0.1), self.publish_estimate)

    def tearDown(self):
        self.timer.shutdown()

    def publish_estimate(self, _event):
        if not self.streaming:
            return
        msg = CentroidEstimate()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "uav2/gps_origin"
        msg.uav_name = "uav2"
        msg.valid = False  # alive, nothing seen yet: still a fresh neighbour
        self.pub.publish(msg)

    def on_raw(self, msg):
        with self.lock:
            self.raw += [(time.monotonic(), s) for s in msg.status if s.name == NAME]

    def on_agg(self, msg):
        with self.lock:
            self.agg += [(time.monotonic(), s) for s in msg.status if s.name == AGG_NAME]
            self.team += [(time.monotonic(), s) for s in msg.status if s.name == TEAM_NAME]

    def wait_for(self, statuses, level, since, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                found = [s for t, s in getattr(self, statuses) if t > since and s.level == level]
            if found:
                return found[-1]
            time.sleep(0.1)
        with self.lock:
            seen = [(s.level, s.message) for _, s in getattr(self, statuses)[-5:]]
        self.fail("no %s status of level %d within %.0f s; last: %r" % (statuses, level, timeout, seen))

    def test_stale_neighbour_turns_sens_fuse_warn(self):
        start = time.monotonic()
        ok = self.wait_for("raw", DiagnosticStatus.OK, start + 1.5, 20.0)
        self.assertEqual(ok.message, "1 neighbour fresh")
        self.assertEqual(ok.hardware_id, "uav1")
        ages = {v.key: v.value for v in ok.values}
        self.assertLess(float(ages["neighbour uav2 age [s]"]), 1.0)
        self.wait_for("agg", DiagnosticStatus.OK, start, 20.0)
        self.wait_for("team", DiagnosticStatus.OK, start, 20.0)

        self.streaming = False
        stopped = time.monotonic()
        warn = self.wait_for("raw", DiagnosticStatus.WARN, stopped, 5.0)
        self.assertIn("uav2 stale", warn.message)
        self.assertGreater(float({v.key: v.value for v in warn.values}["neighbour uav2 age [s]"]), 1.0)
        agg = self.wait_for("agg", DiagnosticStatus.WARN, stopped, 5.0)
        self.assertIn("uav2 stale", agg.message)
        self.wait_for("team", DiagnosticStatus.WARN, stopped, 5.0)  # the team's worst level
        with self.lock:
            groups = {s.name for _, s in self.agg}
        self.assertNotIn("/Other/" + NAME, groups, "uav1's group did not claim its status")

        self.streaming = True
        self.wait_for("raw", DiagnosticStatus.OK, time.monotonic(), 5.0)


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "diagnostics", DiagnosticsTest)
