"""The MotionOptimizer's view of its MRS control manager: `control_manager/diagnostics` into a ReferenceGate
(control.reference_gate), and the reference answers counted there. Glue only.

A diagnostics message that cannot be trusted (an empty or absurdly long tracker name, a foreign uav_name) is
dropped with a throttled warning, so the gate then holds for lack of fresh diagnostics.
"""

import rospy
from mrs_msgs.msg import ControlManagerDiagnostics

from perception_formation.control.reference_gate import ReferenceGate
from perception_formation.params import Param, Rule, at_least, positive

#: Longest tracker name believed [characters] (MRS's are like "MpcTracker").
MAX_TRACKER_NAME = 64
#: MRS lists a handful of trackers and controllers; a message that could hold more elements is dropped unread
MAX_DIAGNOSTICS_ITEMS = 32

PARAMS = (
    Param(
        "control_manager/expected_tracker",
        str,
        "MpcTracker",
        Rule(lambda v, _: 0 < len(v) <= MAX_TRACKER_NAME, "a tracker name"),
    ),
    Param("control_manager/diagnostics_timeout", float, 1.0, positive("[s]")),
    Param("control_manager/max_refusals", int, 10, at_least(1, "references refused in a row")),
)


class ControlReadiness:
    """Subscribes the component's control_manager/diagnostics; `hold_reason(now)` and `on_answer(ok, message)` are
    the ReferenceGate's, under the component's lock."""

    def __init__(self, component, values):
        self.component = component
        self.gate = ReferenceGate(
            values["control_manager/expected_tracker"],
            values["control_manager/diagnostics_timeout"],
            values["control_manager/max_refusals"],
        )
        self.topic = component.relative("control_manager/diagnostics")
        self.subscriber = component.subscribe_bounded(
            self.topic, ControlManagerDiagnostics, self._on_diagnostics, max_items=MAX_DIAGNOSTICS_ITEMS
        )

    def _on_diagnostics(self, msg):
        if msg.uav_name and msg.uav_name != self.component.uav_name:
            self.component.drop(self.topic, "uav_name %r is not the own drone's" % msg.uav_name)
            return
        if not 0 < len(msg.active_tracker) <= MAX_TRACKER_NAME:
            self.component.drop(self.topic, "active_tracker of %d characters" % len(msg.active_tracker))
            return
        with self.component.lock:
            self.gate.on_diagnostics(msg.flying_normally, msg.active_tracker, rospy.get_time())

    def hold_reason(self, now):
        return self.gate.hold_reason(now)

    def on_answer(self, success, message):
        """Count a reference answer; the motion-off reason when refusals in a row reached the limit, else ''."""
        with self.component.lock:
            return self.gate.on_answer(success, message)

    def shutdown(self):
        self.subscriber.unregister()
