"""The stub simulator's truth for tools and RViz: latched objects and world, drone poses, markers, static tf.

What a user (the mission report, RViz) may know and the drones' nodes never read: the objects of the world as
markers, poses and JSON (latched), every drone's true pose at GROUND_TRUTH_RATE, and, while subscribed, each
drone's body, name and camera footprint. Also the static transforms: each drone's camera mount, and every drone's
origin frame linked to the first drone's by an identity (the origins coincide).
"""

import json
import math

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Pose, PoseArray, TransformStamped
from mrs_msgs.msg import PoseWithCovarianceArrayStamped, PoseWithCovarianceIdentified
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from perception_formation.nodelets import markers as mk
from perception_formation.sim.footprint import ground_footprint
from perception_formation.sim.renderer import R_FCU_OPTICAL_DOWN
from perception_formation.sim.simulation import CAMERA_OFFSET_FCU

#: Drone body marker (x, y, z) [m], and the height [m] of footprint lines above the ground (clear of the grid).
BODY_SIZE = (0.6, 0.6, 0.15)
FOOTPRINT_LIFT = 0.02


def quaternion(rot):
    """(x, y, z, w) of a rotation matrix."""
    m = rot
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(max(1e-12, 1.0 + m[i, i] - m[j, j] - m[k, k]))
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    q[3] = (m[k, j] - m[j, k]) / s
    return tuple(q)


class SimTruth:
    """Publishers of the truth under the simulator's private namespace (`private` resolves a relative name)."""

    def __init__(self, private, sim, world, sensor, origin_frame, wires):
        self.sim, self.world, self.sensor, self.wires = sim, world, sensor, wires
        self.origin_frame = origin_frame
        self.frame = "%s/%s" % (sim.drones[0].name, origin_frame)
        self.private = private
        self.gt_pub = rospy.Publisher(private("ground_truth/uav_poses"), PoseArray, queue_size=5)
        self.markers_pub = rospy.Publisher(private("markers"), MarkerArray, queue_size=1)
        self.static_tf = tf2_ros.StaticTransformBroadcaster()

    def publish_world(self, stamp):
        """Latched ground truth of the objects (markers, poses, JSON) and the static camera mounts."""
        frame = self.frame
        markers = MarkerArray()
        poses = PoseWithCovarianceArrayStamped()
        poses.header.frame_id = frame
        poses.header.stamp = stamp
        for i, obj in enumerate(self.world.objects):
            m = Marker()
            m.header.frame_id = frame
            m.header.stamp = stamp
            m.ns = obj.color_class() or "undetectable"
            m.id = i
            m.type = Marker.CYLINDER if obj.shape == "disc" else Marker.CUBE
            m.action = Marker.ADD
            m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in obj.position)
            m.pose.orientation.z, m.pose.orientation.w = math.sin(0.5 * obj.yaw), math.cos(0.5 * obj.yaw)
            m.scale.x = m.scale.y = obj.size
            m.scale.z = obj.thickness
            m.color.r, m.color.g, m.color.b = obj.color
            m.color.a = 1.0
            markers.markers.append(m)
            p = PoseWithCovarianceIdentified()
            p.id = i
            p.pose.position.x, p.pose.position.y, p.pose.position.z = (float(v) for v in obj.top_center)
            p.pose.orientation.w = 1.0
            poses.poses.append(p)
        self.objects_pub = rospy.Publisher(self.private("ground_truth/objects"), MarkerArray, queue_size=1, latch=True)
        self.objects_pub.publish(markers)
        self.object_poses_pub = rospy.Publisher(
            self.private("ground_truth/object_poses"), PoseWithCovarianceArrayStamped, queue_size=1, latch=True
        )
        self.object_poses_pub.publish(poses)
        description = self.world.to_dict()
        description["uav_names"] = [d.name for d in self.sim.drones]
        description["frame_id"] = frame
        self.world_pub = rospy.Publisher(self.private("ground_truth/world"), String, queue_size=1, latch=True)
        self.world_pub.publish(String(data=json.dumps(description)))
        mounts = []
        qx, qy, qz, qw = quaternion(R_FCU_OPTICAL_DOWN)
        for drone in self.sim.drones:
            wire = self.wires[drone.name]
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = wire.fcu_frame
            t.child_frame_id = wire.optical_frame
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = CAMERA_OFFSET_FCU
            t.transform.rotation.x, t.transform.rotation.y = qx, qy
            t.transform.rotation.z, t.transform.rotation.w = qz, qw
            mounts.append(t)
        for drone in self.sim.drones[1:]:
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = frame
            t.child_frame_id = self.wires[drone.name].origin_frame
            t.transform.rotation.w = 1.0
            mounts.append(t)
        self.static_tf.sendTransform(mounts)

    def publish_poses(self, stamp, states):
        msg = PoseArray()
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame
        for _drone, pos, rot, _vel, _rate, _failed in states:
            pose = Pose()
            pose.position.x, pose.position.y, pose.position.z = pos
            q = quaternion(rot)
            pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
            msg.poses.append(pose)
        self.gt_pub.publish(msg)

    def publish_markers(self, stamp, lock):
        """Every drone's body (grey once failed), name and camera footprint (while its camera runs)."""
        with lock:
            drones = [
                (d.name, d.true_position(), d.true_rotation(), d.camera_pose(), d.failed, d.camera_running)
                for d in self.sim.drones
            ]
        frame = self.frame
        fleet = [d.name for d in self.sim.drones]
        out = MarkerArray()
        for name, pos, rot, camera, failed, camera_running in drones:
            index = mk.drone_index(name, fleet)
            color = (0.4, 0.4, 0.4, 1.0) if failed else mk.drone_color(name, fleet)
            body = mk.at(mk.make_marker(frame, stamp, "bodies", index, Marker.CUBE, color, BODY_SIZE), pos)
            q = quaternion(rot)
            body.pose.orientation.x, body.pose.orientation.y, body.pose.orientation.z, body.pose.orientation.w = q
            label = mk.make_marker(
                frame, stamp, "names", index, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0, 1.0), (0, 0, 0.5)
            )
            label.text = name
            out.markers += [body, mk.at(label, (pos[0], pos[1], pos[2] + 0.6))]
            corners = ground_footprint(camera, self.sensor) if camera_running else None
            if corners is not None:
                corners[:, 2] += FOOTPRINT_LIFT
                line = mk.make_marker(frame, stamp, "footprints", index, Marker.LINE_STRIP, color, (0.06, 0, 0))
                out.markers.append(mk.through(line, list(corners) + [corners[0]]))
        self.markers_pub.publish(out)
