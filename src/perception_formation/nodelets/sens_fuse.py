"""SensFuse: the network Kalman filter that makes N drones agree on where the objects are.

Glue only: the algorithm is perception_formation.fusion.centroid_fusion.CentroidFusion. Own detections are fused
as they arrive; the other drones' shared estimates (`/<other>/sens_fuse/estimate`, names from `uav_names`) are
stored; a timer at `rate/publish` lets the filter follow the network, and publishes the estimate (shared), the
formation goal (for the own MotionOptimizer) and RViz covariance ellipsoids. Bad input is dropped with a throttled
warning; a clock jump backwards resets everything.
"""

import numpy as np
import rospy
from geometry_msgs.msg import Point
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import Marker, MarkerArray

from perception_formation.fusion.centroid_fusion import KALMAN_DEFAULTS, MODES, OBJECT_MAP, CentroidFusion, FusionConfig
from perception_formation.fusion.ellipsoid import confidence_scale, covariance_ellipsoid
from perception_formation.fusion.input_validation import ClockWatch, StampPolicy, all_finite, is_covariance
from perception_formation.fusion.network_filter import AVERAGINGS, INFORMATION, SharedEstimate
from perception_formation.fusion.object_map import MapObject
from perception_formation.msg import CentroidEstimate, DetectionArray, FormationGoal, ObjectEstimate
from perception_formation.nodelets.base import Component

_WARN_PERIOD = 5.0

_positive = (lambda v: v > 0, "> 0")
_non_negative = (lambda v: v >= 0, ">= 0")


def estimate_from_msg(msg):
    """(SharedEstimate, [MapObject]) of a CentroidEstimate message."""
    x = [msg.position.x, msg.position.y, msg.position.z, msg.velocity.x, msg.velocity.y, msg.velocity.z]
    estimate = SharedEstimate(
        msg.uav_name,
        msg.header.stamp.to_sec(),
        x,
        np.reshape(msg.covariance, (6, 6)),
        msg.valid,
        msg.spread_radius,
        msg.num_objects,
    )
    objects = [
        MapObject(
            o.id,
            o.color,
            [o.position.x, o.position.y, o.position.z],
            np.reshape(o.position_covariance, (3, 3)),
            o.num_measurements,
            o.confirmed,
        )
        for o in msg.objects
    ]
    return estimate, objects


def objects_problem(objects):
    for o in objects:
        if not (all_finite(o.position) and is_covariance(o.covariance)):
            return "object %d has a non-finite position or a bad covariance" % o.id
    return None


