"""What differs between the MRS UAV System 1.0.x and 1.5 for this package: one table, read by every component, the
simulator, the mission tool and (through the CLI below) the tmux sessions.

    rosrun perception_formation mrs_profile 1.5 world_frame odometry_topic
    /usr/bin/python3 -m perception_formation.mrs_profile 1.0 run_type

print one value per line; an unknown profile or field exits with 2 and a message listing the choices.
"""

import collections
import sys

MrsProfile = collections.namedtuple(
    "MrsProfile",
    [
        "world_frame",  # the shared world frame, prefixed with the drone's name (all drones' origins coincide)
        "odometry_topic",  # the estimated odometry, relative to the drone's namespace
        "slow_odometry_topic",  # the low-rate copy of the odometry ("" when the system has none)
        "run_type",  # RUN_TYPE of a real drone
        "nimbro_package",  # the package of run_nimbro.py
    ],
)

PROFILES = {
    "1.0": MrsProfile("gps_origin", "odometry/odom_main", "odometry/slow_odom", "uav", "mrs_uav_general"),
    "1.5": MrsProfile("world_origin", "estimation_manager/odom_main", "", "realworld", "mrs_uav_deployment"),
}
DEFAULT = "1.0"
NAMES = tuple(sorted(PROFILES))


def profile(name):
    """The MrsProfile of `name` ("1.0" or "1.5"; an unquoted 1.5 from a launch file may arrive as a float)."""
    key = "%s" % (name,)
    if key not in PROFILES:
        raise ValueError("MRS profile must be one of %s, got %r" % (", ".join(NAMES), name))
    return PROFILES[key]


def world_frame(uav_name, name):
    """`<uav>/gps_origin` (1.0) or `<uav>/world_origin` (1.5)."""
    return "%s/%s" % (uav_name, profile(name).world_frame)


def is_world_frame(frame_id, name):
    """True when `frame_id` is the shared world frame of the profile, with any drone's prefix (the origins coincide).
    An empty frame_id is not: a message that does not say its frame cannot be trusted."""
    return bool(frame_id) and frame_id.split("/")[-1] == profile(name).world_frame


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2:
        sys.stderr.write("usage: mrs_profile PROFILE FIELD... (profiles %s; fields %s)\n" % (NAMES, MrsProfile._fields))
        return 2
    try:
        chosen = profile(args[0])
    except ValueError as err:
        sys.stderr.write("mrs_profile: %s\n" % err)
        return 2
    for field in args[1:]:
        if field not in MrsProfile._fields:
            sys.stderr.write("mrs_profile: unknown field %r (one of %s)\n" % (field, ", ".join(MrsProfile._fields)))
            return 2
    sys.stdout.write("".join("%s\n" % getattr(chosen, field) for field in args[1:]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
