"""Multirotor flight as the MRS stack delivers it: a point mass following its reference within constraints.

The MRS MpcTracker moves the setpoint towards the latest reference within the active dynamic constraints
(horizontal and vertical speed and acceleration limits, heading rate) and the controller follows it closely, so
a well-tuned drone behaves like a point mass with a time-optimal, acceleration-limited approach. The body tilts
with the horizontal acceleration (thrust vector = a + g), and the downward camera tilts with it. An optional
wind-like disturbance (Ornstein-Uhlenbeck position error, as a real controller leaves under gusts) can be added.

Life cycle as the MRS UAV manager: LANDED (NullTracker) -> takeoff -> TAKING_OFF (LandoffTracker, climbs to
2.5 m above the spawn) -> FLYING (MpcTracker) -> land -> LANDING -> LANDED. FAILED is a dead drone that fell.
"""

import math

import numpy as np

GRAVITY = 9.81
TAKEOFF_HEIGHT = 2.5
#: LandoffTracker vertical speed [m/s] and acceleration [m/s^2] for takeoff and landing.
LANDOFF_SPEED = 1.0
LANDOFF_ACCELERATION = 1.0
#: Largest tilt [rad] the body takes (MRS default attitude constraint is about 0.5 rad).
MAX_TILT = 0.5
#: Gain [1/s] of the final linear approach, so the time-optimal law settles without chattering.
APPROACH_GAIN = 5.0

LANDED, TAKING_OFF, FLYING, LANDING, FAILED = "LANDED", "TAKING_OFF", "FLYING", "LANDING", "FAILED"


class Constraints:
    """Dynamic constraints of one MRS constraint set."""

    def __init__(self, name, h_speed, h_acc, v_speed_up, v_acc_up, v_speed_down, v_acc_down, heading_rate):
        self.name = name
        self.h_speed, self.h_acc = float(h_speed), float(h_acc)
        self.v_speed_up, self.v_acc_up = float(v_speed_up), float(v_acc_up)
        self.v_speed_down, self.v_acc_down = float(v_speed_down), float(v_acc_down)
        self.heading_rate = float(heading_rate)


#: The named sets of the MRS constraint manager (values like its default config).
CONSTRAINTS = {
    "slow": Constraints("slow", 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5),
    "medium": Constraints("medium", 2.0, 2.0, 1.5, 1.0, 1.0, 1.0, 1.0),
    "fast": Constraints("fast", 4.0, 3.0, 2.0, 2.0, 1.5, 1.5, 2.0),
}


def profile_time(distance, speed, acc):
    """Time [s] of a rest-to-rest trapezoidal (or triangular) profile over `distance`."""
    distance = abs(distance)
    if distance <= 0.0:
        return 0.0
    if distance >= speed * speed / acc:
        return distance / speed + speed / acc
    return 2.0 * math.sqrt(distance / acc)


def predicted_travel_time(start, goal, constraints):
    """Time [s] the tracker needs to bring a hovering drone from `start` to `goal` (x, y, z) at rest."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    horizontal = profile_time(np.linalg.norm(goal[:2] - start[:2]), constraints.h_speed, constraints.h_acc)
    dz = goal[2] - start[2]
    if dz >= 0:
        vertical = profile_time(dz, constraints.v_speed_up, constraints.v_acc_up)
    else:
        vertical = profile_time(dz, constraints.v_speed_down, constraints.v_acc_down)
    return max(horizontal, vertical)


def wrap_angle(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _approach_speed(distance, speed, acc):
    """Speed towards the goal of the time-optimal law: full speed, braking parabola, then a linear settle."""
    return min(speed, math.sqrt(2.0 * acc * distance), APPROACH_GAIN * distance)


def rotation_from_tilt(thrust_dir, heading):
    """Body rotation (3x3, body to world) with z along the thrust and heading = atan2 of body x's XY projection."""
    tx, ty, tz = (float(v) for v in thrust_dir)
    n = math.sqrt(tx * tx + ty * ty + tz * tz)
    zx, zy, zz = tx / n, ty / n, tz / n
    cx, cy = math.cos(heading), math.sin(heading)
    # y_b = z_b x x_c (x_c = (cx, cy, 0)), normalised; x_b = y_b x z_b
    yx, yy, yz = -zz * cy, zz * cx, zx * cy - zy * cx
    n = math.sqrt(yx * yx + yy * yy + yz * yz)
    yx, yy, yz = yx / n, yy / n, yz / n
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    return np.array([[xx, yx, zx], [xy, yy, zy], [xz, yz, zz]])


