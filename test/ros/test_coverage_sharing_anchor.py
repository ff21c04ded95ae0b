"""CoverageSharing carries the plan anchor (issue 14, cover7): a drone's CoverageSummary holds its anchor for the
current plan, and the receiving drone's CoverageSearch holds it under the same plan key, so both assign the first
region's bands from identical inputs. Without ROS master: the sharing object is built without its publisher."""

import threading
from types import SimpleNamespace as NS

import numpy as np
import rospy.rostime

from perception_formation.control.coverage_path import Footprint
from perception_formation.control.coverage_search import CoverageSearch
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
    sharing.component = NS(uav_name=name, world_frame="common_origin", drop=lambda topic, why: None)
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
