"""ControlReadiness (no master): control_manager/diagnostics feed the ReferenceGate; untrusted ones are dropped."""

import io
import threading
from types import SimpleNamespace

import rospy
from mrs_msgs.msg import ControlManagerDiagnostics

from perception_formation.control.reference_gate import HOLD_NO_DIAGNOSTICS, HOLD_TRACKER, MOTION_OFF
from perception_formation.nodelets import base, control_readiness
from perception_formation.nodelets.control_readiness import ControlReadiness
from perception_formation.params import dict_lookup, load


class _Component:
    uav_name = "uav1"

    def __init__(self):
        self.lock = threading.RLock()
        self.dropped = []
        self.subscribed = {}

    def relative(self, name):
        return "/uav1/" + name

    def guarded(self, callback, _what):
        return callback

    def drop(self, topic, problem):
        self.dropped.append((topic, problem))

    def subscribe_bounded(self, topic, msg_class, callback, max_items):
        """Component.subscribe_bounded's check, fed serialized messages the way rospy.AnyMsg is."""
        self.subscribed[topic] = base.bounded_callback(msg_class, callback, max_items, lambda p: self.drop(topic, p))


def _serialized(msg):
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return SimpleNamespace(_buff=buffer.getvalue())


def _readiness(monkeypatch, now):
    monkeypatch.setattr(rospy, "get_time", lambda: now[0])
    values = load(control_readiness.PARAMS, dict_lookup({"~control_manager/max_refusals": 3}), lambda n: "~" + n)
    component = _Component()
    readiness = ControlReadiness(component, values)
    raw = component.subscribed["/uav1/control_manager/diagnostics"]
    return readiness, component, lambda msg: raw(_serialized(msg))


def test_diagnostics_open_and_close_the_gate(monkeypatch):
    now = [10.0]
    readiness, component, callback = _readiness(monkeypatch, now)
    assert readiness.hold_reason(10.0).startswith(HOLD_NO_DIAGNOSTICS)
    callback(ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker="MpcTracker"))
    assert readiness.hold_reason(10.5) == ""
    now[0] = 11.0
    callback(ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker="LineTracker"))
    assert readiness.hold_reason(11.0).startswith(HOLD_TRACKER)
    assert readiness.on_answer(False, "x") == "" and readiness.on_answer(False, "y") == ""
    assert readiness.on_answer(False, "z").startswith(MOTION_OFF)


def test_untrusted_diagnostics_are_dropped(monkeypatch):
    now = [10.0]
    readiness, component, callback = _readiness(monkeypatch, now)
    callback(ControlManagerDiagnostics(uav_name="uav2", flying_normally=True, active_tracker="MpcTracker"))
    callback(ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker="M" * 65))
    callback(ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker=""))
    assert len(component.dropped) == 3 and readiness.hold_reason(10.0).startswith(HOLD_NO_DIAGNOSTICS)


def test_diagnostics_too_large_to_be_real_are_dropped_unread(monkeypatch):
    now = [10.0]
    readiness, component, callback = _readiness(monkeypatch, now)
    real = ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker="MpcTracker")
    real.available_trackers = ["MpcTracker", "LandoffTracker", "NullTracker", "LineTracker", "SpeedTracker"]
    real.available_controllers = ["Se3Controller", "MpcController", "FailsafeController", "EmergencyController"]
    callback(real)
    assert component.dropped == [] and readiness.hold_reason(10.0) == ""
    now[0] = 20.0
    huge = ControlManagerDiagnostics(uav_name="uav1", flying_normally=True, active_tracker="MpcTracker")
    huge.available_trackers = ["T%d" % i for i in range(10000)]
    callback(huge)
    assert len(component.dropped) == 1 and "bytes" in component.dropped[0][1]
    assert readiness.hold_reason(20.0) != ""  # the last trusted diagnostics are 10 s old
