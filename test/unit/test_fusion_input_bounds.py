"""InputBounds: every field that feeds a computation is checked against a physical bound, named when refused."""

import math

import numpy as np
import pytest

from perception_formation.fusion.input_validation import OPENCV_DISTORTION_COUNTS, InputBounds
from perception_formation.safety_area import SafetyArea

AREA = SafetyArea([[-30, -30], [30, -30], [30, 30], [-30, 30]], 0.5, 10.0)
COV3 = 0.01 * np.eye(3)
COV6 = 0.01 * np.eye(6)
K = [600.0, 0.0, 320.0, 0.0, 600.0, 240.0, 0.0, 0.0, 1.0]


def bounds(**values):
    return InputBounds(AREA, **values)


def test_defaults_accept_what_a_flying_team_sends():
    b = bounds()
    assert b.problem_of_estimate([6.0, 5.7, 0.1], [0.0, 0.0, 0.0], COV6, 3.5, 10, [("red", [1, 2, 0], COV3)]) is None
    assert b.problem_of_claim([1.0, 2.0, 5.0], 1, 3, 4.0, 1.5) is None
    assert b.problem_of_goal([6.0, 5.7, 0.0], COV3, 4.0) is None
    assert b.problem_of_detections([("red", [1.0, 2.0, 0.15], COV3)], 100.0, 100.1, [1.0, 2.0, 5.0]) is None
    assert b.problem_of_odometry([1.0, 2.0, 0.0], [0, 0, 0, 1], [1.0, 0, 0], [0, 0, 0.3], 100.0, 100.0) is None
    assert b.problem_of_camera_info(K, [0.0] * 5, 640, 480) is None
    assert b.problem_of_image("rgb8", 640, 480, 1920, 1920 * 480, ("rgb8", "bgr8"), (640, 480)) is None
    assert b.problem_of_image("16UC1", 640, 480, 1280, 1280 * 480, ("16UC1", "32FC1")) is None


@pytest.mark.parametrize(
    "position, field",
    [
        ([1e200, 0.0, 0.0], "beyond"),
        ([1e155, 0.0, 0.0], "beyond"),
        ([math.nan, 0.0, 0.0], "not finite"),
        ([math.inf, 0.0, 0.0], "not finite"),
        ([45.0, 0.0, 0.0], "outside the safety area"),
        ([0.0, 0.0, 25.0], "height band"),
    ],
)
def test_positions_must_lie_within_the_area_plus_the_margin(position, field):
    problem = bounds().problem_of_position(position, "centroid")
    assert problem is not None and problem.startswith("centroid") and field in problem
    assert bounds().problem_of_position([39.0, 0.0, 0.0]) is None  # 9 m outside, margin 10 m


def test_without_an_area_the_maximum_coordinate_bounds_positions():
    b = InputBounds(max_coordinate=100.0)
    assert b.problem_of_position([99.0, -99.0, 0.0]) is None
    assert "beyond 100 m" in b.problem_of_position([0.0, -101.0, 0.0])


@pytest.mark.parametrize(
    "covariance, text",
    [
        (1e-320 * np.eye(3), "eigenvalues"),
        (1e5 * np.eye(3), "entry above"),
        (np.diag([1.0, 1.0, -1.0]), "eigenvalues"),
        (np.array([[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]]), "not symmetric"),
        (np.full((3, 3), math.nan), "not finite"),
        (np.eye(2), "has 4 values"),
    ],
)
def test_covariances_are_spd_with_eigenvalues_in_range(covariance, text):
    problem = bounds().problem_of_covariance(covariance, 3, "position_covariance")
    assert problem.startswith("position_covariance") and text in problem


def test_estimate_fields_are_named():
    b = bounds()

    def problem(**kw):
        args = dict(
            position=[1, 2, 0], velocity=[0, 0, 0], covariance=COV6, spread=2.0, num_objects=3, objects=(), now=None
        )
        args.update(kw)
        return b.problem_of_estimate(**args)

    assert "spread_radius" in problem(spread=1e200)
    assert "spread_radius" in problem(spread=-1.0)
    assert "velocity" in problem(velocity=[100.0, 0, 0])
    assert problem(num_objects=1000) is None  # all drones' maps merged
    assert "num_objects" in problem(num_objects=4294967295)
    assert "objects: 10000 items, at most 64" in problem(objects=[("red", [0, 0, 0], COV3)] * 10000)
    assert "objects[1] position" in problem(objects=[("red", [0, 0, 0], COV3), ("red", [1e150, 0, 0], COV3)])
    assert "objects[0] has no colour" in problem(objects=[("", [0, 0, 0], COV3)])
    assert "stamp" in problem(stamp=4294967295.0, now=100.0)
    assert "stamp" in problem(stamp=10.0, now=100.0)


