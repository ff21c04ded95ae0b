"""BlobDet: coloured plates in the drone's downward RGB-D camera, as world-frame detections with covariance.

Glue only: the per-frame computation is perception_formation.perception.blob_locator. Colour and aligned depth
images are paired with an approximate-time synchroniser; camera_info is cached when it arrives; the camera pose
is looked up in tf at the image's stamp. The pairing runs in the thread that delivers the images (in the nodelet
manager: the camera's own, nodelets.intraprocess.synchronous) and hands each pair to one worker thread that keeps
only the newest pair waiting, so a slow detector skips stale frames and never holds up the camera; that worker
also runs the in-process subscribers of the detections (SensFuse, MotionOptimizer), so a slow fusion makes the
detector skip frames too instead of queueing stale detections. One DetectionArray is published per frame (also
when empty) stamped with the image time, and none while camera_info or tf is missing. Frames that cannot be
trusted (encoding, size, data length, a stamp outside the window of now, non-finite pose) and camera_info that
OpenCV would refuse are dropped with a throttled warning (bounds: parameter `input_bounds`, see
fusion.input_validation); the stamp is checked before the tf lookup. Both callbacks are guarded: nothing raised
in the frame worker's callback escapes into it.
"""

import message_filters
import numpy as np
import rospy
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image

from perception_formation.msg import Detection, DetectionArray
from perception_formation.nodelets import inputs, intraprocess
from perception_formation.nodelets.base import Component, NewestWorker, ParamError
from perception_formation.nodelets.diagnostics import Diagnostics, Timed, Window, blob_det_report
from perception_formation.nodelets.reconfigure import blob_det_server
from perception_formation.params import Param, Rule, at_least, non_empty, nonnegative, positive, within
from perception_formation.perception.blob_detector import RETRIEVAL_MODES, BlobDetector, to_bgr
from perception_formation.perception.blob_locator import BlobLocator
from perception_formation.perception.color_sets import DEFAULT_COLOR_SETS, DEFAULT_COLORS, select_color_set
from perception_formation.perception.image_encodings import BGR8, COLOR_ENCODINGS, DEPTH_ENCODINGS, LAYOUT
from perception_formation.perception.projection import CameraIntrinsics, RGBDCamera, quaternion_to_rotation

_WARN_PERIOD = 5.0
PARAMS = (
    Param("color_set", str, "ground"),
    Param("color_sets", dict, DEFAULT_COLOR_SETS),
    Param("colors", dict, DEFAULT_COLORS),
    Param("min_blob_area", float, 200.0, nonnegative("[px^2]")),
    Param(
        "morphology", int, 0, Rule(lambda k, _: k >= 0, "0 (off, as the original) or the open/close kernel size [px]")
    ),
    Param(
        "contour_retrieval",
        str,
        "tree",
        Rule(lambda r, _: r in RETRIEVAL_MODES, "tree (original: holes are blobs too) or external"),
    ),
    Param("min_depth_fraction", float, 0.3, within(0, 1, "fraction of a blob's pixels that need a valid depth,")),
    Param("sync_slop", float, 0.05, positive("[s]")),
    Param("skip_first_frames", int, 10, at_least(0, "number of frames ignored at start (exposure settling),")),
    Param("tf_timeout", float, 0.05, nonnegative("[s]")),
    Param("pixel_sigma", float, 1.0, positive("[px]")),
    Param("depth_sigma0", float, 0.005, nonnegative("[m]")),
    Param("depth_sigma_k", float, 0.002, nonnegative("[1/m] (depth sigma = sigma0 + k d^2)")),
    Param("min_depth", float, 0.2, nonnegative("[m]")),
    Param("max_depth", float, 15.0, Rule(lambda d, v: d > v["min_depth"], "[m] > min_depth")),
    Param("camera/image_topic", str, "rgbd_down/color/image_raw", non_empty("a topic")),
    Param("camera/depth_topic", str, "rgbd_down/aligned_depth_to_color/image_raw", non_empty("a topic")),
    Param("camera/info_topic", str, "rgbd_down/color/camera_info", non_empty("a topic")),
)
_IMAGE_BUFF_SIZE = 2**24  # rospy's default 64 kB receive buffer adds latency to 1 MB images


