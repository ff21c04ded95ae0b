"""Malformed and hostile coverage maps (perception_formation/CoverageSummary) for fuzz_test.py: what forged uav3
shares on motion_optimizer/coverage, which MotionOptimizer reads in coverage search mode (fuzz_coverage.test;
in circle mode nothing subscribes and the cases only check that sending them harms nothing)."""

import rospy
from std_msgs.msg import Header

from perception_formation.msg import CoverageSummary

FORGED = "uav3"
CELL = 0.5  # [m] the drones' coverage/cell_size (config/default.yaml)
NAN, INF = float("nan"), float("inf")


def _summary(**fields):
    """A well-formed 8 x 8 box at the origin, half of it seen, then `fields`."""
    msg = CoverageSummary(
        uav_name=FORGED,
        epoch=1,
        team=["uav1", "uav2", FORGED],
        cell_size=CELL,
        origin_i=0,
        origin_j=0,
        size_i=8,
        size_j=8,
        seen=bytes([0xF0] * 8),
        coverage_fraction=0.1,
        region_area=300.0,
    )
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "%s/gps_origin" % FORGED
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def coverage_cases():
    """[(name, heavy, build(uav) -> [(topic, msg)])], in fuzz_cases.Forger's catalogue form."""
    topic = "/%s/motion_optimizer/coverage" % FORGED

    def case(name, heavy=False, **fields):
        return (name, heavy, lambda _uav: [(topic, _summary(**fields))])

    cases = [
        case("coverage cell_size %s" % label, cell_size=v)
        for label, v in (("nan", NAN), ("inf", INF), ("0", 0.0), ("-0.5", -0.5), ("0.25 (not the own)", 0.25))
    ]
    return cases + [
        case("coverage size 2^32-1 x 2^32-1, 8 bytes", size_i=4294967295, size_j=4294967295),
        case("coverage size 0 x 0, no bytes", size_i=0, size_j=0, seen=b""),
        case("coverage seen 1 byte short", seen=bytes(7)),
        case("coverage seen 1 byte long", seen=bytes(9)),
        case("coverage seen 1 MB", True, size_i=2000, size_j=4000, seen=bytes(1000000)),
        case("coverage origin 2^31-1", origin_i=2147483647, origin_j=2147483647),
        case("coverage origin -2^31", origin_i=-2147483648, origin_j=-2147483648),
        # well-formed and hostile: every cell of 250 m x 500 m seen (62 500 bytes, under the subscriber's bound)
        case(
            "coverage all of 500 x 1000 cells seen",
            True,
            origin_i=-250,
            origin_j=-500,
            size_i=500,
            size_j=1000,
            seen=bytes([0xFF] * 62500),
        ),
        case("coverage epoch 2^32-1", epoch=4294967295),
        case("coverage uav_name uav1 on uav3's topic", uav_name="uav1"),
        case("coverage 100000 team names", True, team=["u%d" % i for i in range(100000)]),
        case("coverage coverage_fraction nan, complete", coverage_fraction=NAN, complete=True),
        case("coverage region_area -inf", region_area=-INF),
        case(
            "coverage stamp 4294967295 s",
            header=Header(stamp=rospy.Time(4294967295, 0), frame_id="%s/gps_origin" % FORGED),
        ),
        case("coverage all zero", cell_size=0.0, size_i=0, size_j=0, seen=b"", uav_name="", team=[], epoch=0),
    ]
