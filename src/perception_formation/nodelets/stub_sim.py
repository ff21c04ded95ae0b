"""StubSim: one global node that stands in for the MRS UAV System, Gazebo and a downward RealSense per drone.

Thin glue around `perception_formation.sim.simulation.Simulation`: one thread runs the physics in fixed steps
driven by the wall clock at the requested real-time factor (0: free-running, as fast as the machine allows,
optionally in lockstep with the drones' perception and control: nodelets.camera_lockstep, control_lockstep) and
publishes /clock, odometry, tf and the cameras; rospy's service threads answer the MRS control-manager and
UAV-manager calls at once. A camera frame is rendered here, or, with camera/in_drone_managers, only its true pose
is sent to the drone's own manager, which renders it (nodelets.sim_camera). The truth for tools and RViz:
nodelets.sim_truth; the MRS command services: nodelets.sim_control.
"""

import json
import threading
import time

import rosgraph.names
import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Header, String
from tf2_msgs.msg import TFMessage

from perception_formation import mrs_profile
from perception_formation.nodelets.base import Component, ParamError
from perception_formation.nodelets.camera_lockstep import CameraLockstep
from perception_formation.nodelets.control_lockstep import ControlLockstep
from perception_formation.nodelets.sim_camera import (
    CameraSettings,
    CameraWire,
    camera_pose_topic,
    load_world_param,
    optical_frame,
)
from perception_formation.nodelets.sim_control import DIAGNOSTICS_RATE, DiagnosticsWire, advertise_control
from perception_formation.nodelets.sim_truth import SimTruth, quaternion
from perception_formation.sim.flight import CONSTRAINTS
from perception_formation.sim.simulation import Faults, Localisation, Simulation

PHYSICS_RATE = 100.0
SLOW_ODOM_RATE = 2.0
GROUND_TRUTH_RATE = 20.0
MARKER_RATE = 5.0
#: Wall seconds over which the achieved real-time factor is measured and published.
RTF_WINDOW = 2.0
#: Physics steps run at most per loop pass; beyond that the simulation lags rather than bursts.
MAX_STEPS_PER_PASS = 10


def _is_color(value):
    return (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(c, (int, float)) and not isinstance(c, bool) and 0.0 <= c <= 1.0 for c in value)
    )


#: queue_size of the 100 Hz streams (/clock, /tf, odometry): None publishes synchronously, written to each
#: subscriber's socket in the simulator's loop. A queued publisher wakes one writer thread per subscriber and
#: message (about ten subscribe to /clock), which was most of the simulator's publishing cost; a subscriber that
#: stops reading without closing its socket would block the loop only once the kernel's socket buffer is full.
STREAM_QUEUE = None


class _DroneWire:
    """Publishers and frame names of one drone; its camera either renders here or in the drone's manager."""

    def __init__(self, name, origin_frame, profile, sensor=None, simulator=None):
        self.name = name
        self.origin_frame = origin_frame
        self.fcu_frame = name + "/fcu"
        self.optical_frame = optical_frame(name)
        topics = mrs_profile.profile(profile)
        self.odom_pub = rospy.Publisher("/%s/%s" % (name, topics.odometry_topic), Odometry, queue_size=STREAM_QUEUE)
        self.slow_odom_pub = (
            rospy.Publisher("/%s/%s" % (name, topics.slow_odometry_topic), Odometry, queue_size=10)
            if topics.slow_odometry_topic
            else None
        )
        self.camera = CameraWire(name, sensor) if sensor is not None else None
        self.camera_pose_pub = (
            rospy.Publisher(camera_pose_topic(simulator, name), PoseStamped, queue_size=2) if simulator else None
        )


