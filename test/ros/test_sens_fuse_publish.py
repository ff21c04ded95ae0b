"""SensFuse publishes its estimate and goal when an own frame changes them, not only on the publish timer, and
stamps them with exactly the newest measurement's stamp (the pipeline latency, docs/performance.md)."""

import numpy as np
import pytest
import rospy
from sens_fuse_harness import sens_fuse_node

from perception_formation.fusion.gating import REJECT
from perception_formation.nodelets.sens_fuse import stamp_of


class Recorder:
    def __init__(self):
        self.messages = []

    def publish(self, msg):
        self.messages.append(msg)


@pytest.fixture
def node(monkeypatch):
    component, clock, frame = sens_fuse_node(monkeypatch)
    component.pub_estimate, component.pub_goal = Recorder(), Recorder()
    return component, clock, frame


def test_an_own_frame_the_filter_takes_is_published_at_once_with_its_stamp(node):
    """The harness' last timer publish was at clock.t: a frame a period later publishes both at once."""
    component, clock, frame = node
    clock.t += 1.0 / component.rate
    image = frame(clock.t)
    component.on_detections(image)
    (estimate,) = component.pub_estimate.messages
    (goal,) = component.pub_goal.messages
    assert estimate.valid and goal.valid
    assert estimate.header.stamp == image.header.stamp and goal.header.stamp == image.header.stamp
    assert estimate.num_objects == goal.num_objects == 3


def test_a_frame_soon_after_the_last_shared_estimate_publishes_only_the_goal(node):
    component, clock, frame = node
    clock.t += 0.033
    image = frame(clock.t)
    component.on_detections(image)
    (goal,) = component.pub_goal.messages
    assert goal.valid and goal.header.stamp == image.header.stamp
    assert component.pub_estimate.messages == []
    component.on_timer(None)
    (estimate,) = component.pub_estimate.messages
    assert estimate.header.stamp == image.header.stamp


def test_a_frame_that_changes_nothing_waits_for_the_timer(node):
    component, clock, frame = node
    clock.t += 0.033
    component.on_detections(frame(clock.t - 5.0))  # older than input/max_age: dropped
    empty = frame(clock.t)
    del empty.detections[:]
    component.on_detections(empty)
    assert component.pub_estimate.messages == [] and component.pub_goal.messages == []
    component.on_timer(None)
    assert len(component.pub_estimate.messages) == len(component.pub_goal.messages) == 1


def test_a_frame_the_gate_rejects_is_not_published(node, monkeypatch):
    component, clock, frame = node
    monkeypatch.setattr(component.fusion, "add_detections", lambda detections, stamp: REJECT)
    clock.t += 0.033
    component.on_detections(frame(clock.t))
    assert component.pub_estimate.messages == [] and component.pub_goal.messages == []


@pytest.mark.parametrize("seconds", [15.36, 1702980000.123456789, 7.999999999, 0.0])
def test_stamp_of_gives_back_the_same_seconds(seconds):
    stamp = stamp_of(seconds)
    assert stamp.to_sec() == seconds
    assert 0 <= stamp.nsecs < 1000000000


def test_stamp_of_keeps_the_nanoseconds_from_sec_loses():
    t = rospy.Time(15, 360000000)
    assert rospy.Time.from_sec(t.to_sec()) < t  # why stamp_of exists
    assert stamp_of(t.to_sec()) == t
    assert np.isclose(stamp_of(0.5).to_sec(), 0.5)


def test_own_frames_share_the_estimate_at_most_at_the_publish_rate_and_the_goal_each_time(node):
    """At 30 Hz of taken frames the goal follows every frame; the estimate, which goes to the other drones, leaves
    once per timer period (rate/publish, 10 Hz)."""
    component, clock, frame = node
    period = 1.0 / component.rate
    sent = []
    for _ in range(30):
        clock.t += 1.0 / 30.0
        before = len(component.pub_estimate.messages)
        component.on_detections(frame(clock.t))
        if len(component.pub_estimate.messages) > before:
            sent.append(clock.t)
    assert len(component.pub_goal.messages) == 30
    assert len(component.pub_estimate.messages) == len(sent) == 10
    assert all(b - a >= period - 1e-6 for a, b in zip(sent, sent[1:]))
    assert component.pub_estimate.messages[-1].header.stamp.to_sec() == pytest.approx(sent[-1], abs=1e-6)
