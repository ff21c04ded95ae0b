"""Robust blob depth: median of the valid pixels inside the contour, 16UC1 mm and 32FC1 m."""

import cv2
import numpy as np
import pytest

from perception_formation.perception.depth import blob_depth, check_depth_image

H, W = 120, 160


def square_contour(x0, y0, x1, y1):
    mask = np.zeros((H, W), np.uint8)
    mask[y0:y1, x0:x1] = 255
    contour = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)[-2][0]
    return contour, cv2.boundingRect(contour)


def test_16uc1_median_in_metres_ignores_zeros_and_the_background():
    depth = np.full((H, W), 5000, np.uint16)  # background (ground) at 5 m
    depth[40:80, 60:100] = 4850  # plate top at 4.85 m
    depth[40:50, 60:100] = 0  # a quarter of the plate has no data
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "16UC1", contour, bbox) == pytest.approx(4.85)


def test_32fc1_median_ignores_nan_inf_and_non_positive():
    depth = np.full((H, W), 5.0, np.float32)
    depth[40:80, 60:100] = 2.5
    depth[40:45, 60:100] = np.nan
    depth[45:48, 60:100] = np.inf
    depth[48:50, 60:100] = -1.0
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "32FC1", contour, bbox) == pytest.approx(2.5)


def test_median_is_robust_to_outliers_unlike_one_centre_pixel():
    depth = np.full((H, W), 3000, np.uint16)
    rng = np.random.RandomState(1)
    outliers = rng.rand(40, 40) < 0.2
    patch = depth[40:80, 60:100]
    patch[outliers] = 60000
    patch[20, 20] = 60000  # the centre pixel the original would have read
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "16UC1", contour, bbox) == pytest.approx(3.0)


def test_too_few_valid_pixels_gives_no_depth():
    depth = np.zeros((H, W), np.uint16)
    depth[40:45, 60:100] = 4000  # 5 of 40 rows valid: 12.5 % < 30 %
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "16UC1", contour, bbox) is None
    assert blob_depth(depth, "16UC1", contour, bbox, min_valid_fraction=0.1) == pytest.approx(4.0)
    assert blob_depth(np.zeros((H, W), np.float32), "32FC1", contour, bbox) is None


def test_values_outside_the_sensor_range_are_invalid():
    depth = np.full((H, W), 100, np.uint16)  # 0.1 m: closer than a RealSense can measure
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "16UC1", contour, bbox, min_depth=0.2, max_depth=15.0) is None
    depth[:] = 20000
    assert blob_depth(depth, "16UC1", contour, bbox, min_depth=0.2, max_depth=15.0) is None


def test_only_pixels_inside_the_contour_count():
    """A diagonal band covers ~17 % of its bounding box; the rest of the box sees the ground, which must not enter
    the median (a bounding-box median would give the ground's depth here)."""
    depth = np.full((H, W), 1000, np.uint16)
    mask = np.zeros((H, W), np.uint8)
    cv2.fillPoly(mask, [np.array([[20, 10], [40, 10], [140, 110], [120, 110]], np.int32)], 255)
    depth[mask > 0] = 4000
    contour = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)[-2][0]
    bbox = cv2.boundingRect(contour)
    assert np.median(depth[bbox[1] : bbox[1] + bbox[3], bbox[0] : bbox[0] + bbox[2]]) == 1000
    assert blob_depth(depth, "16UC1", contour, bbox) == pytest.approx(4.0)


def test_check_depth_image():
    check_depth_image(np.zeros((2, 2), np.uint16), "16UC1")
    check_depth_image(np.zeros((2, 2), np.float32), "32FC1")
    with pytest.raises(ValueError, match="encoding"):
        check_depth_image(np.zeros((2, 2), np.uint16), "mono16")
    with pytest.raises(ValueError, match="16UC1"):
        check_depth_image(np.zeros((2, 2), np.float32), "16UC1")
    with pytest.raises(ValueError, match="non-empty"):
        check_depth_image(np.zeros((0, 0), np.float32), "32FC1")


def test_median_of_an_even_count_is_the_mean_of_the_middle_pair():
    depth = np.zeros((H, W), np.uint16)
    depth[40:60, 60:100] = 4000
    depth[60:80, 60:100] = 4003  # 800 + 800 valid pixels
    contour, bbox = square_contour(60, 40, 100, 80)
    assert blob_depth(depth, "16UC1", contour, bbox) == pytest.approx(4.0015)
    depth[79, 99] = 0  # odd count: the middle value
    assert blob_depth(depth, "16UC1", contour, bbox) == pytest.approx(4.0)
