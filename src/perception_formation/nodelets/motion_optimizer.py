"""MotionOptimizer: the per-drone formation controller, glue around control.formation_controller.

Inputs: own odometry (in the profile's world frame, else dropped), the SensFuse goal and the confirmed objects of
its fused map (sens_fuse/estimate, for the observation term), own detections (for ignore off), every other drone's
claim (its position, last sent reference, slot and searching phase). A claim up to `claim_timeout` old counts in the
formation; for the safety filter every neighbour is a protected capsule from its claimed position to its reference,
whose radius grows with the claim's age (now - stamp) times `neighbour_max_speed`, until `lost_timeout` (then it
is dropped with a warning). Every control tick with fresh odometry (`odometry_timeout`) it runs
FormationController.tick, publishes its own claim (with the last reference it sent), and, while motion is on, sends
the filtered reference to the MRS control manager through the ReferenceSender (the timer never waits for the call).
Without fresh odometry nothing is sent and the state's hold_reason says why. Commands come as explicit services
(SetMode, SetFlag, SetSearchCircle, GetState) and as the original's std_srvs/Trigger toggles, which answer with the
resulting state.
Parameters: the table in motion_optimizer_params.

`motion_optimizer/cost` is a std_msgs/Float64MultiArray: data = [total, smoothness, attraction, goal_dip,
neighbours, observation], the labels in layout.dim[0].label (comma separated), for plotting.
`motion_optimizer/markers` (published each control tick only while subscribed): markers.formation_markers.
"""

import math

import numpy as np
import rospy
from geometry_msgs.msg import Point
from mrs_msgs.msg import ReferenceStamped
from mrs_msgs.srv import ReferenceStampedSrvRequest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray, Header, MultiArrayDimension
from visualization_msgs.msg import MarkerArray

from perception_formation import mrs_profile
from perception_formation.control.cost import TERM_NAMES
from perception_formation.control.formation_controller import FormationTarget, Neighbour
from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.msg import CentroidEstimate, DetectionArray, FormationClaim, FormationGoal, MotionState
from perception_formation.nodelets import markers as mk
from perception_formation.nodelets.base import Component
from perception_formation.nodelets.motion_commands import MotionCommands
from perception_formation.nodelets.motion_optimizer_params import PARAMS, build_controller
from perception_formation.nodelets.reference_sender import ReferenceSender

_WARN = 5.0
_NAN = float("nan")


def _finite(*values):
    return all(math.isfinite(v) for v in values)


def _point(xyz):
    return Point(*(float(v) for v in xyz)) if xyz is not None else Point(_NAN, _NAN, _NAN)


def _with_reference(msg, position, heading):
    """`msg` (ReferenceStamped or its service request) carrying the reference."""
    msg.reference.position = _point(position)
    msg.reference.heading = heading
    return msg


