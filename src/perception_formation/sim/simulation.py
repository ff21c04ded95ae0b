"""The whole simulated fleet without ROS: drones, their MRS-like command answers, cameras, faults, collisions.

The StubSim nodelet only adds the wire: it calls `step()` at the physics rate, publishes what it returns, and
forwards service calls to the command methods here. Everything that decides behaviour is in this module, so
it is unit-tested without a ROS master.
"""

import math

import numpy as np

from perception_formation.sim import control_interface as ci
from perception_formation.sim.flight import CONSTRAINTS, FAILED, LANDED, Multirotor
from perception_formation.sim.localisation import LocalisationError
from perception_formation.sim.renderer import CameraPose, Face

#: Camera mount under the fcu [m] (x forward, z up): the downward RGB-D camera sits a little ahead and below.
CAMERA_OFFSET_FCU = (0.05, 0.0, -0.08)
#: Lowest height [m] of the lens above the ground (a landed drone stands on its legs).
MIN_CAMERA_HEIGHT = 0.1
#: The false-positive object: a square of this edge [m] hanging at this point of the optical frame [m].
FALSE_POSITIVE_SIZE = 0.1
FALSE_POSITIVE_AT = (0.3, 0.2, 1.0)


def false_positive_face(color):
    """The false-positive object of the thesis' field experiment: a square of `color` ([r, g, b] in [0, 1])
    hanging before the lens, fixed in the optical frame."""
    h = 0.5 * FALSE_POSITIVE_SIZE
    x, y, z = FALSE_POSITIVE_AT
    corners = [[x - h, y - h, z], [x + h, y - h, z], [x + h, y + h, z], [x - h, y + h, z]]
    return Face(corners, [255.0 * float(c) for c in color])


class Faults:
    """Injected faults; a drone name of "" disables a fault."""

    def __init__(
        self,
        false_positive_uav="",
        false_positive_color=(1.0, 0.0, 0.0),
        camera_stop_uav="",
        camera_stop_time=0.0,
        drone_fail_uav="",
        drone_fail_time=0.0,
    ):
        self.false_positive_uav = false_positive_uav
        self.false_positive_color = tuple(float(c) for c in false_positive_color)
        self.camera_stop_uav = camera_stop_uav
        self.camera_stop_time = float(camera_stop_time)
        self.drone_fail_uav = drone_fail_uav
        self.drone_fail_time = float(drone_fail_time)


class Localisation:
    """Settings of every drone's localisation error (sim.localisation): sigmas of the constant horizontal offset
    [m], of the drift's random walk [m/sqrt(s)] and of the heading offset [rad]; all 0 = perfect localisation."""

    def __init__(self, offset_sigma=0.0, drift_sigma=0.0, heading_sigma=0.0):
        self.offset_sigma = float(offset_sigma)
        self.drift_sigma = float(drift_sigma)
        self.heading_sigma = float(heading_sigma)

    def for_drone(self, seed, index):
        """The error of drone `index`, from its own stream of `seed` (the other random draws do not move it)."""
        rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, 7919, index])
        return LocalisationError(self.offset_sigma, self.drift_sigma, self.heading_sigma, rng)


class SimDrone:
    """One simulated drone: its body (flown in its estimated frame, as MRS flies it), its localisation error, its
    control-manager logic and its camera schedule."""

    def __init__(self, name, index, body, control, camera_phase, localisation=None):
        self.name = name
        self.index = index
        self.body = body
        self.localisation = localisation if localisation is not None else LocalisationError()
        self.control = control
        self.camera_next = camera_phase
        self.camera_running = True
        self.camera_faces = []

    @property
    def failed(self):
        return self.body.state == FAILED

    def estimated_pose(self):
        """(position, rotation) the drone's estimator reports: odometry and tf."""
        return self.body.true_position(), self.body.true_rotation()

    def true_position(self):
        """Where the drone is in the world (the renderer, collisions, metrics)."""
        return self.localisation.true_position(self.body.true_position())

    def true_rotation(self):
        return self.localisation.true_rotation(self.body.true_rotation())

    def camera_pose(self):
        """The true pose of the camera: a real camera sees from where the drone is, not from where it believes."""
        pose = CameraPose.from_body(self.true_position(), self.true_rotation(), CAMERA_OFFSET_FCU)
        # on the ground the legs keep the lens above the grass (the fcu itself is at ground height then)
        pose.position[2] = max(pose.position[2], MIN_CAMERA_HEIGHT)
        return pose


