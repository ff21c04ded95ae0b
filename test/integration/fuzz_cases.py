"""The malformed messages of fuzz_test.py: a well-behaved forged uav3, and a catalogue of malformed cases of the
real message types for every input topic of a drone (issue 18; the control manager's in fuzz_cases_mrs, the
coverage maps' in fuzz_cases_coverage)."""

import math

import numpy as np
import rospy
from fuzz_cases_coverage import coverage_cases
from fuzz_cases_mrs import control_manager_cases
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image

from perception_formation.msg import (
    CentroidEstimate,
    Detection,
    DetectionArray,
    FormationClaim,
    FormationGoal,
    ObjectEstimate,
)

FORGED = "uav3"
CENTROID = (6.0, 5.7, 0.0)  # the world's objects, what a well-behaved uav3 reports
UAV3_POSITION = (6.0, 0.0, 5.0)  # its third spawn at the formation height
NAN, INF = float("nan"), float("inf")
MAX_STAMP = rospy.Time(4294967295, 0)
ABSURD = {"nan": NAN, "inf": INF, "1e150": 1e150, "1e155": 1e155, "1e200": 1e200, "1e308": 1e308}


def _xyz(point, values):
    point.x, point.y, point.z = (float(v) for v in values)
    return point


def finite(*values):
    return all(math.isfinite(v) for v in values)


