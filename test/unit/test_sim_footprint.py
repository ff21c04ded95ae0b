"""Camera footprint of the simulated D435 on the ground: size from the intrinsics, placement from the pose."""

import math

import numpy as np

from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.sim.flight import rotation_from_tilt
from perception_formation.sim.footprint import ground_footprint
from perception_formation.sim.renderer import R_FCU_OPTICAL_DOWN, CameraPose

SENSOR = RGBDSensorModel.realsense_d435()


def _nadir(position, heading=0.0):
    c, s = math.cos(heading), math.sin(heading)
    yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return CameraPose(position, yaw @ R_FCU_OPTICAL_DOWN)


def _sides(corners):
    return [float(np.linalg.norm(corners[(i + 1) % 4] - corners[i])) for i in range(4)]


def test_nadir_footprint_from_5_m_matches_the_intrinsics():
    corners = ground_footprint(_nadir([2.0, -1.0, 5.0]), SENSOR)
    # 640 px / 615 px * 5 m across the image, 480 px / 615 px * 5 m along it
    across, along = 640.0 / 615.0 * 5.0, 480.0 / 615.0 * 5.0
    assert abs(across - 5.2033) < 1e-3 and abs(along - 3.9024) < 1e-3
    top, right, bottom, left = _sides(corners)
    assert math.isclose(top, across, rel_tol=1e-9) and math.isclose(bottom, across, rel_tol=1e-9)
    assert math.isclose(right, along, rel_tol=1e-9) and math.isclose(left, along, rel_tol=1e-9)
    np.testing.assert_allclose(corners[:, 2], 0.0, atol=1e-12)
    # centred under the lens (cx, cy sit in the middle of the pixel grid)
    np.testing.assert_allclose(corners.mean(axis=0)[:2], [2.0, -1.0], atol=1e-9)


def test_nadir_footprint_is_oriented_with_the_image_top_forward():
    corners = ground_footprint(_nadir([0.0, 0.0, 5.0]), SENSOR)
    top_left, top_right, _, bottom_left = corners
    # the top edge is ahead (+x at heading 0) and runs from left (+y) to right (-y): across the image is along y
    assert top_left[0] > 0 and top_right[0] > 0 and bottom_left[0] < 0
    assert top_left[1] > top_right[1]
    rotated = ground_footprint(_nadir([0.0, 0.0, 5.0], heading=0.5 * math.pi), SENSOR)
    np.testing.assert_allclose(rotated[:, :2], np.column_stack([-corners[:, 1], corners[:, 0]]), atol=1e-9)


def test_footprint_scales_with_height_and_stretches_when_tilted():
    low = _sides(ground_footprint(_nadir([0.0, 0.0, 2.5]), SENSOR))
    high = _sides(ground_footprint(_nadir([0.0, 0.0, 5.0]), SENSOR))
    np.testing.assert_allclose(np.array(high), 2.0 * np.array(low), rtol=1e-9)
    tilted = CameraPose.from_body([0.0, 0.0, 5.0], rotation_from_tilt([2.0, 0.0, 9.81], 0.0), (0.0, 0.0, 0.0))
    corners = ground_footprint(tilted, SENSOR)
    forward_edge, _, back_edge, _ = _sides(corners)
    # nose down (thrust tilted forward) turns the camera backwards: the back edge is the far, longer one
    assert back_edge > forward_edge
    assert corners[:, 0].mean() < 0.0


def test_no_footprint_when_the_view_reaches_the_horizon_or_the_lens_is_underground():
    looking_forward = CameraPose([0.0, 0.0, 5.0], np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]))
    assert ground_footprint(looking_forward, SENSOR) is None
    assert ground_footprint(_nadir([0.0, 0.0, -0.1]), SENSOR) is None