def test_claims():
    b = bounds()
    assert "slot_index" in b.problem_of_claim([0, 0, 5], 3, 3, 4.0, 0.0)
    assert "slot_index" in b.problem_of_claim([0, 0, 5], -2, 3, 4.0, 0.0)
    assert "search_phase" in b.problem_of_claim([0, 0, 5], 0, 3, 4.0, 1e200)
    assert "formation_radius" in b.problem_of_claim([0, 0, 5], 0, 3, 1e200, 0.0)
    assert "position" in b.problem_of_claim([1e155, 0, 5], 0, 3, 4.0, 0.0)
    assert b.problem_of_claim([0, 0, 5], -1, 3, 0.0, 0.0) is None  # no slot while holding
    strict = bounds(min_formation_radius=4.0)
    assert strict.problem_of_claim([0, 0, 5], -1, 3, 0.0, 0.0) is None
    assert "formation_radius" in strict.problem_of_claim([0, 0, 5], 0, 3, 2.0, 0.0)


def test_goals_and_radius_range():
    b = bounds(min_formation_radius=1.0, max_formation_radius=50.0)
    assert "formation_radius" in b.problem_of_goal([0, 0, 0], COV3, 0.5)
    assert "formation_radius" in b.problem_of_goal([0, 0, 0], COV3, 51.0)
    assert "centroid_covariance" in b.problem_of_goal([0, 0, 0], 1e-320 * np.eye(3), 4.0)


def test_detections_are_capped_and_checked_one_by_one():
    b = bounds()
    det = ("red", [1.0, 1.0, 0.1], COV3)
    assert "detections: 10000 items, at most 256" in b.problem_of_detections([det] * 10000)
    assert "max_object_height" in b.problem_of_detections([det, ("red", [1.0, 1.0, 3.0], COV3)])
    assert "detections[0] covariance" in b.problem_of_detections([("red", [1, 1, 0], np.zeros((3, 3)))])
    assert "camera_position" in b.problem_of_detections([], camera_position=[math.inf, 0, 0])
    assert "stamp" in b.problem_of_detections([], stamp=4294967295.0, now=50.0)
    assert b.problem_of_detections([]) is None  # an empty frame is a frame


def test_odometry():
    b = bounds()
    assert "orientation" in b.problem_of_odometry([0, 0, 0], [0, 0, 0, 0], [0, 0, 0], [0, 0, 0])
    assert "linear velocity" in b.problem_of_odometry([0, 0, 0], [0, 0, 0, 1], [1e150, 0, 0], [0, 0, 0])
    assert "angular velocity" in b.problem_of_odometry([0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, math.nan])
    assert "position" in b.problem_of_odometry([1e200, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])


def test_camera_info():
    b = bounds()
    for count in OPENCV_DISTORTION_COUNTS:
        assert b.problem_of_camera_info(K, [0.01] * count, 640, 480) is None
    assert "1000 coefficients" in b.problem_of_camera_info(K, [0.0] * 1000, 640, 480)
    assert "3 coefficients" in b.problem_of_camera_info(K, [0.0] * 3, 640, 480)
    assert "D" in b.problem_of_camera_info(K, [1e200, 0, 0, 0, 0], 640, 480)
    assert "focal" in b.problem_of_camera_info([0.0] * 9, [], 640, 480)
    assert "focal" in b.problem_of_camera_info([1e150, 0, 320, 0, 600, 240, 0, 0, 1], [], 640, 480)
    assert "K" in b.problem_of_camera_info([math.nan] * 9, [], 640, 480)
    assert "image size" in b.problem_of_camera_info(K, [], 0, 480)
    assert "image size" in b.problem_of_camera_info(K, [], 100000, 480)


def test_images():
    b = bounds()
    rgb = ("rgb8", "bgr8")
    assert "encoding 'mono8'" in b.problem_of_image("mono8", 64, 48, 64, 64 * 48, rgb)
    assert "encoding 'yuv422'" in b.problem_of_image("yuv422", 64, 48, 128, 128 * 48, rgb + ("yuv422",))
    assert "data has 10 bytes" in b.problem_of_image("rgb8", 64, 48, 192, 10, rgb)
    assert "data has" in b.problem_of_image("rgb8", 64, 48, 192, 192 * 48 + 1, rgb)
    assert "step 100" in b.problem_of_image("rgb8", 64, 48, 100, 100 * 48, rgb)
    assert "differs from the camera" in b.problem_of_image("rgb8", 64, 48, 192, 192 * 48, rgb, (640, 480))
    assert "image size" in b.problem_of_image("rgb8", 0, 48, 0, 0, rgb)


def test_bounds_are_parameters_checked_at_start():
    b = InputBounds.from_dict({"max_objects": 10, "area_margin": 0.0}, AREA)
    assert b.max_objects == 10 and b.area_margin == 0.0 and b.max_detections == 256
    with pytest.raises(ValueError, match="unknown input bound"):
        InputBounds.from_dict({"max_object": 10})
    with pytest.raises(ValueError, match="max_variance"):
        InputBounds(max_variance=math.inf)
    with pytest.raises(ValueError, match="max_objects must be an integer"):
        InputBounds(max_objects=2.5)
    with pytest.raises(ValueError, match="min_variance"):
        InputBounds(min_variance=0.0)
    with pytest.raises(ValueError, match="min_variance < max_variance"):
        InputBounds(min_variance=10.0, max_variance=1.0)