class MotionOptimizer(MotionCommands, Component):
    """Per-drone formation controller: claims, state, cost and the reference to the MRS control manager."""

    default_name = "motion_optimizer"

    # -- parameters ----------------------------------------------------------------------------------------------
    def _load_params(self):
        self.load_identity()
        self.uav_names = sorted(self.load_team())
        self.odometry_topic = self.relative(mrs_profile.profile(self.mrs_profile).odometry_topic)
        values = self.params(PARAMS)
        self.control_rate = values["rate/control"]
        self.state_rate = values["rate/state"]
        self.reference_output = values["reference_output"]
        self.reference_timeout = values["reference_timeout"]
        self.claim_timeout = values["claim_timeout"]
        self.goal_timeout = values["goal_timeout"]
        self.odometry_timeout = values["odometry_timeout"]
        self.detections_timeout = values["detections_timeout"]
        self.controller = build_controller(values, self.uav_name, self.uav_names, self.private)

    # -- life cycle ------------------------------------------------------------------------------------------
    def initialize(self):
        self._load_params()
        self.odometry = None  # (x, y, z), receive time
        self.goal = None  # FormationTarget, receive time, stamp
        self.detections = None  # (K x 3), receive time
        self.objects = None  # (M x 3) confirmed objects of the own SensFuse's fused map, receive time
        self.claims = {}  # name -> (FormationClaim, receive time)
        self.odometry_problem = ""  # why the last odometry message was dropped ('' = it was not)
        self.hold_reason = ""  # why this tick sends no reference ('' = it sends one, or motion is off)
        self.last_tick = None
        self.last_result = None
        self.last_reference = None
        self._published_key = None

        self.pub_claim = rospy.Publisher(self.private("claim"), FormationClaim, queue_size=1)
        self.pub_state = rospy.Publisher(self.private("state"), MotionState, queue_size=1, latch=True)
        self.pub_cost = rospy.Publisher(self.private("cost"), Float64MultiArray, queue_size=1)
        self.pub_reference_record = rospy.Publisher(self.private("reference"), ReferenceStamped, queue_size=5)
        self.pub_markers = rospy.Publisher(self.private("markers"), MarkerArray, queue_size=1)
        reference_name = self.relative("control_manager/reference")
        self.sender = None
        self.pub_reference = None
        if self.reference_output == "service":
            self.sender = ReferenceSender(reference_name, self.reference_timeout, self.name)
        else:
            self.pub_reference = rospy.Publisher(reference_name, ReferenceStamped, queue_size=1)

        self.subscribers = [
            rospy.Subscriber(self.odometry_topic, Odometry, self._on_odometry, queue_size=1),
            rospy.Subscriber(self.relative("sens_fuse/goal"), FormationGoal, self._on_goal, queue_size=1),
            rospy.Subscriber(self.relative("blob_det/detections"), DetectionArray, self._on_detections, queue_size=1),
            rospy.Subscriber(self.relative("sens_fuse/estimate"), CentroidEstimate, self._on_estimate, queue_size=1),
        ]
        self.subscribers += self.subscribe_to_others("motion_optimizer/claim", FormationClaim, self._on_claim)
        self.timers = [
            rospy.Timer(rospy.Duration(1.0 / self.control_rate), self._on_control_timer),
            rospy.Timer(rospy.Duration(1.0 / self.state_rate), self._on_state_timer),
        ]
        self._advertise_commands()
        self._publish_state()
        self.is_initialized = True

    def shutdown(self):
        for timer in getattr(self, "timers", []):
            timer.shutdown()
        if getattr(self, "sender", None) is not None:
            self.sender.stop()

    # -- inputs ----------------------------------------------------------------------------------------------
    def _on_odometry(self, msg):
        if not self.is_initialized:
            return
        if not self._world_frame_ok(msg, "odometry"):
            with self.lock:
                self.odometry_problem = "frame_id %r is not the world frame" % msg.header.frame_id
            return
        p = msg.pose.pose.position
        if not _finite(p.x, p.y, p.z):
            rospy.logwarn_throttle(_WARN, "[%s] dropping non-finite odometry" % self.name)
            return
        with self.lock:
            self.odometry = (np.array([p.x, p.y, p.z]), rospy.get_time())
            self.odometry_problem = ""

    def _on_goal(self, msg):
        if not self.is_initialized or not self._world_frame_ok(msg, "the goal"):
            return
        c = msg.centroid
        if not msg.valid:
            with self.lock:
                self.goal = None
            return
        if not _finite(c.x, c.y, c.z, msg.formation_radius):
            rospy.logwarn_throttle(_WARN, "[%s] dropping a non-finite goal" % self.name)
            return
        with self.lock:
            self.goal = (FormationTarget((c.x, c.y, c.z), msg.formation_radius), rospy.get_time(), msg.header.stamp)

    def _world_frame_ok(self, msg, what):
        if self.is_world_frame(msg.header.frame_id):
            return True
        rospy.logwarn_throttle(
            _WARN,
            "[%s] dropping %s in frame %r (expected %s)" % (self.name, what, msg.header.frame_id, self.world_frame),
        )
        return False

    def _on_detections(self, msg):
        if not self.is_initialized or not self._world_frame_ok(msg, "detections"):
            return
        points = [
            (d.position.x, d.position.y, d.position.z)
            for d in msg.detections
            if _finite(d.position.x, d.position.y, d.position.z)
        ]
        with self.lock:
            self.detections = (np.array(points).reshape(-1, 3), rospy.get_time())

    def _on_estimate(self, msg):
        """The observation term's objects: the confirmed objects of the fused map the own SensFuse shares."""
        if not self.is_initialized or not self._world_frame_ok(msg, "the fused estimate"):
            return
        points = [
            (o.position.x, o.position.y, o.position.z)
            for o in msg.objects
            if o.confirmed and _finite(o.position.x, o.position.y, o.position.z)
        ]
        with self.lock:
            self.objects = (np.array(points).reshape(-1, 3), rospy.get_time())

    def _on_claim(self, msg, name):
        if not self.is_initialized:
            return
        p = msg.position
        if msg.uav_name and msg.uav_name != name:
            rospy.logwarn_throttle(_WARN, "[%s] dropping a claim of %r on %s's topic" % (self.name, msg.uav_name, name))
            return
        r = msg.reference
        if not _finite(p.x, p.y, p.z, msg.search_phase) or (msg.has_reference and not _finite(r.x, r.y, r.z)):
            # The last good claim stays, ageing: its protected radius grows.
            rospy.logwarn_throttle(_WARN, "[%s] dropping a non-finite claim of %s" % (self.name, name))
            return
        with self.lock:
            self.claims[name] = (msg, rospy.get_time())

    @staticmethod
    def _claim_age(msg, received, now):
        """Age [s] of a claim: since its stamp (a claim delayed on the way is as old as it is), at least since it
        was received (a sender's clock ahead of ours does not make it younger)."""
        return max(now - msg.header.stamp.to_sec(), now - received)

    def _fresh_neighbours(self, now):
        """The formation's neighbours: claims up to claim_timeout old."""
        out = []
        for name in sorted(self.claims):
            msg, received = self.claims[name]
            age = self._claim_age(msg, received, now)
            if age <= self.claim_timeout:
                out.append(Neighbour(name, (msg.position.x, msg.position.y), msg.slot_index, msg.search_phase, age))
        return out

    def _obstacles(self, now):
        """The safety filter's neighbours: every claim, with its intent and age (the filter drops the lost ones)."""
        out = []
        for name in sorted(self.claims):
            msg, received = self.claims[name]
            ref = (msg.reference.x, msg.reference.y) if msg.has_reference else None
            age = self._claim_age(msg, received, now)
            out.append(NeighbourObstacle(name, (msg.position.x, msg.position.y), ref, age))
        return out

    # -- the control tick ------------------------------------------------------------------------------------
    def _on_control_timer(self, _event):
        if not self.is_initialized:
            return
        if self.sender is not None:
            self.sender.watchdog()
        with self.lock:
            now = rospy.get_time()
            if self.odometry is None or now - self.odometry[1] > self.odometry_timeout:
                hold = "no odometry on %s within %.2f s%s: nothing sent" % (
                    self.odometry_topic,
                    self.odometry_timeout,
                    " (last dropped: %s)" % self.odometry_problem if self.odometry_problem else "",
                )
                rospy.logwarn_throttle(_WARN, "[%s] %s" % (self.name, hold))
                self._set_hold_reason(hold)
                return
            own = self.odometry[0]
            dt = 1.0 / self.control_rate if self.last_tick is None else min(1.0, max(0.0, now - self.last_tick))
            self.last_tick = now
            fresh_goal = self.goal is not None and now - self.goal[1] <= self.goal_timeout
            goal = self.goal[0] if fresh_goal else None
            decision_stamp = self.goal[2] if fresh_goal else rospy.Time(0)
            dets = (
                self.detections[0]
                if (self.detections is not None and now - self.detections[1] <= self.detections_timeout)
                else []
            )
            fresh_objects = self.objects is not None and now - self.objects[1] <= self.goal_timeout
            objects = self.objects[0] if fresh_objects else ()
            neighbours, obstacles = self._fresh_neighbours(now), self._obstacles(now)
            result = self.controller.tick(own, neighbours, goal, dets, dt, objects, obstacles)
            self.last_result = result
            if result.filter_reason:
                rospy.logwarn_throttle(_WARN, "[%s] safety filter: %s" % (self.name, result.filter_reason))
            if result.lost_neighbours:
                rospy.logwarn_throttle(
                    _WARN,
                    "[%s] no claim of %s for more than lost_timeout %.1f s: no longer avoided"
                    % (
                        self.name,
                        ", ".join(result.lost_neighbours),
                        self.controller.safety_filter.separation.lost_timeout,
                    ),
                )
            motion = self.controller.modes.motion_enabled
            send = motion and result.reference is not None
            if send:
                self.last_reference = result.reference
            self._publish_claim(own, result)
            self._publish_cost(result)
            self._set_hold_reason(
                "safety filter refused even holding: %s" % result.filter_reason if motion and not send else ""
            )
            if self.controller.modes.key() != self._published_key:
                self._publish_state()
            markers = self._markers(own, result) if self.pub_markers.get_num_connections() > 0 else None
        if markers is not None:
            self.pub_markers.publish(markers)
        if send:
            self._send_reference(result.reference, result.heading, decision_stamp)

    def _set_hold_reason(self, reason):
        """The state's hold_reason, published at once when it changes (under the lock)."""
        if reason != self.hold_reason:
            self.hold_reason = reason
            self._publish_state()

    def _send_reference(self, position, heading, decision_stamp):
        header = Header(stamp=rospy.Time.now(), frame_id=self.world_frame)
        # The record copy is stamped with the newest measurement behind the goal (0 without one), so that
        # receive time minus stamp is the end-to-end latency from the camera image to this reference.
        record = ReferenceStamped(header=Header(stamp=decision_stamp, frame_id=self.world_frame))
        self.pub_reference_record.publish(_with_reference(record, position, heading))
        if self.pub_reference is not None:
            self.pub_reference.publish(_with_reference(ReferenceStamped(header=header), position, heading))
        else:
            self.sender.submit(_with_reference(ReferenceStampedSrvRequest(header=header), position, heading))

    def _publish_claim(self, own, result):
        msg = FormationClaim()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.world_frame
        msg.uav_name = self.uav_name
        msg.slot_index = result.slot_index
        msg.num_slots = result.num_slots
        msg.formation_radius = result.formation_radius
        msg.search_phase = self.controller.search_phase
        msg.position = _point(own)
        slot = result.slot_position
        msg.slot_position = _point(None if slot is None else (slot[0], slot[1], self.controller.formation_height))
        msg.has_reference = self.last_reference is not None
        if msg.has_reference:
            msg.reference = _point(self.last_reference)
        self.pub_claim.publish(msg)

    def _markers(self, own, result):
        height = self.controller.formation_height
        slot, goal = result.slot_position, result.goal_point
        return mk.formation_markers(
            self.world_frame,
            rospy.Time.now(),
            self.uav_name,
            self.uav_names,
            None if slot is None else (slot[0], slot[1], height),
            None if goal is None else (goal[0], goal[1], height),
            own,
            self.last_reference,
        )

    def _publish_cost(self, result):
        msg = Float64MultiArray()
        labels = ["total"] + list(TERM_NAMES)
        msg.layout.dim = [MultiArrayDimension(label=",".join(labels), size=len(labels), stride=len(labels))]
        msg.data = [result.cost] + list(result.term_values)
        self.pub_cost.publish(msg)

    # -- state -----------------------------------------------------------------------------------------------
    def _state_message(self):
        modes = self.controller.modes
        msg = MotionState()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.world_frame
        msg.uav_name = self.uav_name
        msg.mode = modes.mode
        msg.motion_enabled = modes.motion_enabled
        msg.ignore_detections = modes.ignore_detections
        msg.recording_centroid = modes.recording
        msg.automatic_search = modes.automatic
        msg.search_center = Point(modes.search_center[0], modes.search_center[1], 0.0)
        msg.search_radius = modes.search_radius
        res = self.last_result
        msg.slot_index = res.slot_index if res is not None else -1
        goal = (
            None
            if res is None or res.goal_point is None
            else (res.goal_point[0], res.goal_point[1], self.controller.formation_height)
        )
        msg.goal = _point(goal)
        msg.last_reference = _point(self.last_reference)
        msg.last_reference_accepted = (
            self.sender.accepted if self.sender is not None else self.last_reference is not None
        )
        msg.cost = res.cost if res is not None else _NAN
        msg.cost_term_names = list(res.term_names) if res is not None else list(TERM_NAMES)
        msg.cost_terms = list(res.term_values) if res is not None else [0.0] * len(TERM_NAMES)
        msg.hold_reason = self.hold_reason
        return msg

    def _publish_state(self):
        with self.lock:
            msg = self._state_message()
            self._published_key = self.controller.modes.key()
        self.pub_state.publish(msg)

    def _on_state_timer(self, _event):
        if self.is_initialized:
            self._publish_state()
