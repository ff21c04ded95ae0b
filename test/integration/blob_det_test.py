#!/usr/bin/python3
"""BlobDet on the stub simulator: hovering 5 m above the plates of `plates_field`, detections are within 5 cm RMS.

The drone takes off, is sent through /uav1/control_manager/reference to three hover points from which every
plate of the world is in view (not cut by the image border), and the detections received while it hovers are
matched to the world file's plates. Truth is the centre of each plate's top face (the surface the camera sees).
"""

import math
import os
import threading
import unittest

import cv2
import numpy as np
import rospkg
import rospy
import rostest
import yaml
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvRequest
from nav_msgs.msg import Odometry
from std_srvs.srv import Trigger

from perception_formation.msg import DetectionArray
from perception_formation.perception.color_sets import select_color_set

WORLD = "plates_field"
HEIGHT = 5.0  # [m] above the plates
HOVER_POINTS = [(4.0, 4.75), (6.0, 3.5), (5.5, 7.0)]  # together they see all five plates away from the border
HOVER_TIME = 2.0  # [s] of detections collected per hover point
MATCH_RADIUS = 0.5  # [m] a detection farther than this from every plate of its colour is a false detection
BORDER = 40  # [px] detections nearer the image border may be cut plates (centre of the visible part only)
W, H = 640, 480


def hsv_label(rgb01):
    """Colour label the default `ground` table gives a plate colour (RGB in [0, 1])."""
    pixel = np.array([[[round(255 * c) for c in rgb01]]], np.uint8)
    hsv = cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV)
    for color in select_color_set("ground"):
        for band in color.bands:
            if cv2.inRange(hsv, np.array(band.lower, np.uint8), np.array(band.upper, np.uint8))[0, 0]:
                return color.name
    return None


def world_plates():
    path = os.path.join(rospkg.RosPack().get_path("perception_formation"), "config", "worlds", WORLD + ".yaml")
    with open(path) as f:
        world = yaml.safe_load(f)
    plates = []
    for obj in world["objects"]:
        x, y, z = obj["position"]
        plates.append((obj["name"], hsv_label(obj["color"]), np.array([x, y, z + 0.5 * obj.get("thickness", 0.0)])))
    return plates


class BlobDetOnStubSimTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("blob_det_test")
        self.lock = threading.Lock()
        self.position = None
        self.speed = None
        self.collecting = False
        self.detections = []  # (label, position, pixel u, v)
        self.messages = 0
        self.frames = set()  # header frame_ids of the collected messages
        rospy.Subscriber("/uav1/odometry/odom_main", Odometry, self.on_odom, queue_size=1)
        rospy.Subscriber("/uav1/blob_det/detections", DetectionArray, self.on_detections, queue_size=20)

    def on_odom(self, msg):
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        with self.lock:
            self.position = np.array([p.x, p.y, p.z])
            self.speed = math.sqrt(v.x**2 + v.y**2 + v.z**2)

    def on_detections(self, msg):
        with self.lock:
            self.messages += 1
            if not self.collecting:
                return
            self.frames.add(msg.header.frame_id)
            for d in msg.detections:
                self.detections.append(
                    (d.color, np.array([d.position.x, d.position.y, d.position.z]), d.pixel_u, d.pixel_v)
                )

    def wait_until(self, predicate, timeout, what):
        deadline = rospy.get_rostime() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.get_rostime() < deadline:
            with self.lock:
                if predicate():
                    return
            rospy.sleep(0.1)
        self.fail("timed out (%g s sim time) waiting for %s" % (timeout, what))

    def fly_to(self, x, y, z):
        req = ReferenceStampedSrvRequest()
        req.header.frame_id = "uav1/gps_origin"
        req.reference.position.x, req.reference.position.y, req.reference.position.z = x, y, z
        req.reference.heading = 0.0
        answer = self.reference(req)
        self.assertTrue(answer.success, answer.message)
        target = np.array([x, y, z])
        self.wait_until(
            lambda: np.linalg.norm(self.position - target) < 0.05 and self.speed < 0.05, 40.0, "arrival at %s" % target
        )

    def test_detections_within_5cm_rms_at_5m(self):
        plates = world_plates()
        self.assertEqual(sorted({p[1] for p in plates}), ["blue", "red"])
        for name in ("/uav1/uav_manager/takeoff", "/uav1/control_manager/reference"):
            rospy.wait_for_service(name, timeout=30.0)
        self.reference = rospy.ServiceProxy("/uav1/control_manager/reference", ReferenceStampedSrv)
        self.wait_until(lambda: self.position is not None, 20.0, "odometry")
        answer = rospy.ServiceProxy("/uav1/uav_manager/takeoff", Trigger)()
        self.assertTrue(answer.success, answer.message)
        self.wait_until(lambda: self.position[2] > 2.0 and self.speed < 0.05, 30.0, "the end of the takeoff")
        self.wait_until(lambda: self.messages > 0, 10.0, "BlobDet's first DetectionArray")
        z = HEIGHT + max(p[2][2] for p in plates)
        for x, y in HOVER_POINTS:
            self.fly_to(x, y, z)
            with self.lock:
                self.collecting = True
            rospy.sleep(HOVER_TIME)
            with self.lock:
                self.collecting = False

        with self.lock:
            detections = list(self.detections)
            self.assertEqual(self.frames, {"uav1/gps_origin"})
        inner = [d for d in detections if BORDER <= d[2] <= W - 1 - BORDER and BORDER <= d[3] <= H - 1 - BORDER]
        self.assertGreater(len(inner), 0.5 * len(detections))
        errors, seen = [], set()
        for label, pos, _, _ in inner:
            same = [p for p in plates if p[1] == label]
            self.assertTrue(same, "detection of colour %s, which no plate has" % label)
            name, _, truth = min(same, key=lambda p: np.linalg.norm(p[2] - pos))
            err = float(np.linalg.norm(truth - pos))
            self.assertLess(err, MATCH_RADIUS, "%s detection at %s matches no plate" % (label, pos))
            errors.append(err)
            seen.add(name)
        self.assertEqual(seen, {p[0] for p in plates}, "every plate seen")
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        rospy.loginfo(
            "blob_det on %s: %d detections, RMS error %.4f m, max %.4f m", WORLD, len(errors), rms, max(errors)
        )
        self.assertLess(rms, 0.05)


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "blob_det", BlobDetOnStubSimTest)
