"""The static transform from a field drone's body frame to its RealSense (config/camera_mount.yaml), published by
launch/camera_mount.launch (node: nodelets/camera_mount.py). Without it BlobDet cannot place a detection in the
world: MRS publishes the body frame, realsense2_camera its optical frames below `<UAV_NAME>/<camera>_link`, and
nothing else joins the two.
"""

import math

from perception_formation.params import Param, Rule, dict_lookup, load, non_empty

_NAME = Rule(lambda v, _: bool(v) and "/" not in v and " " not in v, "a frame or camera name without '/' or spaces")
_FINITE3 = Rule(
    lambda v, _: len(v) == 3
    and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v),
    "three finite numbers",
)
_LEVER = Rule(lambda v, loaded: _FINITE3.test(v, loaded) and all(abs(x) <= 2.0 for x in v), "three numbers, |x| <= 2 m")
_ANGLES = Rule(
    lambda v, loaded: _FINITE3.test(v, loaded) and all(abs(x) <= 2 * math.pi for x in v),
    "three angles, |a| <= 2 pi rad",
)

PARAMS = (
    Param("uav_name", str, rule=non_empty("the drone's name")),
    Param("camera_mount/camera", str, rule=_NAME),
    Param("camera_mount/parent_frame", str, "fcu", _NAME),
    Param("camera_mount/xyz", list, rule=_LEVER),
    Param("camera_mount/ypr", list, rule=_ANGLES),
)


def quaternion_from_ypr(yaw, pitch, roll):
    """(x, y, z, w) of the rotation Rz(yaw) Ry(pitch) Rx(roll), the convention of static_transform_publisher."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def mount(values):
    """(parent frame, child frame, xyz, quaternion xyzw) of the loaded parameters."""
    uav = values["uav_name"]
    parent = "%s/%s" % (uav, values["camera_mount/parent_frame"])
    child = "%s/%s_link" % (uav, values["camera_mount/camera"])
    xyz = tuple(float(x) for x in values["camera_mount/xyz"])
    return parent, child, xyz, quaternion_from_ypr(*(float(a) for a in values["camera_mount/ypr"]))


def load_mount(params):
    """mount() of a dict of private parameter names (tests, tools); ParamError naming the bad one."""
    return mount(load(PARAMS, dict_lookup(params), lambda name: "~" + name))
