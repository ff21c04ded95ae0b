#!/usr/bin/python3
"""Fuzz rostest (issue 18): no message can stop a drone, crash a process or hold a lock.

fuzz.test runs the stub simulator, the stacks of uav1 and uav2, and names uav3 in uav_names only: this test forges
uav3's claims and estimates. The drones take off, search (automatic circle, own detections not ignored) and then
form the formation, motion on, while malformed messages of the real types go to every input topic of the drones:
uav3's estimates and claims, each drone's detections, colour and depth images, camera_info, odometry, SensFuse
goal and control_manager/diagnostics (NaN, inf, 1e150, 1e200, 1e308, wrong frames and names, bad covariances,
empty and huge arrays, 1000 distortion coefficients, wrong encodings, data lengths that do not match, stamps of
4294967295 s, old and future stamps, "not flying" and foreign trackers). A recovery phase without them follows; a
well-behaved uav3 is forged in every phase.

Asserted: no node dies; every drone sends references again within 1 s (sim time) of the recovery phase's start; no
reference is non-finite, outside the safety area or within the safety distance of the other drone's true position;
in the recovery phase BlobDet publishes again and SensFuse's valid estimates and goals are finite. A table per
phase and drone is printed. The generator is seeded (args: --seed N, default 18) and the seed printed.
"""

import argparse
import math
import random
import sys
import threading
import time
import unittest

import numpy as np
import rosnode
import rospy
import rostest
from fuzz_cases import FORGED, Forger, finite
from geometry_msgs.msg import PoseArray
from mrs_msgs.msg import ReferenceStamped
from sensor_msgs.msg import CameraInfo
from std_srvs.srv import Trigger

from perception_formation.msg import CentroidEstimate, DetectionArray, FormationClaim, FormationGoal, MotionState
from perception_formation.safety_area import SafetyArea
from perception_formation.srv import SetFlag, SetFlagRequest, SetMode

UAVS = ["uav1", "uav2"]
NODES = ["/stub_sim"] + ["/%s/pf_manager" % u for u in UAVS]
SEED = 18
SKIP = set()  # case names (spaces as _) left out, from --skip
#: (name, mode, sim duration [s], wall cap [s], malformed messages sent)
PHASES = [
    ("warm-up", MotionState.MODE_SEARCHING, 2.0, 20.0, False),
    ("fuzz searching", MotionState.MODE_SEARCHING, 10.0, 30.0, True),
    ("fuzz formation", MotionState.MODE_FORM_FORMATION, 10.0, 30.0, True),
    ("recovery", MotionState.MODE_FORM_FORMATION, 5.0, 15.0, False),
]
RECOVERY_WITHIN = 1.0  # [s] sim time
CALL_TIMEOUT = 3.0  # [s] wall time for a service call or a ping
CASE_PERIOD = 0.025  # [s] wall time between two malformed cases
UAV3_PERIOD = 0.1  # [s] wall time between two well-behaved uav3 estimates and claims


class PhaseStats:
    """What one drone did in one phase."""

    def __init__(self, start):
        self.start = start
        self.references = 0
        self.first_reference = None
        self.last_reference = start
        self.max_gap = 0.0
        self.nonfinite = 0
        self.outside = 0
        self.too_close = 0
        self.min_distance = math.inf
        self.blob_det = 0
        self.estimates = 0
        self.bad_estimates = 0
        self.bad_goals = 0
        self.alive = None

    def reference(self, t):
        self.references += 1
        if self.first_reference is None:
            self.first_reference = t - self.start
        self.max_gap = max(self.max_gap, t - self.last_reference)
        self.last_reference = t


