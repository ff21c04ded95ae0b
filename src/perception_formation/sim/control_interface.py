"""The answers of the MRS control manager and UAV manager, without ROS.

`ControlInterface.set_reference` runs the checks of MRS `ControlManager::setReference()` in its order (finite
values, frame transformation, safety area for the point and for the path to it, active tracker) and returns
(success, message, goal) with MRS-like texts; only a successful answer gives the goal the tracker should fly to.
`hover` is MRS `control_manager/hover` (std_srvs/Trigger): the active tracker stops where it is.
`switch_tracker` is MRS `control_manager/switch_tracker` (mrs_msgs/String) between the trackers a flying drone can
use, and `status` is what MRS publishes on `control_manager/diagnostics` (ControlManagerDiagnostics 1.0.4) plus the
last refusal, which MRS only says in the refused answer.
"""

import collections
import math

import numpy as np

from perception_formation import mrs_profile
from perception_formation.sim.flight import FAILED, FLYING, LANDED, LANDING, TAKING_OFF

MSG_REFERENCE_SET = "reference set"
MSG_NOT_FINITE = "NaN detected: the incoming reference is not finite!"
MSG_NOT_TRANSFORMED = "the reference could not be transformed"
MSG_OUTSIDE = "failed to set the reference, the point is outside of the safety area!"
MSG_PATH_OUTSIDE = "failed to set the reference, the path is going outside the safety area!"
MSG_NOT_FLYING = "not flying"
MSG_HOVERING = "hover initiated"

#: The trackers a flying drone can be switched to (MRS 1.0 trackers.yaml); MpcTracker is the one after takeoff.
FLIGHT_TRACKERS = ("MpcTracker", "LineTracker", "SpeedTracker")
AVAILABLE_TRACKERS = ("NullTracker", "LandoffTracker") + FLIGHT_TRACKERS
CONTROLLER = "Se3Controller"

#: What control_manager/diagnostics says of one drone, plus the last refused command ("" = none yet).
ControlStatus = collections.namedtuple(
    "ControlStatus", "motors flying_normally active_tracker have_goal active_controller last_refusal"
)

#: Spacing [m] of the samples on the path from the last command to a new reference (safety-area check).
PATH_CHECK_STEP = 0.25


def tracker_refusal(tracker, function="setReference()"):
    return "the tracker '%s' does not implement the '%s' function!" % (tracker, function)


def active_tracker(state, flight_tracker="MpcTracker"):
    """Name of the tracker the MRS control manager would have active in a flight state (`flight_tracker`: the one
    switched to while flying)."""
    if state == FLYING:
        return flight_tracker
    if state in (TAKING_OFF, LANDING):
        return "LandoffTracker"
    return "NullTracker"


