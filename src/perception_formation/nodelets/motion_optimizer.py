"""MotionOptimizer: the per-drone formation controller, glue around control.formation_controller.

Inputs: own odometry, the SensFuse goal, own detections (for ignore off and the observation term), every other
drone's claim (its position, slot and searching phase; a neighbour without a fresh claim is absent). Every control
tick it runs FormationController.tick, publishes its own claim, and, while motion is on, sends the filtered
reference to the MRS control manager. The service call runs in a worker thread: the timer never waits for it;
a failed call is logged and the next tick's reference is sent instead; a call hanging longer than
`reference_timeout` is logged and its connection closed. Commands come as explicit services (SetMode, SetFlag,
SetSearchCircle, GetState) and as the original's std_srvs/Trigger toggles, which answer with the resulting state.

`motion_optimizer/cost` is a std_msgs/Float64MultiArray: data = [total, smoothness, attraction, goal_dip,
neighbours, observation], the labels in layout.dim[0].label (comma separated), for plotting.

`motion_optimizer/markers` (visualization_msgs/MarkerArray, world frame, published each control tick only while
subscribed) shows the claimed slot (sphere), the current goal point (cube) and an arrow from the drone to the last
reference sent, in the drone's colour, namespaces `slot`, `goal`, `reference`, marker id = the drone's index.
"""

import math
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Point
from mrs_msgs.msg import ReferenceStamped
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvRequest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray, Header, MultiArrayDimension
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import Marker, MarkerArray

from perception_formation.control import motion_modes
from perception_formation.control.cost import TERM_NAMES, CostWeights
from perception_formation.control.formation import ASSIGNMENTS
from perception_formation.control.formation_controller import HEADING_MODES, FormationController, Goal, Neighbour
from perception_formation.control.irprop import IRpropPlus
from perception_formation.control.observation import MEASURES, ObservationModel
from perception_formation.control.optimizer import VARIANTS, FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.control.search_circle import SearchCircle
from perception_formation.msg import DetectionArray, FormationClaim, FormationGoal, MotionState
from perception_formation.nodelets import markers as mk
from perception_formation.nodelets.base import Component, ParamError
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea
from perception_formation.srv import (
    GetState,
    GetStateResponse,
    SetFlag,
    SetFlagRequest,
    SetFlagResponse,
    SetMode,
    SetModeResponse,
    SetSearchCircle,
    SetSearchCircleResponse,
)

ODOMETRY_TOPICS = {"1.0": "odometry/odom_main", "1.5": "estimation_manager/odom_main"}
FLAG_IDS = {
    SetFlagRequest.FLAG_MOTION: "motion",
    SetFlagRequest.FLAG_IGNORE: "ignore",
    SetFlagRequest.FLAG_RECORD: "record",
    SetFlagRequest.FLAG_AUTOMATIC: "automatic",
}
#: detections closer than this [m] are taken for the same object in the observation term's object memory
OBJECT_MERGE_DISTANCE = 0.5
#: Marker sizes [m]: slot sphere diameter, goal cube edge, reference arrow (shaft diameter, head diameter, head length).
SLOT_SIZE = 1.0
GOAL_SIZE = 0.3
ARROW_SIZE = (0.1, 0.25, 0.3)
_WARN = 5.0
_NAN = float("nan")


def _finite(*values):
    return all(math.isfinite(v) for v in values)


def _point(xyz):
    return Point(*(float(v) for v in xyz)) if xyz is not None else Point(_NAN, _NAN, _NAN)


