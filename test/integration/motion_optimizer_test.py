#!/usr/bin/python3
"""Three drones of the stub simulator take off, get a scripted SensFuse goal, are switched to form formation and
motion on, and must settle on a regular triangle of the goal's radius around it, never closer than the safety
distance. Also checks the command services answer with the resulting state."""

import itertools
import math
import threading
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from scripted_team import goal_message, motion_on, set_mode, take_off, wait_while
from std_srvs.srv import Trigger

from perception_formation.msg import FormationClaim, FormationGoal, MotionState
from perception_formation.nodelets.base import ParamError
from perception_formation.nodelets.motion_optimizer import MotionOptimizer

UAVS = ["uav1", "uav2", "uav3"]
CENTROID = (0.0, 6.0)
RADIUS = 4.0
SAFETY_DISTANCE = 1.5
HEIGHT = 5.0


class MotionOptimizerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("motion_optimizer_test")

    def setUp(self):
        self.lock = threading.Lock()
        self.positions = {}
        self.claims = {}
        self.min_distance = math.inf
        self.subs = [
            rospy.Subscriber("/%s/odometry/odom_main" % u, Odometry, self._on_odom, callback_args=u, queue_size=1)
            for u in UAVS
        ]
        self.subs += [
            rospy.Subscriber(
                "/%s/motion_optimizer/claim" % u, FormationClaim, self._on_claim, callback_args=u, queue_size=1
            )
            for u in UAVS
        ]
        self.goal_pubs = {u: rospy.Publisher("/%s/sens_fuse/goal" % u, FormationGoal, queue_size=1) for u in UAVS}

    def _on_odom(self, msg, uav):
        p = msg.pose.pose.position
        with self.lock:
            self.positions[uav] = (p.x, p.y, p.z)
            if len(self.positions) == len(UAVS) and all(q[2] > 1.0 for q in self.positions.values()):
                for a, b in itertools.combinations(UAVS, 2):
                    pa, pb = self.positions[a], self.positions[b]
                    self.min_distance = min(self.min_distance, math.hypot(pa[0] - pb[0], pa[1] - pb[1]))

    def _on_claim(self, msg, uav):
        with self.lock:
            self.claims[uav] = msg

    def _publish_goals(self):
        for uav, pub in self.goal_pubs.items():
            pub.publish(goal_message(uav, CENTROID, RADIUS))

    def _wait(self, predicate, timeout, what):
        wait_while(self, self._publish_goals, predicate, timeout, what, lambda: "positions %s" % self.positions)

    def test_three_drones_form_a_regular_triangle(self):
        take_off(self, UAVS)
        self._wait(
            lambda: len(self.positions) == 3 and all(p[2] > 1.5 for p in self.positions.values()), 30.0, "take-off"
        )
        for uav in UAVS:
            set_mode(self, uav, MotionState.MODE_FORM_FORMATION)
            # the Trigger toggles keep their meaning and report the resulting state
            toggled = rospy.ServiceProxy("/%s/trigger_ignore" % uav, Trigger)()
            self.assertIn("ignore=off", toggled.message)
            toggled = rospy.ServiceProxy("/%s/trigger_ignore" % uav, Trigger)()
            self.assertIn("ignore=on", toggled.message)
            motion_on(self, uav)

        def converged():
            if len(self.positions) < 3:
                return False
            pts = [self.positions[u] for u in UAVS]
            radii = [math.hypot(p[0] - CENTROID[0], p[1] - CENTROID[1]) for p in pts]
            sides = [math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in itertools.combinations(pts, 2)]
            return (
                all(abs(r - RADIUS) < 0.3 for r in radii)
                and all(abs(s - RADIUS * math.sqrt(3.0)) < 0.5 for s in sides)
                and all(abs(p[2] - HEIGHT) < 0.3 for p in pts)
            )

        self._wait(converged, 50.0, "a regular triangle of radius %.1f m around %s" % (RADIUS, CENTROID))
        with self.lock:
            slots = sorted(self.claims[u].slot_index for u in UAVS)
            min_distance = self.min_distance
        rospy.loginfo("converged; smallest horizontal distance between drones in flight %.2f m", min_distance)
        self.assertEqual(slots, [0, 1, 2])
        self.assertGreaterEqual(min_distance, SAFETY_DISTANCE)

    def test_bad_parameters_are_refused_naming_the_parameter(self):
        name = "/uav1/motion_optimizer_check"
        bad = {
            "variant": "rprop",
            "search_circle/radius": -2.0,
            "formation_height": 50.0,
            "heading_mode": "north",
            "reference_output": "both",
            "optimisation/eta_minus": 1.5,
            "safety_area/polygon": [[0, 0], [1, 1]],
            "observation/measure": "det",
            "rate/control": 0.0,
        }
        for key, value in bad.items():
            rospy.set_param("%s/%s" % (name, key), value)
            with self.assertRaises(ParamError) as err:
                MotionOptimizer(name).initialize()
            self.assertIn("%s/%s" % (name, key.split("/")[0]), str(err.exception))
            rospy.delete_param("%s/%s" % (name, key))


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "motion_optimizer", MotionOptimizerTest)
