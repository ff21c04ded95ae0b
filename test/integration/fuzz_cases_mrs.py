"""Malformed and hostile control_manager/diagnostics (mrs_msgs/ControlManagerDiagnostics) for fuzz_test.py: what
the MotionOptimizer's reference gate reads. The stub simulator keeps publishing the true diagnostics at 10 Hz, so
a forged "not flying" or "other tracker" only holds references until the next true message."""

import rospy
from mrs_msgs.msg import ControlManagerDiagnostics

MAX_STAMP = rospy.Time(4294967295, 0)


def _diagnostics(uav, **fields):
    msg = ControlManagerDiagnostics(
        stamp=rospy.Time.now(),
        uav_name=uav,
        motors=True,
        flying_normally=True,
        active_tracker="MpcTracker",
        active_controller="Se3Controller",
    )
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


def control_manager_cases():
    """[(name, heavy, build(uav) -> [(topic, msg)])], in fuzz_cases.Forger's catalogue form."""

    def case(name, heavy=False, **fields):
        def build(uav):
            return [("/%s/control_manager/diagnostics" % uav, _diagnostics(uav, **fields))]

        return (name, heavy, build)

    return [
        case("diagnostics active_tracker 100000 characters", active_tracker="M" * 100000),
        case("diagnostics active_tracker empty", active_tracker=""),
        case("diagnostics uav_name of another drone", uav_name="uav9"),
        case("diagnostics not flying normally", flying_normally=False),
        case("diagnostics motors off", motors=False, flying_normally=False),
        case("diagnostics tracker LandoffTracker", active_tracker="LandoffTracker"),
        case("diagnostics 100000 available trackers", True, available_trackers=["T%d" % i for i in range(100000)]),
        case("diagnostics switchable flags without trackers", human_switchable_trackers=[True] * 50),
        case("diagnostics stamp 4294967295 s", stamp=MAX_STAMP),
        case("diagnostics stamp 0", stamp=rospy.Time(0, 0)),
    ]
