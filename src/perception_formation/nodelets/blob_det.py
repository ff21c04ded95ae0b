"""BlobDet: coloured plates in the drone's downward RGB-D camera, as world-frame detections with covariance.

Glue only: the per-frame computation is perception_formation.perception.blob_locator. Colour and aligned depth
images are paired with an approximate-time synchroniser; camera_info is cached when it arrives; the camera pose
is looked up in tf at the image's stamp. One DetectionArray is published per frame (also when empty) stamped with
the image time, and none while camera_info or tf is missing. Frames that cannot be trusted (encoding, size,
non-finite pose) are dropped with a throttled warning.
"""

import message_filters
import numpy as np
import rospy
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image

from perception_formation.msg import Detection, DetectionArray
from perception_formation.nodelets.base import Component, ParamError
from perception_formation.perception.blob_detector import RETRIEVAL_MODES, BlobDetector, to_bgr
from perception_formation.perception.blob_locator import BlobLocator
from perception_formation.perception.color_sets import DEFAULT_COLOR_SETS, DEFAULT_COLORS, select_color_set
from perception_formation.perception.projection import CameraIntrinsics, RGBDCamera, quaternion_to_rotation

_LAYOUT = {"rgb8": (np.uint8, 3), "bgr8": (np.uint8, 3), "16UC1": (np.uint16, 1), "32FC1": (np.float32, 1)}
COLOR_ENCODINGS = ("rgb8", "bgr8")
DEPTH_ENCODINGS = ("16UC1", "32FC1")
_WARN_PERIOD = 5.0
_IMAGE_BUFF_SIZE = 2**24  # rospy's default 64 kB receive buffer adds latency to 1 MB images


