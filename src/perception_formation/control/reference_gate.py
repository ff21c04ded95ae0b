"""Whether a drone is ready for references, from the MRS control manager's own word (control_manager/diagnostics),
and when repeated refusals must switch motion off.

MRS answers a reference sent before takeoff, during landing or to another tracker with a refusal or, worse, with a
success that the wrong tracker then flies. So a reference goes out only while the latest diagnostics, not older
than `diagnostics_timeout`, say `flying_normally` under `expected_tracker`; otherwise `hold_reason` says why.
Refusals in a row are counted; the `max_refusals`-th trips the gate once (motion off, with the reason for the
state and the ModeCommander's table). A success resets the count. No ROS here: the MotionOptimizer feeds it.
"""

#: Hold reasons begin with these, so a table can show the cause without the details.
HOLD_NO_DIAGNOSTICS = "no control_manager/diagnostics"
HOLD_STALE = "control_manager/diagnostics older than"
HOLD_NOT_FLYING = "the control manager is not flying normally"
HOLD_TRACKER = "the active tracker is"
MOTION_OFF = "motion off:"


class ReferenceGate:
    """Readiness for references (hold_reason) and the refusal count (on_answer) of one drone."""

    def __init__(self, expected_tracker="MpcTracker", diagnostics_timeout=1.0, max_refusals=10):
        if not expected_tracker:
            raise ValueError("expected_tracker must name a tracker")
        if not diagnostics_timeout > 0.0:
            raise ValueError("diagnostics_timeout must be > 0 s, got %r" % (diagnostics_timeout,))
        if int(max_refusals) != max_refusals or max_refusals < 1:
            raise ValueError("max_refusals must be an integer >= 1, got %r" % (max_refusals,))
        self.expected_tracker = expected_tracker
        self.diagnostics_timeout = float(diagnostics_timeout)
        self.max_refusals = int(max_refusals)
        self.consecutive_refusals = 0
        self.last_refusal = ""
        self._diagnostics = None  # (received time, flying_normally, active_tracker)

    def on_diagnostics(self, flying_normally, active_tracker, now):
        """The control manager's latest word, received at `now` (the node's clock)."""
        self._diagnostics = (float(now), bool(flying_normally), str(active_tracker))

    def hold_reason(self, now):
        """'' when a reference may be sent now, else why not."""
        if self._diagnostics is None:
            return "%s received yet: nothing sent" % HOLD_NO_DIAGNOSTICS
        received, flying_normally, tracker = self._diagnostics
        if now - received > self.diagnostics_timeout:
            return "%s %.2f s (last %.1f s ago): nothing sent" % (HOLD_STALE, self.diagnostics_timeout, now - received)
        if not flying_normally:
            return "%s (active tracker %s): nothing sent" % (HOLD_NOT_FLYING, tracker)
        if tracker != self.expected_tracker:
            return "%s %s, not %s: nothing sent" % (HOLD_TRACKER, tracker, self.expected_tracker)
        return ""

    def on_answer(self, success, message):
        """Count an answer of the control manager. Returns the motion-off reason when this refusal is the
        max_refusals-th in a row (the count then starts again), else ''."""
        if success:
            self.consecutive_refusals = 0
            return ""
        self.consecutive_refusals += 1
        self.last_refusal = message
        if self.consecutive_refusals < self.max_refusals:
            return ""
        count, self.consecutive_refusals = self.consecutive_refusals, 0
        return "%s the control manager refused %d references in a row (last: %s)" % (MOTION_OFF, count, message)
