"""The mission: take off, search, find the objects, form the formation around them, hold it, land, report.

Automates the thesis' operating procedure (§5.2.2) for any number of drones: take off all drones, record the
centroid of their positions, switch motion on, search on an automatic circle widened step by step, switch to form
formation once the fused estimate is stable, wait until every drone holds its slot, hold, land. Every phase has a
timeout; progress is printed; everything is recorded into a rosbag from which the report is generated.

By default it starts its own roscore, stub simulator and drone stacks (simulation.launch) on a free port; with
--attach it drives an already running system (the rostest and tmux sessions do that).
"""

import argparse
import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np

from perception_formation import mrs_profile
from perception_formation.sim.world import load_world, resolve_world_path

PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
WORLDS_DIR = os.path.join(PACKAGE_DIR, "config", "worlds")

PHASES = ("wait", "takeoff", "search", "form_formation", "hold", "land", "done")


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="mission", description=__doc__.splitlines()[0])
    parser.add_argument("--uavs", nargs="+", default=["uav1", "uav2", "uav3"], help="drone names (any number)")
    parser.add_argument("--world", default="grass_plane_color_boxes", help="world name or YAML path")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rtf", type=float, default=1.0, help="real-time factor of the simulation")
    parser.add_argument("--duration", type=float, default=600.0, help="maximum simulated mission time [s]")
    parser.add_argument(
        "--search-radius",
        type=float,
        default=6.0,
        help="largest radius [m] of the searching circle before the search gives up",
    )
    parser.add_argument("--initial-search-radius", type=float, default=2.0)
    parser.add_argument("--search-step", type=float, default=2.0, help="[m] widening of the circle per lap")
    parser.add_argument(
        "--centroid-lap-radius", type=float, default=4.0, help="[m] radius of the final laps around the fused centroid"
    )
    parser.add_argument(
        "--search-speed",
        type=float,
        default=0.444,
        help="[m/s] of the searching circle's virtual point when the mission starts the system "
        "(0.444: the thesis' field experiments; the optimiser's own default is 0.222)",
    )
    parser.add_argument("--hold", type=float, default=20.0, help="time [s] the formation is held before landing")
    parser.add_argument("--formation-timeout", type=float, default=60.0)
    parser.add_argument("--slot-tolerance", type=float, default=0.5, help="[m] a drone within this holds its slot")
    parser.add_argument("--out", default=os.path.join(os.getcwd(), "output", "mission"))
    parser.add_argument("--attach", action="store_true", help="drive a running system instead of starting one")
    parser.add_argument("--mrs-profile", default=mrs_profile.DEFAULT, choices=mrs_profile.NAMES)
    parser.add_argument("--false-positive", metavar="UAV", help="fault: a coloured object hangs before UAV's camera")
    parser.add_argument("--camera-stop", metavar="UAV:T", help="fault: UAV's camera stops publishing at sim time T")
    parser.add_argument("--drone-fail", metavar="UAV:T", help="fault: UAV fails (stops responding) at sim time T")
    parser.add_argument("--no-report", action="store_true")
    args = parser.parse_args(argv)
    if len(set(args.uavs)) != len(args.uavs) or not args.uavs:
        parser.error("--uavs must list distinct drone names")
    if not args.search_speed > 0:
        parser.error("--search-speed must be > 0")
    if not args.centroid_lap_radius >= 1.0:
        parser.error("--centroid-lap-radius must be >= 1")
    if not args.search_step > 0:
        parser.error("--search-step must be > 0")
    if not (args.rtf > 0 and math.isfinite(args.rtf)):
        parser.error("--rtf must be > 0")
    if args.search_radius < args.initial_search_radius or args.initial_search_radius < 1.0:
        parser.error("--search-radius must be >= --initial-search-radius >= 1")
    for option in ("camera_stop", "drone_fail"):
        value = getattr(args, option)
        if value is not None:
            uav, _, t = value.partition(":")
            try:
                setattr(args, option, (uav, float(t)))
            except ValueError:
                parser.error("--%s takes UAV:T, got %r" % (option.replace("_", "-"), value))
            if uav not in args.uavs:
                parser.error("--%s names %r, which is not in --uavs" % (option.replace("_", "-"), uav))
    if args.false_positive is not None and args.false_positive not in args.uavs:
        parser.error("--false-positive names %r, which is not in --uavs" % args.false_positive)
    return args


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def sim_fault_params(args):
    """Stub-simulator fault parameters for the command-line fault options."""
    params = {}
    if args.false_positive:
        params["fault/false_positive_uav"] = args.false_positive
    if args.camera_stop:
        params["fault/camera_stop_uav"], params["fault/camera_stop_time"] = args.camera_stop
    if args.drone_fail:
        params["fault/drone_fail_uav"], params["fault/drone_fail_time"] = args.drone_fail
    return params


