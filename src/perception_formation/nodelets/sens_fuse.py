"""SensFuse: the network Kalman filter that makes N drones agree on where the objects are.

Glue only: the algorithm is perception_formation.fusion.centroid_fusion.CentroidFusion. Own detections are fused
as they arrive; the other drones' shared estimates (`/<other>/sens_fuse/estimate`, names from `uav_names`) are
stored; a timer at `rate/publish` lets the filter follow the network, and publishes the estimate (shared), the
formation goal (for the own MotionOptimizer) and RViz covariance ellipsoids. An own frame that changes the estimate
(the filter takes its measurement) publishes the goal at once, so that an image reaches the formation without
waiting for the timer (the pipeline latency, docs/performance.md); it publishes the shared estimate too when the
last one is at least a timer period old, so the other drones get it at most at `rate/publish` (the field link
carries 5 Hz: tmux/uav/nimbro.yaml), not once per camera frame. Input outside the bounds (parameter
`input_bounds`, and `input/max_future`, `input/max_age`, `max_object_height`; see fusion.input_validation) is dropped
with a throttled warning naming the topic and the field, before anything is built from it; the array lengths are
checked first, so the work per message is bounded. A clock jump backwards resets everything. A neighbour whose
stamps lead the local clock by more than `input/clock_ahead` (its clock runs ahead: fix the clocks, README
"Field deployment") is warned about and named on the latched `sens_fuse/clock_state` ('' = every clock agrees).
Callbacks and the timer are guarded (nodelets.base.guarded).
"""

import math

import numpy as np
import rospy
from std_msgs.msg import String
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import MarkerArray

from perception_formation.fusion.centroid_fusion import DEFAULTS as FUSION_DEFAULTS
from perception_formation.fusion.centroid_fusion import MODES, PROCESS_NOISE, CentroidFusion, FusionConfig
from perception_formation.fusion.clock_skew import ClockSkew
from perception_formation.fusion.ellipsoid import confidence_scale
from perception_formation.fusion.gating import REJECT
from perception_formation.fusion.network_filter import AVERAGINGS, SharedEstimate
from perception_formation.fusion.object_map import MapObject
from perception_formation.fusion.stamps import ClockWatch
from perception_formation.msg import CentroidEstimate, DetectionArray, FormationGoal, ObjectEstimate
from perception_formation.nodelets import inputs, periodic
from perception_formation.nodelets import markers as mk
from perception_formation.nodelets.base import Component
from perception_formation.nodelets.diagnostics import Diagnostics, sens_fuse_report
from perception_formation.nodelets.reconfigure import sens_fuse_server
from perception_formation.params import Param, Rule, at_least, nonnegative, one_of, positive


class _Tunable(Param):
    """A parameter that is one FusionConfig field, with the core's default (the parameters map 1:1 onto these)."""

    __slots__ = ("field",)

    def __init__(self, name, field, kind, rule=None, default=None):
        Param.__init__(self, name, kind, FUSION_DEFAULTS[field] if default is None else default, rule)
        self.field = field


PARAMS = (
    _Tunable("mode", "mode", str, one_of(MODES)),
    _Tunable("averaging", "averaging", str, one_of(AVERAGINGS)),
    Param("ageing_timeout", float, FUSION_DEFAULTS["max_extrapolation"], positive("[s]")),
    _Tunable("neighbour_timeout", "neighbour_timeout", float, positive("[s]")),
    _Tunable("kalman/q", "q", float, positive("[m^2 per step]"), lambda v: PROCESS_NOISE[v["mode"]]),
    _Tunable("kalman/p0", "p0", float, positive()),
    _Tunable("centroid_memory/measurement_noise", "measurement_noise", float, positive("[m^2]")),
    _Tunable("memory_size", "memory_size", int, at_least(1)),
    _Tunable("gate/chi2", "gate_chi2", float, positive("(squared Mahalanobis distance, 3 dof)")),
    _Tunable("gate/confirm_count", "confirm_count", int, at_least(1)),
    _Tunable("object_map/added_noise", "added_noise", float, positive("[m^2]")),
    _Tunable("object_map/confirm_hits", "confirm_hits", int, at_least(1)),
    _Tunable("object_map/confirm_time", "confirm_time", float, nonnegative("[s]")),
    _Tunable("object_map/process_noise", "object_process_noise", float, nonnegative("[m^2/s]")),
    _Tunable("object_map/tentative_timeout", "tentative_timeout", float, positive("[s]")),
    _Tunable("object_map/localisation_noise", "localisation_noise", float, nonnegative("[m^2]")),
    _Tunable("object_map/association_noise", "association_noise", float, nonnegative("[m^2]")),
    _Tunable("object_map/alignment/enabled", "alignment", bool),
    _Tunable("object_map/alignment/inlier_radius", "align_inlier_radius", float, positive("[m]")),
    _Tunable("object_map/alignment/min_shared", "align_min_shared", int, at_least(1, "objects")),
    _Tunable("object_map/alignment/max_offset", "align_max_offset", float, positive("[m]")),
    _Tunable("object_map/alignment/max_step", "align_max_step", float, positive("[m] per update")),
    _Tunable(
        "object_map/alignment/max_rotation",
        "align_max_rotation",
        float,
        Rule(lambda v, _: 0.0 <= v <= math.pi / 4, "in [0, pi/4] rad"),
    ),
    _Tunable("max_object_height", "max_object_height", float, positive("[m] above the world origin")),
    _Tunable("formation/min_radius", "min_radius", float, positive("[m]")),
    _Tunable("formation/radius_scale", "radius_scale", float, nonnegative()),
    Param("rate/publish", float, 10.0, positive("[Hz]")),
    Param("marker_confidence", float, 0.95, Rule(lambda c, _: 0 < c < 1, "in (0, 1)")),
    Param("input/max_future", float, 0.5, nonnegative("[s]")),
    Param("input/max_age", float, 2.0, positive("[s]")),
    Param("input/clock_jump", float, 1.0, nonnegative("[s]")),
    Param("input/clock_ahead", float, 0.05, nonnegative("[s] a neighbour's stamp may lead the local clock by")),
)
#: parameter -> FusionConfig field
CONFIG_FIELDS = {p.name: p.field for p in PARAMS if isinstance(p, _Tunable)}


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


