"""One synthetic RGB-D frame of a nadir camera over plates -> world detections with covariance."""

import cv2
import numpy as np
import pytest

from perception_formation.perception.blob_detector import BlobDetector
from perception_formation.perception.blob_locator import BlobLocator
from perception_formation.perception.color_sets import select_color_set
from perception_formation.perception.projection import CameraIntrinsics, RGBDCamera
from perception_formation.perception.synthetic_images import R_WORLD_OPTICAL_NADIR, render_nadir

W, H = 640, 480
FX = FY = 615.0
CX, CY = 319.5, 239.5
R_NADIR = R_WORLD_OPTICAL_NADIR
CAMERA_POS = np.array([5.0, 4.0, 5.0])
PLATE_TOP = 0.15  # 0.3 m cubes centred at z = 0, as the original's worlds
PLATES = {"red": (5.0, 3.0), "blue": (5.6, 4.4), "purple": (4.2, 4.9)}


def render(depth_encoding="16UC1"):
    """BGR image and aligned depth of PLATES seen from CAMERA_POS looking straight down."""
    img, depth = render_nadir(list(PLATES.items()), CAMERA_POS, FX, FY, CX, CY, W, H, plate_top=PLATE_TOP, seed=5)
    if depth_encoding == "16UC1":
        return img, np.round(depth * 1000).astype(np.uint16)
    return img, depth.astype(np.float32)


def make_locator():
    return BlobLocator(BlobDetector(select_color_set("ground")))


def make_camera(**noise):
    return RGBDCamera(CameraIntrinsics([FX, 0, CX, 0, FY, CY, 0, 0, 1], [0.0] * 5, W, H), **noise)


@pytest.mark.parametrize("depth_encoding", ["16UC1", "32FC1"])
@pytest.mark.parametrize("color_encoding", ["bgr8", "rgb8"])
def test_plates_are_located_within_a_centimetre(color_encoding, depth_encoding):
    img, depth = render(depth_encoding)
    if color_encoding == "rgb8":
        img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    # sensor noise holes: 0 / NaN in a tenth of the pixels
    holes = np.random.RandomState(2).rand(H, W) < 0.1
    depth[holes] = 0 if depth_encoding == "16UC1" else np.nan
    detections, blobs = make_locator().process(
        img, color_encoding, depth, depth_encoding, make_camera(), R_NADIR, CAMERA_POS
    )
    assert len(blobs) == 3
    assert sorted(d.label for d in detections) == ["blue", "purple", "red"]
    for d in detections:
        x, y = PLATES[d.label]
        assert d.position == pytest.approx([x, y, PLATE_TOP], abs=0.01)
        assert d.depth == pytest.approx(CAMERA_POS[2] - PLATE_TOP, abs=1e-3)
        assert d.covariance.shape == (3, 3)
        # vertical variance = depth variance of the model at 4.85 m
        assert d.covariance[2, 2] == pytest.approx((0.005 + 0.002 * 4.85**2) ** 2, rel=1e-3)


def test_blob_without_valid_depth_is_dropped_not_put_at_the_camera():
    img, depth = render("16UC1")
    depth[:, :] = 0
    detections, blobs = make_locator().process(img, "bgr8", depth, "16UC1", make_camera(), R_NADIR, CAMERA_POS)
    assert len(blobs) == 3 and detections == []


def test_inconsistent_frames_are_refused():
    img, depth = render("16UC1")
    locator, cam = make_locator(), make_camera()
    with pytest.raises(ValueError, match="sizes differ"):
        locator.process(img, "bgr8", depth[:, :320], "16UC1", cam, R_NADIR, CAMERA_POS)
    with pytest.raises(ValueError, match="encoding"):
        locator.process(img, "bgr8", depth, "mono16", cam, R_NADIR, CAMERA_POS)
    with pytest.raises(ValueError, match="encoding"):
        locator.process(img, "mono8", depth, "16UC1", cam, R_NADIR, CAMERA_POS)
    with pytest.raises(ValueError, match="camera_info is for"):
        small = RGBDCamera(CameraIntrinsics([FX, 0, CX, 0, FY, CY, 0, 0, 1], [], 320, 240))
        locator.process(img, "bgr8", depth, "16UC1", small, R_NADIR, CAMERA_POS)
    with pytest.raises(ValueError, match="non-finite"):
        locator.process(img, "bgr8", depth, "16UC1", cam, R_NADIR, [np.nan, 0.0, 0.0])


def test_min_valid_fraction_is_checked():
    with pytest.raises(ValueError, match="min_valid_fraction"):
        BlobLocator(BlobDetector(select_color_set("ground")), min_valid_fraction=0.0)
