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

Its claim, state and cost messages: motion_messages; the others' claims: neighbour_claims; failure counting and
the hover fail-safe: motion_failsafe; in coverage search mode (`search_mode`), the coverage maps shared on
motion_optimizer/coverage: coverage_sharing.
`motion_optimizer/markers` (published each control tick only while subscribed): markers.formation_markers.

Fail-safe (issue 18): every input is checked against the bounds of parameter `input_bounds` (positions within the
safety area plus a margin; see fusion.input_validation and nodelets.inputs) before anything is built from it, and
dropped with a throttled warning naming the topic and the field. Every callback and timer is guarded
(nodelets.base.guarded): a control tick that raises is logged, counted in the state (tick_failures, last_error)
and sends nothing, so the control manager holds the last safe reference; after `failsafe/max_tick_failures`
consecutive failures motion is switched off and `control_manager/hover` is called (failsafe_hovers).
"""

import numpy as np
import rospy
from mrs_msgs.msg import ReferenceStamped
from mrs_msgs.srv import ReferenceStampedSrvRequest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import MarkerArray

from perception_formation import mrs_profile
from perception_formation.control.formation import FormationInputError
from perception_formation.control.formation_controller import FormationTarget
from perception_formation.msg import (
    CentroidEstimate,
    CoverageSummary,
    DetectionArray,
    FormationClaim,
    FormationGoal,
    MotionState,
)
from perception_formation.nodelets import inputs, periodic
from perception_formation.nodelets import markers as mk
from perception_formation.nodelets.base import Component
from perception_formation.nodelets.control_readiness import PARAMS as READINESS_PARAMS
from perception_formation.nodelets.control_readiness import ControlReadiness
from perception_formation.nodelets.coverage_sharing import CoverageSharing
from perception_formation.nodelets.diagnostics import Diagnostics, motion_optimizer_report
from perception_formation.nodelets.motion_commands import MotionCommands
from perception_formation.nodelets.motion_failsafe import MotionFailsafe
from perception_formation.nodelets.motion_messages import claim_message, cost_message, state_message, with_reference
from perception_formation.nodelets.motion_optimizer_params import PARAMS, build_controller
from perception_formation.nodelets.neighbour_claims import NeighbourClaims
from perception_formation.nodelets.reconfigure import motion_optimizer_server
from perception_formation.nodelets.reference_sender import ReferenceSender

_WARN = 5.0


class MotionOptimizer(MotionCommands, MotionFailsafe, Component):
    """Per-drone formation controller: claims, state, cost and the reference to the MRS control manager."""

    default_name = "motion_optimizer"

    # -- parameters ----------------------------------------------------------------------------------------------
    def _load_params(self):
        self.load_identity()
        self.uav_names = sorted(self.load_team())
        self.odometry_topic = self.relative(mrs_profile.profile(self.mrs_profile).odometry_topic)
        values = self.params(PARAMS)
        self.param_values = values
        self.control_rate = values["rate/control"]
        self.state_rate = values["rate/state"]
        self.reference_output = values["reference_output"]
        self.reference_timeout = values["reference_timeout"]
        self.goal_timeout = values["goal_timeout"]
        self.odometry_timeout = values["odometry_timeout"]
        self.detections_timeout = values["detections_timeout"]
        self.coverage_rate = values["coverage/summary_rate"]
        self.controller = build_controller(values, self.uav_name, self.uav_names, self.private)
        self.bounds = self.load_input_bounds(self.controller.safety_filter.area)
        self._init_failsafe(values["failsafe/max_tick_failures"], self.relative("control_manager/hover"))
        self.claims = NeighbourClaims(self, self.bounds, len(self.uav_names), values["claim_timeout"])
        self.readiness_values = self.params(READINESS_PARAMS)

    # -- life cycle ------------------------------------------------------------------------------------------
    def initialize(self):
        self._load_params()
        self.odometry = None  # (x, y, z), receive time
        self.goal = None  # FormationTarget, receive time, stamp
        self.detections = None  # (K x 3), receive time
        self.objects = None  # (M x 3) confirmed objects of the own SensFuse's fused map, receive time
        self.odometry_problem = ""  # why the last odometry message was dropped ('' = it was not)
        self.hold_reason = ""  # why this tick sends no reference ('' = it sends one, or motion is off)
        self.last_tick = None
        self.last_result = None
        self.last_reference = None
        self._published_key = None
        self.references_sent, self.last_filter_reason, self.diagnostic_refused = 0, "", 0  # for the diagnostics
        self.motion_off_reason = ""  # why the drone switched its motion off itself (refusals in a row)
        self.readiness = ControlReadiness(self, self.readiness_values)

        self.pub_claim = rospy.Publisher(self.private("claim"), FormationClaim, queue_size=1)
        self.pub_state = rospy.Publisher(self.private("state"), MotionState, queue_size=1, latch=True)
        self.pub_cost = rospy.Publisher(self.private("cost"), Float64MultiArray, queue_size=1)
        self.pub_reference_record = rospy.Publisher(self.private("reference"), ReferenceStamped, queue_size=5)
        self.pub_markers = rospy.Publisher(self.private("markers"), MarkerArray, queue_size=1)
        reference_name = self.relative("control_manager/reference")
        self.sender = None
        self.pub_reference = None
        if self.reference_output == "service":
            self.sender = ReferenceSender(
                reference_name, self.reference_timeout, self.name, self._guarded(self._on_answer, "a reference answer")
            )
        else:
            self.pub_reference = rospy.Publisher(reference_name, ReferenceStamped, queue_size=1)

        self.goal_topic = self.relative("sens_fuse/goal")
        self.detections_topic = self.relative("blob_det/detections")
        self.estimate_topic = self.relative("sens_fuse/estimate")
        self.subscribers = [
            rospy.Subscriber(topic, kind, self._guarded(callback, "the callback of " + topic), queue_size=1)
            for topic, kind, callback in (
                (self.odometry_topic, Odometry, self._on_odometry),
                (self.goal_topic, FormationGoal, self._on_goal),
            )
        ]
        self.subscribers += [  # arrays: refused by size before they are deserialized
            self.subscribe_bounded(topic, kind, self._guarded(callback, "the callback of " + topic), limit)
            for topic, kind, callback, limit in (
                (self.detections_topic, DetectionArray, self._on_detections, self.bounds.max_detections),
                (self.estimate_topic, CentroidEstimate, self._on_estimate, self.bounds.max_objects),
            )
        ]
        self.subscribers += self.subscribe_to_others(
            "motion_optimizer/claim", FormationClaim, self._guarded(self._on_claim, "a claim callback")
        )
        self.timers = [
            periodic.every(1.0 / self.control_rate, self._guarded_tick(self._on_control_timer)),
            periodic.every(1.0 / self.state_rate, self._guarded(self._on_state_timer, "the state timer")),
        ]
        coverage = self.controller.coverage
        self.coverage_sharing = None if coverage is None else CoverageSharing(self, coverage, self.coverage_rate)
        # advertised in circle mode too (nothing is sent), so that the relays of tmux/uav/nimbro.yaml find it
        self.pub_idle_coverage = (
            rospy.Publisher(self.private("coverage"), CoverageSummary, queue_size=1) if coverage is None else None
        )
        self._advertise_commands()
        self._publish_state()
        self.diagnostics = Diagnostics(self, motion_optimizer_report)
        self.reconfigure = motion_optimizer_server(self, PARAMS, self.param_values)
        self.is_initialized = True

    def shutdown(self):
        for timer in getattr(self, "timers", []):
            timer.shutdown()
        for part in (
            getattr(self, "diagnostics", None),
            getattr(self, "reconfigure", None),
            getattr(self, "readiness", None),
        ):
            if part is not None:
                part.shutdown()
        if getattr(self, "sender", None) is not None:
            self.sender.stop()
        if getattr(self, "coverage_sharing", None) is not None:
            self.coverage_sharing.shutdown()

    # -- inputs ----------------------------------------------------------------------------------------------
    def _on_odometry(self, msg):
        if not self.is_initialized:
            return
        if not self._world_frame_ok(msg, self.odometry_topic):
            with self.lock:
                self.odometry_problem = "frame_id %r is not the world frame" % msg.header.frame_id
            return
        problem = inputs.problem_of_odometry(self.bounds, msg, rospy.get_time())
        if problem is not None:
            self.drop(self.odometry_topic, problem)
            with self.lock:
                self.odometry_problem = problem
            return
        p = msg.pose.pose.position
        with self.lock:
            self.odometry = (np.array([p.x, p.y, p.z]), rospy.get_time())
            self.odometry_problem = ""

    def _on_goal(self, msg):
        if not self.is_initialized or not self._world_frame_ok(msg, self.goal_topic):
            return
        c = msg.centroid
        if not msg.valid:
            with self.lock:
                self.goal = None
            return
        problem = inputs.problem_of_goal(self.bounds, msg, rospy.get_time())
        if problem is not None:
            self.drop(self.goal_topic, problem)
            return
        with self.lock:
            self.goal = (FormationTarget((c.x, c.y, c.z), msg.formation_radius), rospy.get_time(), msg.header.stamp)

    def _world_frame_ok(self, msg, topic):
        if self.is_world_frame(msg.header.frame_id):
            return True
        self.drop(topic, "frame_id %r is not the world frame %s" % (msg.header.frame_id, self.world_frame))
        return False

    def _on_detections(self, msg):
        """The own detections, with SensFuse's checks (nodelets.inputs.detections, the maximum object height too)."""
        if not self.is_initialized or not self._world_frame_ok(msg, self.detections_topic):
            return
        if msg.uav_name and msg.uav_name != self.uav_name:
            self.drop(self.detections_topic, "uav_name %r is not the own drone's" % msg.uav_name)
            return
        detections, problem, dropped = inputs.detections(self.bounds, msg, rospy.get_time())
        if problem is not None:
            self.drop(self.detections_topic, problem)
            return
        if dropped is not None:
            self.warn(("detection", self.detections_topic), "dropping detections, the first: %s" % dropped)
        points = np.array([position for _, position, _ in detections], dtype=float).reshape(-1, 3)
        with self.lock:
            self.detections = (points, rospy.get_time())

    def _on_estimate(self, msg):
        """The observation term's objects: the confirmed objects of the fused map the own SensFuse shares."""
        if not self.is_initialized or not self._world_frame_ok(msg, self.estimate_topic):
            return
        problem = self.bounds.problem_of_count(len(msg.objects), self.bounds.max_objects, "objects")
        problem = problem or self.bounds.problem_of_objects(inputs.estimate_objects(msg))
        if problem is not None:
            self.drop(self.estimate_topic, problem)
            return
        points = [(o.position.x, o.position.y, o.position.z) for o in msg.objects if o.confirmed]
        points = np.array(points, dtype=float).reshape(-1, 3)
        with self.lock:
            self.objects = (points, rospy.get_time())

    def _on_claim(self, msg, name):
        if self.is_initialized:
            self.claims.on_claim(msg, name)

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
            neighbours, obstacles = self.claims.neighbours(now), self.claims.obstacles(now)
            if self.coverage_sharing is not None:
                self.coverage_sharing.apply()
            try:
                result = self.controller.tick(own, neighbours, goal, dets, dt, objects, obstacles)
            except FormationInputError as err:  # input the bounds let through: nothing is sent, the last holds
                self.last_error = "formation refused its input: %s" % err
                self.warn("formation input", "%s; holding the last reference" % self.last_error)
                return
            self.last_result = result
            if result.filter_reason:
                self.last_filter_reason = result.filter_reason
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
            if motion:
                self.motion_off_reason = ""
            not_ready = self.readiness.hold_reason(now) if motion else ""  # MRS diagnostics: flying normally?
            send = motion and result.reference is not None and not not_ready
            if send:
                self.last_reference = result.reference
            self._publish_claim(own, result)
            self._publish_cost(result)
            self._set_hold_reason(
                not_ready
                or ("safety filter refused even holding: %s" % result.filter_reason if motion and not send else "")
            )
            if self.controller.modes.key() != self._published_key:
                self._publish_state()
            markers = self._markers(own, result) if self.pub_markers.get_num_connections() > 0 else None
        if markers is not None:
            self.pub_markers.publish(markers)
        if send:
            self._send_reference(result.reference, result.heading, decision_stamp)

    def _on_answer(self, success, message):
        """The control manager's answer to a reference: after control_manager/max_refusals refusals in a row motion
        goes off, and the state (and so the ModeCommander's table) says why."""
        reason = self.readiness.on_answer(success, message)
        if not reason:
            return
        with self.lock:
            self.controller.modes.set_flag("motion", False)
            self.motion_off_reason = self.last_error = reason
            self._publish_state()
        rospy.logerr("[%s] %s" % (self.name, reason))

    def _set_hold_reason(self, reason):
        """The state's hold_reason, published at once when it changes (under the lock)."""
        if reason != self.hold_reason:
            self.hold_reason = reason
            self._publish_state()

    def _send_reference(self, position, heading, decision_stamp):
        self.references_sent += 1
        header = Header(stamp=rospy.Time.now(), frame_id=self.world_frame)
        # The record copy is stamped with the newest measurement behind the goal (0 without one), so that
        # receive time minus stamp is the end-to-end latency from the camera image to this reference.
        record = ReferenceStamped(header=Header(stamp=decision_stamp, frame_id=self.world_frame))
        self.pub_reference_record.publish(with_reference(record, position, heading))
        if self.pub_reference is not None:
            self.pub_reference.publish(with_reference(ReferenceStamped(header=header), position, heading))
        else:
            self.sender.submit(with_reference(ReferenceStampedSrvRequest(header=header), position, heading))

    def _publish_claim(self, own, result):
        self.pub_claim.publish(claim_message(self, own, result))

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
        self.pub_cost.publish(cost_message(result))

    # -- state -----------------------------------------------------------------------------------------------
    def _state_message(self):
        return state_message(self)

    def _publish_state(self):
        with self.lock:
            msg = self._state_message()
            self._published_key = self.controller.modes.key()
        self.pub_state.publish(msg)

    def _on_state_timer(self, _event):
        if self.is_initialized:
            self._publish_state()
