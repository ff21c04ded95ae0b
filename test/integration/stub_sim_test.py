#!/usr/bin/python3
"""StubSim through ROS: takeoff, a reference reached in the time the constraints predict, MRS-like refusals that
do not move the drone, and three drones at the requested real-time factor with every camera at its rate."""

import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from mrs_msgs.msg import ControlManagerDiagnostics
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvRequest, String, Vec4
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String as StringMsg
from std_srvs.srv import Trigger

from perception_formation.sim.flight import CONSTRAINTS, TAKEOFF_HEIGHT, predicted_travel_time
from perception_formation.sim.simulation import CAMERA_OFFSET_FCU

UAVS = ["uav1", "uav2", "uav3"]
CAMERA_RATE = 30.0


def _wait_until(predicate, sim_timeout, wall_timeout=60.0):
    """Poll until predicate() in simulated time; returns its last value."""
    start_sim, start_wall = rospy.get_time(), time.time()
    while not rospy.is_shutdown():
        value = predicate()
        if value or rospy.get_time() - start_sim > sim_timeout or time.time() - start_wall > wall_timeout:
            return value
        time.sleep(0.005)
    return False


class StubSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("stub_sim_test")
        cls.lock = threading.Lock()
        cls.odom = {}
        cls.subs = [
            rospy.Subscriber("/%s/odometry/odom_main" % u, Odometry, cls._on_odom, callback_args=u) for u in UAVS
        ]
        for u in UAVS:
            rospy.wait_for_service("/%s/control_manager/reference" % u, timeout=30.0)
        _wait_until(lambda: rospy.get_time() > 0.5, 30.0)

    @classmethod
    def _on_odom(cls, msg, uav):
        with cls.lock:
            cls.odom[uav] = (msg.header.stamp.to_sec(), msg)

    def _position(self, uav):
        with self.lock:
            msg = self.odom[uav][1]
        p = msg.pose.pose.position
        return np.array([p.x, p.y, p.z])

    def _reference(self, uav, frame, x, y, z, heading=0.0):
        call = rospy.ServiceProxy("/%s/control_manager/reference" % uav, ReferenceStampedSrv)
        req = ReferenceStampedSrvRequest()
        req.header.frame_id = frame
        req.reference.position.x, req.reference.position.y, req.reference.position.z = x, y, z
        req.reference.heading = heading
        return call(req)

    @classmethod
    def _on_diagnostics(cls, msg, uav):
        with cls.lock:
            cls.diagnostics.setdefault(uav, []).append((rospy.get_time(), msg))

    def _latest_diagnostics(self, uav):
        with self.lock:
            return self.diagnostics[uav][-1][1] if self.diagnostics.get(uav) else None

    def test_0_control_manager_diagnostics(self):
        """10 Hz ControlManagerDiagnostics (1.0.4 md5) saying flying_normally and the tracker, a tracker switch, and
        the last refusal on the stub's own topic."""
        self.__class__.diagnostics = {}
        subs = [
            rospy.Subscriber(
                "/%s/control_manager/diagnostics" % u, ControlManagerDiagnostics, self._on_diagnostics, callback_args=u
            )
            for u in UAVS
        ]
        refusals = []
        refusal_sub = rospy.Subscriber("/stub_sim/uav3/last_refusal", StringMsg, lambda m: refusals.append(m.data))
        self.assertEqual(ControlManagerDiagnostics._md5sum, "739e0d9e7c44e1a1b9b450d58889c80b")
        uav = "uav3"
        self.assertTrue(_wait_until(lambda: self._latest_diagnostics(uav) is not None, 5.0))
        _wait_until(lambda: False, 2.0)
        with self.lock:
            stamps = [t for t, _ in self.diagnostics[uav]]
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        self.assertAlmostEqual(rate, 10.0, delta=1.5)
        first = self._latest_diagnostics(uav)
        self.assertEqual((first.uav_name, first.flying_normally, first.active_tracker), (uav, False, "NullTracker"))
        refused = self._reference(uav, "", 1.0, 1.0, 3.0)
        self.assertTrue(_wait_until(lambda: refusals and refusals[-1] == refused.message, 2.0), refusals)
        self.assertTrue(rospy.ServiceProxy("/%s/uav_manager/takeoff" % uav, Trigger)().success)
        self.assertTrue(_wait_until(lambda: self._latest_diagnostics(uav).flying_normally, 10.0))
        self.assertEqual(self._latest_diagnostics(uav).active_tracker, "MpcTracker")
        switch = rospy.ServiceProxy("/%s/control_manager/switch_tracker" % uav, String)(value="LineTracker")
        self.assertTrue(switch.success, switch.message)
        self.assertTrue(_wait_until(lambda: self._latest_diagnostics(uav).active_tracker == "LineTracker", 1.0))
        self.assertTrue(rospy.ServiceProxy("/%s/control_manager/switch_tracker" % uav, String)("MpcTracker").success)
        for sub in subs + [refusal_sub]:
            sub.unregister()

    def test_1_takeoff_reference_hover_and_refusals(self):
        uav = "uav1"
        self.assertTrue(_wait_until(lambda: uav in self.odom, 10.0))
        ground = self._position(uav)
        self.assertAlmostEqual(ground[2], 0.0, places=3)
        res = self._reference(uav, "", 1.0, 1.0, 3.0)
        self.assertFalse(res.success)
        self.assertIn("NullTracker", res.message)
        takeoff = rospy.ServiceProxy("/%s/uav_manager/takeoff" % uav, Trigger)()
        self.assertTrue(takeoff.success, takeoff.message)
        self.assertTrue(_wait_until(lambda: abs(self._position(uav)[2] - TAKEOFF_HEIGHT) < 0.05, 10.0))
        # the LandoffTracker hands over to the MpcTracker once the climb is over
        self.assertTrue(_wait_until(lambda: self._reference(uav, "", *self._position(uav)).success, 5.0))
        _wait_until(lambda: False, 0.5)
        start = self._position(uav)
        goal = start + np.array([6.0, 3.0, 1.0])
        predicted = predicted_travel_time(start, goal, CONSTRAINTS["medium"])
        t0 = rospy.get_time()
        res = self._reference(uav, "uav1/gps_origin", *goal)
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.message, "reference set")
        arrived = _wait_until(lambda: np.linalg.norm(self._position(uav) - goal) < 0.1, 2.0 * predicted)
        took = rospy.get_time() - t0
        self.assertTrue(arrived, "did not reach the goal")
        self.assertLess(abs(took - predicted), 0.2 * predicted, "took %.2f s, predicted %.2f s" % (took, predicted))
        # it hovers there
        _wait_until(lambda: False, 2.0)
        self.assertLess(np.linalg.norm(self._position(uav) - goal), 0.05)

        refusals = [
            ("", float("nan"), 0.0, 3.0, "NaN"),
            ("uav1/nowhere_origin", 1.0, 1.0, 3.0, "could not be transformed"),
            ("", 100.0, 0.0, 3.0, "outside of the safety area!"),
            ("", 1.0, 1.0, 25.0, "outside of the safety area!"),
        ]
        for frame, x, y, z, text in refusals:
            res = self._reference(uav, frame, x, y, z)
            self.assertFalse(res.success, (frame, x, y, z))
            self.assertIn(text, res.message)
        goto = rospy.ServiceProxy("/%s/control_manager/goto" % uav, Vec4)(goal=[60.0, 0.0, 3.0, 0.0])
        self.assertFalse(goto.success)
        self.assertIn("outside of the safety area!", goto.message)
        _wait_until(lambda: False, 1.0)
        self.assertLess(np.linalg.norm(self._position(uav) - goal), 0.05, "a refused reference moved the drone")
        # goto_relative moves it by the offset
        rel = rospy.ServiceProxy("/%s/control_manager/goto_relative" % uav, Vec4)(goal=[-1.0, 0.0, 0.0, 0.0])
        self.assertTrue(rel.success, rel.message)
        self.assertTrue(_wait_until(lambda: np.linalg.norm(self._position(uav) - goal - [-1, 0, 0]) < 0.1, 5.0))
        # control_manager/hover, which the MotionOptimizer's failsafe calls: served as MRS does
        hover = rospy.ServiceProxy("/%s/control_manager/hover" % uav, Trigger)()
        self.assertEqual((hover.success, hover.message), (True, "hover initiated"))
        grounded = rospy.ServiceProxy("/uav2/control_manager/hover", Trigger)()
        self.assertFalse(grounded.success)
        self.assertIn("NullTracker", grounded.message)

    def test_2_three_drones_at_the_requested_rtf_and_camera_rates(self):
        counts = {u: 0 for u in UAVS}
        stamps = {u: [] for u in UAVS}
        infos = {}
        depth_seen = {}
        lock = threading.Lock()

        def on_image(msg, uav):
            with lock:
                counts[uav] += 1

        def on_info(msg, uav):
            with lock:
                infos[uav] = msg
                stamps[uav].append(msg.header.stamp.to_sec())

        def on_depth(msg, uav):
            with lock:
                depth_seen[uav] = msg

        subs = []
        for u in UAVS:
            subs.append(
                rospy.Subscriber(
                    "/%s/rgbd_down/color/image_raw" % u,
                    rospy.AnyMsg,
                    on_image,
                    callback_args=u,
                    queue_size=30,
                    buff_size=8 << 20,
                )
            )
            subs.append(
                rospy.Subscriber(
                    "/%s/rgbd_down/color/camera_info" % u, CameraInfo, on_info, callback_args=u, queue_size=200
                )
            )
        subs.append(
            rospy.Subscriber(
                "/uav2/rgbd_down/aligned_depth_to_color/image_raw",
                Image,
                on_depth,
                callback_args="uav2",
                queue_size=2,
                buff_size=4 << 20,
            )
        )
        slow = []
        subs.append(rospy.Subscriber("/uav3/odometry/slow_odom", Odometry, lambda m: slow.append(m.header.stamp)))
        _wait_until(lambda: False, 1.0)  # connections up
        with lock:
            for u in UAVS:
                counts[u] = 0
                stamps[u] = []
            del slow[:]
        sim0, wall0 = rospy.get_time(), time.time()
        _wait_until(lambda: False, 5.0, wall_timeout=30.0)
        sim1, wall1 = rospy.get_time(), time.time()
        with lock:
            got = dict(counts)
            got_stamps = {u: list(s) for u, s in stamps.items()}
        for s in subs:
            s.unregister()
        rtf = (sim1 - sim0) / (wall1 - wall0)
        self.assertAlmostEqual(len(slow) / (sim1 - sim0), 2.0, delta=0.5)  # MRS 1.0 slow_odom at 2 Hz
        self.assertGreater(rtf, 0.85, "real-time factor %.2f of 1.0" % rtf)
        for u in UAVS:
            sim_rate = (len(got_stamps[u]) - 1) / (got_stamps[u][-1] - got_stamps[u][0])
            self.assertAlmostEqual(sim_rate, CAMERA_RATE, delta=0.1 * CAMERA_RATE, msg="%s %.1f Hz" % (u, sim_rate))
            # Every image travels with its camera_info. Frames are lost only when this process cannot take the
            # 3 x 30 x 0.9 MB/s in wall time and rospy's queues drop them; measured with 2 cores at load 16-26:
            # 149-151 of 150 images per drone at real-time factors 0.27-0.86 (the simulation slows, not the transport).
            self.assertGreater(got[u], 0.85 * CAMERA_RATE * (sim1 - sim0), "%s: %d images" % (u, got[u]))
            info = infos[u]
            self.assertEqual((info.width, info.height, info.distortion_model), (640, 480, "plumb_bob"))
            self.assertEqual(info.header.frame_id, "%s/rgbd_down/color_optical" % u)
            self.assertAlmostEqual(info.K[0], 615.0)
            self.assertEqual(list(info.D), [0.0] * 5)
        depth = depth_seen["uav2"]
        self.assertEqual((depth.encoding, depth.width, depth.height, depth.step), ("16UC1", 640, 480, 1280))
        values = np.frombuffer(depth.data, dtype="<u2")
        # uav2 sits on the ground at its spawn: its camera is 8 cm above the grass, nearer than the 0.2 m minimum
        self.assertEqual(np.count_nonzero(values), 0, "uav2's camera 8 cm above the ground sees depth")
        self._check_depth_above_red_1()

    def _check_depth_above_red_1(self):
        """test_1 leaves uav1 hovering 1 m higher than the take-off height right above red_1 (a 0.3 m cube centred
        on the ground at (5, 3)): its depth image is the ground at the camera's height with the cube's top 0.15 m
        nearer, covering (0.3 f / d)^2 pixels, and 1 % of the pixels without data (missing_depth_fraction)."""
        msg = rospy.wait_for_message("/uav1/rgbd_down/aligned_depth_to_color/image_raw", Image, timeout=10.0)
        position = self._position("uav1")
        self.assertLess(np.linalg.norm(position[:2] - [5.0, 3.0]), 0.1, "uav1 is not above red_1")
        height = position[2] + CAMERA_OFFSET_FCU[2]
        depth = np.frombuffer(msg.data, dtype="<u2").astype(float) / 1000.0
        valid = depth[depth > 0]
        self.assertAlmostEqual(1.0 - valid.size / depth.size, 0.01, delta=0.005)
        self.assertAlmostEqual(np.median(valid), height, delta=0.01)
        cube_top = height - 0.15
        sigma = 0.005 + 0.002 * cube_top**2  # the sensor model's depth noise
        on_cube = np.count_nonzero(np.abs(valid - cube_top) < 2.0 * sigma)
        # 95 % of the cube's pixels lie within 2 sigma; its drawn outline and ground pixels 3.5 sigma off add ~8 %
        expected = 0.99 * (0.3 * 615.0 / cube_top) ** 2
        self.assertAlmostEqual(
            on_cube / expected, 1.0, delta=0.15, msg="%d cube pixels, %.0f expected" % (on_cube, expected)
        )


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "stub_sim_test", StubSimTest)
