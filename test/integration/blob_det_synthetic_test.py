#!/usr/bin/python3
"""BlobDet node fed by this test: synthetic rgb8/bgr8 frames, camera_info and a static tf; bad frames are dropped.

The camera hangs 5 m above the world origin's (5, 4) looking straight down (static tf uav1/gps_origin ->
uav1/rgbd_down/color_optical); plates are drawn where that camera sees them, so every detection has a known
world position. Each frame gets its own stamp, so which frames produced a DetectionArray is exact.
"""

import threading
import time
import unittest

import cv2
import numpy as np
import rosgraph
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo, Image

from perception_formation.msg import DetectionArray
from perception_formation.perception.synthetic_images import render_nadir

W, H = 640, 480
FX = FY = 615.0
CX, CY = 319.5, 239.5
CAMERA_POS = (5.0, 4.0, 5.0)
PLATE_TOP = 0.15
PLATES = [("red", (5.0, 3.0)), ("blue", (5.6, 4.4)), ("purple", (4.2, 4.9))]
OPTICAL = "uav1/rgbd_down/color_optical"
SKIP = 3  # skip_first_frames in blob_det_synthetic.test


def image_msg(array, encoding, stamp, frame=OPTICAL):
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.height, msg.width = array.shape[:2]
    msg.encoding = encoding
    msg.step = array.shape[1] * array.itemsize * (array.shape[2] if array.ndim == 3 else 1)
    msg.data = array.tobytes()
    return msg


class BlobDetSyntheticTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("blob_det_synthetic_test")
        cls.received = {}
        cls.debug = []
        cls.cond = threading.Condition()
        cls.last_stamp = rospy.Time(0)
        bgr, depth_m = render_nadir(PLATES, CAMERA_POS, FX, FY, CX, CY, W, H, plate_top=PLATE_TOP, seed=11)
        cls.bgr, cls.depth_mm = bgr, np.round(depth_m * 1000).astype(np.uint16)
        cls.depth_m = depth_m.astype(np.float32)
        cls.pub_rgb = rospy.Publisher("/uav1/rgbd_down/color/image_raw", Image, queue_size=10)
        cls.pub_depth = rospy.Publisher("/uav1/rgbd_down/aligned_depth_to_color/image_raw", Image, queue_size=10)
        cls.pub_info = rospy.Publisher("/uav1/rgbd_down/color/camera_info", CameraInfo, queue_size=1, latch=True)
        cls.sub = rospy.Subscriber("/uav1/blob_det/detections", DetectionArray, cls.on_detections)
        cls.static_tf = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = "uav1/gps_origin", OPTICAL
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = CAMERA_POS
        s = np.sqrt(0.5)  # R_WORLD_OPTICAL_NADIR: 180 deg about (1, -1, 0) / sqrt 2
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = s, -s, 0, 0
        cls.static_tf.sendTransform(t)
        info = CameraInfo()
        info.header.frame_id = OPTICAL
        info.width, info.height = W, H
        info.distortion_model = "plumb_bob"
        info.D = [0.0] * 5
        info.K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
        info.P = [FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0]
        cls.pub_info.publish(info)
        deadline = time.time() + 20.0
        while time.time() < deadline and not (
            cls.pub_rgb.get_num_connections() and cls.pub_depth.get_num_connections() and cls.sub.get_num_connections()
        ):
            time.sleep(0.1)
        time.sleep(1.0)  # camera_info and tf reach the node

    @classmethod
    def on_detections(cls, msg):
        with cls.cond:
            cls.received[msg.header.stamp.to_sec()] = msg
            cls.cond.notify_all()

    def send(self, rgb, rgb_encoding, depth, depth_encoding, frame=OPTICAL):
        """Publish one frame with a fresh stamp (the current time: BlobDet drops frames outside its stamp window),
        distinct from every earlier one; return the stamp [s]."""
        stamp = max(rospy.Time.now(), self.last_stamp + rospy.Duration(0, 1000000))
        type(self).last_stamp = stamp
        self.pub_rgb.publish(image_msg(rgb, rgb_encoding, stamp, frame))
        self.pub_depth.publish(image_msg(depth, depth_encoding, stamp, frame))
        time.sleep(0.05)
        return stamp.to_sec()

    def wait_for(self, stamp, timeout=5.0):
        with self.cond:
            self.cond.wait_for(lambda: stamp in self.received, timeout)
            return self.received.get(stamp)

    def check_plates(self, msg):
        self.assertIsNotNone(msg)
        self.assertEqual(msg.header.frame_id, "uav1/gps_origin")
        self.assertEqual(msg.uav_name, "uav1")
        self.assertEqual(msg.camera_frame_id, OPTICAL)
        self.assertAlmostEqual(msg.camera_position.z, 5.0, places=6)
        self.assertEqual(sorted(d.color for d in msg.detections), ["blue", "purple", "red"])
        truth = dict(PLATES)
        for d in msg.detections:
            x, y = truth[d.color]
            self.assertLess(np.linalg.norm([d.position.x - x, d.position.y - y, d.position.z - PLATE_TOP]), 0.01)
            cov = np.array(d.position_covariance).reshape(3, 3)
            self.assertAlmostEqual(cov[2, 2], (0.005 + 0.002 * 4.85**2) ** 2, delta=1e-5)
            self.assertTrue(np.allclose(cov, cov.T))

    def test_1_warm_up_frames_are_skipped_then_every_frame_is_published(self):
        stamps = [self.send(self.bgr, "bgr8", self.depth_mm, "16UC1") for _ in range(SKIP + 2)]
        last = self.wait_for(stamps[-1])
        self.check_plates(last)
        self.check_plates(self.wait_for(stamps[-2]))
        for s in stamps[:SKIP]:
            self.assertNotIn(s, self.received)

    def test_2_rgb8_and_32fc1(self):
        rgb = cv2.cvtColor(self.bgr, cv2.COLOR_BGR2RGB)
        self.check_plates(self.wait_for(self.send(rgb, "rgb8", self.depth_m, "32FC1")))

    def test_3_empty_scene_is_published_empty(self):
        msg = self.wait_for(
            self.send(render_nadir([], CAMERA_POS, FX, FY, CX, CY, W, H, seed=3)[0], "bgr8", self.depth_mm, "16UC1")
        )
        self.assertIsNotNone(msg)
        self.assertEqual(msg.detections, [])

    def test_4_bad_frames_are_dropped_and_the_node_survives(self):
        mono = cv2.cvtColor(self.bgr, cv2.COLOR_BGR2GRAY)
        bad = [
            self.send(mono, "mono8", self.depth_mm, "16UC1"),  # colour encoding
            self.send(self.bgr, "bgr8", self.depth_mm.astype(np.uint8), "8UC1"),  # depth encoding
            self.send(np.zeros((0, 0, 3), np.uint8), "bgr8", np.zeros((0, 0), np.uint16), "16UC1"),  # empty
            self.send(self.bgr, "bgr8", self.depth_mm[: H // 2, : W // 2].copy(), "16UC1"),  # size mismatch
            self.send(self.bgr, "bgr8", self.depth_mm, "16UC1", frame="uav1/no_such_frame"),  # no tf
        ]
        good = self.send(self.bgr, "bgr8", self.depth_mm, "16UC1")
        self.check_plates(self.wait_for(good))
        time.sleep(0.5)
        for s in bad:
            self.assertNotIn(s, self.received)

    def test_5_debug_image_only_while_subscribed(self):
        images = []
        sub = rospy.Subscriber("/uav1/blob_det/debug_image", Image, images.append)
        deadline = time.time() + 5.0
        while not sub.get_num_connections() and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)
        self.wait_for(self.send(self.bgr, "bgr8", self.depth_mm, "16UC1"))
        deadline = time.time() + 3.0
        while not images and time.time() < deadline:
            time.sleep(0.05)
        self.assertTrue(images)
        self.assertEqual(images[-1].encoding, "bgr8")
        self.assertEqual((images[-1].width, images[-1].height), (W, H))
        sub.unregister()

    def test_6_unknown_colour_set_refuses_to_start(self):
        """blob_det_bad (color_set: sea) must exit before advertising anything."""
        state = rosgraph.Master("/blob_det_synthetic_test").getSystemState()
        publishers = [topic for topic, _ in state[0]]
        self.assertIn("/uav1/blob_det/detections", publishers)
        self.assertNotIn("/uav1/blob_det_bad/detections", publishers)


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "blob_det_synthetic", BlobDetSyntheticTest)
