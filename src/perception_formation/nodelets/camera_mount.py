"""The camera_mount node: publishes perception_formation.camera_mount's static transform once (latched) and spins.

rosrun perception_formation camera_mount _uav_name:=uav1 (parameters in ~camera_mount/*, launch/camera_mount.launch)
"""

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped

from perception_formation.camera_mount import PARAMS, mount
from perception_formation.params import ParamError, load


def main():
    rospy.init_node("camera_mount")
    try:
        values = load(
            PARAMS,
            lambda full: (rospy.has_param(full), rospy.get_param(full, None)),
            lambda name: rospy.resolve_name("~" + name),
        )
    except ParamError as err:
        rospy.logfatal("camera_mount: %s", err)
        return 1
    parent, child, xyz, quat = mount(values)
    msg = TransformStamped()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id, msg.child_frame_id = parent, child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = xyz
    (msg.transform.rotation.x, msg.transform.rotation.y, msg.transform.rotation.z, msg.transform.rotation.w) = quat
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(msg)
    rospy.loginfo("camera_mount: %s -> %s at %s", parent, child, xyz)
    rospy.spin()
    return 0