def image_to_array(msg, encodings):
    """Zero-copy numpy view (H x W x 3 uint8 or H x W uint16/float32) of a sensor_msgs/Image; ValueError if its
    encoding is not in `encodings`, it is empty or its size fields do not match its data."""
    if msg.encoding not in encodings:
        raise ValueError("encoding %r is not one of %s" % (msg.encoding, ", ".join(encodings)))
    dtype, channels = _LAYOUT[msg.encoding]
    height, width, step = msg.height, msg.width, msg.step
    if height == 0 or width == 0:
        raise ValueError("empty %dx%d image" % (width, height))
    itemsize = np.dtype(dtype).itemsize
    if step < width * channels * itemsize or step % itemsize or len(msg.data) < step * height:
        raise ValueError("malformed image: %dx%d step %d with %d bytes" % (width, height, step, len(msg.data)))
    wire = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    array = np.frombuffer(msg.data, dtype=wire, count=height * step // itemsize).reshape(height, step // itemsize)
    array = array[:, : width * channels]
    if wire != np.dtype(dtype):
        array = array.astype(dtype)
    if channels > 1:
        array = array.reshape(height, width, channels)
    return np.ascontiguousarray(array)


def build_detection_array(header, world_frame, uav_name, camera_frame, camera_position, detections):
    """DetectionArray message of one frame's detections (core Detection tuples)."""
    out = DetectionArray()
    out.header.stamp = header.stamp
    out.header.frame_id = world_frame
    out.uav_name = uav_name
    out.camera_frame_id = camera_frame
    out.camera_position.x, out.camera_position.y, out.camera_position.z = (float(c) for c in camera_position)
    for det in detections:
        msg = Detection()
        msg.color = det.label
        msg.position.x, msg.position.y, msg.position.z = (float(c) for c in det.position)
        msg.position_covariance = det.covariance.reshape(9).tolist()
        msg.pixel_area = det.area
        msg.pixel_u = det.u
        msg.pixel_v = det.v
        msg.depth = det.depth
        out.detections.append(msg)
    return out


def bgr_image_msg(header, bgr):
    """sensor_msgs/Image (bgr8) of an H x W x 3 uint8 array."""
    msg = Image()
    msg.header = header
    msg.height, msg.width = bgr.shape[:2]
    msg.encoding = "bgr8"
    msg.step = bgr.shape[1] * 3
    msg.data = np.ascontiguousarray(bgr).tobytes()
    return msg


def process_frame(locator, camera, rgb_msg, depth_msg, transform, world_frame, uav_name, camera_frame):
    """(DetectionArray, colour array, blobs) of one synchronised frame: everything BlobDet does per frame except
    the transport and the tf lookup. `transform` is the geometry_msgs/Transform world <- optical at the image
    stamp. ValueError (frame to drop) on a bad encoding, empty or inconsistent images or a non-finite pose."""
    color = image_to_array(rgb_msg, COLOR_ENCODINGS)
    depth = image_to_array(depth_msg, DEPTH_ENCODINGS)
    q, t = transform.rotation, transform.translation
    rotation = quaternion_to_rotation(q.x, q.y, q.z, q.w)
    translation = np.array([t.x, t.y, t.z])
    if not np.all(np.isfinite(translation)):
        raise ValueError("non-finite camera translation %r" % (translation.tolist(),))
    detections, blobs = locator.process(
        color, rgb_msg.encoding, depth, depth_msg.encoding, camera, rotation, translation
    )
    msg = build_detection_array(rgb_msg.header, world_frame, uav_name, camera_frame, translation, detections)
    return msg, color, blobs


class BlobDet(Component):
    """Per-drone coloured-object detector on the downward RGB-D camera."""

    default_name = "blob_det"

    def initialize(self):
        self.load_identity()

        color_set = self.param("color_set", "ground", kind=str)
        color_sets = self.param("color_sets", DEFAULT_COLOR_SETS, kind=dict)
        colors = dict(DEFAULT_COLORS)  # a user file may override single colours; the others keep the defaults
        colors.update(self.param("colors", DEFAULT_COLORS, kind=dict))
        try:
            selected = select_color_set(color_set, color_sets, colors)
        except ValueError as err:
            raise ParamError("parameter %s = %r is refused: %s" % (self.private("color_set"), color_set, err))
        min_blob_area = self.param("min_blob_area", 200.0, kind=float, check=lambda a: a >= 0, why="[px^2] >= 0")
        morphology = self.param(
            "morphology",
            0,
            kind=int,
            check=lambda k: k >= 0,
            why="0 (off, as the original) or the open/close kernel size [px]",
        )
        retrieval = self.param(
            "contour_retrieval",
            "tree",
            kind=str,
            check=lambda r: r in RETRIEVAL_MODES,
            why="tree (original: holes are blobs too) or external",
        )
        min_depth_fraction = self.param(
            "min_depth_fraction",
            0.3,
            kind=float,
            check=lambda f: 0 < f <= 1,
            why="fraction of a blob's pixels that need a valid depth, in (0, 1]",
        )
        self.sync_slop = self.param("sync_slop", 0.05, kind=float, check=lambda s: s > 0, why="[s] > 0")
        self.skip_first_frames = self.param(
            "skip_first_frames",
            10,
            kind=int,
            check=lambda n: n >= 0,
            why="number of frames ignored at start (exposure settling), >= 0",
        )
        self.tf_timeout = self.param("tf_timeout", 0.05, kind=float, check=lambda t: t >= 0, why="[s] >= 0")
        noise = {
            "pixel_sigma": self.param("pixel_sigma", 1.0, kind=float, check=lambda s: s > 0, why="[px] > 0"),
            "depth_sigma0": self.param("depth_sigma0", 0.005, kind=float, check=lambda s: s >= 0, why="[m] >= 0"),
            "depth_sigma_k": self.param(
                "depth_sigma_k",
                0.002,
                kind=float,
                check=lambda s: s >= 0,
                why="[1/m] >= 0 (depth sigma = sigma0 + k d^2)",
            ),
            "min_depth": self.param("min_depth", 0.2, kind=float, check=lambda d: d >= 0, why="[m] >= 0"),
        }
        noise["max_depth"] = self.param(
            "max_depth", 15.0, kind=float, check=lambda d: d > noise["min_depth"], why="[m] > min_depth"
        )
        self.noise = noise
        self.image_topic = self.relative(
            self.param("camera/image_topic", "rgbd_down/color/image_raw", kind=str, check=bool)
        )
        self.depth_topic = self.relative(
            self.param("camera/depth_topic", "rgbd_down/aligned_depth_to_color/image_raw", kind=str, check=bool)
        )
        self.info_topic = self.relative(
            self.param("camera/info_topic", "rgbd_down/color/camera_info", kind=str, check=bool)
        )

        detector = BlobDetector(selected, min_area=min_blob_area, morphology=morphology, retrieval=retrieval)
        self.locator = BlobLocator(detector, min_valid_fraction=min_depth_fraction)
        self.camera = None  # RGBDCamera of the last valid camera_info, guarded by self.lock
        self._camera_key = None
        self.camera_frame = ""
        self.frames_seen = 0

        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub_detections = rospy.Publisher(self.private("detections"), DetectionArray, queue_size=1)
        self.pub_debug = rospy.Publisher(self.private("debug_image"), Image, queue_size=1)
        self.sub_info = rospy.Subscriber(self.info_topic, CameraInfo, self.on_camera_info, queue_size=1)
        self.sub_image = message_filters.Subscriber(self.image_topic, Image, queue_size=2, buff_size=_IMAGE_BUFF_SIZE)
        self.sub_depth = message_filters.Subscriber(self.depth_topic, Image, queue_size=2, buff_size=_IMAGE_BUFF_SIZE)
        self.sync = message_filters.ApproximateTimeSynchronizer([self.sub_image, self.sub_depth], 10, self.sync_slop)
        self.sync.registerCallback(self.on_rgbd)
        rospy.loginfo(
            "[%s] colours %s (set %s), world frame %s, camera %s",
            self.name,
            ", ".join(c.name for c in selected),
            color_set,
            self.world_frame,
            self.image_topic,
        )
        self.is_initialized = True

    def shutdown(self):
        for sub in (self.sub_info, self.sub_image.sub, self.sub_depth.sub):
            sub.unregister()
        self.pub_detections.unregister()
        self.pub_debug.unregister()

    # -- callbacks ---------------------------------------------------------------------------------------------
    def on_camera_info(self, msg):
        if not self.is_initialized:
            return
        key = (tuple(msg.K), tuple(msg.D), msg.width, msg.height, msg.distortion_model)
        with self.lock:
            if key == self._camera_key:
                self.camera_frame = msg.header.frame_id
                return
        try:
            camera = RGBDCamera(
                CameraIntrinsics(msg.K, msg.D, msg.width, msg.height, msg.distortion_model), **self.noise
            )
        except ValueError as err:
            rospy.logwarn_throttle(
                _WARN_PERIOD, "[%s] ignoring camera_info on %s: %s" % (self.name, self.info_topic, err)
            )
            return
        with self.lock:
            self.camera, self._camera_key, self.camera_frame = camera, key, msg.header.frame_id

    def on_rgbd(self, rgb_msg, depth_msg):
        if not self.is_initialized:
            return
        with self.lock:
            camera, info_frame = self.camera, self.camera_frame
            self.frames_seen += 1
            warming_up = self.frames_seen <= self.skip_first_frames
        if warming_up:
            return
        if camera is None:
            rospy.logwarn_throttle(
                _WARN_PERIOD, "[%s] no valid camera_info on %s yet: no detections" % (self.name, self.info_topic)
            )
            return
        camera_frame = rgb_msg.header.frame_id or info_frame
        stamp = rgb_msg.header.stamp
        if not camera_frame or stamp.is_zero():
            rospy.logwarn_throttle(_WARN_PERIOD, "[%s] dropping frame: image without frame_id or stamp" % self.name)
            return
        try:
            tf = self.tf_buffer.lookup_transform(
                self.world_frame, camera_frame, stamp, rospy.Duration(self.tf_timeout)
            ).transform
        except tf2_ros.TransformException as err:  # lookup, connectivity, extrapolation, timeout
            rospy.logwarn_throttle(
                _WARN_PERIOD,
                "[%s] no transform %s <- %s at the image time: no detections (%s)"
                % (self.name, self.world_frame, camera_frame, err),
            )
            return
        try:
            msg, color, blobs = process_frame(
                self.locator, camera, rgb_msg, depth_msg, tf, self.world_frame, self.uav_name, camera_frame
            )
        except ValueError as err:
            rospy.logwarn_throttle(_WARN_PERIOD, "[%s] dropping frame: %s" % (self.name, err))
            return
        self.pub_detections.publish(msg)
        if self.pub_debug.get_num_connections() > 0:
            bgr = to_bgr(color, rgb_msg.encoding)
            bgr = self.locator.detector.draw(bgr.copy() if bgr is color else bgr, blobs)
            self.pub_debug.publish(bgr_image_msg(rgb_msg.header, bgr))