class SystemLauncher:
    """Starts roscore + simulation.launch on a free port in its own process group, and stops it."""

    def __init__(self, args, out_dir):
        self.args = args
        self.out_dir = out_dir
        self.port = free_port()
        self.process = None
        self.log = None

    def start(self):
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = "http://localhost:%d" % self.port
        env["ROS_LOG_DIR"] = os.path.join(self.out_dir, "ros_log")
        os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
        sim_config = os.path.join(self.out_dir, "sim_faults.yaml")
        with open(sim_config, "w") as handle:
            json.dump(sim_fault_params(self.args), handle)  # JSON is YAML
        team_config = os.path.join(self.out_dir, "team_config.yaml")
        with open(team_config, "w") as handle:
            json.dump({"motion_optimizer": {"search_circle": {"linear_speed": self.args.search_speed}}}, handle)
        cmd = [
            "roslaunch",
            "-p",
            str(self.port),
            "--screen",
            "perception_formation",
            "simulation.launch",
            "uav_names:=[%s]" % ",".join(self.args.uavs),
            "world:=%s" % self.args.world,
            "rtf:=%s" % self.args.rtf,
            "seed:=%d" % self.args.seed,
            "mrs_profile:=%s" % self.args.mrs_profile,
            "sim_config:=%s" % sim_config,
            "custom_config:=%s" % team_config,
        ]
        self.log = open(os.path.join(self.out_dir, "launch.log"), "w")
        print("[mission] starting: %s (log: %s)" % (" ".join(cmd), self.log.name), flush=True)
        self.process = subprocess.Popen(cmd, env=env, stdout=self.log, stderr=subprocess.STDOUT, preexec_fn=os.setsid)

    def wait_for_sim_time(self, timeout):
        """Block until the master runs and /use_sim_time is set: rospy reads it once, in init_node."""
        import rosgraph

        master = rosgraph.Master("/mission_wait")
        deadline = time.time() + timeout
        while time.time() < deadline:
            if not self.alive():
                raise RuntimeError("simulation.launch exited, see %s" % self.log.name)
            try:
                if master.getParam("/use_sim_time"):
                    return
            except Exception:  # master not up yet, or the parameter not set yet
                pass
            time.sleep(0.2)
        raise RuntimeError("no ROS master with /use_sim_time within %.0f s, see %s" % (timeout, self.log.name))

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def stop(self):
        if self.process is None:
            return
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGINT)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        self.log.close()


class BagRecorder:
    """rosbag record of the mission topics (no images), closed cleanly with SIGINT."""

    def __init__(self, path, uavs, profile):
        self.path = path
        odom = mrs_profile.profile(profile).odometry_topic
        topics = [
            "/mission/events",
            "/stub_sim/ground_truth/objects",
            "/stub_sim/ground_truth/uav_poses",
            "/stub_sim/collisions",
            "/stub_sim/real_time_factor",
        ]
        for uav in uavs:
            topics += [
                "/%s/%s" % (uav, t)
                for t in (
                    odom,
                    "blob_det/detections",
                    "sens_fuse/estimate",
                    "sens_fuse/goal",
                    "motion_optimizer/state",
                    "motion_optimizer/claim",
                    "motion_optimizer/reference",
                )
            ]
        self.topics = topics
        self.process = None

    def start(self):
        cmd = ["rosbag", "record", "--quiet", "-O", self.path] + self.topics
        self.process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, preexec_fn=os.setsid)

    def stop(self):
        if self.process is None or self.process.poll() is not None:
            return
        os.killpg(self.process.pid, signal.SIGINT)
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
        for _ in range(50):  # rosbag renames .bag.active when it has closed the file
            if os.path.exists(self.path) and not os.path.exists(self.path + ".active"):
                break
            time.sleep(0.1)