def image_to_array(msg, encodings):
    """Zero-copy numpy view (H x W x 3 uint8 or H x W uint16/float32) of a sensor_msgs/Image; ValueError if its
    encoding is not in `encodings`, it is empty or its size fields do not match its data."""
    if msg.encoding not in encodings:
        raise ValueError("encoding %r is not one of %s" % (msg.encoding, ", ".join(encodings)))
    dtype, channels = LAYOUT[msg.encoding]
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
    """DetectionArray message of one frame's detections (perception.blob_locator.WorldDetection tuples)."""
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
    msg.encoding = BGR8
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
        v = self.params(PARAMS)
        self.locator = self.build_locator(v)
        self.sync_slop = v["sync_slop"]
        self.skip_first_frames = v["skip_first_frames"]
        self.tf_timeout = v["tf_timeout"]
        self.noise = self.camera_noise(v)
        self.image_topic = self.relative(v["camera/image_topic"])
        self.depth_topic = self.relative(v["camera/depth_topic"])
        self.info_topic = self.relative(v["camera/info_topic"])
        self.bounds = self.load_input_bounds()
        self.camera = None  # RGBDCamera of the last valid camera_info, guarded by self.lock
        self._camera_key = None
        self.camera_frame = ""
        self.frames_seen = 0

        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub_detections = rospy.Publisher(self.private("detections"), DetectionArray, queue_size=1)
        self.pub_debug = rospy.Publisher(self.private("debug_image"), Image, queue_size=1)
        self.sub_info = rospy.Subscriber(
            self.info_topic, CameraInfo, self.guarded(self.on_camera_info, "camera_info callback"), queue_size=1
        )
        self.sub_image = message_filters.Subscriber(self.image_topic, Image, queue_size=2, buff_size=_IMAGE_BUFF_SIZE)
        self.sub_depth = message_filters.Subscriber(self.depth_topic, Image, queue_size=2, buff_size=_IMAGE_BUFF_SIZE)
        self.sync = message_filters.ApproximateTimeSynchronizer([self.sub_image, self.sub_depth], 10, self.sync_slop)
        self.worker = NewestWorker(self.guarded(self.on_rgbd, "RGB-D frame callback"), "%s frames" % self.name)
        self.sync.registerCallback(self.worker.put)
        for endpoint in (self.sub_info, self.sub_image.sub, self.sub_depth.sub, self.pub_detections):
            intraprocess.synchronous(endpoint)
        self.diagnostic_frames = Window()  # frames and their processing times since the last diagnostics report
        self.diagnostics = Diagnostics(self, blob_det_report)
        self.reconfigure = blob_det_server(self, PARAMS, v)
        rospy.loginfo(
            "[%s] colours %s (set %s), world frame %s, camera %s",
            self.name,
            ", ".join(c.name for c in self.locator.detector.colors),
            v["color_set"],
            self.world_frame,
            self.image_topic,
        )
        self.is_initialized = True

    def build_locator(self, v):
        """The BlobLocator of the loaded parameter values `v` (start-up and reconfigure); ParamError if refused."""
        colors = dict(DEFAULT_COLORS)  # a user file may override single colours; the others keep the defaults
        colors.update(v["colors"])
        try:
            selected = select_color_set(v["color_set"], v["color_sets"], colors)
        except ValueError as err:
            raise ParamError("parameter %s = %r is refused: %s" % (self.private("color_set"), v["color_set"], err))
        detector = BlobDetector(
            selected, min_area=v["min_blob_area"], morphology=v["morphology"], retrieval=v["contour_retrieval"]
        )
        return BlobLocator(detector, min_valid_fraction=v["min_depth_fraction"])

    @staticmethod
    def camera_noise(v):
        """The RGBDCamera noise model's and depth window's arguments of the loaded values `v`."""
        return {key: v[key] for key in ("pixel_sigma", "depth_sigma0", "depth_sigma_k", "min_depth", "max_depth")}

    def shutdown(self):
        self.worker.close()
        self.diagnostics.shutdown()
        self.reconfigure.shutdown()
        for sub in (self.sub_info, self.sub_image.sub, self.sub_depth.sub):
            sub.unregister()
        self.pub_detections.unregister()
        self.pub_debug.unregister()

    # -- callbacks ---------------------------------------------------------------------------------------------
    def on_camera_info(self, msg):
        # no is_initialized guard: everything used here exists before the subscriber, and a latched camera_info
        # (a bag, a static camera) that arrives while initialize() finishes would otherwise be lost for good
        problem = inputs.problem_of_camera_info(self.bounds, msg)
        if problem is not None:
            self.drop(self.info_topic, problem)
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
            self.drop(self.info_topic, err)
            return
        with self.lock:
            self.camera, self._camera_key, self.camera_frame = camera, key, msg.header.frame_id

    def on_rgbd(self, rgb_msg, depth_msg):
        if not self.is_initialized:
            return
        with Timed(self.diagnostic_frames):
            frame = self._on_rgbd(rgb_msg, depth_msg)
        if frame is not None:  # outside the timing: the in-process subscribers run in this thread
            self._publish(rgb_msg, *frame)

    def _publish(self, rgb_msg, msg, color, blobs):
        self.pub_detections.publish(msg)
        if self.pub_debug.get_num_connections() > 0:
            bgr = to_bgr(color, rgb_msg.encoding)
            bgr = self.locator.detector.draw(bgr.copy() if bgr is color else bgr, blobs)
            self.pub_debug.publish(bgr_image_msg(rgb_msg.header, bgr))

    def _on_rgbd(self, rgb_msg, depth_msg):
        """(detections message, colour array, blobs) of one frame, or None (dropped, or nothing to publish)."""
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
            self.drop(self.image_topic, "image without frame_id or stamp")
            return
        size = (camera.intrinsics.width, camera.intrinsics.height)
        for topic, image, encodings in (
            (self.image_topic, rgb_msg, COLOR_ENCODINGS),
            (self.depth_topic, depth_msg, DEPTH_ENCODINGS),
        ):
            problem = inputs.problem_of_image_stamp(self.bounds, image, rospy.get_time()) or inputs.problem_of_image(
                self.bounds, image, encodings, size
            )
            if problem is not None:
                self.drop(topic, problem)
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
            return process_frame(
                self.locator, camera, rgb_msg, depth_msg, tf, self.world_frame, self.uav_name, camera_frame
            )
        except ValueError as err:
            self.drop(self.image_topic, err)
            return None
