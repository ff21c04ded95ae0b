"""SensFuse's clock-jump reset without a master: a callback delayed on a loaded machine is not a clock jump.

At a real-time factor of 0.42 the mission's drones reset their fusion a dozen times ("clock jumped backwards"),
though /clock never went back: a callback had read the clock, then waited seconds of sim time for the lock while
another callback saw a newer time. Each reset wiped the object map, and objects out of view were lost for good
(centroid error 0.65 m). Here the wait is made deterministic: the lock runs the other callback before it is taken.
"""

import threading

import numpy as np
import pytest
import rospy

from perception_formation.msg import CentroidEstimate, Detection, DetectionArray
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


@pytest.fixture
def node(monkeypatch):
    clock = FakeClock(100.0)
    monkeypatch.setattr(rospy, "has_param", lambda name: name in PARAMS)
    monkeypatch.setattr(rospy, "get_param", lambda name, *default: PARAMS[name])
    monkeypatch.setattr(rospy, "search_param", lambda name: None)
    for name in ("Publisher", "Subscriber", "Service", "Timer"):
        monkeypatch.setattr(rospy, name, _Fake)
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


def estimate_of(other, stamp, world_frame):
    msg = CentroidEstimate(uav_name=other, valid=True)
    msg.header.stamp = rospy.Time.from_sec(stamp)
    msg.header.frame_id = world_frame
    msg.position.x, msg.position.y = 2.0, 2.67
    msg.covariance = (0.01 * np.eye(6)).reshape(36).tolist()
    return msg


@pytest.mark.parametrize("callback", ["on_detections", "on_estimate", "on_timer"])
def test_a_callback_delayed_behind_a_newer_one_keeps_the_map(node, callback):
    component, clock, frame = node
    arrived = clock.t  # the message arrives; the thread is then held up for 1.6 s of sim time (> clock_jump 1.0)

    def meanwhile():
        clock.t = arrived + 1.6
        component.on_timer(None)  # the publish timer, running on time, sees the newer clock first

    component.lock.meanwhile = meanwhile
    if callback == "on_detections":
        component.on_detections(frame(arrived))
    elif callback == "on_estimate":
        component.on_estimate(estimate_of("uav2", arrived, component.world_frame), "uav2")
    else:
        component.on_timer(None)
    assert len(component.fusion.map.confirmed()) == len(OBJECTS)
    assert component.fusion.estimate().valid


def test_a_real_jump_backwards_still_resets(node):
    component, clock, _ = node
    clock.t = 1.0  # simulation restarted
    component.on_timer(None)
    assert component.fusion.map.objects == []
    assert not component.fusion.estimate().valid


def test_a_neighbour_clock_ahead_is_named_in_the_clock_state(node):
    component, clock, _ = node
    published = []
    component.pub_clock_state = type("Pub", (), {"publish": lambda self, msg: published.append(msg.data)})()
    component.on_estimate(estimate_of("uav2", clock.t - 0.1, component.world_frame), "uav2")
    assert component.clock_state == "" and published == [""]
    component.on_estimate(estimate_of("uav3", clock.t + 0.8, component.world_frame), "uav3")  # dropped: > max_future
    assert published[-1].startswith("uav3 0.80 s ahead of this clock")
    component.on_estimate(estimate_of("uav3", clock.t + 0.3, component.world_frame), "uav3")  # kept, still ahead
    assert published[-1].startswith("uav3 0.30 s ahead")
    component.on_estimate(estimate_of("uav3", clock.t - 0.05, component.world_frame), "uav3")
    assert published[-1] == "" and len(published) == 4