def stamp_of(seconds):
    """The rospy.Time of a stamp in seconds, to the nearest nanosecond: rospy.Time.from_sec truncates, so an
    estimate stamped from its measurement's to_sec() came out a nanosecond before it and did not count as carrying
    it; rounded, to_sec() gives the same float back."""
    secs = int(math.floor(seconds))
    nsecs = int(round((seconds - secs) * 1e9))
    if nsecs >= 1000000000:
        secs, nsecs = secs + 1, nsecs - 1000000000
    return rospy.Time(secs, nsecs)


class SensFuse(Component):
    """Per-drone sensor fusion: own detections + neighbours' estimates -> shared estimate and formation goal."""

    default_name = "sens_fuse"

    def initialize(self):
        self.load_identity()
        self.uav_names = self.load_team()
        v = self.params(PARAMS)
        self.ageing_timeout = v["ageing_timeout"]
        self.bounds = self.load_input_bounds(
            max_future=v["input/max_future"], max_age=v["input/max_age"], max_object_height=v["max_object_height"]
        )
        config = self.fusion_config(v)
        mode, averaging = config.mode, config.averaging
        self.rate = v["rate/publish"]
        self.last_estimate_sent = -math.inf  # ROS time [s] of the last shared estimate
        self.marker_scale = confidence_scale(v["marker_confidence"])
        self.clock = ClockWatch(v["input/clock_jump"])
        self.clock_skew = ClockSkew(v["input/clock_ahead"])
        self.clock_state = None
        self.pub_clock_state = rospy.Publisher(self.private("clock_state"), String, queue_size=1, latch=True)

        self.fusion = CentroidFusion(self.uav_name, self.uav_names, config)
        self.last_detections = []
        self.pub_estimate = rospy.Publisher(self.private("estimate"), CentroidEstimate, queue_size=1)
        self.pub_goal = rospy.Publisher(self.private("goal"), FormationGoal, queue_size=1)
        self.pub_markers = rospy.Publisher(self.private("markers"), MarkerArray, queue_size=1)
        self.srv_clear = rospy.Service(self.private("clear"), Trigger, self.on_clear)
        self.detections_topic = self.relative("blob_det/detections")
        self.subs = [
            self.subscribe_bounded(
                self.detections_topic, DetectionArray, self.on_detections, self.bounds.max_detections
            )
        ]
        self.subs += self.subscribe_to_others(
            "sens_fuse/estimate",
            CentroidEstimate,
            self.on_estimate,
            queue_size=len(self.uav_names),
            max_items=self.bounds.max_objects,
        )
        self.timer = periodic.every(1.0 / self.rate, self.guarded(self.on_timer, "the publish timer"))
        self.heard, self.diagnostic_rejected = {}, 0  # neighbour -> ROS time of its last estimate; for diagnostics
        self.diagnostics = Diagnostics(self, sens_fuse_report)
        self.reconfigure = sens_fuse_server(self, PARAMS, v)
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
        self.diagnostics.shutdown()
        self.reconfigure.shutdown()
        for sub in self.subs:
            sub.unregister()
        self.srv_clear.shutdown()
        for pub in (self.pub_estimate, self.pub_goal, self.pub_markers, self.pub_clock_state):
            pub.unregister()

    # -- helpers -----------------------------------------------------------------------------------------------
    def fusion_config(self, v):
        """The FusionConfig of the loaded parameter values `v` (start-up and reconfigure)."""
        return FusionConfig(
            max_extrapolation=v["ageing_timeout"],
            bounds=self.bounds,
            **{f: v[name] for name, f in CONFIG_FIELDS.items()},
        )

    def _check_clock(self):
        """Reset on a clock jump backwards; call with the lock held. `now` is read here, under the lock: read
        before waiting for it, it would lag behind the time a callback that held the lock already saw."""
        now = rospy.get_time()
        if self.clock.jumped_back(now):
            self.warn("clock", "clock jumped backwards to %.3f: estimate, memory and map reset" % now)
            self.fusion.clear()
            self.last_detections = []

    def _watch_clock(self, other, stamp, now):
        """A neighbour whose stamps lead the local clock: throttled warning, and sens_fuse/clock_state (latched,
        '' = every clock agrees) says who and by how much."""
        with self.lock:
            ahead = self.clock_skew.observe(other, stamp, now)
            state = self.clock_skew.describe()
            changed, self.clock_state = state != self.clock_state, state
        if ahead:
            self.warn(("clock ahead", other), "%s's stamps run %.2f s ahead of this clock" % (other, stamp - now))
        if changed:
            self.pub_clock_state.publish(String(data=state))

    # -- callbacks ---------------------------------------------------------------------------------------------
    def on_detections(self, msg):
        if not self.is_initialized:
            return
        topic = self.detections_topic
        if msg.uav_name and msg.uav_name != self.uav_name:
            self.drop(topic, "uav_name %r is not the own drone's" % msg.uav_name)
            return
        if not self.is_world_frame(msg.header.frame_id):
            self.drop(topic, "frame_id %r is not the world frame %s" % (msg.header.frame_id, self.world_frame))
            return
        detections, problem, dropped = inputs.detections(self.bounds, msg, rospy.get_time())
        if problem is not None:
            self.drop(topic, problem)
            return
        if dropped is not None:
            self.warn(("detection", topic), "dropping detections on %s, the first: %s" % (topic, dropped))
        with self.lock:
            self._check_clock()
            self.last_detections = detections
            result = self.fusion.add_detections(detections, msg.header.stamp.to_sec())
            if result is not None and result != REJECT:
                self._publish(rospy.Time.now(), own_frame=True)

    def on_estimate(self, msg, other):
        if not self.is_initialized:
            return
        topic = "/%s/sens_fuse/estimate" % other
        if msg.uav_name != other:
            self.drop(topic, "uav_name %r is not %s" % (msg.uav_name, other))
            return
        self.heard[other] = rospy.get_time()
        if not msg.valid:
            return
        if not self.is_world_frame(msg.header.frame_id):
            self.drop(topic, "frame_id %r is not the world frame %s" % (msg.header.frame_id, self.world_frame))
            return
        now = rospy.get_time()
        self._watch_clock(other, msg.header.stamp.to_sec(), now)
        problem = inputs.problem_of_estimate(self.bounds, msg, now)
        if problem is not None:
            self.drop(topic, problem)
            return
        estimate, objects = estimate_from_msg(msg)
        with self.lock:
            self._check_clock()
            problem = self.fusion.add_neighbour(estimate, objects)
        if problem is not None and not problem.startswith("older"):
            self.drop(topic, problem)

    def on_clear(self, _request):
        with self.lock:
            self.fusion.clear()
            self.last_detections = []
        return TriggerResponse(success=True, message="estimate, memory and object map cleared")

    def on_timer(self, _event):
        if not self.is_initialized:
            return
        with self.lock:
            self._check_clock()
            now_time = rospy.Time.now()
            self.fusion.tick(now_time.to_sec())
            estimate, goal = self._publish(now_time)
            detections = list(self.last_detections)
        if self.pub_markers.get_num_connections() > 0:
            self.pub_markers.publish(
                mk.fusion_markers(
                    self.world_frame,
                    now_time,
                    self.marker_scale,
                    (estimate.x[:3], estimate.P[:3, :3]) if estimate.valid else None,
                    (goal.centroid, goal.covariance) if goal.valid else None,
                    [(position, covariance) for _, position, covariance in detections],
                )
            )

    def _publish(self, now_time, own_frame=False):
        """Publish the goal and the estimate, stamped with the newest measurement they rest on (now while not
        valid); for an own frame the estimate only when the last one is a timer period old. Call with the lock held,
        so that the timer and an own frame publish in the order of their stamps. Returns (estimate, goal) for the
        markers."""
        estimate = self.fusion.estimate()
        goal = self.fusion.goal()
        ageing = estimate.valid and now_time.to_sec() - estimate.stamp > self.ageing_timeout
        stamp = stamp_of(estimate.stamp) if estimate.valid else now_time
        now = now_time.to_sec()
        if not own_frame or now - self.last_estimate_sent >= 1.0 / self.rate - 1e-6 or now < self.last_estimate_sent:
            self.last_estimate_sent = now
            objects, num_measurements = self.fusion.shared_objects(), self.fusion.filter.num_measurements
            self.pub_estimate.publish(self._estimate_msg(estimate, objects, ageing, stamp, num_measurements))
        self.pub_goal.publish(self._goal_msg(goal, ageing, stamp))
        return estimate, goal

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
