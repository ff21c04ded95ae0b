"""What the mission records is what the report reads, and messages land in the right drone's lists."""

import json
from types import SimpleNamespace as NS

import pytest

from perception_formation.tools.bag import (
    DRONE_TOPICS,
    ODOMETRY_TOPICS,
    BagData,
    marker_objects,
    mission_topics,
    world_objects,
)


def stamped(t):
    return NS(stamp=NS(to_sec=lambda: t), frame_id="uav1/gps_origin")


@pytest.mark.parametrize("profile", sorted(ODOMETRY_TOPICS))
def test_every_recorded_drone_topic_is_read_by_the_report(profile):
    topics = mission_topics(["uav1", "uav7"], profile)
    drone_topics = [t for t in topics if t.startswith("/uav")]
    assert len(drone_topics) == 2 * (len(DRONE_TOPICS) - len(ODOMETRY_TOPICS) + 1)
    assert "/uav7/%s" % ODOMETRY_TOPICS[profile] in topics
    assert all(BagData.wanted(t) for t in drone_topics)
    assert BagData.wanted("/mission/events") and "/mission/events" in topics
    assert not any("image" in t for t in topics)


def test_messages_are_sorted_by_drone_and_kind():
    data = BagData()
    odom = NS(header=stamped(0.0), pose=NS(pose=NS(position=NS(x=1.0, y=2.0, z=3.0))))
    data.add("/uav2/estimation_manager/odom_main", odom, 7.5)  # zero stamp: the bag time counts
    foreign = NS(header=stamped(8.0), uav_name="uav1", position=NS(x=0, y=0, z=0), covariance=[0] * 36, valid=True)
    data.add("/uav2/sens_fuse/estimate", foreign, 8.0)  # another drone's estimate relayed: not uav2's own
    ref = NS(header=stamped(8.9), reference=NS(position=NS(x=4.0, y=5.0, z=6.0)))
    data.add("/uav2/motion_optimizer/reference", ref, 9.0)
    data.add("/unrelated/topic", NS(data="x"), 9.0)
    assert list(data.drones) == ["uav2"]
    rec = data.drones["uav2"]
    assert rec.odom_t == [7.5] and rec.odom_p == [[1.0, 2.0, 3.0]]
    assert rec.est_t == []
    assert rec.ref_receive_t == [9.0] and rec.ref_stamp == [8.9] and rec.ref_p == [[4.0, 5.0, 6.0]]


def test_events_truth_and_collisions_with_bad_json_skipped():
    data = BagData()
    data.add("/mission/events", NS(data=json.dumps({"event": "start", "seed": 4})), 1.0)
    data.add("/mission/events", NS(data="{not json"), 2.0)
    data.add("/mission/events", NS(data="[1, 2]"), 3.0)
    data.add("/stub_sim/collisions", NS(data="oops"), 4.0)
    data.add(
        "/stub_sim/ground_truth/world",
        NS(data=json.dumps({"objects": [{"color_class": "red", "position": [1, 2, 0]}]})),
        5.0,
    )
    data.add("/stub_sim/ground_truth/world", NS(data="{broken"), 6.0)
    assert data.events == [{"event": "start", "seed": 4, "_bag_time": 1.0}]
    assert data.collisions == [{"raw": "oops"}]
    assert world_objects(data.world) == [{"color": "red", "position": [1, 2, 0]}]
    markers = NS(markers=[NS(ns="blue", pose=NS(position=NS(x=1, y=1, z=0))), NS(ns="undetectable", pose=None)])
    assert marker_objects(markers) == [{"color": "blue", "position": [1, 1, 0]}]
