"""SimCamera: the simulator's RGB-D camera of one drone, rendered inside that drone's nodelet manager.

A 640x480 colour + depth pair is 1.5 MB; sent by the simulator at 30 Hz to every drone's manager it made the
kernel's TCP loopback and rospy's receive path the largest cost of the simulation. As a Gazebo camera plugin does
for a real nodelet pipeline, this component is the camera's side of the simulator: the simulator keeps the truth
and sends, for each frame it decides to take (its schedule, the camera faults), only the frame's stamp and the
true optical-frame pose on /<simulator>/<uav>/camera_pose; this component renders the frame with the simulator's
own world, sensor and noise parameters (read from the simulator's namespace) and publishes it on the camera
topics, where BlobDet in the same manager receives the image objects in-process (nodelets.intraprocess).
Nothing else in the drone's process sees the truth: the pose topic lives under the simulator's name.

Also the camera wire shared with StubSim (which renders itself when run without the drones' managers).
"""

import os

import cv2
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from perception_formation.nodelets.base import Component, ParamError, publish_unless_shutting_down
from perception_formation.perception.projection import quaternion_to_rotation
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.sim.renderer import CameraPose, RGBDRenderer
from perception_formation.sim.simulation import false_positive_face
from perception_formation.sim.world import load_world, resolve_world_path


def worlds_dir():
    try:
        import rospkg

        return os.path.join(rospkg.RosPack().get_path("perception_formation"), "config", "worlds")
    except Exception:  # not in a ROS package path: the source tree layout
        here = os.path.dirname(os.path.abspath(__file__))
        return os.path.normpath(os.path.join(here, "..", "..", "..", "config", "worlds"))


def load_world_param(reader):
    """The world named by the simulator's `world` parameter (`reader` is a Component in its namespace)."""
    world_name = reader.param("world", kind=str, why="a world yaml path or a name in config/worlds")
    try:
        return load_world(resolve_world_path(world_name, worlds_dir()))
    except (ValueError, OSError) as err:
        raise ParamError("parameter %s: %s" % (reader.private("world"), err))


class CameraSettings:
    """The simulated camera's size, rate and noise, from the simulator's parameters."""

    def __init__(self, reader, max_rate):
        self.width = reader.param("camera/width", 640, kind=int, check=lambda v: 16 <= v <= 4096, why="in [16, 4096]")
        self.height = reader.param("camera/height", 480, kind=int, check=lambda v: 16 <= v <= 4096, why="in [16, 4096]")
        self.rate = reader.param(
            "camera/rate", 30.0, kind=float, check=lambda v: 0 < v <= max_rate, why="in (0, %g] Hz" % max_rate
        )
        default_sensor = RGBDSensorModel.realsense_d435(self.width, self.height)
        nonneg = dict(kind=float, check=lambda v: v >= 0.0, why=">= 0")
        self.image_sigma = reader.param("noise/image_sigma", 2.0, **nonneg)
        self.depth_sigma0 = reader.param("noise/depth_sigma0", default_sensor.depth_sigma0, **nonneg)
        self.depth_sigma_k = reader.param("noise/depth_sigma_k", default_sensor.depth_sigma_k, **nonneg)
        self.missing = reader.param(
            "noise/missing_depth_fraction", 0.01, kind=float, check=lambda v: 0.0 <= v < 1.0, why="in [0, 1)"
        )

    def sensor_model(self):
        return RGBDSensorModel.realsense_d435(
            self.width, self.height, depth_sigma0=self.depth_sigma0, depth_sigma_k=self.depth_sigma_k
        )

    def renderer(self, world, seed):
        """(sensor model, renderer) of this camera in `world`."""
        cv2.setNumThreads(1)
        sensor = self.sensor_model()
        renderer = RGBDRenderer(
            world, sensor, self.image_sigma, self.depth_sigma0, self.depth_sigma_k, self.missing, seed
        )
        return sensor, renderer


def camera_pose_topic(simulator, uav):
    """Where the simulator sends the true optical-frame pose of each frame it takes of `uav`."""
    return "%s/%s/camera_pose" % (simulator.rstrip("/"), uav)


def optical_frame(uav):
    return uav + "/rgbd_down/color_optical"