class Simulation:
    """All drones of uav_names in one world, advanced in fixed physics steps."""

    def __init__(
        self,
        world,
        uav_names,
        profile="1.0",
        constraints="medium",
        physics_rate=100.0,
        camera_rate=30.0,
        faults=None,
        wind_sigma=0.0,
        wind_tau=2.0,
        collision_distance=1.0,
        seed=0,
        localisation=None,
    ):
        if not uav_names or len(set(uav_names)) != len(uav_names):
            raise ValueError("uav_names must be a non-empty list of distinct names, got %r" % (uav_names,))
        if constraints not in CONSTRAINTS:
            raise ValueError("constraints must be one of %s, got %r" % (", ".join(CONSTRAINTS), constraints))
        if not (physics_rate > 0 and camera_rate > 0 and camera_rate <= physics_rate):
            raise ValueError("need 0 < camera_rate <= physics_rate, got %r, %r" % (camera_rate, physics_rate))
        self.faults = faults if faults is not None else Faults()
        for field in ("false_positive_uav", "camera_stop_uav", "drone_fail_uav"):
            value = getattr(self.faults, field)
            if value and value not in uav_names:
                raise ValueError("fault %s = %r is not one of uav_names %r" % (field, value, uav_names))
        self.world = world
        self.dt = 1.0 / physics_rate
        self.camera_period = 1.0 / camera_rate
        self.collision_distance = float(collision_distance)
        self.time = 0.0
        self.steps = 0
        rng = np.random.default_rng(seed)
        self.localisation = localisation if localisation is not None else Localisation()
        self.drones = []
        for i, name in enumerate(uav_names):
            error = self.localisation.for_drone(seed, i)
            # the drone stands on its true spawn; its estimator (and so its control frame) puts it elsewhere
            spawn = error.estimated_position(world.spawn_for(i))
            body = Multirotor(
                spawn, CONSTRAINTS[constraints], wind_sigma, wind_tau, np.random.default_rng(rng.integers(1 << 31))
            )
            control = ci.ControlInterface(name, profile, world.safety_area, spawn)
            # staggered phases: the cameras of different drones render in different physics steps
            phase = self.camera_period * (i / float(len(uav_names)))
            self.drones.append(SimDrone(name, i, body, control, phase, error))
        self.by_name = {d.name: d for d in self.drones}
        if self.faults.false_positive_uav:
            self.by_name[self.faults.false_positive_uav].camera_faces.append(
                false_positive_face(self.faults.false_positive_color)
            )
        self._colliding = set()

    # -- time ----------------------------------------------------------------------------------------------------
    def step(self):
        """Advance one physics step; returns the collisions that started in it as (uav_a, uav_b, distance)."""
        self.time = (self.steps + 1) * self.dt
        self.steps += 1
        f = self.faults
        if f.drone_fail_uav and self.time >= f.drone_fail_time:
            drone = self.by_name[f.drone_fail_uav]
            if not drone.failed:
                drone.body.fail()
                drone.camera_running = False
        if f.camera_stop_uav and self.time >= f.camera_stop_time:
            self.by_name[f.camera_stop_uav].camera_running = False
        for drone in self.drones:
            drone.body.step(self.dt)
            drone.localisation.step(self.dt)
        return self._collisions()

    def _collisions(self):
        started = []
        airborne = [d for d in self.drones if d.body.state != LANDED and not d.failed]
        now = set()
        for i, a in enumerate(airborne):
            pa = a.true_position()
            for b in airborne[i + 1 :]:
                dist = float(np.linalg.norm(pa - b.true_position()))
                if dist < self.collision_distance:
                    pair = (a.name, b.name)
                    now.add(pair)
                    if pair not in self._colliding:
                        started.append((a.name, b.name, dist))
        self._colliding = now
        return started

    def due_cameras(self):
        """Drones whose camera frame is due at the current time (each is rescheduled; late frames are dropped)."""
        due = []
        eps = 1e-9
        for drone in self.drones:
            if self.time + eps >= drone.camera_next:
                drone.camera_next += self.camera_period
                if drone.camera_next < self.time:
                    missed = math.ceil((self.time - drone.camera_next) / self.camera_period)
                    drone.camera_next += missed * self.camera_period
                if drone.camera_running:
                    due.append(drone)
        return due

    # -- commands (MRS control manager and UAV manager) ----------------------------------------------------------
    def reference(self, name, frame_id, point, heading):
        """control_manager/reference: (success, message)."""
        drone = self.by_name[name]
        body = drone.body
        ok, msg, goal, goal_heading = drone.control.set_reference(
            body.state, frame_id, point, heading, body.position, body.heading
        )
        if ok:
            body.set_reference(goal, goal_heading)
        return drone.control.answered(ok, msg)

    def goto(self, name, goal):
        """control_manager/goto: [x, y, z, heading] in the control frame."""
        return self.reference(name, "", goal[:3], goal[3])

    def goto_relative(self, name, offset):
        """control_manager/goto_relative: [dx, dy, dz, dheading] added to the last tracker command."""
        drone = self.by_name[name]
        body = drone.body
        ok, msg, goal, goal_heading = drone.control.goto_relative(
            body.state, offset, body.position, body.heading, body.heading
        )
        if ok:
            body.set_reference(goal, goal_heading)
        return drone.control.answered(ok, msg)

    def hover(self, name):
        """control_manager/hover: stop at the current tracker position; (success, message)."""
        body = self.by_name[name].body
        ok, msg, goal, heading = self.by_name[name].control.hover(body.state, body.position, body.heading)
        if ok:
            body.set_reference(goal, heading)
        return self.by_name[name].control.answered(ok, msg)

    def switch_tracker(self, name, tracker):
        """control_manager/switch_tracker: (success, message)."""
        control = self.by_name[name].control
        return control.answered(*control.switch_tracker(self.by_name[name].body.state, tracker))

    def control_status(self, name):
        """What drone `name`'s control_manager/diagnostics says now (control_interface.ControlStatus), or None for
        a failed drone, whose autopilot is silent."""
        drone = self.by_name[name]
        if drone.failed:
            return None
        body = drone.body
        moving = float(np.linalg.norm(body.goal - body.position)) > 0.05 or float(np.linalg.norm(body.velocity)) > 0.05
        return drone.control.status(body.state, moving)

    def takeoff(self, name):
        body = self.by_name[name].body
        ok, msg = ci.takeoff_answer(body.state)
        if ok:
            body.takeoff()
        return self.by_name[name].control.answered(ok, msg)

    def land(self, name):
        body = self.by_name[name].body
        ok, msg = ci.land_answer(body.state)
        if ok:
            body.land()
        return self.by_name[name].control.answered(ok, msg)
