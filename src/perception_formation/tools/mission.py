"""The mission's state machine: take off, search, form the formation around the objects, hold it, land.

Automates the thesis' operating procedure (§5.2.2) for any number of drones through the explicit-state services:
take off all drones, record the centroid of their positions, switch motion on, search, switch to form formation
once the drones' estimates agree, wait until every drone holds its slot, hold, land. The search (--search) is the
thesis' automatic circle widened step by step, then laps around the fused centroid (circle), or the cooperative
coverage search (coverage): the disc of --search-radius around the recorded centroid until the drones' merged
coverage maps reach the threshold, then discs around the fused centroid reaching --coverage-margin beyond the
farthest known object while they find new objects. Every phase has a timeout; progress is printed; every
phase and result is published as a JSON event on /mission/events for the bag. rospy must be initialised.
"""

import json
import math
import time

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from std_msgs.msg import String
from std_srvs.srv import Trigger

from perception_formation.fusion.map_alignment import DEFAULTS as ALIGNMENT_DEFAULTS
from perception_formation.msg import CentroidEstimate, CoverageSummary, FormationClaim, MotionState
from perception_formation.srv import GetState, SetFlag, SetFlagRequest, SetMode, SetSearchCircle
from perception_formation.tools.bag import EVENTS_TOPIC, ODOMETRY_TOPICS
from perception_formation.tools.coverage_follow_up import FollowUpDiscs
from perception_formation.tools.team import TeamView

#: Per-drone services the mission waits for and calls: key -> (name relative to the drone, type).
SERVICES = {
    "takeoff": ("uav_manager/takeoff", Trigger),
    "land": ("uav_manager/land", Trigger),
    "set_mode": ("motion_optimizer/set_mode", SetMode),
    "set_flag": ("motion_optimizer/set_flag", SetFlag),
    "set_search_circle": ("motion_optimizer/set_search_circle", SetSearchCircle),
    "get_state": ("motion_optimizer/get_state", GetState),
}

#: [m] every drone above this has taken off; below LANDED_HEIGHT_M it has landed.
TAKEOFF_HEIGHT_M = 2.0
LANDED_HEIGHT_M = 0.3
#: [s] take-off and landing timeouts; how long the drones may take to agree again after a lap.
TAKEOFF_TIMEOUT_S = LANDING_TIMEOUT_S = 60.0
AGREEMENT_TIMEOUT_S = 15.0
#: [s] after a disc, drones whose maps cannot be aligned for this long are not waited for: they hold still, so
#: their maps cannot come to share objects
UNALIGNED_SETTLE_S = 3.0
#: --search coverage: at most this many discs around the known objects after the search region
MAX_FOLLOW_UP_REGIONS = 10


def map_alignment(uavs):
    """(inlier_radius, min_shared, max_offset) of the drones' SensFuse map alignment when one of them has it on
    (their frames then differ: TeamView compares their estimates aligned), else None."""
    base = "/%s/sens_fuse/object_map/alignment/"
    if not any(rospy.get_param(base % u + "enabled", False) for u in uavs):
        return None
    return tuple(
        rospy.get_param(base % uavs[0] + name, ALIGNMENT_DEFAULTS[field])
        for name, field in (
            ("inlier_radius", "align_inlier_radius"),
            ("min_shared", "align_min_shared"),
            ("max_offset", "align_max_offset"),
        )
    )


