"""A SensFuse component without a master, for the test/ros tests of its glue: rospy's parameters, publishers,
subscribers, services and timers replaced, the clock in the test's hands."""

import threading

import numpy as np
import rospy

from perception_formation.msg import Detection, DetectionArray
from perception_formation.nodelets import periodic
from perception_formation.nodelets import sens_fuse as sens_fuse_module
from perception_formation.nodelets.sens_fuse import SensFuse

UAVS = ["uav1", "uav2", "uav3"]
PARAMS = {"/uav1/sens_fuse/uav_names": UAVS}
OBJECTS = [("red", (1.0, 2.0, 0.0)), ("blue", (3.0, 2.0, 0.0)), ("purple", (2.0, 4.0, 0.0))]
SIGMA = 0.01


class FakeClock:
    def __init__(self, t):
        self.t = t

    def now(self):
        return rospy.Time.from_sec(self.t)


class DelayedLock:
    """The component's lock; `meanwhile`, when set, runs once before the next acquisition: what other threads do
    while this one waits for the lock."""

    def __init__(self):
        self.lock = threading.RLock()
        self.meanwhile = None

    def __enter__(self):
        action, self.meanwhile = self.meanwhile, None
        if action is not None:
            action()
        return self.lock.__enter__()

    def __exit__(self, *exc):
        return self.lock.__exit__(*exc)


class _Fake:
    """Stands in for a publisher, subscriber, service or timer."""

    def __init__(self, *args, **kwargs):
        pass

    def __getattr__(self, name):
        return lambda *args, **kwargs: 0


def sens_fuse_node(monkeypatch):
    """(component, clock, frame): uav1's SensFuse with its three objects confirmed; frame(stamp) is a
    DetectionArray of them at that stamp."""
    clock = FakeClock(100.0)
    monkeypatch.setattr(rospy, "has_param", lambda name: name in PARAMS)
    monkeypatch.setattr(rospy, "get_param", lambda name, *default: PARAMS[name])
    monkeypatch.setattr(rospy, "search_param", lambda name: None)
    for name in ("Publisher", "Subscriber", "Service", "Timer"):
        monkeypatch.setattr(rospy, name, _Fake)
    monkeypatch.setattr(periodic, "every", _Fake)
    monkeypatch.setattr(rospy.Time, "now", staticmethod(clock.now))
    # the dynamic_reconfigure server needs a master; this test has none
    monkeypatch.setattr(sens_fuse_module, "sens_fuse_server", lambda *args: _Fake())
    component = SensFuse("/uav1/sens_fuse")
    component.initialize()
    component.lock = DelayedLock()
    rng = np.random.RandomState(0)

    def frame(stamp):
        msg = DetectionArray(uav_name="uav1")
        msg.header.stamp = rospy.Time.from_sec(stamp)
        msg.header.frame_id = component.world_frame
        for color, p in OBJECTS:
            d = Detection(color=color)
            d.position.x, d.position.y, d.position.z = np.asarray(p) + rng.normal(0.0, SIGMA, 3)
            d.position_covariance = (SIGMA**2 * np.eye(3)).reshape(9).tolist()
            msg.detections.append(d)
        return msg

    # 3 s of frames at 10 Hz with the publish timer running: all three objects confirmed
    for _ in range(30):
        clock.t += 0.1
        component.on_detections(frame(clock.t))
        component.on_timer(None)
    assert len(component.fusion.map.confirmed()) == len(OBJECTS)
    return component, clock, frame
