"""nodelets.periodic: rospy.Timer's timing (rospy.Rate) for every callback on one thread, guarded, sim and wall time."""

import threading
import time

import pytest
import rospy

from perception_formation.nodelets import periodic


class _Stepped(periodic.Scheduler):
    """A scheduler without its thread: the test runs what is due with run_due(now)."""

    def _start_thread(self):
        pass


@pytest.fixture
def clock():
    """Simulated ROS time set by the test; rospy's time state restored afterwards."""
    saved = (rospy.rostime._rostime_initialized, rospy.rostime._rostime_current)
    rospy.rostime.set_rostime_initialized(True)

    def set_time(t):
        rospy.rostime._set_rostime(rospy.Time.from_sec(t))

    set_time(100.0)
    yield set_time
    rospy.rostime._rostime_initialized, rospy.rostime._rostime_current = saved


def _drive(scheduler, set_time, start, stop, step=0.01):
    """Advance the simulated clock from `start` to `stop` like /clock does, running what is due at each step."""
    for i in range(int(round((stop - start) / step)) + 1):
        now = start + i * step
        set_time(now)
        scheduler.run_due(now)


def test_periods_and_order_of_equal_deadlines(clock):
    scheduler, calls = _Stepped(), []
    scheduler.every(0.1, lambda event: calls.append(("fast", round(event.current_expected.to_sec(), 3))))
    scheduler.every(0.5, lambda event: calls.append(("slow", round(event.current_expected.to_sec(), 3))))
    _drive(scheduler, clock, 100.0, 101.0)
    assert [t for name, t in calls if name == "fast"] == [round(100.0 + 0.1 * k, 3) for k in range(1, 11)]
    assert [t for name, t in calls if name == "slow"] == [100.5, 101.0]
    # equal deadlines run in registration order
    assert calls.index(("fast", 100.5)) < calls.index(("slow", 100.5))


def test_a_raising_callback_keeps_its_period_and_spares_the_others(clock):
    scheduler, calls = _Stepped(), []

    def fails(_event):
        calls.append("fails")
        raise RuntimeError("boom")

    scheduler.every(0.1, fails)
    scheduler.every(0.1, lambda _event: calls.append("other"))
    _drive(scheduler, clock, 100.0, 100.5)
    assert calls.count("fails") == 5 and calls.count("other") == 5


def test_behind_catches_up_within_two_periods_and_restarts_beyond(clock):
    scheduler, calls = _Stepped(), []
    scheduler.every(0.1, lambda event: calls.append(round(event.current_expected.to_sec(), 3)))
    clock(100.25)
    scheduler.run_due(100.25)  # 0.15 s late: both missed calls, back to back, as rospy.Rate
    assert calls == [100.1, 100.2]
    del calls[:]
    clock(101.0)
    scheduler.run_due(101.0)  # 0.7 s late: one call, and the period restarts from now
    assert calls == [100.3]
    del calls[:]
    _drive(scheduler, clock, 101.0, 101.2)
    assert calls == [101.1, 101.2]


def test_a_clock_jump_backwards_restarts_the_period(clock):
    scheduler, calls = _Stepped(), []
    scheduler.every(0.1, lambda event: calls.append(round(event.current_expected.to_sec(), 3)))
    _drive(scheduler, clock, 100.0, 100.35)
    assert calls == [100.1, 100.2, 100.3]
    del calls[:]
    _drive(scheduler, clock, 50.0, 50.35)
    assert calls == [50.1, 50.2, 50.3]


def test_shutdown_stops_one_callback(clock):
    scheduler, calls = _Stepped(), []
    first = scheduler.every(0.1, lambda _event: calls.append("first"))
    scheduler.every(0.1, lambda _event: calls.append("second"))
    _drive(scheduler, clock, 100.0, 100.2)
    first.shutdown()
    first.shutdown()
    _drive(scheduler, clock, 100.21, 100.4)
    assert calls.count("first") == 2 and calls.count("second") == 4


def test_no_call_before_the_clock_has_a_time():
    saved = (rospy.rostime._rostime_initialized, rospy.rostime._rostime_current)
    rospy.rostime.set_rostime_initialized(False)
    try:
        scheduler, calls = _Stepped(), []
        entry = scheduler.every(0.1, calls.append)
        assert entry.deadline is None and calls == []
    finally:
        rospy.rostime._rostime_initialized, rospy.rostime._rostime_current = saved


def test_the_thread_follows_the_simulated_clock(clock):
    scheduler, calls = periodic.Scheduler(), []
    done = threading.Event()

    def tick(event):
        calls.append(event.current_expected.to_sec())
        if len(calls) == 5:
            done.set()

    entry = scheduler.every(0.1, tick)
    try:
        for i in range(1, 200):
            clock(100.0 + 0.01 * i)
            time.sleep(0.002)
            if done.is_set():
                break
        assert done.wait(2.0)
        assert calls[:5] == pytest.approx([100.1, 100.2, 100.3, 100.4, 100.5])
    finally:
        entry.shutdown()


def test_the_thread_follows_the_wall_clock():
    saved = (rospy.rostime._rostime_initialized, rospy.rostime._rostime_current)
    rospy.rostime.set_rostime_initialized(True)
    rospy.rostime.switch_to_wallclock()
    try:
        scheduler, calls = periodic.Scheduler(), []
        start = time.time()
        entry = scheduler.every(0.05, lambda event: calls.append(time.time() - start))
        time.sleep(0.52)
        entry.shutdown()
        assert 5 <= len(calls) <= 11
        assert calls[0] >= 0.04
    finally:
        rospy.rostime._rostime_initialized, rospy.rostime._rostime_current = saved
