#!/usr/bin/python3
"""StubSim in the MRS 1.5 profile: names and frames of that era, ground truth, tf, faults, a faster clock."""

import json
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseArray
from mrs_msgs.msg import PoseWithCovarianceArrayStamped
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvRequest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64, String
from visualization_msgs.msg import MarkerArray

UAVS = ["uav7", "uav8"]


def _sleep_sim(seconds, wall_timeout=60.0):
    start_sim, start_wall = rospy.get_time(), time.time()
    while rospy.get_time() - start_sim < seconds and time.time() - start_wall < wall_timeout:
        time.sleep(0.01)


class Profile15Test(unittest.TestCase):
    def test_profile_1_5(self):
        rospy.init_node("stub_sim_profile_1_5_test")
        lock = threading.Lock()
        odom, infos, rtf = {}, {u: [] for u in UAVS}, []

        def on_odom(msg, uav):
            with lock:
                odom[uav] = msg

        def on_info(msg, uav):
            with lock:
                infos[uav].append(msg.header.stamp.to_sec())

        subs = [rospy.Subscriber("/stub_sim/real_time_factor", Float64, lambda m: rtf.append(m.data))]
        for u in UAVS:
            subs.append(rospy.Subscriber("/%s/estimation_manager/odom_main" % u, Odometry, on_odom, callback_args=u))
            subs.append(rospy.Subscriber("/%s/rgbd_down/color/camera_info" % u, CameraInfo, on_info, callback_args=u))
        rospy.wait_for_service("/uav7/control_manager/reference", timeout=30.0)
        topics = {name for name, _ in rospy.get_published_topics()}
        self.assertIn("/uav7/estimation_manager/odom_main", topics)
        self.assertNotIn("/uav7/odometry/odom_main", topics)
        self.assertNotIn("/uav7/odometry/slow_odom", topics)

        # latched ground truth
        world = json.loads(rospy.wait_for_message("/stub_sim/ground_truth/world", String, timeout=10.0).data)
        self.assertEqual(world["name"], "plates_field")
        self.assertEqual(world["uav_names"], UAVS)
        self.assertEqual(world["frame_id"], "uav7/world_origin")
        poses = rospy.wait_for_message("/stub_sim/ground_truth/object_poses", PoseWithCovarianceArrayStamped, 10.0)
        self.assertEqual([p.id for p in poses.poses], list(range(len(world["objects"]))))
        first = world["objects"][0]
        self.assertAlmostEqual(poses.poses[0].pose.position.x, first["position"][0])
        self.assertAlmostEqual(poses.poses[0].pose.position.z, first["top_center"][2])
        markers = rospy.wait_for_message("/stub_sim/ground_truth/objects", MarkerArray, 10.0)
        self.assertEqual(len(markers.markers), len(world["objects"]))
        self.assertEqual({m.ns for m in markers.markers}, {"red", "blue"})

        # autostart: both drones climb to 2.5 m and take references in world_origin
        wall0, sim0 = time.time(), rospy.get_time()
        _sleep_sim(5.0)
        with lock:
            self.assertAlmostEqual(odom["uav7"].pose.pose.position.z, 2.5, delta=0.05)
            self.assertEqual(odom["uav7"].header.frame_id, "uav7/world_origin")
            self.assertEqual(odom["uav7"].child_frame_id, "uav7/fcu")
        call = rospy.ServiceProxy("/uav7/control_manager/reference", ReferenceStampedSrv)
        req = ReferenceStampedSrvRequest()
        req.header.frame_id = "uav7/gps_origin"
        req.reference.position.x, req.reference.position.y, req.reference.position.z = 1.0, 1.0, 3.0
        res = call(req)
        self.assertFalse(res.success)
        self.assertEqual(res.message, "the reference could not be transformed")
        req.header.frame_id = "uav7/world_origin"
        self.assertEqual(call(req).message, "reference set")
        gt = rospy.wait_for_message("/stub_sim/ground_truth/uav_poses", PoseArray, 10.0)
        self.assertEqual(len(gt.poses), 2)

        # tf: origin -> fcu -> downward optical frame
        buf = tf2_ros.Buffer()
        listener = tf2_ros.TransformListener(buf)
        tf = buf.lookup_transform(
            "uav7/world_origin", "uav7/rgbd_down/color_optical", rospy.Time(0), rospy.Duration(5.0)
        )
        q = tf.transform.rotation
        # optical z (third column of the rotation) points down
        z_axis_z = 1.0 - 2.0 * (q.x * q.x + q.y * q.y)
        self.assertLess(z_axis_z, -0.95)
        del listener

        # faster clock: the simulated time runs at about twice the wall time
        _sleep_sim(5.0)
        ratio = (rospy.get_time() - sim0) / (time.time() - wall0)
        self.assertGreater(ratio, 1.6)
        self.assertTrue(rtf and rtf[-1] > 1.6, rtf)

        # faults: uav8's camera stops at t = 8 s, the drone dies at t = 12 s and its odometry ends
        _sleep_sim(max(0.0, 13.5 - rospy.get_time()))
        with lock:
            last_info = infos["uav8"][-1]
            self.assertLess(last_info, 8.05)
            self.assertGreater(infos["uav7"][-1], 13.0)
            dead = odom["uav8"].header.stamp.to_sec()
        self.assertLess(dead, 12.05)
        gt = rospy.wait_for_message("/stub_sim/ground_truth/uav_poses", PoseArray, 10.0)
        self.assertLess(gt.poses[1].position.z, 0.05)  # it fell

        # the false positive: a red square hanging in front of uav7's camera, 1 m from the lens
        img = rospy.wait_for_message("/uav7/rgbd_down/color/image_raw", Image, 10.0)
        depth = rospy.wait_for_message("/uav7/rgbd_down/aligned_depth_to_color/image_raw", Image, 10.0)
        rgb = np.frombuffer(img.data, np.uint8).reshape(img.height, img.width, 3)
        d = np.frombuffer(depth.data, "<u2").reshape(depth.height, depth.width)
        u, v = int(615.0 * 0.3 + 319.5), int(615.0 * 0.2 + 239.5)
        self.assertGreater(int(rgb[v, u, 0]), 200)
        self.assertLess(int(rgb[v, u, 1]), 40)
        patch = d[v - 3 : v + 4, u - 3 : u + 4]
        self.assertAlmostEqual(float(np.median(patch[patch > 0])), 1000.0, delta=20.0)
        for s in subs:
            s.unregister()


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "stub_sim_profile_1_5_test", Profile15Test)