class ControlInterface:
    """MRS-like reference handling of one drone: frames, checks and answers."""

    def __init__(self, uav_name, profile, safety_area, local_origin):
        self.origin_frame = mrs_profile.world_frame(uav_name, profile)  # ValueError for an unknown profile
        self.uav_name = uav_name
        self.profile = profile
        self.safety_area = safety_area
        self.local_origin = np.array(local_origin, dtype=float)
        self.flight_tracker = "MpcTracker"
        self.last_refusal = ""

    def resolve_frame(self, frame_id):
        """The frame with the drone prefix MRS adds to unprefixed names ("" = the control frame)."""
        if frame_id == "":
            return self.origin_frame
        if "/" not in frame_id:
            return "%s/%s" % (self.uav_name, frame_id)
        return frame_id.lstrip("/")

    def to_world(self, frame_id, point, heading, body_position, body_heading):
        """(point, heading) in the control frame, or None when the frame is not known to this drone."""
        frame = self.resolve_frame(frame_id)
        p = np.asarray(point, dtype=float)
        if frame == self.origin_frame:
            return p.copy(), heading
        if frame == "%s/local_origin" % self.uav_name:
            return p + self.local_origin, heading
        if frame == "%s/fcu_untilted" % self.uav_name:
            c, s = math.cos(body_heading), math.sin(body_heading)
            world = np.array([c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]) + np.asarray(body_position)
            return world, heading + body_heading
        return None

    def set_reference(self, state, frame_id, point, heading, last_command, body_heading):
        """(success, message, goal_world, goal_heading) for a reference in `frame_id` in flight state `state`.

        `last_command` is the current tracker setpoint (path check start and fcu_untilted origin).
        """
        values = list(point) + [heading]
        if not all(math.isfinite(v) for v in values):
            return False, MSG_NOT_FINITE, None, None
        resolved = self.to_world(frame_id, point, heading, last_command, body_heading)
        if resolved is None:
            return False, MSG_NOT_TRANSFORMED, None, None
        goal, goal_heading = resolved
        if not self.safety_area.contains(goal):
            return False, MSG_OUTSIDE, None, None
        if state == FLYING and not self._path_inside(last_command, goal):
            return False, MSG_PATH_OUTSIDE, None, None
        if state != FLYING:
            return False, tracker_refusal(active_tracker(state)), None, None
        return True, MSG_REFERENCE_SET, goal, goal_heading

    def answered(self, ok, message):
        """Remember a refused command's message (status().last_refusal); returns (ok, message)."""
        if not ok:
            self.last_refusal = message
        return ok, message

    def switch_tracker(self, state, name):
        """MRS switch_tracker: (success, message). Only a flying drone switches, and only to a flight tracker."""
        if name not in AVAILABLE_TRACKERS:
            return False, "the tracker '%s' does not exist" % name
        if state != FLYING:
            return False, "can not switch the tracker, not flying"
        if name not in FLIGHT_TRACKERS:
            return False, "the tracker '%s' can not be switched to in flight" % name
        self.flight_tracker = name
        return True, "switched to %s" % name

    def status(self, state, have_goal):
        """ControlStatus in a flight state; after landing the next takeoff starts with MpcTracker again."""
        if state != FLYING:
            self.flight_tracker = "MpcTracker"
        airborne = state in (TAKING_OFF, FLYING, LANDING)
        return ControlStatus(
            motors=airborne,
            flying_normally=state == FLYING,
            active_tracker=active_tracker(state, self.flight_tracker),
            have_goal=bool(have_goal) and airborne,
            active_controller=CONTROLLER,
            last_refusal=self.last_refusal,
        )

    def goto_relative(self, state, offset, last_command, last_heading, body_heading):
        """MRS goto_relative: the offset is added to the last tracker command; refused when not flying."""
        if state != FLYING:
            return False, MSG_NOT_FLYING, None, None
        values = list(offset)
        if not all(math.isfinite(v) for v in values):
            return False, MSG_NOT_FINITE, None, None
        point = np.asarray(last_command, float) + np.asarray(values[:3], float)
        return self.set_reference(state, "", point, last_heading + values[3], last_command, body_heading)

    def hover(self, state, current_position, current_heading):
        """MRS hover: (success, message, goal, heading). Flying, the MpcTracker holds the current tracker position
        and heading; the LandoffTracker (taking off, landing) and the NullTracker (on the ground) refuse."""
        if state != FLYING:
            return False, tracker_refusal(active_tracker(state), "hover()"), None, None
        return True, MSG_HOVERING, np.array(current_position, dtype=float), float(current_heading)

    def _path_inside(self, start, goal):
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        n = max(1, int(math.ceil(np.linalg.norm(goal - start) / PATH_CHECK_STEP)))
        for t in np.linspace(0.0, 1.0, n + 1):
            p = start + t * (goal - start)
            if not self.safety_area.contains_xy(p[0], p[1]):
                return False
        return True


def takeoff_answer(state):
    """(success, message) of uav_manager/takeoff in a flight state."""
    if state == LANDED:
        return True, "taking off"
    if state == FAILED:
        return False, "can not takeoff, the UAV is not responding"
    return False, "can not takeoff, already in the air"


def land_answer(state):
    """(success, message) of uav_manager/land in a flight state."""
    if state == FLYING:
        return True, "landing"
    if state == FAILED:
        return False, "can not land, the UAV is not responding"
    if state == LANDING:
        return False, "can not land, already landing"
    return False, "can not land, not flying"
