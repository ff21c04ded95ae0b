"""MotionOptimizer's commands: the explicit services (SetMode, SetFlag, SetSearchCircle, GetState) and the original's
std_srvs/Trigger toggles, which answer with the resulting state. Each command runs under the node's lock, then the
new MotionState is published at once.

A mixin of MotionOptimizer: it uses the node's lock, controller (its MotionModes), pub_state, _state_message and
_published_key.
"""

import rospy
from std_srvs.srv import Trigger, TriggerResponse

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

FLAG_IDS = {
    SetFlagRequest.FLAG_MOTION: "motion",
    SetFlagRequest.FLAG_IGNORE: "ignore",
    SetFlagRequest.FLAG_RECORD: "record",
    SetFlagRequest.FLAG_AUTOMATIC: "automatic",
}


class MotionCommands:
    """The command services of MotionOptimizer."""

    def _advertise_commands(self):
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
