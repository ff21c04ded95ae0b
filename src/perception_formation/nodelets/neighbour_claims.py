"""The other drones' formation claims as MotionOptimizer sees them: checked, stored with their receive time, and
turned into the formation's neighbours and the safety filter's obstacles.

A claim up to `claim_timeout` old counts in the formation; for the safety filter every claim counts, and its age
(since its stamp, at least since it was received) lets the filter grow the protected radius and drop the lost ones.
A bad claim is dropped and the last good one stays, ageing.
"""

import threading

import rospy

from perception_formation.control.formation_controller import Neighbour
from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.nodelets import inputs


class NeighbourClaims:
    """The last good claim of each other drone (one lock of its own: claim callbacks and the control tick)."""

    def __init__(self, component, bounds, team_size, claim_timeout):
        self.component = component
        self.bounds = bounds
        self.team_size = team_size
        self.claim_timeout = claim_timeout
        self.lock = threading.Lock()
        self._claims = {}  # name -> (FormationClaim, receive time)

    def on_claim(self, msg, name):
        """Callback of /<name>/motion_optimizer/claim."""
        topic = "/%s/motion_optimizer/claim" % name
        if msg.uav_name and msg.uav_name != name:
            self.component.drop(topic, "uav_name %r is not %s" % (msg.uav_name, name))
            return
        problem = inputs.problem_of_claim(self.bounds, msg, self.team_size, rospy.get_time())
        if problem is None and msg.has_reference:
            r = msg.reference
            problem = self.bounds.problem_of_position((r.x, r.y, r.z), "reference")
        if problem is not None:
            self.component.drop(topic, problem)
            return
        with self.lock:
            self._claims[name] = (msg, rospy.get_time())

    @staticmethod
    def age(msg, received, now):
        """Age [s] of a claim: since its stamp (a claim delayed on the way is as old as it is), at least since it
        was received (a sender's clock ahead of ours does not make it younger)."""
        return max(now - msg.header.stamp.to_sec(), now - received)

    def _aged(self, now):
        with self.lock:
            claims = sorted(self._claims.items())
        return [(name, msg, self.age(msg, received, now)) for name, (msg, received) in claims]

    def neighbours(self, now):
        """The formation's neighbours: claims up to claim_timeout old."""
        return [
            Neighbour(name, (msg.position.x, msg.position.y), msg.slot_index, msg.search_phase, age)
            for name, msg, age in self._aged(now)
            if age <= self.claim_timeout
        ]

    def obstacles(self, now):
        """The safety filter's neighbours: every claim, with its intent and age (the filter drops the lost ones)."""
        return [
            NeighbourObstacle(
                name,
                (msg.position.x, msg.position.y),
                (msg.reference.x, msg.reference.y) if msg.has_reference else None,
                age,
            )
            for name, msg, age in self._aged(now)
        ]
