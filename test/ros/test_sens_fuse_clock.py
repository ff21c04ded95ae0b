"""SensFuse's clock-jump reset without a master: a callback delayed on a loaded machine is not a clock jump.

At a real-time factor of 0.42 the mission's drones reset their fusion a dozen times ("clock jumped backwards"),
though /clock never went back: a callback had read the clock, then waited seconds of sim time for the lock while
another callback saw a newer time. Each reset wiped the object map, and objects out of view were lost for good
(centroid error 0.65 m). Here the wait is made deterministic: the lock runs the other callback before it is taken.
"""

import numpy as np
import pytest
import rospy
from sens_fuse_harness import OBJECTS, sens_fuse_node

from perception_formation.msg import CentroidEstimate


@pytest.fixture
def node(monkeypatch):
    return sens_fuse_node(monkeypatch)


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
