"""The mission: take off, search, find the objects, form the formation around them, hold it, land, report.

By default it starts its own roscore, stub simulator and drone stacks (simulation.launch) on a free port; with
--attach it drives an already running system (the rostest and tmux sessions do that). Everything is recorded into
`<out>/mission.bag`, from which the report (report.md, metrics.json, figures) is generated. Exit code 0 when the
mission succeeded and its report was written, 1 otherwise; 2 for a bad option.
"""

import argparse
import math
import os
import sys
import time

import numpy as np

from perception_formation import mrs_profile
from perception_formation.sim.world import load_world, resolve_world_path
from perception_formation.tools.analysis import DEFAULT_SAFETY_DISTANCE
from perception_formation.tools.bag import mission_topics
from perception_formation.tools.launcher import BagRecorder, SystemLauncher

PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
WORLDS_DIR = os.path.join(PACKAGE_DIR, "config", "worlds")


#: wall seconds the bag recorder may take to subscribe (rosbag starts slowly on a loaded machine; a mission.test
#: bag once began 40 s late and lost the start event with its safety area)
RECORDER_TIMEOUT = 120.0


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="mission", description=__doc__.splitlines()[0])
    parser.add_argument("--uavs", nargs="+", default=["uav1", "uav2", "uav3"], help="drone names (any number)")
    parser.add_argument("--world", default="grass_plane_color_boxes", help="world name or YAML path")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--rtf",
        type=float,
        default=1.0,
        help="real-time factor of the simulation; 0: free-running, each camera frame in lockstep with its drone's "
        "BlobDet (as fast as the machine allows, the same mission on a loaded machine)",
    )
    parser.add_argument("--duration", type=float, default=600.0, help="maximum simulated mission time [s]")
    parser.add_argument(
        "--search-radius",
        type=float,
        default=6.0,
        help="largest radius [m] of the searching circle before the search gives up",
    )
    parser.add_argument(
        "--search",
        choices=("coverage", "circle"),
        default="coverage",
        help="coverage (default): the cooperative coverage search; circle: the thesis' widening circle",
    )
    parser.add_argument("--initial-search-radius", type=float, default=2.0)
    parser.add_argument("--search-step", type=float, default=2.0, help="[m] widening of the circle per lap")
    parser.add_argument(
        "--centroid-lap-radius", type=float, default=4.0, help="[m] radius of the final laps around the fused centroid"
    )
    parser.add_argument(
        "--coverage-margin",
        type=float,
        default=2.0,
        help="[m] --search coverage: the regions after the search region reach this far beyond the farthest known "
        "object from the fused centroid",
    )
    parser.add_argument(
        "--coverage-min-follow-up",
        type=float,
        default=6.0,
        help="[m] --search coverage: the least radius of a region after the search region (a new partition's "
        "transits pay only for a region of some size; 6: the default search region's radius)",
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
    parser.add_argument(
        "--localisation-offset",
        type=float,
        metavar="SIGMA",
        help="[m] per drone and axis, constant horizontal localisation offset (GPS bias), N(0, SIGMA^2), seeded",
    )
    parser.add_argument(
        "--localisation-drift",
        type=float,
        metavar="SIGMA_PER_S",
        help="[m/sqrt(s)] per drone and axis, random-walk drift of the localisation (std of one second's drift)",
    )
    parser.add_argument("--localisation-heading", type=float, metavar="SIGMA", help="[rad] heading offset, <= pi/4")
    parser.add_argument("--no-report", action="store_true")
    args = parser.parse_args(argv)
    if len(set(args.uavs)) != len(args.uavs) or not args.uavs:
        parser.error("--uavs must list distinct drone names")
    if not args.search_speed > 0:
        parser.error("--search-speed must be > 0")
    if not args.centroid_lap_radius >= 1.0:
        parser.error("--centroid-lap-radius must be >= 1")
    if not args.coverage_margin > 0:
        parser.error("--coverage-margin must be > 0")
    if not (math.isfinite(args.coverage_min_follow_up) and args.coverage_min_follow_up >= 0):
        parser.error("--coverage-min-follow-up must be a finite number >= 0, got %r" % args.coverage_min_follow_up)
    if not args.search_step > 0:
        parser.error("--search-step must be > 0")
    if not (args.rtf >= 0 and math.isfinite(args.rtf)):
        parser.error("--rtf must be > 0, or 0 (free-running, lockstep cameras)")
    if args.search_radius < args.initial_search_radius or args.initial_search_radius < 1.0:
        parser.error("--search-radius must be >= --initial-search-radius >= 1")
    for option in ("localisation_offset", "localisation_drift", "localisation_heading"):
        value = getattr(args, option)
        if value is not None and not (math.isfinite(value) and value >= 0.0):
            parser.error("--%s must be a finite number >= 0, got %r" % (option.replace("_", "-"), value))
    if args.localisation_heading is not None and args.localisation_heading > math.pi / 4:
        parser.error("--localisation-heading must be <= pi/4 rad")
    if args.attach and sim_localisation_params(args):
        parser.error(
            "--localisation-* options set the simulator this command starts; with --attach give them to the running "
            "simulator (simulation.launch sim_config, stub_sim's localisation/* parameters)"
        )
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


def sim_localisation_params(args):
    """Stub-simulator localisation-error parameters of the options given (every drone, seeded by --seed); the
    others keep config/stub_sim.yaml's values."""
    options = {
        "localisation/offset_sigma": args.localisation_offset,
        "localisation/drift_sigma": args.localisation_drift,
        "localisation/heading_sigma": args.localisation_heading,
    }
    return {name: value for name, value in options.items() if value is not None}


def world_summary(world, world_file):
    """The ground truth the start event announces: detectable objects, their centroid, the safety area."""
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


def launch_configuration(args):
    """(launch arguments, configs) of simulation.launch for the command line (see launcher.SystemLauncher)."""
    launch_args = {
        "uav_names": "[%s]" % ",".join(args.uavs),
        "world": args.world,
        "rtf": args.rtf,
        "seed": "%d" % args.seed,
        "mrs_profile": args.mrs_profile,
    }
    if args.rtf == 0:
        launch_args["lockstep"] = "true"
    configs = {
        "sim_config": ("sim_faults.yaml", dict(sim_fault_params(args), **sim_localisation_params(args))),
        "custom_config": (
            "team_config.yaml",
            {"motion_optimizer": {"search_mode": args.search, "search_circle": {"linear_speed": args.search_speed}}},
        ),
    }
    return launch_args, configs


def main(argv=None):
    """Run the mission (and its report); the exit code."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    out_dir = os.path.abspath(args.out)
    os.makedirs(out_dir, exist_ok=True)
    world_file = resolve_world_path(args.world, WORLDS_DIR)
    world = load_world(world_file)
    bag_path = os.path.join(out_dir, "mission.bag")

    launcher = None
    if not args.attach:
        launcher = SystemLauncher(out_dir, "perception_formation", "simulation.launch", *launch_configuration(args))
    recorder = None
    success = False
    try:
        if launcher:
            launcher.start()
            launcher.wait_for_sim_time(timeout=60.0)
        import rospy

        from perception_formation.tools.mission import Mission

        rospy.init_node("mission", anonymous=False, disable_signals=True)
        recorder = BagRecorder(bag_path, mission_topics(args.uavs, args.mrs_profile))
        mission = Mission(args)
        mission.connect(timeout=120.0)
        recorder.start()
        if not mission.wait_for_recorder(timeout=RECORDER_TIMEOUT):
            print("[mission] warning: rosbag record did not subscribe within %.0f s" % RECORDER_TIMEOUT, flush=True)
        safety_distance = rospy.get_param(
            "/%s/motion_optimizer/safety_distance" % args.uavs[0], DEFAULT_SAFETY_DISTANCE
        )
        # seed and localisation error as the running simulator has them (with --attach no option sets them)
        mission.emit(
            "start",
            uavs=args.uavs,
            seed=rospy.get_param("/stub_sim/seed", args.seed),
            rtf=rospy.get_param("/stub_sim/real_time_factor", args.rtf),
            safety_distance=safety_distance,
            wall_time=time.time(),
            localisation=rospy.get_param("/stub_sim/localisation", sim_localisation_params(args)),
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

        if report.main([bag_path, out_dir]) == 0:
            print("[mission] report: %s" % os.path.join(out_dir, "report.md"), flush=True)
        else:
            print("[mission] no report could be made from %s" % bag_path, flush=True)
            success = False
    return 0 if success else 1


if __name__ == "__main__":
    sys.exit(main())