class StubSim(Component):
    """Simulates every drone of uav_names: MRS control interface, flight, odometry, tf, RGB-D cameras."""

    default_name = "stub_sim"

    def initialize(self):
        uav_names = self.load_uav_names()
        self.world = load_world_param(self)
        if len(self.world.spawns) < len(uav_names):
            raise ParamError(
                "parameter %s: world %s has %d spawns for %d drones"
                % (self.private("world"), self.world.name, len(self.world.spawns), len(uav_names))
            )
        profile = self.param(
            "mrs_profile",
            "1.0",
            kind=(str, float),
            check=lambda v: "%s" % v in mrs_profile.PROFILES,
            why="one of %s" % ", ".join(mrs_profile.NAMES),
        )
        profile = "%s" % profile  # an unquoted 1.5 in a launch file arrives as a float
        self.rtf = self.param(
            "real_time_factor",
            1.0,
            kind=float,
            check=lambda v: v == 0.0 or 0.01 <= v <= 100.0,
            why="in [0.01, 100], or 0: free-running, as fast as the machine allows",
        )
        self.lockstep = self.param("lockstep", False, kind=bool)
        lockstep_topic = self.param(
            "lockstep_topic",
            "blob_det/detections",
            kind=str,
            check=lambda v: rosgraph.names.is_legal_name(v) and v not in ("", "/") and not v.startswith("~"),
            why="a topic name in each drone's namespace (not private)",
        )
        control_topic = self.param(
            "lockstep_control_topic",
            "motion_optimizer/claim",
            kind=str,
            check=lambda v: v == "" or (rosgraph.names.is_legal_name(v) and not v.startswith("~")),
            why="'' (off) or a topic name in each drone's namespace (not private)",
        )
        self.lockstep_timeout = self.param(
            "lockstep_timeout", 0.5, kind=float, check=lambda v: 0.0 < v <= 10.0, why="in (0, 10] wall seconds"
        )
        if self.lockstep and self.rtf != 0.0:
            raise ParamError(
                "parameter %s needs %s = 0 (free-running)"
                % (self.private("lockstep"), self.private("real_time_factor"))
            )
        self.publish_clock = self.param("publish_clock", True, kind=bool)
        if not self.publish_clock and self.rtf != 1.0:
            raise ParamError(
                "parameter %s must be 1.0 when publish_clock is false (stamps follow the wall clock)"
                % self.private("real_time_factor")
            )
        constraints = self.param(
            "constraints",
            "medium",
            kind=str,
            check=lambda v: v in CONSTRAINTS,
            why="one of %s" % ", ".join(CONSTRAINTS),
        )
        camera = CameraSettings(self, max_rate=PHYSICS_RATE)
        self.cameras_in_managers = self.param("camera/in_drone_managers", False, kind=bool)
        nonneg = dict(kind=float, check=lambda v: v >= 0.0, why=">= 0")
        wind_sigma = self.param("wind/sigma", 0.0, **nonneg)
        wind_tau = self.param("wind/tau", 2.0, kind=float, check=lambda v: v > 0.0, why="> 0 s")
        collision = self.param("collision_distance", 1.0, kind=float, check=lambda v: v > 0.0, why="> 0 m")
        in_fleet = dict(kind=str, check=lambda v: v == "" or v in uav_names, why="'' or one of uav_names")
        faults = Faults(
            false_positive_uav=self.param("fault/false_positive_uav", "", **in_fleet),
            false_positive_color=self.param(
                "fault/false_positive_color", [1.0, 0.0, 0.0], kind=list, check=_is_color, why="[r, g, b] in [0, 1]"
            ),
            camera_stop_uav=self.param("fault/camera_stop_uav", "", **in_fleet),
            camera_stop_time=self.param("fault/camera_stop_time", 0.0, **nonneg),
            drone_fail_uav=self.param("fault/drone_fail_uav", "", **in_fleet),
            drone_fail_time=self.param("fault/drone_fail_time", 0.0, **nonneg),
        )
        localisation = Localisation(
            offset_sigma=self.param("localisation/offset_sigma", 0.0, **nonneg),
            drift_sigma=self.param("localisation/drift_sigma", 0.0, **nonneg),
            heading_sigma=self.param(
                "localisation/heading_sigma", 0.0, kind=float, check=lambda v: 0.0 <= v <= 0.785398, why="in [0, pi/4]"
            ),
        )
        self.autostart = self.param("autostart", False, kind=bool)
        self.lockstep_cameras = (
            CameraLockstep(uav_names, lockstep_topic, self.lockstep_timeout) if self.lockstep else None
        )
        self.lockstep_control = (
            ControlLockstep(uav_names, control_topic, self.lockstep_timeout)
            if self.lockstep and control_topic
            else None
        )
        seed = self.param("seed", 0, kind=int)

        # the sensor model serves the markers' footprints; the renderer only when the cameras render here
        self.sensor, self.renderer = camera.renderer(self.world, seed) if not self.cameras_in_managers else (None, None)
        if self.sensor is None:
            self.sensor = camera.sensor_model()
        self.sim = Simulation(
            self.world,
            uav_names,
            profile,
            constraints,
            PHYSICS_RATE,
            camera.rate,
            faults,
            wind_sigma,
            wind_tau,
            collision,
            seed,
            localisation,
        )
        self.origin_frame = mrs_profile.profile(profile).world_frame
        self.wires = {
            n: _DroneWire(
                n,
                mrs_profile.world_frame(n, profile),
                profile,
                sensor=None if self.cameras_in_managers else self.sensor,
                simulator=self.name if self.cameras_in_managers else None,
            )
            for n in uav_names
        }

        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=STREAM_QUEUE) if self.publish_clock else None
        if self.publish_clock and not rospy.get_param("/use_sim_time", False):
            rospy.logwarn(
                "[%s] publishing /clock but /use_sim_time is not true: other nodes will use wall time" % self.name
            )
        self.rtf_pub = rospy.Publisher(self.private("real_time_factor"), Float64, queue_size=1)
        self.collision_pub = rospy.Publisher(self.private("collisions"), String, queue_size=10)
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=STREAM_QUEUE)
        self.stamp_base = 0.0 if self.publish_clock else rospy.get_time()
        self.truth = SimTruth(self.private, self.sim, self.world, self.sensor, self.origin_frame, self.wires)
        self.truth.publish_world(self._stamp(0.0))
        self.diagnostics = [DiagnosticsWire(self, n) for n in uav_names]
        self._services, self._subscribers = [], []
        for name in uav_names:
            services, subscriber = advertise_control(self, name)
            self._services += services
            self._subscribers.append(subscriber)
        self.wall_base = None  # set when the loop starts
        self._running = True
        self._thread = threading.Thread(target=self._run, name="stub_sim_loop", daemon=True)
        self.is_initialized = True
        if self.autostart:
            for name in uav_names:
                self.sim.takeoff(name)
        self._thread.start()

    def shutdown(self):
        self._running = False

    # -- the loop ------------------------------------------------------------------------------------------------
    def _stamp(self, sim_time):
        return rospy.Time.from_sec(self.stamp_base + sim_time)

    def _run(self):
        try:
            self._loop()
        except rospy.ROSException:
            # a publisher closed by rospy's shutdown under the running loop: the loop ends with the node
            if not rospy.core.is_shutdown_requested():
                raise

    def _loop(self):
        """Fixed physics steps paced by the wall clock at the real-time factor (or free-running); cameras when due."""
        self.wall_base = time.monotonic()
        sim_base = 0.0
        rtf_wall, rtf_sim = self.wall_base, 0.0
        dt = self.sim.dt
        free = self.rtf == 0.0
        while self._running and not rospy.is_shutdown():
            now = time.monotonic()
            target = self.sim.time + dt * MAX_STEPS_PER_PASS if free else sim_base + (now - self.wall_base) * self.rtf
            steps = 0
            while self.sim.time + dt <= target + 1e-9 and steps < MAX_STEPS_PER_PASS:
                if self.lockstep_control is not None:
                    self.lockstep_control.wait(self.stamp_base + self.sim.time + dt, dt, self._failed_drones())
                self._physics_step()
                # every frame is rendered at its own simulated time: when the machine is slow, the clock slows
                # down (and says so), the cameras keep their rate in simulated time
                for drone in self._due_cameras():
                    if self.lockstep_cameras is not None:
                        self.lockstep_cameras.wait(drone.name)
                    self._publish_camera(drone)
                steps += 1
            if not free and steps == MAX_STEPS_PER_PASS and self.sim.time + dt <= target:
                # cannot keep up: drop the backlog instead of bursting
                self.wall_base, sim_base = time.monotonic(), self.sim.time
            now = time.monotonic()
            if now - rtf_wall >= RTF_WINDOW:
                achieved = (self.sim.time - rtf_sim) / (now - rtf_wall)
                self.rtf_pub.publish(Float64(data=achieved))
                if not free and achieved < 0.9 * self.rtf and rtf_sim > 0.0:  # the first window holds the start-up
                    rospy.logwarn_throttle(
                        10.0,
                        "[%s] cannot keep up: real-time factor %.2f of %.2f requested"
                        % (self.name, achieved, self.rtf),
                    )
                rtf_wall, rtf_sim = now, self.sim.time
            if free:
                continue
            wait = (self.sim.time + dt - sim_base) / self.rtf - (time.monotonic() - self.wall_base)
            if wait > 0:
                time.sleep(wait)

    def _failed_drones(self):
        with self.lock:
            return {d.name for d in self.sim.drones if d.failed}

    def _due_cameras(self):
        with self.lock:
            return self.sim.due_cameras()

    def _physics_step(self):
        with self.lock:
            collisions = self.sim.step()
            sim_time = self.sim.time
            # odometry and tf: what each drone's estimator says; the truth only to the truth topics (metrics, RViz)
            estimated = [
                (d, *d.estimated_pose(), d.body.true_velocity(), d.body.heading_rate, d.failed) for d in self.sim.drones
            ]
            truth = [
                (d, d.true_position(), d.true_rotation(), d.body.true_velocity(), d.body.heading_rate, d.failed)
                for d in self.sim.drones
            ]
            diagnostics_due = self.sim.steps % int(round(PHYSICS_RATE / DIAGNOSTICS_RATE)) == 0
            statuses = [self.sim.control_status(w.name) for w in self.diagnostics] if diagnostics_due else ()
        stamp = self._stamp(sim_time)
        for wire, status in zip(self.diagnostics, statuses):
            wire.publish(stamp, status)
        self._publish_clock(stamp)
        self._publish_tf(stamp, self._publish_odometry(stamp, estimated))
        if self.sim.steps % int(round(PHYSICS_RATE / GROUND_TRUTH_RATE)) == 0:
            self.truth.publish_poses(stamp, truth)
        markers_due = self.sim.steps % int(round(PHYSICS_RATE / MARKER_RATE)) == 0
        if markers_due and self.truth.markers_pub.get_num_connections() > 0:
            self.truth.publish_markers(stamp, self.lock)
        for a, b, dist in collisions:
            rospy.logwarn(
                "[%s] collision: %s and %s are %.2f m apart (threshold %.2f m)"
                % (self.name, a, b, dist, self.sim.collision_distance)
            )
            self.collision_pub.publish(String(data=json.dumps({"time": sim_time, "uavs": [a, b], "distance": dist})))

    def _publish_clock(self, stamp):
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=stamp))

    def _publish_odometry(self, stamp, states):
        """Every live drone's odometry (its estimator's output, localisation error included); returns its poses."""
        poses = []
        slow = self.sim.steps % int(round(PHYSICS_RATE / SLOW_ODOM_RATE)) == 0
        for drone, pos, rot, vel, yaw_rate, failed in states:
            if failed:
                continue  # a dead drone's estimator and autopilot are silent
            wire = self.wires[drone.name]
            odom = Odometry()
            odom.header.stamp = stamp
            odom.header.frame_id = wire.origin_frame
            odom.child_frame_id = wire.fcu_frame
            p = odom.pose.pose
            p.position.x, p.position.y, p.position.z = pos
            p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = quaternion(rot)
            body_vel = rot.T @ vel
            odom.twist.twist.linear.x, odom.twist.twist.linear.y, odom.twist.twist.linear.z = body_vel
            odom.twist.twist.angular.z = yaw_rate
            wire.odom_pub.publish(odom)
            if slow and wire.slow_odom_pub is not None:
                wire.slow_odom_pub.publish(odom)
            poses.append((wire, p))
        return poses

    def _publish_tf(self, stamp, poses):
        transforms = []
        for wire, pose in poses:
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = wire.origin_frame
            t.child_frame_id = wire.fcu_frame
            t.transform.translation.x = pose.position.x
            t.transform.translation.y = pose.position.y
            t.transform.translation.z = pose.position.z
            t.transform.rotation = pose.orientation
            transforms.append(t)
        if transforms:
            self.tf_pub.publish(TFMessage(transforms=transforms))

    def _publish_camera(self, drone):
        """Render the frame here, or send its true pose to the camera in the drone's manager (sim_camera)."""
        with self.lock:
            pose = drone.camera_pose()
            sim_time = self.sim.time
        stamp = self._stamp(sim_time)
        wire = self.wires[drone.name]
        if wire.camera is not None and not wire.camera.images_wanted():
            wire.camera.publish_info(Header(stamp=stamp, frame_id=wire.optical_frame))
            return
        if wire.camera is not None:
            rgb, depth = self.renderer.render(pose, camera_faces=drone.camera_faces)
            wire.camera.publish(rgb, depth, stamp)
        else:
            msg = PoseStamped()
            msg.header.stamp = stamp
            msg.header.frame_id = wire.origin_frame
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in pose.position)
            q = msg.pose.orientation
            q.x, q.y, q.z, q.w = quaternion(pose.rotation)
            wire.camera_pose_pub.publish(msg)
        if self.lockstep_cameras is not None:
            self.lockstep_cameras.frame_sent(drone.name, stamp.to_sec())
