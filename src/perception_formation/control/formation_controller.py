"""One control tick of a drone, without ROS: modes -> goal point -> optimiser -> heading -> safety filter.

The MotionOptimizer nodelet only gathers the inputs (own odometry, neighbours' claims, the SensFuse goal, own
detections), calls `tick`, and sends what comes out. Keeping the whole decision here makes it testable.

Which goal point the optimiser is given (thesis section 4.4, original section 3.5):
- form formation, valid goal: the own slot on the circle of the goal's formation radius around the goal centroid;
- form formation, no goal: hold the position where the goal was lost;
- searching: the own slot on the circle of `search_formation_radius` around the virtual point of the searching
  circle; with ignore off and fresh own detections, the mean of the detections instead (the drone breaks
  formation and flies over what it sees).
"""

import math

import numpy as np

from perception_formation.control import motion_modes
from perception_formation.control.formation import ASSIGNMENTS, greedy_slot, hungarian_assignment, slot_positions
from perception_formation.control.neighbour_obstacles import NeighbourObstacle
from perception_formation.control.search_circle import SearchCircle

HEADING_MODES = ("fixed", "face_centroid")


class Neighbour:
    """What a fresh claim of another drone tells: its position, slot, searching phase and the claim's age [s]."""

    def __init__(self, name, position, slot_index=-1, search_phase=0.0, age=0.0):
        self.name = name
        self.position = np.asarray(position, dtype=float).reshape(-1)[:2]
        self.slot_index = int(slot_index)
        self.search_phase = float(search_phase)
        self.age = float(age)


class FormationTarget:
    """What the formation forms around (the SensFuse goal as received): its centre (x, y, z) and radius."""

    def __init__(self, centroid, formation_radius):
        self.centroid = np.asarray(centroid, dtype=float).reshape(3)
        self.formation_radius = float(formation_radius)


class TickResult:
    """Everything one tick decided (published in the claim and the state, sent as the reference)."""

    def __init__(self):
        self.slot_index = -1
        self.num_slots = 0
        self.formation_radius = 0.0
        self.formation_center = None
        self.slot_position = None
        self.goal_point = None
        self.target = None
        self.reference = None
        self.heading = 0.0
        self.filter_reason = ""
        self.holding = False
        self.lost_neighbours = []  # neighbours dropped by the safety filter: claim older than lost_timeout
        self.invalid_neighbours = []  # neighbours dropped by the safety filter: a non-finite claim
        self.cost = float("nan")
        self.term_names = []
        self.term_values = []


