"""ControlReadiness (no master): control_manager/diagnostics feed the ReferenceGate; untrusted ones are dropped."""

import threading

import rospy
from mrs_msgs.msg import ControlManagerDiagnostics

from perception_formation.control.reference_gate import HOLD_NO_DIAGNOSTICS, HOLD_TRACKER, MOTION_OFF
from perception_formation.nodelets import control_readiness
from perception_formation.nodelets.control_readiness import ControlReadiness
from perception_formation.params import dict_lookup, load


class _Component:
    uav_name = "uav1"

    def __init__(self):
        self.lock = threading.RLock()
        self.dropped = []

    def relative(self, name):
        return "/uav1/" + name

    def guarded(self, callback, _what):
        return callback

    def drop(self, topic, problem):
        self.dropped.append((topic, problem))


def _readiness(monkeypatch, now):
    subscribed = {}
    monkeypatch.setattr(rospy, "Subscriber", lambda topic, kind, callback, **kw: subscribed.update({topic: callback}))
    monkeypatch.setattr(rospy, "get_time", lambda: now[0])
    values = load(control_readiness.PARAMS, dict_lookup({"~control_manager/max_refusals": 3}), lambda n: "~" + n)
    component = _Component()
    readiness = ControlReadiness(component, values)
    return readiness, component, subscribed["/uav1/control_manager/diagnostics"]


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