class TeamView:
    """The latest odometry, estimate, claim and motion state of every drone (filled by rospy callbacks)."""

    def __init__(self, uavs):
        self.uavs = list(uavs)
        self.lock = threading.Lock()
        self.position = {}
        self.estimate = {}
        self.claim = {}
        self.state = {}
        self.detections_seen = {u: 0 for u in uavs}
        self.first_detection_time = None

    def on_odometry(self, uav, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.position[uav] = np.array([p.x, p.y, p.z])

    def on_estimate(self, uav, msg):
        with self.lock:
            self.estimate[uav] = msg

    def on_claim(self, uav, msg):
        with self.lock:
            self.claim[uav] = msg

    def on_state(self, uav, msg):
        with self.lock:
            self.state[uav] = msg

    def on_detections(self, uav, msg, now):
        if msg.detections:
            with self.lock:
                self.detections_seen[uav] += len(msg.detections)
                if self.first_detection_time is None:
                    self.first_detection_time = now

    def slot_errors(self):
        """Horizontal distance of each drone to the slot it claims (None when unknown)."""
        errors = {}
        with self.lock:
            for uav in self.uavs:
                claim, pos = self.claim.get(uav), self.position.get(uav)
                if claim is None or pos is None or claim.slot_index < 0:
                    errors[uav] = None
                    continue
                errors[uav] = math.hypot(pos[0] - claim.slot_position.x, pos[1] - claim.slot_position.y)
        return errors

    def estimates(self):
        with self.lock:
            return dict(self.estimate)


class Mission:
    """Drives the team through the phases through the explicit-state services; rospy must be initialised."""

    def __init__(self, args, world, out_dir):
        import rospy
        from std_msgs.msg import String

        self.rospy = rospy
        self.args = args
        self.world = world
        self.out_dir = out_dir
        self.team = TeamView(args.uavs)
        self.phase = "wait"
        self.phase_start = 0.0
        self.result_reason = ""
        self.events = rospy.Publisher("/mission/events", String, queue_size=20, latch=False)

    # -- set-up ------------------------------------------------------------------------------------------------
    def connect(self, timeout):
        import rospy
        from nav_msgs.msg import Odometry
        from std_srvs.srv import Trigger

        from perception_formation.msg import CentroidEstimate, DetectionArray, FormationClaim, MotionState
        from perception_formation.srv import GetState, SetFlag, SetMode, SetSearchCircle

        odom = mrs_profile.profile(self.args.mrs_profile).odometry_topic
        self.subscribers = []
        self.proxies = {}
        for uav in self.args.uavs:
            self.subscribers += [
                rospy.Subscriber(
                    "/%s/%s" % (uav, odom), Odometry, lambda m, u=uav: self.team.on_odometry(u, m), queue_size=1
                ),
                rospy.Subscriber(
                    "/%s/sens_fuse/estimate" % uav,
                    CentroidEstimate,
                    lambda m, u=uav: self.team.on_estimate(u, m),
                    queue_size=1,
                ),
                rospy.Subscriber(
                    "/%s/motion_optimizer/claim" % uav,
                    FormationClaim,
                    lambda m, u=uav: self.team.on_claim(u, m),
                    queue_size=1,
                ),
                rospy.Subscriber(
                    "/%s/motion_optimizer/state" % uav,
                    MotionState,
                    lambda m, u=uav: self.team.on_state(u, m),
                    queue_size=5,
                ),
                rospy.Subscriber(
                    "/%s/blob_det/detections" % uav,
                    DetectionArray,
                    lambda m, u=uav: self.team.on_detections(u, m, self.now()),
                    queue_size=5,
                ),
            ]
            names = {
                "takeoff": ("uav_manager/takeoff", Trigger),
                "land": ("uav_manager/land", Trigger),
                "set_mode": ("motion_optimizer/set_mode", SetMode),
                "set_flag": ("motion_optimizer/set_flag", SetFlag),
                "set_search_circle": ("motion_optimizer/set_search_circle", SetSearchCircle),
                "get_state": ("motion_optimizer/get_state", GetState),
            }
            for key, (service, kind) in names.items():
                full = "/%s/%s" % (uav, service)
                rospy.wait_for_service(full, timeout=timeout)
                self.proxies[(uav, key)] = rospy.ServiceProxy(full, kind, persistent=False)
        deadline = time.time() + timeout
        while time.time() < deadline and len(self.team.position) < len(self.args.uavs):
            time.sleep(0.2)
        missing = [u for u in self.args.uavs if u not in self.team.position]
        if missing:
            raise RuntimeError("no odometry from %s within %.0f s" % (", ".join(missing), timeout))

    def now(self):
        return self.rospy.get_time()

    def emit(self, event, **fields):
        fields["event"] = event
        fields.setdefault("time", self.now())
        self.events.publish(json.dumps(fields))

    def call_all(self, key, *request):
        """Call one service on every drone; raise naming the drones that refused."""
        failures = []
        for uav in self.args.uavs:
            try:
                resp = self.proxies[(uav, key)](*request)
            except Exception as err:  # rospy.ServiceException and transport errors alike
                failures.append("%s: %s" % (uav, err))
                continue
            if hasattr(resp, "success") and not resp.success:
                failures.append("%s: %s" % (uav, resp.message))
        if failures:
            raise RuntimeError("%s refused by %s" % (key, "; ".join(failures)))

    def set_flag(self, flag, value):
        self.call_all("set_flag", flag, value)

    # -- phases ------------------------------------------------------------------------------------------------
    def enter(self, phase):
        self.phase = phase
        self.phase_start = self.now()
        self.emit("phase", phase=phase)
        print("[mission] t=%6.1f s phase %s" % (self.phase_start, phase), flush=True)

    def wait_until(self, condition, timeout, what):
        """Spin until condition() holds, printing progress; False on timeout or rospy shutdown."""
        start = self.now()
        last_print = 0.0
        while not self.rospy.is_shutdown():
            if condition():
                return True
            now = self.now()
            if now - start > timeout:
                print("[mission] timeout after %.0f s waiting for %s" % (timeout, what), flush=True)
                return False
            if time.time() - last_print > 2.0:
                last_print = time.time()
                self.print_progress()
            time.sleep(0.05)
        return False

    def print_progress(self):
        errors = self.team.slot_errors()
        estimates = self.team.estimates()
        objects = ",".join(
            str(estimates[u].num_objects) if u in estimates and estimates[u].valid else "-" for u in self.args.uavs
        )
        slots = " ".join("%s:%s" % (u, "-" if errors[u] is None else "%.2fm" % errors[u]) for u in self.args.uavs)
        print(
            "[mission] t=%6.1f s %-14s objects[%s] slot distance %s" % (self.now(), self.phase, objects, slots),
            flush=True,
        )

    def takeoff(self):
        self.enter("takeoff")
        self.call_all("takeoff")
        height = 2.0
        return self.wait_until(
            lambda: all(p[2] > height for p in self.team.position.values()), 60.0, "all drones above %.1f m" % height
        )

    def team_estimate(self):
        """(centre [x, y], number of objects) agreed by every drone, or None while they do not agree. An ageing
        estimate counts: the objects are static, and nobody seeing one at the moment does not make it wrong."""
        estimates = self.team.estimates()
        if len(estimates) < len(self.args.uavs) or not all(e.valid for e in estimates.values()):
            return None
        points = np.array([[e.position.x, e.position.y] for e in estimates.values()])
        centre = points.mean(axis=0)
        if float(np.max(np.linalg.norm(points - centre, axis=1))) > 0.3:
            return None
        return centre, min(e.num_objects for e in estimates.values())

    def search(self):
        """Automatic circle around the drones' recorded centroid, widened by --search-step after every lap in which
        new objects were found; it ends after a lap that found nothing new (and at least one object is known), or
        fails when the circle would exceed --search-radius without any object found."""
        from geometry_msgs.msg import Point

        from perception_formation.msg import MotionState
        from perception_formation.srv import SetFlagRequest

        self.enter("search")
        self.set_flag(SetFlagRequest.FLAG_RECORD, True)
        time.sleep(1.0)
        self.set_flag(SetFlagRequest.FLAG_RECORD, False)
        radius = self.args.initial_search_radius
        self.call_all("set_search_circle", True, radius, False, Point())
        self.call_all("set_mode", MotionState.MODE_SEARCHING)
        self.set_flag(SetFlagRequest.FLAG_IGNORE, True)
        self.set_flag(SetFlagRequest.FLAG_AUTOMATIC, True)
        self.set_flag(SetFlagRequest.FLAG_MOTION, True)
        speed = self.rospy.get_param("/%s/motion_optimizer/search_circle/linear_speed" % self.args.uavs[0], 0.222)
        while not self.rospy.is_shutdown():
            lap = 2.0 * math.pi * radius / speed
            before = self.objects_known()
            print(
                "[mission] searching on a %.0f m circle (one lap %.0f s), %d objects known" % (radius, lap, before),
                flush=True,
            )
            lap_end = self.now() + lap
            if not self.wait_until(lambda end=lap_end: self.now() >= end, lap + 5.0, "a lap of the searching circle"):
                return False
            after = self.objects_known()
            last_lap = radius + self.args.search_step > self.args.search_radius + 1e-6
            if after > 0 and (after <= before or last_lap):
                # the drones' estimates agree again within a few seconds of a new object being merged
                if not self.wait_until(lambda: self.team_estimate() is not None, 15.0, "the drones to agree"):
                    self.result_reason = "the drones' estimates of %d objects do not agree" % after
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
        from geometry_msgs.msg import Point

        # In searching mode the slots keep their world directions, so each drone traces a circle of this radius
        # around centroid + formation radius * slot direction: with 4 m it sweeps 0-8 m from the centroid.
        radius = self.args.centroid_lap_radius
        for _ in range(max_laps):
            centre, before = self.team_estimate()
            self.call_all("set_search_circle", True, radius, True, Point(x=centre[0], y=centre[1]))
            lap = 2.0 * math.pi * radius / speed
            print(
                "[mission] a lap around the fused centroid (%.1f, %.1f), %d objects known"
                % (centre[0], centre[1], before),
                flush=True,
            )
            lap_end = self.now() + lap
            if not self.wait_until(lambda end=lap_end: self.now() >= end, lap + 5.0, "a lap around the centroid"):
                return False
            if not self.wait_until(lambda: self.team_estimate() is not None, 15.0, "the drones to agree"):
                self.result_reason = "the drones' estimates do not agree after the search"
                return False
            if self.objects_known() <= before:
                return True
        return True

    def objects_known(self):
        """The smallest number of objects any drone's valid estimate rests on (0 while one has none)."""
        estimates = self.team.estimates()
        if len(estimates) < len(self.args.uavs):
            return 0
        return min(e.num_objects if e.valid else 0 for e in estimates.values())

    def form_formation(self):
        from perception_formation.msg import MotionState

        self.enter("form_formation")
        self.call_all("set_mode", MotionState.MODE_FORM_FORMATION)
        self.emit("form_formation_command")

        def in_slots():
            errors = self.team.slot_errors()
            return all(e is not None and e < self.args.slot_tolerance for e in errors.values())

        if not self.wait_until(in_slots, self.args.formation_timeout, "every drone in its slot"):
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
        from perception_formation.srv import SetFlagRequest

        self.enter("land")
        self.set_flag(SetFlagRequest.FLAG_MOTION, False)
        self.call_all("land")
        return self.wait_until(lambda: all(p[2] < 0.3 for p in self.team.position.values()), 60.0, "landing")

    def run(self):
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


def world_summary(world, world_file):
    detectable = world.detectable_objects()
    positions = np.array([o.position for o, _ in detectable]).reshape(-1, 3)
    centroid = positions[:, :2].mean(axis=0).tolist() if len(positions) else [math.nan, math.nan]
    return {
        "world": world.name,
        "world_file": os.path.abspath(world_file),
        "true_centroid": centroid,
        "detectable_objects": [{"color": c, "position": list(map(float, o.position))} for o, c in detectable],
        "safety_area": {
            "polygon": world.safety_area.polygon.tolist(),
            "min_z": world.safety_area.min_z,
            "max_z": world.safety_area.max_z,
        },
    }


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    out_dir = os.path.abspath(args.out)
    os.makedirs(out_dir, exist_ok=True)
    world_file = resolve_world_path(args.world, WORLDS_DIR)
    world = load_world(world_file)

    launcher = None if args.attach else SystemLauncher(args, out_dir)
    recorder = None
    success = False
    try:
        if launcher:
            launcher.start()
            launcher.wait_for_sim_time(timeout=60.0)
        import rospy

        rospy.init_node("mission", anonymous=False, disable_signals=True)
        bag_path = os.path.join(out_dir, "mission.bag")
        recorder = BagRecorder(bag_path, args.uavs, args.mrs_profile)
        mission = Mission(args, world, out_dir)
        mission.connect(timeout=120.0)
        recorder.start()
        deadline = time.time() + 15.0
        while mission.events.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        safety_distance = rospy.get_param("/%s/motion_optimizer/safety_distance" % args.uavs[0], 1.5)
        mission.emit(
            "start",
            uavs=args.uavs,
            seed=args.seed,
            rtf=args.rtf,
            safety_distance=safety_distance,
            wall_time=time.time(),
            **world_summary(world, world_file),
        )
        success = mission.run()
        print("[mission] %s: %s" % ("SUCCESS" if success else "FAILED", mission.result_reason or "ok"), flush=True)
    finally:
        if recorder:
            recorder.stop()
        if launcher:
            launcher.stop()
    if not args.no_report:
        from perception_formation.tools import report

        if report.main([os.path.join(out_dir, "mission.bag"), out_dir]) == 0:
            print("[mission] report: %s" % os.path.join(out_dir, "report.md"), flush=True)
        else:
            print("[mission] no report could be made from %s" % os.path.join(out_dir, "mission.bag"), flush=True)
            success = False
    return 0 if success else 1


if __name__ == "__main__":
    sys.exit(main())
