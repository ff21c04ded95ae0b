"""Simulated-time sleeps that wake when their deadline comes, not on every /clock message.

rospy.sleep in simulated time (and with it every rospy.Rate and rospy.Timer) waits on one condition that each
/clock message notifies: every sleeping thread of the process wakes at the clock's rate (100 Hz from the stub
simulator), takes the GIL, finds its deadline not reached and waits again. A nodelet manager holds about ten such
threads (the components' timers, the diagnostics, tf2's polling), so most of its wake-ups were for nothing.
With `install()` (the nodelet manager calls it) each sleep registers its deadline, and a new clock value wakes
only the sleepers it reached; a clock that moves backwards, the node's shutdown and a wall-time poll of 0.5 s
(rospy's own) wake every sleeper as before. The sleep returns and raises exactly as rospy's: on the first clock
value at or after its deadline, ROSTimeMovedBackwardsException when the clock went back, ROSInterruptException
on shutdown. Wall-clock sleeps are rospy's, unchanged.
"""

import heapq
import itertools
import threading

import genpy
import rospy
import rospy.impl.simtime
import rospy.rostime
import rospy.timer

#: rospy's wall-time poll of a sim-time sleep (also what bounds the reaction to a shutdown without a clock)
POLL_S = 0.5

_lock = threading.Lock()
_heap = []  # (deadline in ns, sequence number, threading.Event)
_sequence = itertools.count()
_last_ns = [0]
_installed = []


def _register(deadline_ns):
    event = threading.Event()
    with _lock:
        heapq.heappush(_heap, (deadline_ns, next(_sequence), event))
    return event


def _wake(now_ns):
    """Set the events of the sleepers whose deadline now_ns reached (all of them when the clock went back)."""
    with _lock:
        if now_ns < _last_ns[0]:
            due = [entry[2] for entry in _heap]
            del _heap[:]
        else:
            due = []
            while _heap and _heap[0][0] <= now_ns:
                due.append(heapq.heappop(_heap)[2])
        _last_ns[0] = now_ns
    for event in due:
        event.set()


def wake_all():
    with _lock:
        due = [entry[2] for entry in _heap]
        del _heap[:]
    for event in due:
        event.set()


def sleep(duration):
    """rospy.sleep: `duration` seconds (or a Duration) of ROS time; see the module's docstring."""
    if rospy.rostime.is_wallclock():
        return _installed[0](duration)
    if not isinstance(duration, genpy.Duration):
        duration = genpy.Duration.from_sec(duration)
    get = rospy.rostime.get_rostime
    initial = get()
    while initial == genpy.Time(0) and not rospy.core.is_shutdown():  # until the first clock message
        _register(1).wait(POLL_S)
        initial = get()
    deadline = initial + duration

    def waiting():
        return get() < deadline and get() >= initial and not rospy.core.is_shutdown()

    event = _register(deadline.to_nsec())
    while waiting():
        if event.wait(POLL_S) and waiting():  # set, yet not due (a backwards jump that stayed after `initial`)
            event = _register(deadline.to_nsec())
    now = get()
    if now < initial:
        raise rospy.exceptions.ROSTimeMovedBackwardsException((initial - now).to_sec())
    if rospy.core.is_shutdown():
        raise rospy.exceptions.ROSInterruptException("ROS shutdown request")


def install():
    """Patch rospy in this process (idempotent): sim-time sleeps by deadline, clock updates wake only those due."""
    with _lock:
        if _installed:
            return
        _installed.append(rospy.timer.sleep)
    set_rostime = rospy.impl.simtime._set_rostime

    def _set_rostime(t):
        set_rostime(t)
        _wake(rospy.rostime.get_rostime().to_nsec())

    rospy.impl.simtime._set_rostime = _set_rostime  # what its /clock callback calls
    rospy.timer.sleep = sleep  # what Rate.sleep, and so every Timer, calls
    rospy.sleep = sleep
    rospy.core.add_preshutdown_hook(lambda reason: wake_all())
