#!/usr/bin/python3
"""Three SensFuse nodes, only uav1 sees the objects: all three agree within 5 cm; when uav1's stream stops the
others keep the last estimate (no drift) and mark it ageing.

The test node plays BlobDet for all drones: scripted DetectionArray messages at 30 Hz for uav1 (three plates with
1 cm noise, now and then a detection with NaN in it), empty arrays for uav2 and uav3.
"""

import threading
import unittest

import numpy as np
import rospy
import rostest
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from perception_formation.msg import CentroidEstimate, Detection, DetectionArray, FormationGoal

UAVS = ["uav1", "uav2", "uav3"]
OBJECTS = [("red", (1.0, 2.0, 0.0)), ("blue", (3.0, 2.0, 0.0)), ("purple", (2.0, 4.0, 0.0))]
TRUE_CENTROID = np.mean([p for _, p in OBJECTS], axis=0)
SIGMA = 0.01


class SensFuseTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("sens_fuse_test", anonymous=True)
        self.lock = threading.Lock()
        self.estimates = {}
        self.goals = {}
        self.markers = None
        self.uav1_streaming = True
        self.rng = np.random.RandomState(0)
        self.pubs = {u: rospy.Publisher("/%s/blob_det/detections" % u, DetectionArray, queue_size=1) for u in UAVS}
        for u in UAVS:
            rospy.Subscriber("/%s/sens_fuse/estimate" % u, CentroidEstimate, self.on_estimate, callback_args=u)
            rospy.Subscriber("/%s/sens_fuse/goal" % u, FormationGoal, self.on_goal, callback_args=u)
        rospy.Subscriber("/uav1/sens_fuse/markers", MarkerArray, self.on_markers)
        for u in UAVS:
            rospy.wait_for_service("/%s/sens_fuse/clear" % u, timeout=20.0)
        self.frame = 0
        self.timer = rospy.Timer(rospy.Duration(1.0 / 30.0), self.publish_frames)

    def tearDown(self):
        self.timer.shutdown()

    def on_estimate(self, msg, uav):
        with self.lock:
            self.estimates[uav] = msg

    def on_goal(self, msg, uav):
        with self.lock:
            self.goals[uav] = msg

    def on_markers(self, msg):
        with self.lock:
            self.markers = msg

    def publish_frames(self, _event):
        self.frame += 1
        stamp = rospy.Time.now()
        for u in UAVS:
            msg = DetectionArray()
            msg.header.stamp = stamp
            msg.header.frame_id = "%s/gps_origin" % u
            msg.uav_name = u
            if u == "uav1":
                if not self.uav1_streaming:
                    continue
                for color, p in OBJECTS:
                    d = Detection()
                    d.color = color
                    d.position.x, d.position.y, d.position.z = np.asarray(p) + self.rng.normal(0.0, SIGMA, 3)
                    d.position_covariance = (SIGMA**2 * np.eye(3)).reshape(9).tolist()
                    msg.detections.append(d)
                if self.frame % 20 == 0:  # malformed detection: must be dropped, not crash or move the estimate
                    msg.detections[0].position.x = float("nan")
            self.pubs[u].publish(msg)

    def snapshot(self):
        with self.lock:
            return dict(self.estimates), dict(self.goals)

    def position(self, msg):
        return np.array([msg.position.x, msg.position.y, msg.position.z])

    def wait_for(self, predicate, timeout):
        end = rospy.Time.now() + rospy.Duration(timeout)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            if predicate():
                return True
            rospy.sleep(0.1)
        return predicate()

    def test_agree_then_keep_last_estimate_when_the_seeing_drone_stops(self):
        def agreed():
            estimates, _ = self.snapshot()
            if len(estimates) < 3 or not all(e.valid and not e.ageing for e in estimates.values()):
                return False
            positions = [self.position(estimates[u]) for u in UAVS]
            return max(np.linalg.norm(a - b) for a in positions for b in positions) < 0.05

        self.assertTrue(self.wait_for(agreed, 15.0), "estimates did not agree within 5 cm: %s" % (self.snapshot(),))
        rospy.sleep(1.0)  # stays in agreement
        estimates, goals = self.snapshot()
        positions = {u: self.position(estimates[u]) for u in UAVS}
        for u in UAVS:
            self.assertLess(np.linalg.norm(positions[u] - TRUE_CENTROID), 0.05, u)
            for v in UAVS:
                self.assertLess(np.linalg.norm(positions[u] - positions[v]), 0.05, (u, v))
            self.assertTrue(goals[u].valid)
            self.assertEqual(goals[u].num_objects, 3)
            self.assertGreaterEqual(goals[u].formation_radius, 4.0)
        self.assertEqual(estimates["uav1"].num_objects, 3)
        self.assertEqual(len([o for o in estimates["uav1"].objects if o.confirmed]), 3)
        with self.lock:
            namespaces = {m.ns for m in self.markers.markers} if self.markers else set()
        self.assertTrue({"estimate", "goal", "detections"} <= namespaces, namespaces)

        self.uav1_streaming = False
        stop = rospy.Time.now()
        self.assertTrue(
            self.wait_for(lambda: all(e.ageing for e in self.snapshot()[0].values()), 10.0),
            "estimates not marked ageing after uav1 stopped",
        )
        first, first_goals = self.snapshot()
        rospy.sleep(3.0)
        later, later_goals = self.snapshot()
        for u in UAVS:
            self.assertTrue(later[u].valid, u)
            self.assertTrue(later[u].ageing, u)
            self.assertTrue(later_goals[u].valid and later_goals[u].ageing, u)
            self.assertLess(np.linalg.norm(self.position(later[u]) - positions["uav1"]), 0.05, u)
            np.testing.assert_allclose(self.position(later[u]), self.position(first[u]), atol=1e-9)  # no drift
            self.assertLess(later[u].header.stamp, stop)  # nothing newer than the last measurement was invented
            self.assertTrue(np.all(np.isfinite(later[u].covariance)))
            self.assertEqual(list(later[u].covariance), list(first[u].covariance))

        clear = rospy.ServiceProxy("/uav2/sens_fuse/clear", Trigger)
        self.assertTrue(clear().success)


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "sens_fuse", SensFuseTest)
