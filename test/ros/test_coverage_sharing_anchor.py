"""CoverageSharing carries the plan anchor (issue 14, cover7): a drone's CoverageSummary holds its anchor for the
current plan, and the receiving drone's CoverageSearch holds it under the same plan key, so both assign the first
region's bands from identical inputs. Without ROS master: the sharing object is built without its publisher."""

import threading
from types import SimpleNamespace as NS

import numpy as np
import rospy.rostime

from perception_formation.control.coverage_path import Footprint
from perception_formation.control.coverage_search import CoverageSearch
from perception_formation.fusion.input_validation import InputBounds
from perception_formation.nodelets.coverage_sharing import CoverageSharing
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea

FOOTPRINT = Footprint(RGBDSensorModel.realsense_d435(), 5.0)
AREA = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)
NAMES = ["uav1", "uav2", "uav3"]
STARTS = {"uav1": (0.0, 0.0), "uav2": (-6.0, 0.0), "uav3": (6.0, 0.0)}


def _sharing(name):
    cov = CoverageSearch(name, FOOTPRINT, safety_area=AREA)
    cov.set_region((0.0, 0.0), 6.0)
    cov.set_team(NAMES)
    sharing = CoverageSharing.__new__(CoverageSharing)
    drops = []
    sharing.component = NS(
        uav_name=name,
        world_frame="common_origin",
        bounds=InputBounds(AREA),
        drop=lambda topic, why: drops.append((topic, why)),
        drops=drops,
    )
    sharing.coverage = cov
    sharing.lock = threading.Lock()
    sharing._pending = {}
    return sharing


def test_the_anchor_goes_with_the_summary_and_counts_for_the_same_plan():
    rospy.rostime.set_rostime_initialized(True)
    team = {n: _sharing(n) for n in NAMES}
    assert team["uav1"].message().anchored is False  # no goal yet: no anchor
    for n in NAMES:
        team[n].coverage.goal(STARTS[n], 0.2)
    for sender in NAMES:
        msg = team[sender].message()
        assert msg.anchored and (msg.anchor_x, msg.anchor_y) == STARTS[sender]
        assert msg.anchor_plan == team[sender].coverage.plan_key
        for receiver in NAMES:
            if receiver != sender:
                team[receiver].on_summary(msg, sender)
    for n in NAMES:
        team[n].apply()
        assert team[n].coverage.plan_anchors() == STARTS
    parts = [team[n].coverage.own_part() for n in NAMES]
    cells = np.vstack(parts)
    assert len(set(map(tuple, cells.tolist()))) == len(cells) == team["uav1"].coverage.region.cell_count


def test_an_anchor_that_is_not_finite_or_far_outside_the_area_drops_the_summary():
    rospy.rostime.set_rostime_initialized(True)
    sender, receiver = _sharing("uav2"), _sharing("uav1")
    sender.coverage.goal(STARTS["uav2"], 0.2)
    for x, why in ((float("nan"), "not finite"), (1e300, "beyond"), (200.0, "outside the safety area")):
        msg = sender.message()
        msg.anchor_x = x
        receiver.on_summary(msg, "uav2")
        assert receiver._pending == {}
        assert why in receiver.component.drops[-1][1] and "anchor" in receiver.component.drops[-1][1]
    receiver.on_summary(sender.message(), "uav2")
    receiver.apply()
    assert receiver.coverage._anchors["uav2"][1] == STARTS["uav2"]
