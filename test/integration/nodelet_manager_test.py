#!/usr/bin/python3
"""Components in one manager process per drone expose exactly the topics and services of standalone nodes."""

import re
import time
import unittest

import rosgraph
import rosnode
import rospy
import rostest

MANAGED = ["uav1", "uav2", "uav3"]
STANDALONE = ["uav4", "uav5", "uav6"]
#: what every drone must offer, whichever way it runs
REQUIRED_TOPICS = [
    "blob_det/detections",
    "sens_fuse/estimate",
    "sens_fuse/goal",
    "motion_optimizer/state",
    "motion_optimizer/claim",
]
REQUIRED_SERVICES = [
    "sens_fuse/clear",
    "motion_optimizer/set_mode",
    "motion_optimizer/set_flag",
    "motion_optimizer/set_search_circle",
    "motion_optimizer/get_state",
    "trigger_motion",
    "trigger_mode",
]


def _own_names(entries, uav):
    """Names under /<uav>/ offered by that drone's own nodes, with the drone name replaced by UAV."""
    names = set()
    for name, providers in entries:
        if name.startswith("/%s/" % uav) and any(p.startswith("/%s/" % uav) for p in providers):
            names.add(re.sub("^/%s/" % uav, "/UAV/", name))
    return names


class NodeletManagerTest(unittest.TestCase):
    def _wait_for_graph(self):
        master = rosgraph.Master("/nodelet_manager_test")
        deadline = time.time() + 60.0
        while time.time() < deadline:
            publishers, _, services = master.getSystemState()
            if all("/%s/motion_optimizer/get_state" % u in [s for s, _ in services] for u in MANAGED + STANDALONE):
                time.sleep(2.0)  # let the last publishers register
                return master.getSystemState()
            time.sleep(0.5)
        self.fail("not every drone came up within 60 s")

    def test_same_interface_in_manager_and_standalone(self):
        publishers, _, services = self._wait_for_graph()
        interfaces = {}
        for uav in MANAGED + STANDALONE:
            topics = _own_names(publishers, uav)
            servs = _own_names(services, uav)
            for topic in REQUIRED_TOPICS:
                self.assertIn("/UAV/" + topic, topics, "%s does not publish %s" % (uav, topic))
            for service in REQUIRED_SERVICES:
                self.assertIn("/UAV/" + service, servs, "%s does not offer %s" % (uav, service))
            # per-process services (rospy's logger services, tf2_ros' tf2_frames) belong to the process
            node_level = re.compile(r"/(get_loggers|set_logger_level|tf2_frames)$")
            interfaces[uav] = (topics - {"/UAV/rosout"}, {s for s in servs if not node_level.search(s)})
        reference = interfaces["uav4"]
        for uav in MANAGED + STANDALONE:
            self.assertEqual(interfaces[uav][0], reference[0], "topics of %s differ from standalone uav4" % uav)
            self.assertEqual(interfaces[uav][1], reference[1], "services of %s differ from standalone uav4" % uav)

    def test_one_process_per_managed_drone(self):
        self._wait_for_graph()
        nodes = rosnode.get_node_names()
        for uav in MANAGED + STANDALONE:
            # diagnostic_aggregator's add_analyzers is its own process on every drone, managed or not: it holds the
            # bond that keeps the drone's analyzer group loaded in the aggregator
            self.assertIn("/%s/diagnostics_group" % uav, nodes)
        for uav in MANAGED:
            own = [n for n in nodes if n.startswith("/%s/" % uav) and n != "/%s/diagnostics_group" % uav]
            self.assertEqual(own, ["/%s/pf_manager" % uav])
        for uav in STANDALONE:
            own = sorted(n for n in nodes if n.startswith("/%s/" % uav) and n != "/%s/diagnostics_group" % uav)
            self.assertEqual(own, ["/%s/blob_det" % uav, "/%s/motion_optimizer" % uav, "/%s/sens_fuse" % uav])


if __name__ == "__main__":
    rospy.init_node("nodelet_manager_test")
    rostest.rosrun("perception_formation", "nodelet_manager", NodeletManagerTest)
