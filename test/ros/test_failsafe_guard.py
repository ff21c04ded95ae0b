"""The fail-safe guard of every callback, timer and worker (nodelets/base.py) and the MotionOptimizer's tick
failsafe (issue 18), without a ROS master: the guard is a plain wrapper, the failsafe plain bookkeeping."""

import threading
from types import SimpleNamespace as NS

import pytest
import rospy
from std_msgs.msg import Empty

from perception_formation.nodelets import base
from perception_formation.nodelets.motion_optimizer import MotionOptimizer


def test_guarded_swallows_every_exception_and_reports_it():
    errors, successes = [], []

    def tick(value):
        if value < 0:
            raise ValueError("slots of radius 1e200 exceed the float range")
        if value == 0:
            raise RuntimeError("anything else")
        return value * 2

    run = base.guarded(tick, "the tick", "/test", lambda err, text: errors.append(text), lambda: successes.append(1))
    assert run(3) == 6 and successes == [1]
    assert run(-1) is None and run(0) is None
    assert errors == ["ValueError: slots of radius 1e200 exceed the float range", "RuntimeError: anything else"]
    assert successes == [1]


def test_a_failing_error_handler_does_not_undo_the_guard():
    def handler(_err, _text):
        raise KeyError("handler bug")

    assert base.guarded(lambda: 1 / 0, "the tick", "/test", handler)() is None


def test_throttle_is_per_key():
    throttle = base.Throttle(period=60.0)
    assert throttle(("/uav1/sens_fuse", "topic a")) and throttle(("/uav1/sens_fuse", "topic b"))
    assert not throttle(("/uav1/sens_fuse", "topic a"))


class _Modes:
    def __init__(self):
        self.motion_enabled = True

    def set_flag(self, flag, value):
        assert flag == "motion"
        self.motion_enabled = value
        return True, "motion %s" % value


def _optimizer(max_tick_failures):
    """A MotionOptimizer with only what the failsafe touches (no ROS): hover calls are recorded."""
    mo = MotionOptimizer.__new__(MotionOptimizer)
    mo.name = "/uav1/motion_optimizer"
    mo.lock = threading.RLock()
    mo.controller = NS(modes=_Modes())
    mo.max_tick_failures = max_tick_failures
    mo.tick_failures = mo.consecutive_tick_failures = mo.callback_failures = mo.failsafe_hovers = 0
    mo.last_error = ""
    mo.hover_service = "/uav1/control_manager/hover"
    mo.hovers = []
    mo._call_hover = lambda: mo.hovers.append(mo.hover_service)
    mo._publish_state = lambda: None
    return mo


def _wait_for(predicate):
    for _ in range(100):
        if predicate():
            return True
        threading.Event().wait(0.01)
    return predicate()


def test_consecutive_tick_failures_switch_motion_off_and_call_hover_once():
    mo = _optimizer(3)
    for _ in range(2):
        mo._on_tick_failure(ValueError(), "ValueError: x")
    mo._on_tick_success()  # a good tick in between: the run starts again
    assert mo.consecutive_tick_failures == 0 and mo.controller.modes.motion_enabled
    for _ in range(3):
        mo._on_tick_failure(ValueError(), "ValueError: y")
    assert not mo.controller.modes.motion_enabled and mo.failsafe_hovers == 1
    assert _wait_for(lambda: mo.hovers == ["/uav1/control_manager/hover"])
    for _ in range(5):  # motion is off now: no second hover until the operator switches it on again
        mo._on_tick_failure(ValueError(), "ValueError: z")
    assert mo.failsafe_hovers == 1 and mo.tick_failures == 10 and mo.last_error == "ValueError: z"


def test_an_array_message_too_large_for_its_bound_is_dropped_unread():
    import io

    from perception_formation.msg import Detection, DetectionArray

    def serialized(n):
        msg = DetectionArray(uav_name="uav1", detections=[Detection(color="red") for _ in range(n)])
        buff = io.BytesIO()
        msg.serialize(buff)
        return NS(_buff=buff.getvalue())

    received, dropped = [], []
    raw = base.bounded_callback(DetectionArray, received.append, 256, dropped.append)
    raw(serialized(256))  # the most a frame may hold passes, deserialized
    assert len(received) == 1 and len(received[0].detections) == 256 and received[0].uav_name == "uav1"
    raw(serialized(10000))
    assert len(received) == 1 and len(dropped) == 1 and "of 256 array elements" in dropped[0]


def test_publishing_on_a_closed_publisher_is_ignored_only_while_shutting_down(monkeypatch):
    publisher = rospy.Publisher("/pf_test/closed", Empty, queue_size=1)
    publisher.unregister()
    with pytest.raises(rospy.ROSException):
        base.publish_unless_shutting_down(publisher, Empty())
    monkeypatch.setattr(rospy.core, "is_shutdown_requested", lambda: True)
    base.publish_unless_shutting_down(publisher, Empty())
