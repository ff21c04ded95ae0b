"""Lockstep of the free-running clock with the drones' control ticks (the companion of nodelets.camera_lockstep).

The camera lockstep holds each frame until the drone's perception answered the last one, but the control loop
ticks on a sim-time timer: on a busy machine its thread wakes late, the clock runs on meanwhile, and a tick due at
t runs at t + 50-100 ms of simulated time, so the same plan takes longer (the coverage mission's search phase grew
with the machine's load). In lockstep the simulator also waits, before it publishes a clock value more than one
physics step past a drone's next tick, until that drone's tick answered: a message on `/<uav>/<topic>` (the
MotionOptimizer's claim, published on every tick) stamped past half a period after its last one (the period
learnt from the stamps: sim.tick_schedule). A drone that does not answer within the wall-clock timeout (no
odometry yet, a failed drone) is not waited for until it answers again, with a warning. A claim stamped more
than a few periods ahead of the simulator's clock is not taken for a tick (throttled warning naming the drone).
The reference itself follows the claim through the MRS service a few milliseconds later, as on a real drone.
"""

import threading

import rospy

from perception_formation.msg import FormationClaim
from perception_formation.nodelets.base import Throttle
from perception_formation.sim.tick_schedule import TickSchedule


class ControlLockstep:
    """Waits for the drones' control ticks before the clock passes them."""

    def __init__(self, uav_names, topic, timeout):
        self.timeout = float(timeout)
        self._cond = threading.Condition()
        self._clock = 0.0  # [s] the latest clock value wait() was asked for; the free-running clock starts at 0
        self._throttle = Throttle()
        self._schedules = {name: TickSchedule() for name in uav_names}
        self._subscribers = [
            rospy.Subscriber(
                "/%s/%s" % (name, topic.lstrip("/")), FormationClaim, self._on_answer, callback_args=name, queue_size=5
            )
            for name in uav_names
        ]

    def _on_answer(self, msg, name):
        stamp = msg.header.stamp.to_sec()
        with self._cond:
            clock = self._clock
            ahead = self._schedules[name].too_far_ahead(stamp, clock)
            if not ahead and self._schedules[name].answered(stamp):
                self._cond.notify_all()
        if ahead and self._throttle(name):
            rospy.logwarn(
                "[lockstep] %s's claim stamped %.2f s is %.2f s ahead of the simulator's clock %.2f s: not taken "
                "for its control tick (does it use /clock?)" % (name, stamp, stamp - clock, clock)
            )

    def wait(self, clock, step, skip=()):
        """Block until every drone not in `skip` has answered the ticks due before `clock` - `step` [s], or the
        timeout passed for it (it is then not waited for until it answers again)."""
        with self._cond:
            self._clock = clock
            for name, schedule in self._schedules.items():
                if name in skip or not schedule.blocks(clock, step):
                    continue
                due = schedule.due()
                if not self._cond.wait_for(lambda s=schedule, d=due: s.last > d, self.timeout):
                    schedule.stalled = True
                    rospy.logwarn(
                        "[lockstep] %s's control tick due at %.2f s did not answer within %.1f s of wall time: "
                        "the clock no longer waits for it until it answers again"
                        % (name, schedule.last + schedule.period, self.timeout)
                    )

    def shutdown(self):
        for sub in self._subscribers:
            sub.unregister()