class _ReferenceSender:
    """Sends the newest reference from a worker thread through a persistent ServiceProxy."""

    def __init__(self, service_name, timeout, log_name):
        self.service_name = service_name
        self.timeout = timeout
        self.log_name = log_name
        self.accepted = False
        self._pending = None
        self._proxy = None
        self._busy_since = None
        self._stop = False
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="reference_sender", daemon=True)
        self._thread.start()

    def submit(self, request):
        """Queue `request`, replacing one not yet sent; never blocks."""
        with self._cond:
            self._pending = request
            self._cond.notify()

    def watchdog(self):
        """Called by the timer: close the connection of a call hanging longer than the timeout."""
        with self._cond:
            busy, proxy = self._busy_since, self._proxy
        if busy is not None and time.monotonic() - busy > self.timeout:
            rospy.logwarn_throttle(
                _WARN,
                "[%s] %s did not answer within %.2f s; closing the connection"
                % (self.log_name, self.service_name, self.timeout),
            )
            if proxy is not None:
                proxy.close()

    def stop(self):
        with self._cond:
            self._stop = True
            self._cond.notify()
        if self._proxy is not None:
            self._proxy.close()

    def _run(self):
        while True:
            with self._cond:
                while self._pending is None and not self._stop:
                    self._cond.wait()
                if self._stop:
                    return
                request, self._pending = self._pending, None
                if self._proxy is None:
                    self._proxy = rospy.ServiceProxy(self.service_name, ReferenceStampedSrv, persistent=True)
                proxy = self._proxy
                self._busy_since = time.monotonic()
            try:
                response = proxy(request)
                self.accepted = bool(response.success)
                if not response.success:
                    rospy.logwarn_throttle(
                        _WARN, "[%s] control manager refused the reference: %s" % (self.log_name, response.message)
                    )
            except Exception as err:  # ServiceException, ROSException, socket errors of a closed connection
                self.accepted = False
                rospy.logwarn_throttle(
                    _WARN, "[%s] calling %s failed (retrying next tick): %s" % (self.log_name, self.service_name, err)
                )
                proxy.close()
                with self._cond:
                    self._proxy = None
            finally:
                with self._cond:
                    self._busy_since = None


