"""Five drones cover the default search region and one fails mid-search, scripted without ROS the way the
MotionOptimizers run it (issue 14's mission_coverage_five_fail): each drone's goal point is flown at first order,
its camera marks its own map, summaries go out at coverage/summary_rate and are merged (with adopt_epoch) at the
next control tick, and the live team is every drone whose last claim is at most lost_timeout old. The failed drone
stops moving and claiming, but its stack goes on sharing its frozen summary, as the stub's failed drone does.

The survivors must reach the threshold within a small multiple of the coverage bound and none may stand still
while incomplete. The second half: the mission's team view must count that drone dead, although its estimates and
its summary still come, so that the survivors' complete maps end the search (the stall measured in the rostest).
"""

from types import SimpleNamespace as NS

import numpy as np

from perception_formation.control.coverage_path import Footprint
from perception_formation.control.coverage_search import CORNER_WAIT_S, CoverageSearch
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea
from perception_formation.tools.team import SILENCE_S, TeamView

FOOTPRINT = Footprint(RGBDSensorModel.realsense_d435(), 5.0)
AREA = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)
NAMES = ["uav1", "uav2", "uav3", "uav4", "uav5"]
STARTS = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (6.0, 0.0), (8.0, 0.0)]
CENTRE, RADIUS = (-1.2, -2.4), 6.0  # the recorded centre of the rostest and the default search radius
DT, SUMMARY_PERIOD, LOST_TIMEOUT, MAX_SPEED, SPEED = 0.2, 0.5, 5.0, 1.0, 0.444
STUCK_S = 2.0 * CORNER_WAIT_S  # a goal point may wait at a turn, not longer


def _fly_team(fail_name, fail_time, limit=600.0):
    """Seconds until every survivor's map is complete; the longest a survivor's goal stood still while incomplete."""
    search = {n: CoverageSearch(n, FOOTPRINT, safety_area=AREA, speed=SPEED) for n in NAMES}
    pos = {n: np.array(p) for n, p in zip(NAMES, STARTS)}
    last_claim = {n: 0.0 for n in NAMES}
    pending = {n: {} for n in NAMES}  # receiver -> {sender: (summary, epoch, anchor)}, as CoverageSharing keeps them
    still = {n: (None, 0.0) for n in NAMES}  # last goal, seconds it has not moved
    longest_still = 0.0
    for n in NAMES:
        search[n].set_region(CENTRE, RADIUS)
    t, next_summary = 0.0, 0.0
    while t < limit:
        failed = t >= fail_time
        flying = [n for n in NAMES if not (failed and n == fail_name)]
        if t >= next_summary:  # every stack shares its map, the failed one its frozen map
            next_summary += SUMMARY_PERIOD
            for sender in NAMES:
                if search[sender].map is None:
                    continue
                for receiver in NAMES:
                    if receiver != sender:
                        summary = search[sender].map.summary()
                        pending[receiver][sender] = (summary, search[sender].epoch, search[sender].anchor)
        for n in flying:  # the control tick: apply the summaries, the claims' live team, mark, goal
            cov = search[n]
            for sender, (summary, epoch, anchor) in pending[n].items():
                cov.merge(summary)
                cov.adopt_epoch(epoch)
                if anchor is not None:
                    cov.set_anchor(sender, *anchor)
            pending[n] = {}
            cov.set_team([o for o in NAMES if o != n and t - last_claim[o] <= LOST_TIMEOUT] + [n])
            cov.mark((pos[n][0], pos[n][1], 5.0), 0.0)
            goal = cov.goal(pos[n], DT)
            d = goal - pos[n]
            dist = float(np.linalg.norm(d))
            if dist > 0:
                pos[n] = pos[n] + d / dist * min(dist, MAX_SPEED * DT)
            last_claim[n] = t
            previous, for_s = still[n]
            for_s = for_s + DT if previous is not None and np.allclose(previous, goal) and not cov.complete else 0.0
            still[n] = (goal.copy(), for_s)
            longest_still = max(longest_still, for_s)
        if failed and all(search[n].complete for n in flying):
            return t, longest_still, search
        t += DT
    return t, longest_still, search


def test_survivors_cover_the_region_within_a_multiple_of_the_bound_when_a_drone_fails_mid_search():
    t, longest_still, search = _fly_team("uav2", 8.0)
    s = search["uav1"]
    bound4 = s.region.area_m2 / (4 * s.lanes.swath * SPEED)  # the survivors alone, from the start
    assert t <= 2.0 * bound4, (t, bound4)  # issue 14: search time / bound <= 2
    assert longest_still <= STUCK_S, longest_still
    for n in ("uav1", "uav3", "uav4", "uav5"):
        assert search[n].fraction >= 0.99 and search[n].names == ("uav1", "uav3", "uav4", "uav5")
    assert search["uav2"].fraction < 0.99  # its frozen map never completes


def test_team_view_counts_a_drone_dead_when_its_claims_stop_though_estimates_and_summaries_go_on():
    clock = [0.0]
    team = TeamView(NAMES, clock=lambda: clock[0])
    estimate = NS(position=NS(x=1.0, y=1.0, z=0.0), num_objects=3, valid=True)
    for n in NAMES:
        team.on_claim(n, NS(slot_index=-1))
    # uav2 fails at t = 0: its MotionOptimizer, without odometry, stops claiming; SensFuse and the coverage timer
    # of its (still running) stack go on
    while clock[0] < SILENCE_S + 2.0:
        clock[0] += 0.1
        for n in NAMES:
            team.on_estimate(n, estimate)
            done = n != "uav2"
            team.on_coverage(n, NS(coverage_fraction=1.0 if done else 0.02, complete=done, epoch=19 if done else 17))
            if n != "uav2":
                team.on_claim(n, NS(slot_index=-1))
        team.newly_dead()
    assert list(team.died()) == ["uav2"]
    assert team.coverage_complete(18)
    assert team.alive() == ["uav1", "uav3", "uav4", "uav5"]
    # landing waits for the living drones only: the dead one's last odometry stays at its flight height
    for k, n in enumerate(NAMES):
        team.on_odometry(n, NS(pose=NS(pose=NS(position=NS(x=0.0, y=0.0, z=5.0 if n == "uav2" else 0.1 * k)))))
    assert max(team.heights(team.alive())) < 0.5 and max(team.heights()) == 5.0
