"""Each component's health on /diagnostics at 1 Hz, in the form diagnostic_aggregator groups per drone.

A status is named "<uav>/<component>" (e.g. "uav1/sens_fuse") with hardware_id the drone's name, so the analyzers
that uav.launch adds per drone (config/diagnostics_uav.yaml) collect a drone's three components under one group of
/diagnostics_agg. A component starts `Diagnostics(self, report)`; `report(component, now, elapsed)` (one per
component below) turns what the component already counts into (level, message, {key: value}). The timer runs on the ROS
clock, the aggregator's clock, and is guarded: a failing report is logged and counted like any other callback.
"""

import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from perception_formation.nodelets import periodic

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
#: [s] between two reports
PERIOD = 1.0
#: [s] a warning or failure stays in the level (WARN) after it happened
RECENT = 5.0


class Window:
    """Events and their durations since the last report (input rate, processing time); thread-safe."""

    def __init__(self):
        self._lock = threading.Lock()
        self._reset()

    def _reset(self):
        self.count, self.total, self.longest = 0, 0.0, 0.0

    def add(self, duration=0.0):
        with self._lock:
            self.count += 1
            self.total += duration
            self.longest = max(self.longest, duration)

    def take(self):
        """(count, mean duration, longest duration) since the last take, and start a new window."""
        with self._lock:
            taken = (self.count, self.total / self.count if self.count else 0.0, self.longest)
            self._reset()
        return taken


class Timed:
    """`with Timed(window):` adds the wall time of the block to the window."""

    def __init__(self, window):
        self.window = window

    def __enter__(self):
        self.start = time.monotonic()

    def __exit__(self, *_exc):
        self.window.add(time.monotonic() - self.start)


class Diagnostics:
    """Publishes report(component, now, elapsed) as "<uav>/<component>" on /diagnostics every PERIOD [s]."""

    def __init__(self, component, report, period=PERIOD):
        self.component = component
        self.report = report
        self.status_name = "%s/%s" % (component.uav_name, component.name.rsplit("/", 1)[-1])
        self.pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=2)
        self.last = rospy.get_time()
        self.timer = periodic.every(period, component.guarded(self.publish, "the diagnostics timer"))

    def status(self, now):
        """The DiagnosticStatus of now (also what the tests check)."""
        elapsed, self.last = max(now - self.last, 1e-9), now
        level, message, values = self.report(self.component, now, elapsed)
        reconfigure = getattr(self.component, "reconfigure", None)  # nodelets/reconfigure.py
        if reconfigure is not None and reconfigure.last:
            values.append(("last reconfigure", reconfigure.last))
        status = DiagnosticStatus(level=level, name=self.status_name, message=message)
        status.hardware_id = self.component.uav_name
        status.values = [KeyValue(key=k, value=_text(v)) for k, v in values]
        return status

    def publish(self, _event=None):
        now = rospy.get_time()
        msg = DiagnosticArray(status=[self.status(now)])
        msg.header.stamp = rospy.Time.from_sec(now)
        self.pub.publish(msg)

    def shutdown(self):
        self.timer.shutdown()
        self.pub.unregister()


def _text(value):
    return "%.4g" % value if isinstance(value, float) else str(value)


def _recent_problem(component, now):
    """The component's last warning or failure if it happened within RECENT [s], else None."""
    last = component.last_problem
    return last[1] if last is not None and now - last[0] <= RECENT else None


def _worst(problems, ok_message):
    """(level, message): WARN with the problems joined, or OK with ok_message."""
    problems = [p for p in problems if p]
    return (WARN, "; ".join(problems)) if problems else (OK, ok_message)


def _last_problem_value(component):
    return component.last_problem[1] if component.last_problem is not None else "none"


def blob_det_report(c, now, elapsed):
    """Input rate, processing time, last error. ERROR without camera_info; WARN without frames or after a problem."""
    frames, mean, longest = c.diagnostic_frames.take()
    rate = frames / elapsed
    values = [
        ("input rate [Hz]", rate),
        ("processing time mean [ms]", 1e3 * mean),
        ("processing time max [ms]", 1e3 * longest),
        ("frames seen", c.frames_seen),
        ("last error", _last_problem_value(c)),
    ]
    if c.camera is None:
        return ERROR, "no valid camera_info on %s" % c.info_topic, values
    level, message = _worst(
        ["no RGB-D frames on %s" % c.image_topic if frames == 0 else "", _recent_problem(c, now)],
        "%.1f Hz, %.1f ms per frame" % (rate, 1e3 * mean),
    )
    return level, message, values


def sens_fuse_report(c, now, elapsed):
    """Neighbours fresh or stale (a neighbour is stale when nothing came from it within neighbour_timeout), gate
    rejections, NEES proxy (the gate's last normalised innovation squared, about 3 when the filter is consistent)."""
    timeout = c.fusion.config.neighbour_timeout
    stale = []
    values = []
    for other in c.uav_names:
        if other == c.uav_name:
            continue
        heard = c.heard.get(other)
        age = now - heard if heard is not None else float("inf")
        values.append(("neighbour %s age [s]" % other, age if heard is not None else "never"))
        if age > timeout:
            stale.append(other)
    gate = c.fusion.filter.gate
    rejected = c.fusion.rejected
    values += [
        ("gate rejections", rejected),
        ("gate rejections in the period", rejected - c.diagnostic_rejected),
        ("rejected above max_object_height", c.fusion.rejected_airborne),
        ("NEES proxy (NIS, 3 dof)", gate.last_distance if gate is not None else "none"),
        ("estimate valid", c.fusion.filter.valid),
        ("objects", c.fusion.filter.num_objects),
        ("last error", _last_problem_value(c)),
    ]
    c.diagnostic_rejected = rejected
    fresh = len(c.uav_names) - 1 - len(stale)
    level, message = _worst(
        [
            "neighbour%s %s stale (nothing for %.1f s)" % ("s" if len(stale) > 1 else "", ", ".join(stale), timeout)
            if stale
            else "",
            _recent_problem(c, now),
        ],
        "%d neighbour%s fresh" % (fresh, "" if fresh == 1 else "s"),
    )
    return level, message, values


def motion_optimizer_report(c, now, elapsed):
    """References sent and refused, the safety filter's last reason, tick failures. ERROR while control ticks fail
    or after the fail-safe switched to hover; WARN when motion is on but nothing is sent, a reference was refused in
    the period, or after a problem."""
    refused = c.sender.refused if c.sender is not None else 0
    values = [
        ("references sent", c.references_sent),
        ("references refused", refused),
        ("safety filter last reason", c.last_filter_reason or "none"),
        ("tick failures", c.tick_failures),
        ("consecutive tick failures", c.consecutive_tick_failures),
        ("callback failures", c.callback_failures),
        ("failsafe hovers", c.failsafe_hovers),
        ("hold reason", c.hold_reason or "none"),
        ("last error", c.last_error or _last_problem_value(c)),
    ]
    newly_refused, c.diagnostic_refused = refused - c.diagnostic_refused, refused
    if c.consecutive_tick_failures:
        return ERROR, "%d control ticks failed in a row: %s" % (c.consecutive_tick_failures, c.last_error), values
    if c.failsafe_hovers:
        return ERROR, "the fail-safe switched motion off and asked for hover", values
    motion = c.controller.modes.motion_enabled
    level, message = _worst(
        [
            c.hold_reason if motion else "",
            "%d references refused by the control manager" % newly_refused if newly_refused else "",
            _recent_problem(c, now),
        ],
        "motion %s, %d references sent" % ("on" if motion else "off", c.references_sent),
    )
    return level, message, values