class MotionOptimizer(Component):
    """Per-drone formation controller: claims, state, cost and the reference to the MRS control manager."""

    default_name = "motion_optimizer"

    # -- parameters ----------------------------------------------------------------------------------------------
    def _positive(self, key, default, why="> 0"):
        return self.param(key, default, kind=float, check=lambda v: v > 0, why=why)

    def _nonnegative(self, key, default, why=">= 0"):
        return self.param(key, default, kind=float, check=lambda v: v >= 0, why=why)

    def _load_params(self):
        self.load_identity()
        self.uav_names = sorted(self.load_team())
        self.odometry_topic = self.relative(ODOMETRY_TOPICS[self.mrs_profile])

        variant = self.param(
            "variant", "irprop_plus", kind=str, check=lambda v: v in VARIANTS, why="one of %s" % ", ".join(VARIANTS)
        )
        self.control_rate = self.param(
            "rate/control", 5.0, kind=float, check=lambda r: 0 < r <= 100, why="[Hz] in (0, 100]"
        )
        self.state_rate = self.param(
            "rate/state", 1.0, kind=float, check=lambda r: 0 < r <= 100, why="[Hz] in (0, 100]"
        )
        height = self._positive("formation_height", 5.0, "[m] > 0")
        heading_mode = self.param(
            "heading_mode",
            "fixed",
            kind=str,
            check=lambda m: m in HEADING_MODES,
            why="one of %s" % ", ".join(HEADING_MODES),
        )
        heading = self.param("heading", 0.0, kind=float)
        self.reference_output = self.param(
            "reference_output", "service", kind=str, check=lambda o: o in ("service", "topic"), why="service or topic"
        )
        self.reference_timeout = self._positive("reference_timeout", 0.5, "[s] > 0")
        self.claim_timeout = self._positive("claim_timeout", 2.0, "[s] > 0")
        self.goal_timeout = self._positive("goal_timeout", 3.0, "[s] > 0")
        self.odometry_timeout = self._positive("odometry_timeout", 1.0, "[s] > 0")
        self.detections_timeout = self._positive("detections_timeout", 1.0, "[s] > 0")

        iterations = self.param("optimisation/steps", 25, kind=int, check=lambda n: n > 0, why="iterations > 0")
        rprop = dict(
            eta_plus=self.param("optimisation/eta_plus", 1.2, kind=float),
            eta_minus=self.param("optimisation/eta_minus", 0.5, kind=float),
            delta_max=self.param("optimisation/delta_max", 1.0, kind=float),
            delta_min=self.param("optimisation/delta_min", 0.005, kind=float),
            delta0=self.param("optimisation/delta0", 0.5, kind=float),
        )
        try:
            IRpropPlus(2, **rprop)
        except ValueError as err:
            raise ParamError("parameters %s/* are refused: %s" % (self.private("optimisation"), err))
        weights = dict(
            smoothness=self._nonnegative("cost/smoothness_weight", 8.0),
            attraction=self._nonnegative("cost/attraction_weight", 1.0),
            goal_depth=self._nonnegative("cost/goal_depth", 5.0),
            goal_width=self._positive("cost/goal_width", 25.0, "[m^2] > 0"),
            obstacle_weight=self._nonnegative("cost/obstacle_weight", 25.0),
            obstacle_width=self._positive("cost/obstacle_width", 4.0, "[m^2] > 0"),
            observation=self._nonnegative("observation/weight", 0.0, ">= 0 (0 = observation term off)"),
        )
        optimizer = FormationOptimizer(variant=variant, iterations=iterations, weights=CostWeights(**weights), **rprop)

        observation_model = None
        measure = self.param(
            "observation/measure",
            "logdet",
            kind=str,
            check=lambda m: m in MEASURES,
            why="one of %s" % ", ".join(MEASURES),
        )
        prior_sigma = self._positive("observation/prior_sigma", 1.0, "[m] > 0")
        softness = self._nonnegative("observation/softness_px", 20.0, "[px] >= 0")
        self.object_memory = self._positive("observation/object_memory", 10.0, "[s] > 0")
        width = self.param("observation/camera/width", 640, kind=int, check=lambda v: v > 0, why="[px] > 0")
        img_height = self.param("observation/camera/height", 480, kind=int, check=lambda v: v > 0, why="[px] > 0")
        default = RGBDSensorModel.realsense_d435(width, img_height)
        try:
            sensor = RGBDSensorModel(
                self._positive("observation/camera/fx", default.fx, "[px] > 0"),
                self._positive("observation/camera/fy", default.fy, "[px] > 0"),
                self.param("observation/camera/cx", default.cx, kind=float),
                self.param("observation/camera/cy", default.cy, kind=float),
                width,
                img_height,
                pixel_sigma=self._positive("observation/camera/pixel_sigma", 1.0, "[px] > 0"),
                depth_sigma0=self._nonnegative("observation/camera/depth_sigma0", 0.005, "[m] >= 0"),
                depth_sigma_k=self._nonnegative("observation/camera/depth_sigma_k", 0.002, "[1/m] >= 0"),
            )
        except ValueError as err:
            raise ParamError("parameters %s/* are refused: %s" % (self.private("observation/camera"), err))
        if weights["observation"] > 0:
            observation_model = ObservationModel(sensor, height, heading, measure, prior_sigma, softness)

        assignment = self.param(
            "formation/assignment",
            "hungarian",
            kind=str,
            check=lambda a: a in ASSIGNMENTS,
            why="one of %s" % ", ".join(ASSIGNMENTS),
        )
        angle_offset = self.param("formation/angle_offset", 0.0, kind=float)
        search_formation_radius = self._positive("search_circle/formation_radius", 4.0, "[m] > 0")
        min_radius = self._positive("search_circle/min_radius", 1.0, "[m] > 0")
        max_radius = self.param(
            "search_circle/max_radius", 20.0, kind=float, check=lambda r: r >= min_radius, why="[m] >= min_radius"
        )
        radius = self.param(
            "search_circle/radius",
            2.0,
            kind=float,
            check=lambda r: min_radius <= r <= max_radius,
            why="[m] in [min_radius, max_radius]",
        )
        center = self.param(
            "search_circle/center",
            [0.0, 0.0],
            kind=list,
            check=lambda c: len(c) == 2 and all(isinstance(v, (int, float)) and _finite(v) for v in c),
            why="[x, y] in metres",
        )
        speed = self._nonnegative("search_circle/linear_speed", 0.222, "[m/s] >= 0")
        modes = motion_modes.MotionModes(radius, min_radius, max_radius, center)

        polygon = self.param(
            "safety_area/polygon", [[-125.0, -125.0], [125.0, -125.0], [125.0, 125.0], [-125.0, 125.0]], kind=list
        )
        min_z = self.param("safety_area/min_z", 0.5, kind=float)
        max_z = self.param("safety_area/max_z", 20.0, kind=float)
        try:
            area = SafetyArea(polygon, min_z, max_z)
        except (ValueError, TypeError) as err:
            raise ParamError("parameters %s/* are refused: %s" % (self.private("safety_area"), err))
        if not area.min_z <= height <= area.max_z:
            raise ParamError(
                "parameter %s = %r is outside the safety area's height band [%r, %r]"
                % (self.private("formation_height"), height, area.min_z, area.max_z)
            )
        safety = SafetyFilter(
            area, self._nonnegative("safety_distance", 1.5, "[m] >= 0"), self._positive("max_step", 3.0, "[m] > 0")
        )
        self.controller = FormationController(
            self.uav_name,
            self.uav_names,
            optimizer,
            safety,
            modes=modes,
            search_circle=SearchCircle(speed),
            assignment=assignment,
            angle_offset=angle_offset,
            search_formation_radius=search_formation_radius,
            formation_height=height,
            heading_mode=heading_mode,
            heading=heading,
            observation_model=observation_model,
        )

    # -- life cycle ------------------------------------------------------------------------------------------
    def initialize(self):
        self._load_params()
        self.odometry = None  # (x, y, z), receive time
        self.goal = None  # Goal, receive time
        self.detections = None  # (K x 3), receive time
        self.objects = []  # [(position, receive time)] memory for the observation term
        self.claims = {}  # name -> (FormationClaim, receive time)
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
            self.sender = _ReferenceSender(reference_name, self.reference_timeout, self.name)
        else:
            self.pub_reference = rospy.Publisher(reference_name, ReferenceStamped, queue_size=1)

        self.subscribers = [
            rospy.Subscriber(self.odometry_topic, Odometry, self._on_odometry, queue_size=1),
            rospy.Subscriber(self.relative("sens_fuse/goal"), FormationGoal, self._on_goal, queue_size=1),
            rospy.Subscriber(self.relative("blob_det/detections"), DetectionArray, self._on_detections, queue_size=1),
        ]
        for other in self.uav_names:
            if other != self.uav_name:
                self.subscribers.append(
                    rospy.Subscriber(
                        "/%s/motion_optimizer/claim" % other,
                        FormationClaim,
                        self._on_claim,
                        callback_args=other,
                        queue_size=1,
                    )
                )
        self.services = [
            rospy.Service(self.private("set_mode"), SetMode, self._srv_set_mode),
            rospy.Service(self.private("set_flag"), SetFlag, self._srv_set_flag),
            rospy.Service(self.private("set_search_circle"), SetSearchCircle, self._srv_set_search_circle),
            rospy.Service(self.private("get_state"), GetState, self._srv_get_state),
        ]
        modes = self.controller.modes
        toggles = {
            "trigger_motion": lambda: modes.toggle_flag("motion"),
            "trigger_mode": modes.toggle_mode,
            "record_centroid": lambda: modes.toggle_flag("record"),
            "increase_radius": lambda: modes.change_radius(+1),
            "decrease_radius": lambda: modes.change_radius(-1),
            "trigger_ignore": lambda: modes.toggle_flag("ignore"),
            "trigger_increase_x": lambda: modes.move_center(1, 0),
            "trigger_decrease_x": lambda: modes.move_center(-1, 0),
            "trigger_increase_y": lambda: modes.move_center(0, 1),
            "trigger_decrease_y": lambda: modes.move_center(0, -1),
            "trigger_automatic_control": lambda: modes.toggle_flag("automatic"),
        }
        for name, command in toggles.items():
            self.services.append(rospy.Service(self.relative(name), Trigger, self._trigger_handler(command)))
        self.timers = [
            rospy.Timer(rospy.Duration(1.0 / self.control_rate), self._on_control_timer),
            rospy.Timer(rospy.Duration(1.0 / self.state_rate), self._on_state_timer),
        ]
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
        p = msg.pose.pose.position
        if not _finite(p.x, p.y, p.z):
            rospy.logwarn_throttle(_WARN, "[%s] dropping non-finite odometry" % self.name)
            return
        with self.lock:
            self.odometry = (np.array([p.x, p.y, p.z]), rospy.get_time())

    def _on_goal(self, msg):
        if not self.is_initialized:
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
            self.goal = (Goal((c.x, c.y, c.z), msg.formation_radius), rospy.get_time(), msg.header.stamp)

    def _on_detections(self, msg):
        if not self.is_initialized:
            return
        if msg.header.frame_id and msg.header.frame_id.split("/")[-1] != self.world_frame.split("/")[-1]:
            rospy.logwarn_throttle(
                _WARN,
                "[%s] dropping detections in frame %r (expected %s)"
                % (self.name, msg.header.frame_id, self.world_frame),
            )
            return
        points = [
            (d.position.x, d.position.y, d.position.z)
            for d in msg.detections
            if _finite(d.position.x, d.position.y, d.position.z)
        ]
        now = rospy.get_time()
        with self.lock:
            self.detections = (np.array(points).reshape(-1, 3), now)
            for p in points:
                self._remember_object(np.array(p), now)

    def _remember_object(self, p, now):
        for k, (q, _) in enumerate(self.objects):
            if np.linalg.norm(q - p) < OBJECT_MERGE_DISTANCE:
                self.objects[k] = (p, now)
                return
        self.objects.append((p, now))

    def _on_claim(self, msg, name):
        if not self.is_initialized:
            return
        p = msg.position
        if msg.uav_name and msg.uav_name != name:
            rospy.logwarn_throttle(_WARN, "[%s] dropping a claim of %r on %s's topic" % (self.name, msg.uav_name, name))
            return
        if not _finite(p.x, p.y, p.z, msg.search_phase):
            rospy.logwarn_throttle(_WARN, "[%s] dropping a non-finite claim of %s" % (self.name, name))
            return
        with self.lock:
            self.claims[name] = (msg, rospy.get_time())

    def _fresh_neighbours(self, now):
        out = []
        for name in sorted(self.claims):
            msg, received = self.claims[name]
            age = now - received
            if age <= self.claim_timeout:
                out.append(Neighbour(name, (msg.position.x, msg.position.y), msg.slot_index, msg.search_phase, age))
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
                rospy.logwarn_throttle(
                    _WARN, "[%s] no fresh odometry on %s: not controlling" % (self.name, self.odometry_topic)
                )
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
            self.objects = [(p, t) for p, t in self.objects if now - t <= self.object_memory]
            objects = [p for p, _ in self.objects]
            result = self.controller.tick(own, self._fresh_neighbours(now), goal, dets, dt, objects)
            self.last_result = result
            if result.filter_reason:
                rospy.logwarn_throttle(_WARN, "[%s] safety filter: %s" % (self.name, result.filter_reason))
            send = self.controller.modes.motion_enabled and result.reference is not None
            if send:
                self.last_reference = result.reference
            self._publish_claim(own, result)
            self._publish_cost(result)
            if self.controller.modes.key() != self._published_key:
                self._publish_state()
            markers = self._markers(own, result) if self.pub_markers.get_num_connections() > 0 else None
        if markers is not None:
            self.pub_markers.publish(markers)
        if send:
            self._send_reference(result.reference, result.heading, decision_stamp)

    def _send_reference(self, position, heading, decision_stamp):
        header = Header(stamp=rospy.Time.now(), frame_id=self.world_frame)
        # The record copy is stamped with the newest measurement behind the goal (0 without one), so that
        # receive time minus stamp is the end-to-end latency from the camera image to this reference.
        record = ReferenceStamped(header=Header(stamp=decision_stamp, frame_id=self.world_frame))
        record.reference.position = _point(position)
        record.reference.heading = heading
        self.pub_reference_record.publish(record)
        if self.pub_reference is not None:
            msg = ReferenceStamped(header=header)
            msg.reference.position = _point(position)
            msg.reference.heading = heading
            self.pub_reference.publish(msg)
            return
        request = ReferenceStampedSrvRequest(header=header)
        request.reference.position = _point(position)
        request.reference.heading = heading
        self.sender.submit(request)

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
        self.pub_claim.publish(msg)

    def _markers(self, own, result):
        """Slot, goal point and the arrow to the last reference; a missing one is left to expire."""
        stamp = rospy.Time.now()
        index = mk.drone_index(self.uav_name, self.uav_names)
        height = self.controller.formation_height
        out = MarkerArray()
        if result.slot_position is not None:
            color = mk.drone_color(self.uav_name, self.uav_names, 0.35)
            slot = mk.make_marker(self.world_frame, stamp, "slot", index, Marker.SPHERE, color, (SLOT_SIZE,) * 3)
            out.markers.append(mk.at(slot, (result.slot_position[0], result.slot_position[1], height)))
        if result.goal_point is not None:
            color = mk.drone_color(self.uav_name, self.uav_names, 0.9)
            goal = mk.make_marker(self.world_frame, stamp, "goal", index, Marker.CUBE, color, (GOAL_SIZE,) * 3)
            out.markers.append(mk.at(goal, (result.goal_point[0], result.goal_point[1], height)))
        if self.last_reference is not None:
            color = mk.drone_color(self.uav_name, self.uav_names)
            arrow = mk.make_marker(self.world_frame, stamp, "reference", index, Marker.ARROW, color, ARROW_SIZE)
            out.markers.append(mk.through(arrow, [own, self.last_reference]))
        return out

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
        return msg

    def _publish_state(self):
        with self.lock:
            msg = self._state_message()
            self._published_key = self.controller.modes.key()
        self.pub_state.publish(msg)

    def _on_state_timer(self, _event):
        if self.is_initialized:
            self._publish_state()

    # -- commands ----------------------------------------------------------------------------------------------
    def _command(self, command):
        with self.lock:
            ok, message = command()
            state = self._state_message()
            self._published_key = self.controller.modes.key()
            description = self.controller.modes.describe()
        self.pub_state.publish(state)
        rospy.loginfo("[%s] %s -> %s" % (self.name, message, description))
        return ok, message, state, description

    def _srv_set_mode(self, req):
        # SetMode and MotionState use the core's mode numbers (0 searching, 1 form formation)
        ok, message, state, _ = self._command(lambda: self.controller.modes.set_mode(req.mode))
        return SetModeResponse(success=ok, message=message, state=state)

    def _srv_set_flag(self, req):
        flag = FLAG_IDS.get(req.flag, "flag id %d" % req.flag)
        ok, message, state, _ = self._command(lambda: self.controller.modes.set_flag(flag, req.value))
        return SetFlagResponse(success=ok, message=message, state=state)

    def _srv_set_search_circle(self, req):
        radius = req.radius if req.set_radius else None
        center = (req.center.x, req.center.y) if req.set_center else None
        ok, message, state, _ = self._command(lambda: self.controller.modes.set_search_circle(radius, center))
        return SetSearchCircleResponse(success=ok, message=message, state=state)

    def _srv_get_state(self, _req):
        with self.lock:
            return GetStateResponse(state=self._state_message())

    def _trigger_handler(self, command):
        def handle(_req):
            ok, message, _, description = self._command(command)
            return TriggerResponse(success=ok, message="%s; %s" % (message, description))

        return handle