class Multirotor:
    """One simulated drone: state, reference and the MRS-like life cycle."""

    def __init__(self, spawn, constraints, wind_sigma=0.0, wind_tau=2.0, rng=None):
        self.spawn = np.array(spawn, dtype=float)
        self.constraints = constraints
        self.position = self.spawn.copy()  # tracker (setpoint) position
        self.velocity = np.zeros(3)
        self.acceleration = np.zeros(3)
        self.heading = 0.0
        self.heading_rate = 0.0
        self.state = LANDED
        self.goal = self.spawn.copy()
        self.goal_heading = 0.0
        self.wind_sigma = float(wind_sigma)
        self.wind_tau = float(wind_tau)
        self.wind_offset = np.zeros(3)
        self.wind_velocity = np.zeros(3)
        self.rng = rng if rng is not None else np.random.default_rng(0)

    # -- commands ------------------------------------------------------------------------------------------------
    @property
    def flying(self):
        return self.state == FLYING

    def takeoff(self):
        """Start the climb to TAKEOFF_HEIGHT above the spawn; False when not landed."""
        if self.state != LANDED:
            return False
        self.state = TAKING_OFF
        self.goal = np.array([self.position[0], self.position[1], self.spawn[2] + TAKEOFF_HEIGHT])
        self.goal_heading = self.heading
        return True

    def land(self):
        """Start descending to the ground; False when not flying."""
        if self.state != FLYING:
            return False
        self.state = LANDING
        self.goal = np.array([self.position[0], self.position[1], self.spawn[2]])
        return True

    def set_reference(self, point, heading):
        """Make (x, y, z, heading) the tracker's goal (only while flying: the caller has checked)."""
        self.goal = np.array(point, dtype=float)
        self.goal_heading = wrap_angle(float(heading))

    def fail(self):
        """The drone dies: motors off, it falls to the ground and stays there."""
        self.state = FAILED

    # -- dynamics --------------------------------------------------------------------------------------------------
    def step(self, dt):
        """Advance by dt seconds."""
        if self.state == LANDED:
            self.velocity[:] = 0.0
            self.acceleration[:] = 0.0
            self.heading_rate = 0.0
            return
        if self.state == FAILED:
            self._fall(dt)
            return
        if self.state in (TAKING_OFF, LANDING):
            h_speed = h_acc = 0.5
            v_up = v_down = LANDOFF_SPEED
            a_up = a_down = LANDOFF_ACCELERATION
        else:
            c = self.constraints
            h_speed, h_acc = c.h_speed, c.h_acc
            v_up, a_up, v_down, a_down = c.v_speed_up, c.v_acc_up, c.v_speed_down, c.v_acc_down
        new_v = self.velocity.copy()
        # horizontal: a 2D time-optimal approach along the line to the goal
        delta = self.goal[:2] - self.position[:2]
        dist = float(np.linalg.norm(delta))
        v_des = delta / dist * _approach_speed(dist, h_speed, h_acc) if dist > 1e-9 else np.zeros(2)
        dv = v_des - self.velocity[:2]
        norm = float(np.linalg.norm(dv))
        if norm > h_acc * dt:
            dv *= h_acc * dt / norm
        new_v[:2] = self.velocity[:2] + dv
        # vertical: its own limits, different up and down
        dz = self.goal[2] - self.position[2]
        # ascending and descending limits, as the MRS constraints name them: they hold for the whole climb
        # (or descent) towards the goal, speeding up and braking alike
        if dz >= 0:
            vz_des, acc_z = _approach_speed(dz, v_up, a_up), a_up
        else:
            vz_des, acc_z = -_approach_speed(-dz, v_down, a_down), a_down
        new_v[2] = self.velocity[2] + max(-acc_z * dt, min(acc_z * dt, vz_des - self.velocity[2]))
        self.acceleration = (new_v - self.velocity) / dt
        self.position += 0.5 * (self.velocity + new_v) * dt
        self.velocity = new_v
        # heading with a rate limit
        err = wrap_angle(self.goal_heading - self.heading)
        max_step = self.constraints.heading_rate * dt
        step = max(-max_step, min(max_step, err))
        self.heading = wrap_angle(self.heading + step)
        self.heading_rate = step / dt
        self._wind(dt)
        if self.state == TAKING_OFF and abs(self.goal[2] - self.position[2]) < 0.02 and abs(self.velocity[2]) < 0.05:
            self.state = FLYING
        elif self.state == LANDING and self.position[2] - self.spawn[2] < 0.02:
            self.position[2] = self.spawn[2]
            self.velocity[:] = 0.0
            self.wind_offset[:] = 0.0
            self.wind_velocity[:] = 0.0
            self.state = LANDED

    def _wind(self, dt):
        if self.wind_sigma <= 0.0 or self.state != FLYING:
            return
        # Ornstein-Uhlenbeck position error with stationary std wind_sigma and correlation time wind_tau
        decay = math.exp(-dt / self.wind_tau)
        noise = self.rng.standard_normal(3) * self.wind_sigma * math.sqrt(1.0 - decay * decay)
        noise[2] *= 0.3
        new_offset = self.wind_offset * decay + noise
        new_velocity = (new_offset - self.wind_offset) / dt
        self.wind_offset = new_offset
        self.wind_velocity = 0.9 * self.wind_velocity + 0.1 * new_velocity

    def _fall(self, dt):
        ground = self.spawn[2]
        if self.position[2] <= ground:
            self.position[2] = ground
            self.velocity[:] = 0.0
            self.acceleration[:] = 0.0
            return
        self.acceleration = np.array([0.0, 0.0, -GRAVITY])
        self.velocity += self.acceleration * dt
        self.position += self.velocity * dt
        if self.position[2] <= ground:
            self.position[2] = ground
            self.velocity[:] = 0.0

    # -- the true state ------------------------------------------------------------------------------------------
    def true_position(self):
        """Where the body is (tracker position plus the wind-like error)."""
        return self.position + self.wind_offset

    def true_velocity(self):
        return self.velocity + self.wind_velocity

    def true_rotation(self):
        """Body-to-world rotation including the tilt from the commanded acceleration."""
        if self.state == FAILED or self.state == LANDED:
            thrust = np.array([0.0, 0.0, 1.0])
        else:
            thrust = np.array([self.acceleration[0], self.acceleration[1], GRAVITY + self.acceleration[2]])
            horiz = math.hypot(thrust[0], thrust[1])
            if thrust[2] <= 0.1:
                thrust[2] = 0.1
            if horiz > math.tan(MAX_TILT) * thrust[2]:
                thrust[:2] *= math.tan(MAX_TILT) * thrust[2] / horiz
        return rotation_from_tilt(thrust, self.heading)