class SensFuse(Component):
    """Per-drone sensor fusion: own detections + neighbours' estimates -> shared estimate and formation goal."""

    default_name = "sens_fuse"

    def initialize(self):
        self.load_identity()
        self.uav_names = self.load_team()

        def number(key, default, rule, unit="", kind=float):
            return self.param(key, default, kind=kind, check=rule[0], why="%s %s" % (unit, rule[1]))

        mode = self.param("mode", OBJECT_MAP, kind=str, check=lambda m: m in MODES, why="one of %s" % ", ".join(MODES))
        averaging = self.param(
            "averaging", INFORMATION, kind=str, check=lambda a: a in AVERAGINGS, why="one of %s" % ", ".join(AVERAGINGS)
        )
        self.ageing_timeout = number("ageing_timeout", 1.0, _positive, "[s]")
        neighbour_timeout = number("neighbour_timeout", 2.0, _positive, "[s]")
        config = FusionConfig(
            mode=mode,
            averaging=averaging,
            q=number("kalman/q", KALMAN_DEFAULTS[mode][0], _positive, "[m^2 per step]"),
            r=number("kalman/r", KALMAN_DEFAULTS[mode][1], _positive, "[m^2]"),
            p0=number("kalman/p0", 1.0, _positive),
            memory_size=number("memory_size", 20, (lambda n: n >= 1, ">= 1"), "", int),
            neighbour_timeout=neighbour_timeout,
            max_extrapolation=self.ageing_timeout,
            gate_chi2=number("gate/chi2", 16.27, _positive, "(squared Mahalanobis distance, 3 dof)"),
            confirm_count=number("gate/confirm_count", 10, (lambda n: n >= 1, ">= 1"), "", int),
            confirm_hits=number("object_map/confirm_hits", 5, (lambda n: n >= 1, ">= 1"), "", int),
            confirm_time=number("object_map/confirm_time", 1.0, _non_negative, "[s]"),
            object_process_noise=number("object_map/process_noise", 1e-4, _non_negative, "[m^2/s]"),
            tentative_timeout=number("object_map/tentative_timeout", 2.0, _positive, "[s]"),
            localisation_noise=number("object_map/localisation_noise", 0.0625, _non_negative, "[m^2]"),
            association_noise=number("object_map/association_noise", 0.0025, _non_negative, "[m^2]"),
            max_object_height=number("max_object_height", 1.5, _positive, "[m] above the world origin"),
            min_radius=number("formation/min_radius", 4.0, _positive, "[m]"),
            radius_scale=number("formation/radius_scale", 0.5, _non_negative),
        )
        self.rate = number("rate/publish", 10.0, _positive, "[Hz]")
        confidence = self.param("marker_confidence", 0.95, kind=float, check=lambda c: 0 < c < 1, why="in (0, 1)")
        self.marker_scale = confidence_scale(confidence)
        self.stamps = StampPolicy(
            number("input/max_future", 0.5, _non_negative, "[s]"), number("input/max_age", 2.0, _positive, "[s]")
        )
        self.clock = ClockWatch(number("input/clock_jump", 1.0, _non_negative, "[s]"))

        self.fusion = CentroidFusion(self.uav_name, self.uav_names, config)
        self.last_detections = []
        self.pub_estimate = rospy.Publisher(self.private("estimate"), CentroidEstimate, queue_size=1)
        self.pub_goal = rospy.Publisher(self.private("goal"), FormationGoal, queue_size=1)
        self.pub_markers = rospy.Publisher(self.private("markers"), MarkerArray, queue_size=1)
        self.srv_clear = rospy.Service(self.private("clear"), Trigger, self.on_clear)
        self.subs = [
            rospy.Subscriber(self.relative("blob_det/detections"), DetectionArray, self.on_detections, queue_size=1)
        ]
        for other in self.uav_names:
            if other != self.uav_name:
                self.subs.append(
                    rospy.Subscriber(
                        "/%s/sens_fuse/estimate" % other,
                        CentroidEstimate,
                        self.on_estimate,
                        callback_args=other,
                        queue_size=len(self.uav_names),
                    )
                )
        self.timer = rospy.Timer(rospy.Duration(1.0 / self.rate), self.on_timer)
        rospy.loginfo(
            "[%s] mode %s, averaging %s, drones %s, world frame %s",
            self.name,
            mode,
            averaging,
            ", ".join(self.uav_names),
            self.world_frame,
        )
        self.is_initialized = True

    def shutdown(self):
        self.timer.shutdown()
        for sub in self.subs:
            sub.unregister()
        self.srv_clear.shutdown()
        for pub in (self.pub_estimate, self.pub_goal, self.pub_markers):
            pub.unregister()

    # -- helpers -----------------------------------------------------------------------------------------------
    def _warn(self, text):
        rospy.logwarn_throttle(_WARN_PERIOD, "[%s] %s" % (self.name, text))

    def _check_clock(self, now):
        """Reset on a clock jump backwards; call with the lock held."""
        if self.clock.jumped_back(now):
            self._warn("clock jumped backwards to %.3f: estimate, memory and map reset" % now)
            self.fusion.clear()
            self.last_detections = []

    # -- callbacks ---------------------------------------------------------------------------------------------
    def on_detections(self, msg):
        if not self.is_initialized:
            return
        now = rospy.Time.now().to_sec()
        if msg.uav_name and msg.uav_name != self.uav_name:
            self._warn("dropping detections of drone %r on the own topic" % msg.uav_name)
            return
        if not self.is_world_frame(msg.header.frame_id):
            self._warn("dropping detections in frame %r (expected %s)" % (msg.header.frame_id, self.world_frame))
            return
        stamp = msg.header.stamp.to_sec()
        problem = self.stamps.problem(stamp, now)
        if problem is not None:
            self._warn("dropping detections: %s" % problem)
            return
        detections = []
        for d in msg.detections:
            position = np.array([d.position.x, d.position.y, d.position.z])
            covariance = np.reshape(d.position_covariance, (3, 3))
            if not (d.color and all_finite(position) and is_covariance(covariance)):
                self._warn("dropping a detection with a non-finite position, a bad covariance or no colour")
                continue
            detections.append((d.color, position, covariance))
        with self.lock:
            self._check_clock(now)
            self.last_detections = detections
            self.fusion.add_detections(detections, stamp)

    def on_estimate(self, msg, other):
        if not self.is_initialized:
            return
        now = rospy.Time.now().to_sec()
        if msg.uav_name != other:
            self._warn("dropping an estimate of %r on /%s/sens_fuse/estimate" % (msg.uav_name, other))
            return
        if not msg.valid:
            return
        if not self.is_world_frame(msg.header.frame_id):
            self._warn("dropping %s's estimate in frame %r" % (other, msg.header.frame_id))
            return
        stamp = msg.header.stamp.to_sec()
        if stamp > now + self.stamps.max_future:
            self._warn("dropping %s's estimate stamped %.3f s in the future" % (other, stamp - now))
            return
        estimate, objects = estimate_from_msg(msg)
        problem = objects_problem(objects)
        with self.lock:
            self._check_clock(now)
            if problem is None:
                problem = self.fusion.add_neighbour(estimate, objects)
        if problem is not None and not problem.startswith("older"):
            self._warn("dropping %s's estimate: %s" % (other, problem))

    def on_clear(self, _request):
        with self.lock:
            self.fusion.clear()
            self.last_detections = []
        return TriggerResponse(success=True, message="estimate, memory and object map cleared")

    def on_timer(self, _event):
        if not self.is_initialized:
            return
        now_time = rospy.Time.now()
        now = now_time.to_sec()
        with self.lock:
            self._check_clock(now)
            self.fusion.tick(now)
            estimate = self.fusion.estimate()
            goal = self.fusion.goal()
            objects = self.fusion.shared_objects()
            detections = list(self.last_detections)
            num_measurements = self.fusion.filter.num_measurements
        ageing = estimate.valid and now - estimate.stamp > self.ageing_timeout
        stamp = rospy.Time.from_sec(estimate.stamp) if estimate.valid else now_time
        self.pub_estimate.publish(self._estimate_msg(estimate, objects, ageing, stamp, num_measurements))
        self.pub_goal.publish(self._goal_msg(goal, ageing, stamp))
        if self.pub_markers.get_num_connections() > 0:
            self.pub_markers.publish(self._markers(estimate, goal, detections, now_time))

    # -- messages ----------------------------------------------------------------------------------------------
    def _estimate_msg(self, e, objects, ageing, stamp, num_measurements):
        msg = CentroidEstimate()
        msg.header.stamp = stamp
        msg.header.frame_id = self.world_frame
        msg.uav_name = self.uav_name
        msg.valid = e.valid
        msg.ageing = ageing
        msg.position.x, msg.position.y, msg.position.z = (float(v) for v in e.x[:3])
        msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(v) for v in e.x[3:])
        msg.covariance = e.P.reshape(36).tolist()
        msg.num_objects = e.num_objects
        msg.num_measurements = num_measurements
        msg.spread_radius = e.spread
        for o in objects:
            item = ObjectEstimate()
            item.id = o.id
            item.color = o.color
            item.position.x, item.position.y, item.position.z = (float(v) for v in o.position)
            item.position_covariance = o.covariance.reshape(9).tolist()
            item.num_measurements = o.hits
            item.confirmed = o.confirmed
            msg.objects.append(item)
        return msg

    def _goal_msg(self, goal, ageing, stamp):
        msg = FormationGoal()
        msg.header.stamp = stamp
        msg.header.frame_id = self.world_frame
        msg.valid = goal.valid
        msg.ageing = ageing and goal.valid
        msg.formation_radius = goal.radius
        msg.num_objects = goal.num_objects
        if goal.valid:
            msg.centroid.x, msg.centroid.y, msg.centroid.z = (float(v) for v in goal.centroid)
            msg.centroid_covariance = goal.covariance.reshape(9).tolist()
        return msg

    def _ellipsoid(self, ns, marker_id, position, covariance, rgba, stamp):
        m = Marker()
        m.header.frame_id = self.world_frame
        m.header.stamp = stamp
        m.ns = ns
        m.id = marker_id
        m.type = Marker.SPHERE
        m.action = Marker.ADD
        diameters, q = covariance_ellipsoid(covariance, self.marker_scale)
        m.pose.position = Point(*(float(v) for v in position))
        m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = (float(v) for v in q)
        m.scale.x, m.scale.y, m.scale.z = (max(float(d), 1e-3) for d in diameters)
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        return m

    def _markers(self, estimate, goal, detections, stamp):
        out = MarkerArray()
        clear = Marker()
        clear.header.frame_id = self.world_frame
        clear.header.stamp = stamp
        clear.action = Marker.DELETEALL
        out.markers.append(clear)
        if estimate.valid:
            out.markers.append(
                self._ellipsoid("estimate", 0, estimate.x[:3], estimate.P[:3, :3], (1.0, 1.0, 0.0, 0.5), stamp)
            )
        if goal.valid:
            out.markers.append(self._ellipsoid("goal", 0, goal.centroid, goal.covariance, (0.0, 1.0, 0.0, 0.3), stamp))
        for i, (_, position, covariance) in enumerate(detections):
            out.markers.append(self._ellipsoid("detections", i, position, covariance, (1.0, 0.0, 1.0, 0.6), stamp))
        return out