class Mission:
    """Drives the team through the phases; `args` are the mission command line's (see mission_cli)."""

    def __init__(self, args):
        self.args = args
        self.team = TeamView(args.uavs, clock=rospy.get_time, alignment=map_alignment(args.uavs))
        self.phase = "wait"
        self.phase_start = 0.0
        self.result_reason = ""
        self.events = rospy.Publisher(EVENTS_TOPIC, String, queue_size=20, latch=False)
        self.subscribers = []
        self.proxies = {}

    # -- set-up ------------------------------------------------------------------------------------------------
    def connect(self, timeout):
        """Subscribe to every drone, wait for its services and its first odometry; RuntimeError after `timeout`."""
        topics = (
            (ODOMETRY_TOPICS[self.args.mrs_profile], Odometry, self.team.on_odometry),
            ("sens_fuse/estimate", CentroidEstimate, self.team.on_estimate),
            ("motion_optimizer/claim", FormationClaim, self.team.on_claim),
            ("motion_optimizer/coverage", CoverageSummary, self.team.on_coverage),
        )
        for uav in self.args.uavs:
            for topic, kind, callback in topics:
                self.subscribers.append(
                    rospy.Subscriber("/%s/%s" % (uav, topic), kind, lambda m, u=uav, f=callback: f(u, m), queue_size=1)
                )
            for key, (service, kind) in SERVICES.items():
                full = "/%s/%s" % (uav, service)
                rospy.wait_for_service(full, timeout=timeout)
                self.proxies[(uav, key)] = rospy.ServiceProxy(full, kind, persistent=False)
        deadline = time.time() + timeout
        while time.time() < deadline and self.team.missing_odometry():
            time.sleep(0.2)
        missing = self.team.missing_odometry()
        if missing:
            raise RuntimeError("no odometry from %s within %.0f s" % (", ".join(missing), timeout))

    def wait_for_recorder(self, timeout):
        """Give the bag recorder up to `timeout` [s] to subscribe to the events; False if it did not (the start
        event, which the report needs, would then be lost)."""
        deadline = time.time() + timeout
        while self.events.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        return self.events.get_num_connections() > 0

    @staticmethod
    def now():
        return rospy.get_time()

    def emit(self, event, **fields):
        fields["event"] = event
        fields.setdefault("time", self.now())
        self.events.publish(json.dumps(fields))

    def call_all(self, key, *request, uavs=None):
        """Call one service on every drone (of `uavs`); raise naming the drones that refused."""
        self.call_each(key, {uav: request for uav in (self.args.uavs if uavs is None else uavs)})

    def call_each(self, key, requests):
        """Call one service on each drone of `requests` ({uav: request arguments}); raise naming those that refused."""
        failures = []
        for uav, request in requests.items():
            try:
                resp = self.proxies[(uav, key)](*request)
            except Exception as err:  # rospy.ServiceException and transport errors alike
                failures.append("%s: %s" % (uav, err))
                continue
            if hasattr(resp, "success") and not resp.success:
                failures.append("%s: %s" % (uav, resp.message))
        if failures:
            raise RuntimeError("%s refused by %s" % (key, "; ".join(failures)))

    def set_search_centre(self, radius, centre):
        """Every drone circles `radius` around `centre` (agreed_estimate's frame), given in its own frame."""
        requests = {uav: (True, radius, True, Point(x=c[0], y=c[1])) for uav, c in self.team.in_frames(centre).items()}
        self.call_each("set_search_circle", requests)

    def set_flag(self, flag, value):
        self.call_all("set_flag", flag, value)

    # -- waiting -----------------------------------------------------------------------------------------------
    def enter(self, phase):
        self.phase = phase
        self.phase_start = self.now()
        self.emit("phase", phase=phase)
        print("[mission] t=%6.1f s phase %s" % (self.phase_start, phase), flush=True)

    def wait_until(self, condition, timeout, what):
        """Spin until condition() holds, printing progress; False on timeout or rospy shutdown."""
        start = self.now()
        last_print = 0.0
        while not rospy.is_shutdown():
            self.report_deaths()
            if condition():
                return True
            if self.now() - start > timeout:
                print("[mission] timeout after %.0f s waiting for %s" % (timeout, what), flush=True)
                return False
            if time.time() - last_print > 2.0:
                last_print = time.time()
                print("[mission] t=%6.1f s %-14s %s" % (self.now(), self.phase, self.team.progress()), flush=True)
            time.sleep(0.05)
        return False

    def report_deaths(self):
        """Print and emit (event drone_died) every drone whose claims stopped since the last call (team.TeamView)."""
        for uav, heard in self.team.newly_dead():
            print("[mission] %s died at t=%.1f s (no claim since)" % (uav, heard), flush=True)
            self.emit("drone_died", uav=uav, time=heard)

    def fly_lap(self, radius, speed, what):
        """Wait for one lap of a circle of `radius` [m] flown at `speed` [m/s]; False on timeout or shutdown."""
        lap = 2.0 * math.pi * radius / speed
        lap_end = self.now() + lap
        return self.wait_until(lambda: self.now() >= lap_end, lap + 5.0, what)

    def wait_for_agreement(self, failure_reason):
        """Wait until the drones' estimates agree; on timeout set the mission's result reason and return False."""
        if self.wait_until(lambda: self.team.agreed_estimate() is not None, AGREEMENT_TIMEOUT_S, "the drones to agree"):
            return True
        self.result_reason = failure_reason
        return False

    def wait_for_agreement_or_unaligned(self):
        """Wait until the drones agree (None) or, with map alignment on, until the maps have been impossible to
        align for UNALIGNED_SETTLE_S (TeamView.unaligned_estimate: (centre, spread) of the first drone's estimate);
        False on timeout."""
        since = []

        def settled():
            if self.team.agreed_estimate() is not None:
                return True
            if self.team.unaligned_estimate() is None:
                since.clear()
                return False
            since[:] = since or [self.now()]
            return self.now() - since[0] >= UNALIGNED_SETTLE_S

        if not self.wait_until(settled, AGREEMENT_TIMEOUT_S, "the drones to agree"):
            return False
        return None if self.team.agreed_estimate() is not None else self.team.unaligned_estimate()

    # -- phases ------------------------------------------------------------------------------------------------
    def takeoff(self):
        self.enter("takeoff")
        self.call_all("takeoff")
        return self.wait_until(
            lambda: all(z > TAKEOFF_HEIGHT_M for z in self.team.heights()),
            TAKEOFF_TIMEOUT_S,
            "all drones above %.1f m" % TAKEOFF_HEIGHT_M,
        )

    def search(self):
        return self.coverage_search() if self.args.search == "coverage" else self.circle_search()

    def start_search(self):
        """Check that the drones search as --search says, record the centroid of their positions; the first drone's
        state (with the recorded centre)."""
        self.enter("search")
        for uav in self.args.uavs:
            mode = self.proxies[(uav, "get_state")]().state.search_mode
            if mode != self.args.search:
                raise RuntimeError(
                    "--search %s, but %s's motion_optimizer/search_mode is %r" % (self.args.search, uav, mode)
                )
        self.emit("search_start", mode=self.args.search)
        self.set_flag(SetFlagRequest.FLAG_RECORD, True)
        time.sleep(1.0)
        self.set_flag(SetFlagRequest.FLAG_RECORD, False)
        return self.proxies[(self.args.uavs[0], "get_state")]().state

    def start_motion(self):
        """Searching mode, ignore on, automatic and motion on."""

        self.call_all("set_mode", MotionState.MODE_SEARCHING)
        self.set_flag(SetFlagRequest.FLAG_IGNORE, True)
        self.set_flag(SetFlagRequest.FLAG_AUTOMATIC, True)
        self.set_flag(SetFlagRequest.FLAG_MOTION, True)

    def set_region(self, centre, radius, what):
        """Every drone covers the disc of `radius` around `centre` (the same region for all: the centre is set
        explicitly); the plan epoch whose completion counts (newer than the last one shared before; a set circle
        equal to the current one is moved by 1 mm)."""
        epoch = self.team.coverage_epoch() + 1
        state = self.proxies[(self.args.uavs[0], "get_state")]().state
        if (state.search_center.x, state.search_center.y, state.search_radius) == (centre[0], centre[1], radius):
            centre = (centre[0] + 1e-3, centre[1])
        self.set_search_centre(radius, centre)
        print(
            "[mission] t=%6.1f s covering %s: a %.1f m disc around (%.2f, %.2f), %d objects known"
            % (self.now(), what, radius, centre[0], centre[1], self.team.objects_known()),
            flush=True,
        )
        self.emit("coverage_region", center=[float(centre[0]), float(centre[1])], radius=float(radius))
        return epoch

    def cover(self, centre, radius, what, then=None):
        """Cover the disc (set_region), then call `then()`; True once every living drone's merged map is complete
        under its plan."""
        epoch = self.set_region(centre, radius, what)
        if then is not None:
            then()
        timeout = max(1.0, self.args.duration - self.now())
        if not self.wait_until(lambda: self.team.coverage_complete(epoch), timeout, "%s covered" % what):
            self.result_reason = "%s not covered within --duration %.0f s" % (what, self.args.duration)
            return False
        fractions = self.team.coverage_fractions()
        self.emit("coverage_complete", what=what, fractions=fractions)
        print("[mission] t=%6.1f s %s covered: %s" % (self.now(), what, self.team.progress()), flush=True)
        return True

    def coverage_search(self):
        """The cooperative coverage search: the disc of --search-radius around the recorded centroid, then the
        follow-up discs (coverage_follow_up): around the fused centroid, reaching --coverage-margin beyond the
        farthest known object and at least --coverage-min-follow-up wide, until the disc covered holds the one the
        objects then known require (at most MAX_FOLLOW_UP_REGIONS discs). The ground already seen is not flown again
        (the drones' maps keep it). With map alignment on, drones whose maps share too few objects cannot agree: the
        first such time, one disc around the first drone's estimate is covered instead (TeamView.unaligned_estimate;
        test/acceptance/README.md)."""
        state = self.start_search()
        centre = (state.search_center.x, state.search_center.y)
        if not self.cover(centre, self.args.search_radius, "the search region", self.start_motion):
            return False
        if self.team.objects_known() == 0:
            self.result_reason = "no objects found within search radius %.1f m" % self.args.search_radius
            return False
        follow = FollowUpDiscs(
            self.args.coverage_margin, MAX_FOLLOW_UP_REGIONS, min_radius=self.args.coverage_min_follow_up
        )
        guessed = False
        while True:
            unaligned = None if guessed else self.wait_for_agreement_or_unaligned()
            if unaligned is False:
                self.result_reason = "the drones' estimates do not agree after the coverage"
                return False
            if unaligned is not None:
                # Every object was seen by one drone only, so no map can be aligned to another: one disc around
                # the first drone's centre, split anew, makes the drones see each other's objects.
                guessed = True
                print("[mission] the drones' maps share too few objects to align them: one disc around", end=" ")
                print("the first drone's estimate", flush=True)
                disc = follow.update(unaligned[0], unaligned[1], 0)
                if not self.cover(disc[0], disc[1], "the region around the objects (maps not aligned)"):
                    return False
                continue
            if not self.wait_for_agreement("the drones' estimates do not agree after the coverage"):
                return False
            centre, known = self.team.agreed_estimate()
            disc = follow.update(centre, self.team.spread_radius(), known)
            if disc is None:
                if follow.exhausted:
                    print("[mission] %d follow-up discs covered: the search ends" % follow.regions, flush=True)
                return True
            if not self.cover(disc[0], disc[1], "the region around the known objects"):
                return False

    def circle_search(self):
        """Automatic circle around the drones' recorded centroid, widened by --search-step after every lap in which
        new objects were found; it ends after a lap that found nothing new (and at least one object is known), or
        fails when the circle would exceed --search-radius without any object found."""
        self.start_search()
        radius = self.args.initial_search_radius
        self.call_all("set_search_circle", True, radius, False, Point())
        self.start_motion()
        speed = rospy.get_param("/%s/motion_optimizer/search_circle/linear_speed" % self.args.uavs[0], 0.222)
        while not rospy.is_shutdown():
            before = self.team.objects_known()
            print(
                "[mission] searching on a %.0f m circle (one lap %.0f s), %d objects known"
                % (radius, 2.0 * math.pi * radius / speed, before),
                flush=True,
            )
            if not self.fly_lap(radius, speed, "a lap of the searching circle"):
                return False
            after = self.team.objects_known()
            last_lap = radius + self.args.search_step > self.args.search_radius + 1e-6
            if after > 0 and (after <= before or last_lap):
                # the drones' estimates agree again within a few seconds of a new object being merged
                if not self.wait_for_agreement("the drones' estimates of %d objects do not agree" % after):
                    return False
                print(
                    "[mission] %s: %d objects"
                    % ("search area covered" if after > before else "a whole lap found nothing new", after),
                    flush=True,
                )
                return self.search_around_centroid(speed)
            if self.now() > self.args.duration:
                self.result_reason = "search did not settle within --duration %.0f s" % self.args.duration
                return False
            if last_lap:
                self.result_reason = "no objects found within search radius %.1f m" % self.args.search_radius
                return False
            radius += self.args.search_step
            self.call_all("set_search_circle", True, radius, False, Point())
        return False

    def search_around_centroid(self, speed, max_laps=3):
        """Laps of --centroid-lap-radius around the fused centroid (the thesis' manual centre offsets, automated),
        repeated while they find new objects: what lies beyond the searched area but near the group is found."""
        # In searching mode the slots keep their world directions, so each drone traces a circle of this radius
        # around centroid + formation radius * slot direction: with 4 m it sweeps 0-8 m from the centroid.
        radius = self.args.centroid_lap_radius
        for _ in range(max_laps):
            centre, before = self.team.agreed_estimate()
            self.set_search_centre(radius, centre)
            print(
                "[mission] a lap around the fused centroid (%.1f, %.1f), %d objects known"
                % (centre[0], centre[1], before),
                flush=True,
            )
            if not self.fly_lap(radius, speed, "a lap around the centroid"):
                return False
            if not self.wait_for_agreement("the drones' estimates do not agree after the search"):
                return False
            if self.team.objects_known() <= before:
                return True
        return True

    def form_formation(self):
        self.enter("form_formation")
        self.call_all("set_mode", MotionState.MODE_FORM_FORMATION)
        self.emit("form_formation_command")
        tolerance = self.args.slot_tolerance
        if not self.wait_until(
            lambda: self.team.all_in_slots(tolerance), self.args.formation_timeout, "every drone in its slot"
        ):
            self.result_reason = "formation not reached within %.0f s" % self.args.formation_timeout
            return False
        print("[mission] formation reached after %.1f s" % (self.now() - self.phase_start), flush=True)
        return True

    def hold(self):
        self.enter("hold")
        self.emit("hold_start")
        end = self.now() + self.args.hold
        self.wait_until(lambda: self.now() >= end, self.args.hold + 5.0, "the hold")
        self.emit("hold_end")
        return True

    def land(self):
        self.enter("land")
        self.set_flag(SetFlagRequest.FLAG_MOTION, False)
        self.call_all("land", uavs=self.team.alive())  # a dead drone's autopilot does not answer
        return self.wait_until(
            lambda: all(z < LANDED_HEIGHT_M for z in self.team.heights(self.team.alive())), LANDING_TIMEOUT_S, "landing"
        )

    def run(self):
        """Every phase in turn (landing even after a failure); publishes the result event; True on success."""
        wall_start, sim_start = time.time(), self.now()
        success = False
        try:
            success = self.takeoff() and self.search() and self.form_formation() and self.hold()
            if not self.result_reason and not success:
                self.result_reason = "phase %s failed" % self.phase
            landed = self.land()
            if success and not landed:
                self.result_reason = "landing did not finish"
                success = False
        except RuntimeError as err:
            self.result_reason = str(err)
            success = False
        wall, sim = time.time() - wall_start, self.now() - sim_start
        self.enter("done")
        self.emit(
            "result",
            mission_success=bool(success),
            reason=self.result_reason or "ok",
            achieved_real_time_factor=sim / wall if wall > 0 else 0.0,
            wall_duration_s=wall,
            sim_duration_s=sim,
        )
        time.sleep(1.0)  # let the recorder take the last events
        return success
