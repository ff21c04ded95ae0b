"""The ROS-free core must stay ROS-free: no rospy or ROS message import under perception/fusion/control/sim."""

import os
import re

import pytest

CORE = os.path.join(os.path.dirname(__file__), "..", "..", "src", "perception_formation")
ROS_IMPORT = re.compile(r"^\s*(import|from)\s+(rospy|roslib|rosbag|tf2_ros|genpy|\w+_msgs|\w+_srvs|cv_bridge)\b", re.M)


def _core_files():
    for layer in ("perception", "fusion", "control", "sim"):
        for root, _, files in os.walk(os.path.join(CORE, layer)):
            for name in files:
                if name.endswith(".py"):
                    yield os.path.join(root, name)
    for name in os.listdir(CORE):
        if name.endswith(".py"):
            yield os.path.join(CORE, name)


@pytest.mark.parametrize("path", sorted(_core_files()), ids=os.path.basename)
def test_core_module_imports_no_ros(path):
    with open(path) as handle:
        match = ROS_IMPORT.search(handle.read())
    assert match is None, "%s imports %s" % (path, match.group(2) if match else "")
