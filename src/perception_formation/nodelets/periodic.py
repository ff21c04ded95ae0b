"""One thread per process runs every component's periodic callbacks on the ROS clock (instead of a rospy.Timer each).

A rospy.Timer is a thread that sleeps in rospy.sleep; in simulated time every /clock message (100 per simulated
second) wakes every such thread, a futex wake-up with the GIL held, some 20-30 us of CPU per timer and message on the
test VM (bench/periodic_timers.py). A nodelet manager holds seven: one scheduler wakes once per /clock message (in
wall time: at the next deadline), and looks at its callbacks only when the earliest deadline has passed.

Each callback keeps rospy.Timer's timing (rospy.Rate): it is due every `period` after it was registered; one that
fell behind by at most two periods catches up (runs back to back), one that fell further behind (a slow callback, a
clock jump forwards) runs once and restarts its period from now, so no burst of stale calls. A clock jump backwards
restarts the period of every callback whose last deadline now lies in the future (rospy.Rate does the same; a
rospy.Timer thread that sleeps across the jump dies of ROSTimeMovedBackwardsException: here nothing dies). Due
callbacks run earliest deadline first, registration order among equal deadlines. They share the thread, so a slow
callback delays the others by its own duration, at most by its catch-up calls (then its period restarts behind the
others' passed deadlines): the components' periodic work runs under their component's lock and the GIL anyway, so
separate threads would mostly wait for each other too. Whatever a callback raises is logged and the scheduler goes
on (the components pass guarded callbacks too, nodelets.base.guarded).
"""

import math
import threading
import time
import traceback

import rospy
from rospy.timer import TimerEvent

__all__ = ["Periodic", "every"]

#: [s] of wall time the thread waits at most for a clock update before it looks again (shutdown, wall clock)
_IDLE_WAIT = 0.5


class Periodic:
    """One registered callback; shutdown() stops it (idempotent, as rospy.Timer.shutdown)."""

    def __init__(self, scheduler, period, callback, order):
        self.period = period
        self.callback = callback
        self.order = order
        self.deadline = None  # ROS time [s] it is due next; None until the clock has a time
        self.last_expected = self.last_real = self.last_duration = None
        self._scheduler = scheduler

    def shutdown(self):
        self._scheduler.remove(self)


class Scheduler:
    """The periodic callbacks of one process and the thread that runs them (see the module docstring)."""

    def __init__(self):
        self._cond = rospy.rostime.get_rostime_cond()  # notified on every /clock message in simulated time
        self._entries = []
        self._count = 0
        self._thread = None
        # ROS time of the last look at the entries and the earliest deadline then: a clock update between the two
        # (most of the 100 per simulated second) needs no look
        self._looked, self._next = -math.inf, -math.inf

    def every(self, period, callback):
        """Call callback(rospy.timer.TimerEvent) every `period` [s] of ROS time; returns its Periodic."""
        period = float(period)
        if not period > 0.0:
            raise ValueError("a period must be > 0 s, got %r" % (period,))
        with self._cond:
            self._count += 1
            entry = Periodic(self, period, callback, self._count)
            now = _now()
            entry.deadline = None if now is None else now + period
            self._entries.append(entry)
            self._next = -math.inf
            self._start_thread()
            self._cond.notify_all()
        return entry

    def _start_thread(self):
        if self._thread is None or not self._thread.is_alive():
            self._thread = threading.Thread(target=self._run, name="periodic callbacks", daemon=True)
            self._thread.start()

    def remove(self, entry):
        with self._cond:
            if entry in self._entries:
                self._entries.remove(entry)

    def _take(self, now):
        """(entry, expected time) of the callback due at ROS time `now` (earliest deadline, then registration order),
        its deadline moved on; else (None, wall seconds to wait). Call with the condition held."""
        if self._looked <= now < self._next:
            return None, self._wait(now)
        best = None
        for entry in self._entries:
            if entry.deadline is None or entry.deadline - entry.period > now:  # no clock before, or it jumped back
                entry.deadline = now + entry.period
            if entry.deadline <= now and (best is None or (entry.deadline, entry.order) < (best.deadline, best.order)):
                best = entry
        if best is not None:
            expected = best.deadline
            # rospy.Rate: more than two periods behind restarts the period from now, else it catches up
            best.deadline = (now if now - expected > 2.0 * best.period else expected) + best.period
        self._looked = now
        self._next = min((e.deadline for e in self._entries), default=math.inf)
        return (best, expected) if best is not None else (None, self._wait(now))

    def _wait(self, now):
        """Wall seconds to wait for the next deadline: in simulated time until the next clock update."""
        if not rospy.rostime.is_wallclock() or self._next == math.inf:
            return _IDLE_WAIT
        return min(_IDLE_WAIT, max(self._next - now, 0.0))

    def run_due(self, now):
        """Run every callback due at ROS time `now`, as the thread does (the tests call it without the thread)."""
        while True:
            with self._cond:
                entry, expected = self._take(now)
            if entry is None:
                return
            self._call(entry, expected, now)

    def _run(self):
        while not rospy.core.is_shutdown():
            with self._cond:
                now = _now()
                entry, expected = (None, _IDLE_WAIT) if now is None else self._take(now)
                if entry is None:
                    self._cond.wait(expected)
                    continue
            self._call(entry, expected, now)

    @staticmethod
    def _call(entry, expected, now):
        expected_time, real_time = rospy.Time.from_sec(expected), rospy.Time.from_sec(now)
        event = TimerEvent(entry.last_expected, entry.last_real, expected_time, real_time, entry.last_duration)
        started = time.monotonic()
        try:
            entry.callback(event)
        except Exception:  # the last resort: the components pass guarded callbacks
            rospy.logerr("periodic callback %r failed\n%s" % (entry.callback, traceback.format_exc()))
        entry.last_duration = time.monotonic() - started
        entry.last_expected, entry.last_real = expected_time, real_time


def _now():
    """ROS time [s], None before the node has a clock (a component built without a node, in the unit tests)."""
    if not rospy.rostime.is_rostime_initialized():
        return None
    return rospy.rostime.get_rostime().to_sec()


_SCHEDULER = None
_LOCK = threading.Lock()


def every(period, callback):
    """Register callback(event) with the process's scheduler (created on first use); returns its Periodic."""
    global _SCHEDULER
    with _LOCK:
        if _SCHEDULER is None:
            _SCHEDULER = Scheduler()
        scheduler = _SCHEDULER
    return scheduler.every(period, callback)