class FormationController:
    """Per-drone controller state: modes, searching phase, optimiser, hold point."""

    def __init__(
        self,
        own_name,
        uav_names,
        optimizer,
        safety_filter,
        modes=None,
        search_circle=None,
        assignment="hungarian",
        angle_offset=0.0,
        search_formation_radius=4.0,
        formation_height=5.0,
        heading_mode="fixed",
        heading=0.0,
        observation_model=None,
    ):
        if own_name not in uav_names:
            raise ValueError("own name %r is not in uav_names %r" % (own_name, uav_names))
        if assignment not in ASSIGNMENTS:
            raise ValueError("assignment must be one of %s, got %r" % (ASSIGNMENTS, assignment))
        if heading_mode not in HEADING_MODES:
            raise ValueError("heading_mode must be one of %s, got %r" % (HEADING_MODES, heading_mode))
        if not (math.isfinite(search_formation_radius) and search_formation_radius > 0):
            raise ValueError("search_formation_radius must be > 0, got %r" % (search_formation_radius,))
        self.own_name = own_name
        self.uav_names = sorted(uav_names)
        self.optimizer = optimizer
        self.safety_filter = safety_filter
        self.modes = modes if modes is not None else motion_modes.MotionModes()
        self.search_circle = search_circle if search_circle is not None else SearchCircle()
        self.assignment = assignment
        self.angle_offset = float(angle_offset)
        self.search_formation_radius = float(search_formation_radius)
        self.formation_height = float(formation_height)
        self.heading_mode = heading_mode
        self.fixed_heading = float(heading)
        self.observation_model = observation_model
        self.search_phase = 0.0
        self.slot_index = -1
        self.claimed_position = None
        self._hold_point = None
        self._heading = float(heading)

    # -- pieces ------------------------------------------------------------------------------------------------
    def assign_slot(self, own_xy, neighbours, slots):
        """Own slot index by the configured rule, from the positions all drones published in their claims."""
        if self.assignment == "greedy":
            return greedy_slot(own_xy, slots, {n.slot_index for n in neighbours if n.slot_index >= 0})
        own_claimed = self.claimed_position if self.claimed_position is not None else own_xy
        positions = {n.name: n.position for n in neighbours}
        positions[self.own_name] = own_claimed
        return hungarian_assignment(positions, slots)[self.own_name]

    def _heading_towards(self, own_xy, center):
        if self.heading_mode == "fixed" or center is None:
            return self.fixed_heading
        d = np.asarray(center, dtype=float)[:2] - own_xy
        if float(np.linalg.norm(d)) > 0.1:
            self._heading = math.atan2(d[1], d[0])
        return self._heading

    def neighbour_heading(self, position, center):
        """The heading a neighbour's reference carries by the same rule (claims do not carry it): towards `center`
        in face_centroid mode; within 0.1 m of the centre, where its own last heading is unknown, the fixed one."""
        if self.heading_mode == "fixed" or center is None:
            return self.fixed_heading
        d = np.asarray(center, dtype=float)[:2] - position
        return math.atan2(d[1], d[0]) if float(np.linalg.norm(d)) > 0.1 else self.fixed_heading

    # -- the tick ---------------------------------------------------------------------------------------------
    def tick(self, own, neighbours, goal, detections, dt, objects=(), obstacles=None):
        """One control tick.

        own: (x, y, z) own position; neighbours: fresh Neighbour list (absent drones simply missing); goal:
        FormationTarget or None; detections: (K x 3) fresh own detections in the world frame; dt: seconds since the
        last tick; objects: (M x 3) object positions for the observation term (the goal centroid when empty);
        obstacles: NeighbourObstacle list for the safety filter (every claim younger than its lost_timeout, with
        its reference and age), or None for the neighbours' positions with their ages.
        """
        own = np.asarray(own, dtype=float).reshape(3)
        own_xy = own[:2]
        modes = self.modes
        res = TickResult()
        res.num_slots = len(self.uav_names)
        modes.record_centroid([own_xy] + [n.position for n in neighbours])
        observation = None
        if modes.mode == motion_modes.FORM_FORMATION:
            if goal is None:
                if self._hold_point is None:
                    self._hold_point = own_xy.copy()
                res.holding = True
                res.goal_point = self._hold_point.copy()
                center = None
            else:
                self._hold_point = None
                center = goal.centroid[:2]
                res.formation_radius = (
                    goal.formation_radius if goal.formation_radius > 0 else self.search_formation_radius
                )
                slots = slot_positions(center, res.formation_radius, res.num_slots, self.angle_offset)
                res.slot_index = self.assign_slot(own_xy, neighbours, slots)
                res.slot_position = slots[res.slot_index] if res.slot_index >= 0 else center.copy()
                res.goal_point = res.slot_position
                if self.observation_model is not None:
                    objs = np.asarray(objects, dtype=float).reshape(-1, 3)
                    if objs.shape[0] == 0:
                        objs = goal.centroid.reshape(1, 3)
                    # every camera faces where its drone's reference points it (heading_mode)
                    observation = self.observation_model.term(
                        objs,
                        [n.position for n in neighbours],
                        self._heading_towards(own_xy, center),
                        [self.neighbour_heading(n.position, center) for n in neighbours],
                    )
        else:
            self._hold_point = None
            self.search_phase = self.search_circle.agree(
                self.search_phase,
                [(n.search_phase, n.age) for n in neighbours],
                modes.search_radius,
                dt,
                modes.automatic,
            )
            center = self.search_circle.virtual_point(modes.search_center, modes.search_radius, self.search_phase)
            res.formation_radius = self.search_formation_radius
            slots = slot_positions(center, res.formation_radius, res.num_slots, self.angle_offset)
            res.slot_index = self.assign_slot(own_xy, neighbours, slots)
            res.slot_position = slots[res.slot_index] if res.slot_index >= 0 else center.copy()
            dets = np.asarray(detections, dtype=float).reshape(-1, 3)
            if not modes.ignore_detections and dets.shape[0] > 0:
                res.goal_point = dets[:, :2].mean(axis=0)
            else:
                res.goal_point = res.slot_position
        res.formation_center = None if center is None else np.asarray(center, dtype=float)[:2].copy()
        self.slot_index = res.slot_index
        self.claimed_position = own_xy.copy()

        nb_xy = [n.position for n in neighbours]
        res.target = np.array(self.optimizer.step(own_xy, nb_xy, res.goal_point, observation))
        cost = self.optimizer.last_cost
        res.cost = float(cost(res.target)[0])
        res.term_names, res.term_values = cost.term_values(res.target)
        res.heading = self._heading_towards(own_xy, center)

        if obstacles is None:
            obstacles = [NeighbourObstacle(n.name, n.position, None, n.age) for n in neighbours]
        candidate = np.array([res.target[0], res.target[1], self.formation_height])
        filtered = self.safety_filter.filter(candidate, own, obstacles)
        res.filter_reason = filtered.reason
        res.lost_neighbours, res.invalid_neighbours = filtered.lost, filtered.invalid
        if filtered.accepted:
            res.reference = filtered.point
        else:
            hold = self.safety_filter.filter(np.array([own[0], own[1], self.formation_height]), own, obstacles)
            res.reference = hold.point
            res.holding = hold.accepted
        return res