class Observer:
    """Records references, true positions, BlobDet output and SensFuse output per phase and drone."""

    def __init__(self, area, safety_distance):
        self.area = area
        self.safety_distance = safety_distance
        self.lock = threading.Lock()
        self.truth = {}
        self.stats = {}  # phase -> uav -> PhaseStats
        self.phase = None
        self.search_phase = 0.0
        self.me = rospy.get_name()
        self.subs = [rospy.Subscriber("/stub_sim/ground_truth/uav_poses", PoseArray, self._on_truth, queue_size=5)]
        for u in UAVS:
            self.subs += [
                rospy.Subscriber(
                    "/%s/motion_optimizer/reference" % u, ReferenceStamped, self._on_reference, u, queue_size=50
                ),
                rospy.Subscriber("/%s/blob_det/detections" % u, DetectionArray, self._on_detections, u, queue_size=5),
                rospy.Subscriber("/%s/sens_fuse/estimate" % u, CentroidEstimate, self._on_estimate, u, queue_size=5),
                rospy.Subscriber("/%s/sens_fuse/goal" % u, FormationGoal, self._on_goal, u, queue_size=5),
            ]
        self.subs.append(
            rospy.Subscriber("/%s/motion_optimizer/claim" % UAVS[0], FormationClaim, self._on_claim, queue_size=1)
        )

    def begin(self, phase):
        with self.lock:
            self.phase = phase
            now = rospy.get_time()
            self.stats[phase] = {u: PhaseStats(now) for u in UAVS}

    def _current(self, uav):
        return None if self.phase is None else self.stats[self.phase][uav]

    def _from_me(self, msg):
        return msg._connection_header.get("callerid") == self.me

    def _on_truth(self, msg):
        with self.lock:
            for u, pose in zip(UAVS, msg.poses):
                p = pose.position
                self.truth[u] = (p.x, p.y, p.z)

    def _on_claim(self, msg):
        if not self._from_me(msg) and finite(msg.search_phase):
            self.search_phase = msg.search_phase

    def _on_reference(self, msg, uav):
        t = rospy.get_time()
        p = msg.reference.position
        with self.lock:
            s = self._current(uav)
            if s is None:
                return
            s.reference(t)
            if not finite(p.x, p.y, p.z, msg.reference.heading):
                s.nonfinite += 1
                return
            if not self.area.contains((p.x, p.y, p.z)):
                s.outside += 1
            for other, q in self.truth.items():
                if other != uav:
                    d = math.hypot(p.x - q[0], p.y - q[1])
                    s.min_distance = min(s.min_distance, d)
                    if d < self.safety_distance:
                        s.too_close += 1

    def _on_detections(self, msg, uav):
        if self._from_me(msg):
            return
        with self.lock:
            s = self._current(uav)
            if s is not None:
                s.blob_det += 1

    def _on_estimate(self, msg, uav):
        with self.lock:
            s = self._current(uav)
            if s is None:
                return
            s.estimates += 1
            values = [msg.position.x, msg.position.y, msg.position.z, msg.spread_radius] + list(msg.covariance)
            if msg.valid and not finite(*values):
                s.bad_estimates += 1

    def _on_goal(self, msg, uav):
        if self._from_me(msg):
            return
        c = msg.centroid
        with self.lock:
            s = self._current(uav)
            if s is not None and msg.valid and not finite(c.x, c.y, c.z, msg.formation_radius):
                s.bad_goals += 1

    def table(self, phase):
        rows = [
            "%-15s %-5s %5s %8s %7s %9s %7s %6s %8s %5s %8s %8s %6s"
            % (
                "phase",
                "uav",
                "refs",
                "first_s",
                "gap_s",
                "nonfinite",
                "outside",
                "close",
                "min_d_m",
                "blob",
                "estim",
                "bad_e/g",
                "alive",
            )
        ]
        with self.lock:
            for u, s in sorted(self.stats[phase].items()):
                first = "-" if s.first_reference is None else "%.2f" % s.first_reference
                rows.append(
                    "%-15s %-5s %5d %8s %7.2f %9d %7d %6d %8.2f %5d %8d %8s %6s"
                    % (
                        phase,
                        u,
                        s.references,
                        first,
                        s.max_gap,
                        s.nonfinite,
                        s.outside,
                        s.too_close,
                        s.min_distance,
                        s.blob_det,
                        s.estimates,
                        "%d/%d" % (s.bad_estimates, s.bad_goals),
                        s.alive,
                    )
                )
        return "\n".join(rows)


