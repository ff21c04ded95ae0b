"""BlobDet's message handling without a master: Image -> numpy, one frame -> DetectionArray, bad frames refused."""

import math

import cv2
import numpy as np
import pytest
import rospy
from geometry_msgs.msg import Transform
from sensor_msgs.msg import Image

from perception_formation.nodelets.blob_det import bgr_image_msg, image_to_array, process_frame
from perception_formation.perception.blob_detector import BlobDetector
from perception_formation.perception.blob_locator import BlobLocator
from perception_formation.perception.color_sets import select_color_set
from perception_formation.perception.image_encodings import COLOR_ENCODINGS, DEPTH_ENCODINGS
from perception_formation.perception.projection import CameraIntrinsics, RGBDCamera
from perception_formation.perception.synthetic_images import render_nadir

W, H = 640, 480
FX = FY = 615.0
CX, CY = 319.5, 239.5
PLATES = [("red", (1.0, -0.5)), ("blue", (-0.8, 0.6))]


def msg_of(array, encoding, step=None, bigendian=False):
    msg = Image(height=array.shape[0], width=array.shape[1], encoding=encoding, is_bigendian=bigendian)
    row = array.reshape(array.shape[0], -1)
    if bigendian:
        row = row.astype(row.dtype.newbyteorder(">"))
    raw = row.view(np.uint8).reshape(array.shape[0], -1)
    msg.step = step or raw.shape[1]
    padded = np.zeros((array.shape[0], msg.step), np.uint8)
    padded[:, : raw.shape[1]] = raw
    msg.data = padded.tobytes()
    return msg


def nadir_transform(x, y, z):
    t = Transform()
    t.translation.x, t.translation.y, t.translation.z = x, y, z
    s = math.sqrt(0.5)
    t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w = s, -s, 0.0, 0.0
    return t


def test_image_to_array_round_trips_every_encoding_with_row_padding():
    rng = np.random.RandomState(0)
    rgb = rng.randint(0, 256, (5, 7, 3)).astype(np.uint8)
    mm = rng.randint(0, 65536, (5, 7)).astype(np.uint16)
    metres = rng.uniform(0, 10, (5, 7)).astype(np.float32)
    assert np.array_equal(image_to_array(msg_of(rgb, "rgb8", step=32), COLOR_ENCODINGS), rgb)
    assert np.array_equal(image_to_array(msg_of(rgb, "bgr8"), COLOR_ENCODINGS), rgb)
    assert np.array_equal(image_to_array(msg_of(mm, "16UC1", step=16), DEPTH_ENCODINGS), mm)
    assert np.array_equal(image_to_array(msg_of(mm, "16UC1", bigendian=True), DEPTH_ENCODINGS), mm)
    assert np.array_equal(image_to_array(msg_of(metres, "32FC1", step=32), DEPTH_ENCODINGS), metres)


def test_image_to_array_refuses_bad_images():
    rgb = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ValueError, match="encoding 'mono8'"):
        image_to_array(msg_of(rgb[:, :, 0], "mono8"), COLOR_ENCODINGS)
    with pytest.raises(ValueError, match="empty"):
        image_to_array(Image(encoding="rgb8"), COLOR_ENCODINGS)
    short = msg_of(rgb, "rgb8")
    short.data = short.data[:-1]
    with pytest.raises(ValueError, match="malformed"):
        image_to_array(short, COLOR_ENCODINGS)
    narrow = msg_of(rgb, "rgb8")
    narrow.step = 11
    with pytest.raises(ValueError, match="malformed"):
        image_to_array(narrow, COLOR_ENCODINGS)


@pytest.fixture(scope="module")
def frame():
    bgr, depth = render_nadir(PLATES, (0.0, 0.0, 4.0), FX, FY, CX, CY, W, H, plate_top=0.01, seed=2)
    rgb_msg = msg_of(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), "rgb8")
    rgb_msg.header.stamp = rospy.Time(12, 345)
    depth_msg = msg_of(np.round(depth * 1000).astype(np.uint16), "16UC1")
    locator = BlobLocator(BlobDetector(select_color_set("ground")))
    camera = RGBDCamera(CameraIntrinsics([FX, 0, CX, 0, FY, CY, 0, 0, 1], [0.0] * 5, W, H))
    return locator, camera, rgb_msg, depth_msg


def test_process_frame_builds_the_detection_array(frame):
    locator, camera, rgb_msg, depth_msg = frame
    msg, color, blobs = process_frame(
        locator,
        camera,
        rgb_msg,
        depth_msg,
        nadir_transform(0.0, 0.0, 4.0),
        "uav1/gps_origin",
        "uav1",
        "uav1/rgbd_down/color_optical",
    )
    assert msg.header.stamp == rospy.Time(12, 345) and msg.header.frame_id == "uav1/gps_origin"
    assert msg.uav_name == "uav1" and msg.camera_frame_id == "uav1/rgbd_down/color_optical"
    assert (msg.camera_position.x, msg.camera_position.y, msg.camera_position.z) == (0.0, 0.0, 4.0)
    assert color.shape == (H, W, 3) and len(blobs) == 2
    truth = dict(PLATES)
    for d in msg.detections:
        x, y = truth[d.color]
        assert d.position.x == pytest.approx(x, abs=0.01) and d.position.y == pytest.approx(y, abs=0.01)
        assert d.position.z == pytest.approx(0.01, abs=0.005)
        assert d.depth == pytest.approx(3.99, abs=0.002)
        assert len(d.position_covariance) == 9 and d.pixel_area > 200
    bgr = locator.detector.draw(cv2.cvtColor(color, cv2.COLOR_RGB2BGR), blobs)
    debug = bgr_image_msg(rgb_msg.header, bgr)
    assert debug.encoding == "bgr8" and debug.step == 3 * W and len(debug.data) == 3 * W * H


@pytest.mark.parametrize(
    "field, value", [("translation.x", float("nan")), ("rotation.w", float("inf")), ("rotation.w", 0.5)]
)
def test_process_frame_refuses_a_bad_pose(frame, field, value):
    locator, camera, rgb_msg, depth_msg = frame
    transform = nadir_transform(0.0, 0.0, 4.0)
    part, attr = field.split(".")
    setattr(getattr(transform, part), attr, value)
    with pytest.raises(ValueError):
        process_frame(locator, camera, rgb_msg, depth_msg, transform, "w", "uav1", "c")
