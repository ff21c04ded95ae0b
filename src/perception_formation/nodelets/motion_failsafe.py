"""MotionOptimizer's fail-safe: counted failures of callbacks and control ticks, and the switch to hover.

A control tick that raises sends nothing, so the MRS control manager holds the last reference. After
`failsafe/max_tick_failures` failed ticks in a row, motion is switched off and `control_manager/hover`
(std_srvs/Trigger) is called once, on a worker thread so that the timer never waits for it.

A mixin of MotionOptimizer: it uses the node's lock, controller (its MotionModes), name, guarded and
_publish_state, and sets max_tick_failures and hover_service before use.
"""

import threading

import rospy
from std_srvs.srv import Trigger


class MotionFailsafe:
    """Failure counters shown in the MotionState, and the hover fail-safe."""

    def _init_failsafe(self, max_tick_failures, hover_service):
        self.max_tick_failures = max_tick_failures
        self.hover_service = hover_service
        self.tick_failures = 0  # control ticks that raised, in total and in a row
        self.consecutive_tick_failures = 0
        self.callback_failures = 0  # other callbacks and timers that raised
        self.failsafe_hovers = 0  # times the failsafe switched motion off and asked for hover
        self.last_error = ""

    def _guarded(self, callback, what):
        """A guarded callback whose failures are counted in the state."""
        return self.guarded(callback, what, self._on_callback_failure)

    def _guarded_tick(self, tick):
        """The control tick, guarded: its failures count towards the hover fail-safe, a success resets the run."""
        return self.guarded(tick, "the control tick", self._on_tick_failure, self._on_tick_success)

    def _on_callback_failure(self, _err, text):
        with self.lock:
            self.callback_failures += 1
            self.last_error = text

    def _on_tick_success(self):
        with self.lock:
            self.consecutive_tick_failures = 0

    def _on_tick_failure(self, _err, text):
        with self.lock:
            self.tick_failures += 1
            self.consecutive_tick_failures += 1
            self.last_error = text
            modes = self.controller.modes
            trip = self.consecutive_tick_failures >= self.max_tick_failures and modes.motion_enabled
            if trip:
                modes.set_flag("motion", False)
                self.failsafe_hovers += 1
        if trip:
            rospy.logerr(
                "[%s] %d control ticks failed in a row (last: %s): motion off, calling %s"
                % (self.name, self.consecutive_tick_failures, text, self.hover_service)
            )
            worker = threading.Thread(
                target=self._guarded(self._call_hover, "the hover call"), name="failsafe_hover", daemon=True
            )
            worker.start()
        self._publish_state()

    def _call_hover(self):
        response = rospy.ServiceProxy(self.hover_service, Trigger)()
        log = rospy.loginfo if response.success else rospy.logerr
        log("[%s] %s answered %s: %s" % (self.name, self.hover_service, response.success, response.message))