class Forger:
    """The well-behaved uav3 messages and the catalogue `cases` of malformed ones. `camera` is the simulator's
    camera_info (size, intrinsics, frame), `phase_source()` the search phase uav3 claims (a real drone's), `rng` a
    seeded numpy generator (positions of the huge arrays)."""

    def __init__(self, rng, camera, phase_source):
        self.rng = rng
        self.camera = camera
        self.phase_source = phase_source
        self.heavy = {
            "detections_10000": self._detections_many(10000),
            "objects_1000": self._objects_many(1000),
            "objects_10000": self._objects_many(10000),
        }
        self.cases = self._catalogue()

    @staticmethod
    def frame(uav):
        return "%s/gps_origin" % uav

    @staticmethod
    def now():
        return rospy.Time.now()

    # -- well-behaved messages ---------------------------------------------------------------------------------
    def estimate(self):
        msg = CentroidEstimate()
        msg.header.stamp = self.now()
        msg.header.frame_id = self.frame(FORGED)
        msg.uav_name = FORGED
        msg.valid = True
        _xyz(msg.position, CENTROID)
        msg.covariance = (0.01 * np.eye(6)).reshape(36).tolist()
        msg.num_objects = 10
        msg.num_measurements = 100
        msg.spread_radius = 3.5
        return msg

    def claim(self):
        msg = FormationClaim()
        msg.header.stamp = self.now()
        msg.header.frame_id = self.frame(FORGED)
        msg.uav_name = FORGED
        msg.slot_index = -1
        msg.num_slots = 3
        msg.formation_radius = 4.0
        msg.search_phase = self.phase_source()
        _xyz(msg.position, UAV3_POSITION)
        _xyz(msg.slot_position, UAV3_POSITION)
        return msg

    def detections(self, uav, items):
        msg = DetectionArray()
        msg.header.stamp = self.now()
        msg.header.frame_id = self.frame(uav)
        msg.uav_name = uav
        msg.camera_frame_id = "%s/rgbd_down/color_optical" % uav
        _xyz(msg.camera_position, (0.0, 0.0, 5.0))
        for color, position, covariance in items:
            d = Detection(color=color, pixel_area=400.0, pixel_u=10.0, pixel_v=10.0, depth=5.0)
            _xyz(d.position, position)
            d.position_covariance = np.asarray(covariance, dtype=float).reshape(9).tolist()
            msg.detections.append(d)
        return msg

    def odometry(self, uav, position=(0.0, 0.0, 5.0)):
        msg = Odometry()
        msg.header.stamp = self.now()
        msg.header.frame_id = self.frame(uav)
        msg.child_frame_id = "%s/fcu" % uav
        _xyz(msg.pose.pose.position, position)
        msg.pose.pose.orientation.w = 1.0
        return msg

    def goal(self, uav):
        msg = FormationGoal()
        msg.header.stamp = self.now()
        msg.header.frame_id = self.frame(uav)
        msg.valid = True
        _xyz(msg.centroid, CENTROID)
        msg.centroid_covariance = (0.01 * np.eye(3)).reshape(9).tolist()
        msg.formation_radius = 4.0
        msg.num_objects = 10
        return msg

    def camera_info(self):
        info = CameraInfo()
        c = self.camera
        info.width, info.height, info.distortion_model = c.width, c.height, c.distortion_model
        info.D, info.K, info.R, info.P = list(c.D), list(c.K), list(c.R), list(c.P)
        info.header.stamp = self.now()
        info.header.frame_id = c.header.frame_id
        return info

    def image_pair(self, uav, stamp=None, width=None, height=None, blob=True):
        """A well-formed colour (rgb8, a red square in the middle when `blob`) and depth (16UC1, 5 m) pair."""
        w = self.camera.width if width is None else width
        h = self.camera.height if height is None else height
        rgb = np.zeros((h, w, 3), np.uint8)
        rgb[:, :] = (40, 120, 40)
        if blob:
            rgb[h // 2 - h // 8 : h // 2 + h // 8, w // 2 - h // 8 : w // 2 + h // 8] = (255, 0, 0)
        depth = np.full((h, w), 5000, "<u2")
        color = Image(height=h, width=w, encoding="rgb8", is_bigendian=0, step=3 * w, data=rgb.tobytes())
        color.header.stamp = self.now() - rospy.Duration(0.2) if stamp is None else stamp
        color.header.frame_id = "%s/rgbd_down/color_optical" % uav
        dmsg = Image(height=h, width=w, encoding="16UC1", is_bigendian=0, step=2 * w, data=depth.tobytes())
        dmsg.header = color.header
        return color, dmsg

    # -- the catalogue -------------------------------------------------------------------------------------------
    def _objects_many(self, n):
        rng = np.random.default_rng(int(self.rng.integers(1 << 31)))
        objects = []
        for i in range(n):
            o = ObjectEstimate(id=i, color=("red", "blue", "purple")[i % 3], num_measurements=10, confirmed=True)
            _xyz(o.position, (rng.uniform(-25, 25), rng.uniform(-25, 25), 0.0))
            o.position_covariance = (0.01 * np.eye(3)).reshape(9).tolist()
            objects.append(o)
        return objects

    def _detections_many(self, n):
        rng = np.random.default_rng(int(self.rng.integers(1 << 31)))
        return [("red", (rng.uniform(-25, 25), rng.uniform(-25, 25), 0.1), 0.01 * np.eye(3)) for _ in range(n)]

    def _catalogue(self):
        """[(name, heavy, build(uav) -> [(topic, msg)])]; `uav` is the drone whose inputs are targeted."""
        cases = []

        def add(name, build, heavy=False):
            cases.append((name, heavy, build))

        est, claim = "/%s/sens_fuse/estimate" % FORGED, "/%s/motion_optimizer/claim" % FORGED

        def estimate_with(change):
            def build(_uav):
                msg = self.estimate()
                change(msg)
                return [(est, msg)]

            return build

        def claim_with(change):
            def build(_uav):
                msg = self.claim()
                change(msg)
                return [(claim, msg)]

            return build

        def stamped(kind):
            def stamp(now):
                if kind == "max":
                    return MAX_STAMP
                if kind == "future":
                    return now + rospy.Duration(1000.0)
                return rospy.Time(1, 0)

            return stamp

        stamps = {k: stamped(k) for k in ("max", "future", "old")}

        # uav3's estimates
        for label, v in ABSURD.items():
            add("estimate position %s" % label, estimate_with(lambda m, v=v: _xyz(m.position, (v, 1.0, 0.0))))
        add("estimate velocity 1e200", estimate_with(lambda m: _xyz(m.velocity, (1e200, 0.0, 0.0))))
        for label, cov in (
            ("1e-320 I", 1e-320 * np.eye(6)),
            ("1e200 I", 1e200 * np.eye(6)),
            ("zero", np.zeros((6, 6))),
            ("negative", -np.eye(6)),
            ("asymmetric", np.eye(6) + np.triu(np.ones((6, 6)), 1)),
            ("nan", np.full((6, 6), NAN)),
        ):
            add(
                "estimate covariance %s" % label,
                estimate_with(lambda m, c=cov: setattr(m, "covariance", c.reshape(36).tolist())),
            )
        for label, v in (("1e200", 1e200), ("inf", INF), ("nan", NAN), ("negative", -5.0)):
            add("estimate spread %s" % label, estimate_with(lambda m, v=v: setattr(m, "spread_radius", v)))
        add("estimate num_objects 2^32-1", estimate_with(lambda m: setattr(m, "num_objects", 4294967295)))

        def with_object(position, covariance, color="red"):
            def change(m):
                o = ObjectEstimate(id=1, color=color, num_measurements=10, confirmed=True)
                _xyz(o.position, position)
                o.position_covariance = np.asarray(covariance, dtype=float).reshape(9).tolist()
                m.objects = [o]

            return change

        good3 = 0.01 * np.eye(3)
        add("estimate object position nan", estimate_with(with_object((NAN, 0, 0), good3)))
        add("estimate object position 1e200", estimate_with(with_object((1e200, 0, 0), good3)))
        add("estimate object covariance 1e-320 I", estimate_with(with_object((5, 5, 0), 1e-320 * np.eye(3))))
        add("estimate object covariance negative", estimate_with(with_object((5, 5, 0), -np.eye(3))))
        add("estimate object without colour", estimate_with(with_object((5, 5, 0), good3, "")))
        for key in ("objects_1000", "objects_10000"):
            add(
                "estimate %s" % key.replace("_", " "),
                estimate_with(lambda m, k=key: setattr(m, "objects", self.heavy[k])),
                True,
            )
        add("estimate frame uav3/map", estimate_with(lambda m: setattr(m.header, "frame_id", "uav3/map")))
        add("estimate frame empty", estimate_with(lambda m: setattr(m.header, "frame_id", "")))
        add("estimate name uav1 on uav3's topic", estimate_with(lambda m: setattr(m, "uav_name", "uav1")))
        add("estimate name uav9", estimate_with(lambda m: setattr(m, "uav_name", "uav9")))
        for label, stamp in stamps.items():
            add(
                "estimate stamp %s" % label,
                estimate_with(lambda m, s=stamp: setattr(m.header, "stamp", s(m.header.stamp))),
            )
        add("estimate all zero", lambda _uav: [(est, CentroidEstimate())])

        # uav3's claims
        for label, v in ABSURD.items():
            add("claim position %s" % label, claim_with(lambda m, v=v: _xyz(m.position, (v, 0.0, 5.0))))
        add("claim slot_index 2^31-1", claim_with(lambda m: setattr(m, "slot_index", 2147483647)))
        add("claim slot_index -5", claim_with(lambda m: setattr(m, "slot_index", -5)))
        add("claim num_slots 0", claim_with(lambda m: setattr(m, "num_slots", 0)))
        add("claim num_slots 2^32-1", claim_with(lambda m: setattr(m, "num_slots", 4294967295)))
        for label, v in (("1e200", 1e200), ("nan", NAN), ("negative", -4.0)):
            add("claim formation_radius %s" % label, claim_with(lambda m, v=v: setattr(m, "formation_radius", v)))
        for label, v in (("1e200", 1e200), ("nan", NAN), ("-1e10", -1e10)):
            add("claim search_phase %s" % label, claim_with(lambda m, v=v: setattr(m, "search_phase", v)))
        add("claim slot_position nan", claim_with(lambda m: _xyz(m.slot_position, (NAN, NAN, NAN))))
        add("claim name uav1 on uav3's topic", claim_with(lambda m: setattr(m, "uav_name", "uav1")))
        add("claim frame uav3/map", claim_with(lambda m: setattr(m.header, "frame_id", "uav3/map")))
        for label, stamp in stamps.items():
            add("claim stamp %s" % label, claim_with(lambda m, s=stamp: setattr(m.header, "stamp", s(m.header.stamp))))
        add("claim all zero", lambda _uav: [(claim, FormationClaim())])

        # the drone's detections
        def detections_with(items, change=None):
            def build(uav):
                msg = self.detections(uav, items(uav) if callable(items) else items)
                if change is not None:
                    change(msg, uav)
                return [("/%s/blob_det/detections" % uav, msg)]

            return build

        for label, v in ABSURD.items():
            add("detection position %s" % label, detections_with([("red", (v, 2.0, 0.1), good3)]))
        for label, cov in (("1e-320 I", 1e-320 * np.eye(3)), ("1e200 I", 1e200 * np.eye(3)), ("negative", -np.eye(3))):
            add("detection covariance %s" % label, detections_with([("red", (2.0, 2.0, 0.1), cov)]))
        add("detection covariance nan", detections_with([("red", (2.0, 2.0, 0.1), np.full((3, 3), NAN))]))
        add("detection without colour", detections_with([("", (2.0, 2.0, 0.1), good3)]))
        add("detection airborne 100 m", detections_with([("red", (2.0, 2.0, 100.0), good3)]))
        add("detections empty", detections_with([]))
        add("detections 10000", detections_with(self.heavy["detections_10000"]), True)
        add("detections frame uavX/map", detections_with([], lambda m, u: setattr(m.header, "frame_id", u + "/map")))
        add(
            "detections frame empty",
            detections_with([("red", (2.0, 2.0, 0.1), good3)], lambda m, u: setattr(m.header, "frame_id", "")),
        )
        add("detections of another drone", detections_with([], lambda m, u: setattr(m, "uav_name", "uav9")))
        add(
            "detections camera_position 1e200", detections_with([], lambda m, u: _xyz(m.camera_position, (1e200, 0, 5)))
        )
        for label, stamp in stamps.items():
            add(
                "detections stamp %s" % label,
                detections_with(
                    [("red", (2.0, 2.0, 0.1), good3)],
                    lambda m, u, s=stamp: setattr(m.header, "stamp", s(m.header.stamp)),
                ),
            )

        # the drone's camera
        def pair_with(change=None, **kw):
            def build(uav):
                color, depth = self.image_pair(uav, **kw)
                if change is not None:
                    change(color, depth)
                base = "/%s/rgbd_down/" % uav
                return [(base + "color/image_raw", color), (base + "aligned_depth_to_color/image_raw", depth)]

            return build

        def set_fields(msg, **fields):
            for key, value in fields.items():
                setattr(msg, key, value)

        add("image colour encoding mono8", pair_with(lambda c, d: set_fields(c, encoding="mono8")))
        add("image depth encoding rgb8", pair_with(lambda c, d: set_fields(d, encoding="rgb8")))
        add("image encoding garbage", pair_with(lambda c, d: set_fields(c, encoding="banana")))
        add("image data too short", pair_with(lambda c, d: set_fields(c, data=c.data[: len(c.data) // 2])))
        add("image data too long", pair_with(lambda c, d: set_fields(d, data=d.data + b"\0" * 1000)))
        add("image step too small", pair_with(lambda c, d: set_fields(c, step=c.width)))
        add("image width 0", pair_with(lambda c, d: set_fields(c, width=0, step=0)))
        add(
            "image 65535 x 65535 with 10 bytes",
            pair_with(lambda c, d: set_fields(d, width=65535, height=65535, step=131070, data=b"\0" * 10)),
        )
        add("image size not the camera's", pair_with(width=48, height=32))
        add("image big-endian depth", pair_with(lambda c, d: set_fields(d, is_bigendian=1)))
        for label, stamp in stamps.items():

            def stamp_pair(c, d, s=stamp):
                c.header.stamp = s(c.header.stamp)
                d.header = c.header

            add("image pair stamp %s" % label, pair_with(stamp_pair))

        def frame_pair(frame):
            def change(c, d):
                c.header.frame_id = frame
                d.header = c.header

            return change

        add("image pair frame unknown", pair_with(frame_pair("uav9/nowhere")))
        add("image pair frame empty", pair_with(frame_pair("")))

        def info_then_blob(change):
            def build(uav):
                info = self.camera_info()
                info.header.frame_id = "%s/rgbd_down/color_optical" % uav
                change(info)
                out = [("/%s/rgbd_down/color/camera_info" % uav, info)]
                return out + pair_with()(uav)

            return build

        add("camera_info 1000 distortion coefficients", info_then_blob(lambda i: set_fields(i, D=[0.001] * 1000)))
        add("camera_info 3 distortion coefficients", info_then_blob(lambda i: set_fields(i, D=[0.01] * 3)))
        add("camera_info distortion 1e200", info_then_blob(lambda i: set_fields(i, D=[1e200, 0.0, 0.0, 0.0, 0.0])))
        add("camera_info distortion nan", info_then_blob(lambda i: set_fields(i, D=[NAN] * 5)))
        add(
            "camera_info distortion model garbage",
            info_then_blob(lambda i: set_fields(i, D=[0.1] * 5, distortion_model="banana")),
        )
        add("camera_info K zero", info_then_blob(lambda i: set_fields(i, K=[0.0] * 9)))
        add("camera_info K nan", info_then_blob(lambda i: set_fields(i, K=[NAN] * 9)))
        add(
            "camera_info focal 1e150",
            info_then_blob(lambda i: set_fields(i, K=[1e150, 0, i.K[2], 0, 1e150, i.K[5], 0, 0, 1])),
        )
        add("camera_info width 0", info_then_blob(lambda i: set_fields(i, width=0)))
        add("camera_info size 100000", info_then_blob(lambda i: set_fields(i, width=100000, height=100000)))

        # the drone's odometry and SensFuse goal
        def odometry_with(change):
            def build(uav):
                msg = self.odometry(uav)
                change(msg, uav)
                return [("/%s/odometry/odom_main" % uav, msg)]

            return build

        for label, v in ABSURD.items():
            add(
                "odometry position %s" % label,
                odometry_with(lambda m, u, v=v: _xyz(m.pose.pose.position, (v, 0.0, 5.0))),
            )
        add("odometry orientation zero", odometry_with(lambda m, u: setattr(m.pose.pose.orientation, "w", 0.0)))
        add("odometry orientation nan", odometry_with(lambda m, u: setattr(m.pose.pose.orientation, "x", NAN)))
        add("odometry velocity 1e200", odometry_with(lambda m, u: _xyz(m.twist.twist.linear, (1e200, 0, 0))))
        add("odometry frame uavX/map", odometry_with(lambda m, u: setattr(m.header, "frame_id", u + "/map")))
        for label, stamp in stamps.items():
            add(
                "odometry stamp %s" % label,
                odometry_with(lambda m, u, s=stamp: setattr(m.header, "stamp", s(m.header.stamp))),
            )

        def goal_with(change):
            def build(uav):
                msg = self.goal(uav)
                change(msg)
                return [("/%s/sens_fuse/goal" % uav, msg)]

            return build

        for label, v in (("1e200", 1e200), ("nan", NAN), ("negative", -4.0), ("inf", INF)):
            add("goal formation_radius %s" % label, goal_with(lambda m, v=v: setattr(m, "formation_radius", v)))
        for label in ("nan", "1e155", "1e308"):
            add("goal centroid %s" % label, goal_with(lambda m, v=ABSURD[label]: _xyz(m.centroid, (v, 0.0, 0.0))))
        add("goal covariance nan", goal_with(lambda m: setattr(m, "centroid_covariance", [NAN] * 9)))
        add("goal frame uavX/map", goal_with(lambda m: setattr(m.header, "frame_id", "uav1/map")))
        for label, stamp in stamps.items():
            add("goal stamp %s" % label, goal_with(lambda m, s=stamp: setattr(m.header, "stamp", s(m.header.stamp))))
        return cases + control_manager_cases() + coverage_cases()
