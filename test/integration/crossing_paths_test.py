#!/usr/bin/python3
"""Issue 19: two drones on crossing paths, uav1 hearing uav2's claims 1.5 s late, must never come closer than the
safety distance, and both must still reach their goals.

uav1 (spawn (0, 0)) is sent to (-8, 8) and uav2 (spawn (-6, 0)) to (2, 8): straight paths of 11.3 m that cross at
(-3, 3) half way, so without separation both would be there at the same time. A relay in this test republishes
uav2's claims on the topic uav1 listens to (remapped in the launch file) 1.5 s after they were sent, stamps kept:
uav1 must protect uav2 by a capsule grown by 1.5 s x neighbour_max_speed. The distance is measured on the stub
simulator's ground truth (both drones in one message, 20 Hz) and by the simulator itself at every 100 Hz physics
step (collision_distance = the safety distance, 3-D, so it reports any approach below it).

Progress bound: each path is 11.3 m, 6 s at the 2 m/s of the simulator's medium constraints; a detour around the
other's protected capsule (radius 1.5 m + 2 m/s x age, 4.5 m for the delayed claims) adds at most about its
circumference, 30 m (15 s). GOAL_TIME = 60 s leaves the rest for a loaded machine (the simulator runs in wall time).
"""

import collections
import json
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseArray
from scripted_team import goal_message, motion_on, set_mode, take_off, wait_while
from std_msgs.msg import String

from perception_formation.msg import FormationClaim, FormationGoal, MotionState

UAVS = ["uav1", "uav2"]
GOALS = {"uav1": (-8.0, 8.0), "uav2": (2.0, 8.0)}
FORMATION_RADIUS = 1.0  # [m] each drone's slot is this far from its own goal centre
GOAL_TOLERANCE = 0.5  # [m] beyond the slot radius
SAFETY_DISTANCE = 1.5  # [m] the MotionOptimizers' safety_distance (motion_optimizer_params.yaml)
CLAIM_DELAY = 1.5  # [s]
GOAL_TIME = 60.0  # [s] wall time from motion on until both are at their goals (bound in the module docstring)
AIRBORNE = 1.0  # [m] height above which a drone counts as flying


class CrossingPathsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("crossing_paths_test")

    def setUp(self):
        self.lock = threading.Lock()
        self.positions = {}
        self.min_distance = math.inf
        self.collisions = []
        self.states = {}
        self.delayed = collections.deque()  # (due wall time, claim)
        self.relayed = 0
        self.relay_pub = rospy.Publisher("/uav2/motion_optimizer/claim_delayed", FormationClaim, queue_size=10)
        self.subs = [
            rospy.Subscriber("/stub_sim/ground_truth/uav_poses", PoseArray, self._on_truth, queue_size=5),
            rospy.Subscriber("/stub_sim/collisions", String, self._on_collision, queue_size=10),
            rospy.Subscriber("/uav2/motion_optimizer/claim", FormationClaim, self._on_uav2_claim, queue_size=10),
        ]
        self.subs += [
            rospy.Subscriber("/%s/motion_optimizer/state" % u, MotionState, self._on_state, callback_args=u)
            for u in UAVS
        ]
        self.goal_pubs = {u: rospy.Publisher("/%s/sens_fuse/goal" % u, FormationGoal, queue_size=1) for u in UAVS}
        self.relay_timer = rospy.Timer(rospy.Duration(0.02), self._relay)

    def tearDown(self):
        self.relay_timer.shutdown()

    # -- the delayed link -------------------------------------------------------------------------------------
    def _on_uav2_claim(self, msg):
        with self.lock:
            self.delayed.append((time.time() + CLAIM_DELAY, msg))

    def _relay(self, _event):
        now = time.time()
        due = []
        with self.lock:
            while self.delayed and self.delayed[0][0] <= now:
                due.append(self.delayed.popleft()[1])
            self.relayed += len(due)
        for msg in due:
            self.relay_pub.publish(msg)

    # -- measurements -----------------------------------------------------------------------------------------
    def _on_truth(self, msg):
        """Ground truth in uav_names order: the horizontal distance while both fly."""
        pts = [(p.position.x, p.position.y, p.position.z) for p in msg.poses]
        if len(pts) != 2:
            return
        with self.lock:
            self.positions = dict(zip(UAVS, pts))
            if all(p[2] > AIRBORNE for p in pts):
                d = math.hypot(pts[0][0] - pts[1][0], pts[0][1] - pts[1][1])
                self.min_distance = min(self.min_distance, d)

    def _on_collision(self, msg):
        with self.lock:
            self.collisions.append(json.loads(msg.data))

    def _on_state(self, msg, uav):
        with self.lock:
            self.states[uav] = msg

    def _publish_goals(self):
        for uav, pub in self.goal_pubs.items():
            pub.publish(goal_message(uav, GOALS[uav], FORMATION_RADIUS))

    def _wait(self, predicate, timeout, what):
        wait_while(self, self._publish_goals, predicate, timeout, what, lambda: "positions %s" % self.positions)

    def _goal_error(self, uav):
        p, g = self.positions[uav], GOALS[uav]
        return math.hypot(p[0] - g[0], p[1] - g[1])

    def test_crossing_paths_keep_the_safety_distance_and_both_arrive(self):
        take_off(self, UAVS)
        self._wait(
            lambda: len(self.positions) == 2 and all(p[2] > 2.0 for p in self.positions.values()), 30, "take-off"
        )
        for uav in UAVS:
            set_mode(self, uav, MotionState.MODE_FORM_FORMATION)
        for uav in UAVS:
            motion_on(self, uav)
        started = time.time()
        self._wait(
            lambda: all(self._goal_error(u) < FORMATION_RADIUS + GOAL_TOLERANCE for u in UAVS),
            GOAL_TIME,
            "both drones within %.1f m of their goals %s" % (FORMATION_RADIUS + GOAL_TOLERANCE, GOALS),
        )
        with self.lock:
            min_distance, collisions, relayed = self.min_distance, list(self.collisions), self.relayed
            hold_reasons = {u: self.states[u].hold_reason for u in UAVS if u in self.states}
        rospy.loginfo(
            "both arrived after %.1f s; smallest horizontal distance %.2f m; %d delayed claims relayed",
            time.time() - started,
            min_distance,
            relayed,
        )
        # The relay really delayed the claims uav1 used (uav2 claims at 5 Hz).
        self.assertGreater(relayed, 20)
        self.assertEqual(collisions, [], "the simulator saw the drones closer than %.1f m" % SAFETY_DISTANCE)
        self.assertGreaterEqual(min_distance, SAFETY_DISTANCE)
        self.assertEqual(hold_reasons, {u: "" for u in UAVS})


if __name__ == "__main__":
    rostest.rosrun("perception_formation", "crossing_paths", CrossingPathsTest)