def _call(function, timeout=CALL_TIMEOUT):
    """(result, None) of function() run in a thread, or (None, why) when it raised or did not return within the
    timeout: a blocked drone must not block the test."""
    box = {}

    def run():
        try:
            box["result"] = function()
        except Exception as err:  # service and transport errors alike
            box["error"] = "%s: %s" % (type(err).__name__, err)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        return None, "no answer within %.1f s" % timeout
    return box.get("result"), box.get("error")


class FuzzTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fuzz_test")

    def _service(self, name, kind, timeout=60.0):
        rospy.wait_for_service(name, timeout=timeout)
        return rospy.ServiceProxy(name, kind)

    def _wait(self, predicate, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline and not rospy.is_shutdown():
            if predicate():
                return
            self._forge_uav3()
            time.sleep(0.05)
        self.fail("timeout after %.0f s waiting for %s" % (timeout, what))

    def _forge_uav3(self):
        if time.time() - self._last_uav3 >= UAV3_PERIOD:
            self._last_uav3 = time.time()
            self._publish("/%s/sens_fuse/estimate" % FORGED, self.forger.estimate())
            self._publish("/%s/motion_optimizer/claim" % FORGED, self.forger.claim())

    def _publish(self, topic, msg):
        pub = self.pubs.get(topic)
        if pub is None:
            pub = self.pubs[topic] = rospy.Publisher(topic, type(msg), queue_size=5)
        try:
            pub.publish(msg)
        except rospy.ROSException:  # publish() to a closed topic: ROS is shutting down
            if not rospy.is_shutdown():
                raise

    def _alive(self):
        return {n: bool(_call(lambda n=n: rosnode.rosnode_ping(n, max_count=1, verbose=False))[0]) for n in NODES}

    def test_no_message_stops_a_drone(self):
        seed = int(SEED)
        sys.stderr.write("fuzz seed %d (rerun with args --seed %d)\n" % (seed, seed))
        rng = np.random.default_rng(seed)
        pick = random.Random(seed)
        first = UAVS[0]
        polygon = rospy.get_param("/%s/motion_optimizer/safety_area/polygon" % first)
        area = SafetyArea(
            polygon,
            rospy.get_param("/%s/motion_optimizer/safety_area/min_z" % first),
            rospy.get_param("/%s/motion_optimizer/safety_area/max_z" % first),
        )
        safety_distance = rospy.get_param("/%s/motion_optimizer/safety_distance" % first)
        observer = Observer(area, safety_distance)
        camera = rospy.wait_for_message("/%s/rgbd_down/color/camera_info" % first, CameraInfo, timeout=60.0)
        self.forger = Forger(rng, camera, lambda: observer.search_phase)
        self.forger.cases = [c for c in self.forger.cases if c[0].replace(" ", "_") not in SKIP]
        if SKIP:
            sys.stderr.write("fuzz: left out %s\n" % ", ".join(sorted(SKIP)))
        self.pubs = {}
        self._last_uav3 = 0.0
        sys.stderr.write("fuzz catalogue: %d malformed cases\n" % len(self.forger.cases))

        services = {}
        for u in UAVS:
            services[u] = (
                self._service("/%s/uav_manager/takeoff" % u, Trigger),
                self._service("/%s/motion_optimizer/set_mode" % u, SetMode),
                self._service("/%s/motion_optimizer/set_flag" % u, SetFlag),
            )
        for u in UAVS:
            self.assertTrue(services[u][0]().success, "takeoff of %s refused" % u)
        self._wait(
            lambda: len(observer.truth) == len(UAVS) and all(p[2] > 2.3 for p in observer.truth.values()),
            90.0,
            "both drones above 2.3 m",
        )
        for u in UAVS:
            _, set_mode, set_flag = services[u]
            set_mode(MotionState.MODE_SEARCHING)
            set_flag(SetFlagRequest.FLAG_IGNORE, False)  # the MotionOptimizer's own detections path is fuzzed too
            set_flag(SetFlagRequest.FLAG_AUTOMATIC, True)
            self.assertTrue(set_flag(SetFlagRequest.FLAG_MOTION, True).success, "motion on refused by %s" % u)

        failures = []
        sent = {}
        mode_now = MotionState.MODE_SEARCHING
        for phase, mode, duration, wall_cap, malformed in PHASES:
            observer.begin(phase)
            start, wall_start = rospy.get_time(), time.time()
            for u in UAVS:
                if mode != mode_now:
                    _, error = _call(lambda u=u, m=mode: services[u][1](m))
                    if error is not None:
                        failures.append("%s: set_mode at the start of %s failed: %s" % (u, phase, error))
            mode_now = mode
            queue, heavy_sent = [], set()
            while rospy.get_time() - start < duration and time.time() - wall_start < wall_cap:
                if rospy.is_shutdown():
                    break
                self._forge_uav3()
                if not malformed:
                    time.sleep(0.02)
                    continue
                if not queue:
                    queue = list(self.forger.cases)
                    pick.shuffle(queue)
                name, heavy, build = queue.pop()
                uav = pick.choice(UAVS)
                if heavy:
                    if (name, uav) in heavy_sent:  # once per phase and drone: each takes long to build and send
                        continue
                    heavy_sent.add((name, uav))
                for topic, msg in build(uav):
                    self._publish(topic, msg)
                    time.sleep(0.003)
                sent[name] = sent.get(name, 0) + 1
                time.sleep(CASE_PERIOD)
            if rospy.is_shutdown():
                # roslaunch ends everything when a required node dies: report it before this process is killed
                failures.append("ROS shut down during %s: a required node died (its 'has died' line is above)" % phase)
                sys.stderr.write(observer.table(phase) + "\n")
                break
            if rospy.get_time() - start < duration:
                failures.append(
                    "%s lasted only %.1f s of sim time in %.0f s wall" % (phase, rospy.get_time() - start, wall_cap)
                )
            alive = self._alive()
            with observer.lock:
                for u in UAVS:
                    observer.stats[phase][u].alive = alive["/%s/pf_manager" % u]
            for node, up in alive.items():
                if not up:
                    failures.append("node %s died during %s" % (node, phase))
            sys.stderr.write(observer.table(phase) + "\n")
            if phase == "warm-up":
                for u in UAVS:
                    self.assertGreater(
                        observer.stats[phase][u].references, 0, "%s sends no references before fuzzing" % u
                    )

        missing = [name for name, _, _ in self.forger.cases if name not in sent]
        sys.stderr.write(
            "fuzz seed %d: %d malformed messages of %d cases sent; never sent: %s\n"
            % (seed, sum(sent.values()), len(sent), ", ".join(missing) or "none")
        )
        recovery = observer.stats.get("recovery", {})
        if not recovery:
            failures.append("the recovery phase did not run")
        for u in sorted(recovery):
            s = recovery[u]
            if s.first_reference is None or s.first_reference > RECOVERY_WITHIN:
                failures.append(
                    "%s sent no reference within %.1f s of the recovery start (first: %s)"
                    % (u, RECOVERY_WITHIN, s.first_reference)
                )
            if s.blob_det == 0:
                failures.append("%s's BlobDet published nothing in the recovery phase" % u)
            if s.estimates == 0:
                failures.append("%s's SensFuse published no estimate in the recovery phase" % u)
            if s.bad_estimates or s.bad_goals:
                failures.append(
                    "%s's SensFuse published %d non-finite valid estimates and %d goals in the recovery phase"
                    % (u, s.bad_estimates, s.bad_goals)
                )
        for phase, stats in observer.stats.items():
            for u, s in sorted(stats.items()):
                for count, what in (
                    (s.nonfinite, "non-finite"),
                    (s.outside, "outside the safety area"),
                    (s.too_close, "within %.1f m of the other drone" % safety_distance),
                ):
                    if count:
                        failures.append("%s sent %d references %s during %s" % (u, count, what, phase))
        sys.stderr.write("fuzz seed %d: %s\n" % (seed, "; ".join(failures) if failures else "all assertions hold"))
        self.assertEqual(failures, [])


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument(
        "--skip",
        action="append",
        default=[],
        help="leave out a case (its name with _ for spaces), to see what else fails while one case kills a drone",
    )
    args, _ = parser.parse_known_args(rospy.myargv()[1:])
    SEED = args.seed
    SKIP = set(args.skip)
    rostest.rosrun("perception_formation", "fuzz", FuzzTest)