class CameraWire:
    """The camera topics of one drone, as the RealSense driver names them."""

    def __init__(self, uav, sensor):
        self.frame = optical_frame(uav)
        self.sensor = sensor
        self.image_pub = rospy.Publisher("/%s/rgbd_down/color/image_raw" % uav, Image, queue_size=2)
        self.depth_pub = rospy.Publisher("/%s/rgbd_down/aligned_depth_to_color/image_raw" % uav, Image, queue_size=2)
        self.info_pub = rospy.Publisher("/%s/rgbd_down/color/camera_info" % uav, CameraInfo, queue_size=2)

    def camera_info(self, header):
        s = self.sensor
        info = CameraInfo(header=header, width=s.width, height=s.height, distortion_model="plumb_bob")
        info.D = [0.0] * 5
        info.K = [s.fx, 0.0, s.cx, 0.0, s.fy, s.cy, 0.0, 0.0, 1.0]
        info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        info.P = [s.fx, 0.0, s.cx, 0.0, 0.0, s.fy, s.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
        return info

    def images_wanted(self):
        """Whether anyone (in this process or another) subscribes to the colour or depth image: rendering a
        frame nobody reads is the largest cost of a camera."""
        return self.image_pub.get_num_connections() > 0 or self.depth_pub.get_num_connections() > 0

    def publish_info(self, header):
        publish_unless_shutting_down(self.info_pub, self.camera_info(header))

    def publish(self, rgb, depth, stamp):
        """Publish one frame and its camera_info (fresh message objects: in-process receivers keep them)."""
        h, w = depth.shape
        image = Image(height=h, width=w, encoding="rgb8", is_bigendian=0, step=3 * w, data=rgb.tobytes())
        image.header.stamp = stamp
        image.header.frame_id = self.frame
        depth_msg = Image(
            height=h, width=w, encoding="16UC1", is_bigendian=0, step=2 * w, data=depth.astype("<u2").tobytes()
        )
        depth_msg.header = image.header
        publish_unless_shutting_down(self.image_pub, image)
        publish_unless_shutting_down(self.depth_pub, depth_msg)
        self.publish_info(image.header)

    def unregister(self):
        for pub in (self.image_pub, self.depth_pub, self.info_pub):
            pub.unregister()


class SimCamera(Component):
    """Renders this drone's frames from the true poses the simulator sends (parameters: `simulator`, `uav_name`)."""

    default_name = "sim_camera"

    def initialize(self):
        self.load_identity()
        simulator = self.param("simulator", "/stub_sim", kind=str, check=lambda s: s.startswith("/"), why="absolute")
        reader = Component(simulator)
        names = reader.param("uav_names", kind=list, check=lambda n: self.uav_name in n, why="with %s" % self.uav_name)
        world = load_world_param(reader)
        settings = CameraSettings(reader, max_rate=1000.0)
        seed = reader.param("seed", 0, kind=int)
        self.sensor, self.renderer = settings.renderer(world, [seed, names.index(self.uav_name)])
        self.faces = []
        if reader.param("fault/false_positive_uav", "", kind=str) == self.uav_name:
            color = reader.param("fault/false_positive_color", [1.0, 0.0, 0.0], kind=list)
            self.faces.append(false_positive_face(color))
        self.wire = CameraWire(self.uav_name, self.sensor)
        self.sub_pose = rospy.Subscriber(
            camera_pose_topic(simulator, self.uav_name), PoseStamped, self.on_pose, queue_size=2
        )
        rospy.loginfo("[%s] rendering %dx%d for %s in-process", self.name, settings.width, settings.height, simulator)
        self.is_initialized = True

    def shutdown(self):
        self.is_initialized = False
        self.sub_pose.unregister()
        self.wire.unregister()

    def on_pose(self, msg):
        if not self.is_initialized:
            return
        if not self.wire.images_wanted():
            self.wire.publish_info(Header(stamp=msg.header.stamp, frame_id=self.wire.frame))
            return
        p, q = msg.pose.position, msg.pose.orientation
        pose = CameraPose(np.array([p.x, p.y, p.z]), quaternion_to_rotation(q.x, q.y, q.z, q.w))
        rgb, depth = self.renderer.render(pose, camera_faces=self.faces)
        self.wire.publish(rgb, depth, msg.header.stamp)
