"""The field drone's camera mount (config/camera_mount.yaml): the transform it publishes and the values it refuses."""

import math
import os

import pytest
import yaml

from perception_formation.camera_mount import load_mount, quaternion_from_ypr
from perception_formation.params import ParamError

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _rotate(q, v):
    x, y, z, w = q
    # v' = q v q*, expanded
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def _params(**overrides):
    with open(os.path.join(REPO, "config", "camera_mount.yaml")) as handle:
        mount = yaml.safe_load(handle)["camera_mount"]
    mount.update(overrides)
    params = {"~camera_mount/" + key: value for key, value in mount.items()}
    params["~uav_name"] = "uav2"
    return params


def test_package_mount_looks_down_from_below_the_body():
    parent, child, xyz, quat = load_mount(_params())
    assert (parent, child) == ("uav2/fcu", "uav2/down_rgbd_link")
    assert xyz == (0.12, 0.0, -0.05)
    forward = _rotate(quat, (1.0, 0.0, 0.0))  # realsense2_camera's link: x along the optical axis
    assert forward == pytest.approx((0.0, 0.0, -1.0), abs=1e-9)
    assert math.isclose(sum(c * c for c in quat), 1.0)


def test_yaw_turns_about_z_like_static_transform_publisher():
    quat = quaternion_from_ypr(math.pi / 2, 0.0, 0.0)
    assert _rotate(quat, (1.0, 0.0, 0.0)) == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)
    roll = quaternion_from_ypr(0.0, 0.0, math.pi / 2)
    assert _rotate(roll, (0.0, 1.0, 0.0)) == pytest.approx((0.0, 0.0, 1.0), abs=1e-12)


@pytest.mark.parametrize(
    "key,value",
    [
        ("xyz", [0.1, 0.0]),
        ("xyz", [0.1, 0.0, float("nan")]),
        ("xyz", [5.0, 0.0, 0.0]),
        ("ypr", [0.0, 10.0, 0.0]),
        ("camera", "uav2/down_rgbd"),
        ("camera", ""),
        ("parent_frame", "f cu"),
    ],
)
def test_bad_mount_is_refused_naming_the_parameter(key, value):
    with pytest.raises(ParamError, match="camera_mount/" + key):
        load_mount(_params(**{key: value}))
