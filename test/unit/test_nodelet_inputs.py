"""The nodelets' message checks (nodelets/inputs.py, issue 18) on plain stand-ins for the messages: the cases of
the fuzzing run that crashed, blocked or poisoned a drone are refused, well-formed messages pass, and the array
length is checked before any element is read."""

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from perception_formation.fusion.input_validation import InputBounds
from perception_formation.nodelets import inputs
from perception_formation.safety_area import SafetyArea

NOW = 100.0
GOOD3 = (0.01 * np.eye(3)).reshape(9).tolist()


def header(stamp=NOW - 0.1):
    return NS(stamp=NS(to_sec=lambda: float(stamp)))


def xyz(x=0.0, y=0.0, z=0.0):
    return NS(x=x, y=y, z=z)


class Untouchable:
    """An array element that fails when read: proves that a too long array is refused before it is unpacked."""

    def __getattr__(self, name):
        raise AssertionError("element read before the length was checked")


def estimate(**fields):
    msg = NS(
        header=header(),
        valid=True,
        position=xyz(6.0, 5.7, 0.0),
        velocity=xyz(),
        covariance=(0.01 * np.eye(6)).reshape(36).tolist(),
        spread_radius=3.5,
        num_objects=10,
        objects=[],
    )
    msg.__dict__.update(fields)
    return msg


def claim(**fields):
    msg = NS(
        header=header(),
        position=xyz(6.0, 0.0, 5.0),
        slot_index=-1,
        formation_radius=4.0,
        search_phase=1.0,
    )
    msg.__dict__.update(fields)
    return msg


def detection(position=(2.0, 2.0, 0.1), color="red", covariance=GOOD3):
    return NS(color=color, position=xyz(*position), position_covariance=covariance)


def detections(items, **fields):
    msg = NS(header=header(), camera_position=xyz(0.0, 0.0, 5.0), detections=items)
    msg.__dict__.update(fields)
    return msg


@pytest.fixture
def bounds():
    area = SafetyArea([[-25.0, -25.0], [25.0, -25.0], [25.0, 25.0], [-25.0, 25.0]], 0.5, 20.0)
    return InputBounds(area)


def test_a_well_formed_estimate_claim_and_frame_pass(bounds):
    assert inputs.problem_of_estimate(bounds, estimate(), NOW) is None
    assert inputs.problem_of_claim(bounds, claim(), 3, NOW) is None
    found, problem, dropped = inputs.detections(bounds, detections([detection()]), NOW)
    assert problem is None and dropped is None and len(found) == 1
    color, position, covariance = found[0]
    assert color == "red" and position.tolist() == [2.0, 2.0, 0.1] and covariance.shape == (3, 3)


@pytest.mark.parametrize(
    "fields,field",
    [
        (dict(spread_radius=1e200), "spread_radius"),  # case 1: became the goal radius, then a ValueError
        (dict(position=xyz(1e308, 1.0, 0.0)), "position"),  # case 5: left the fused estimate non-finite
        (dict(covariance=(1e-320 * np.eye(6)).reshape(36).tolist()), "covariance"),  # case 5
        (dict(header=header(4294967295.0)), "stamp"),
        (dict(num_objects=4294967295), "num_objects"),
    ],
)
def test_absurd_neighbour_estimates_are_refused_naming_the_field(bounds, fields, field):
    problem = inputs.problem_of_estimate(bounds, estimate(**fields), NOW)
    assert problem is not None and field in problem


def test_an_estimate_resting_on_an_old_measurement_is_accepted(bounds):
    assert inputs.problem_of_estimate(bounds, estimate(header=header(NOW - 60.0)), NOW) is None


def test_ten_thousand_objects_are_refused_before_one_is_read(bounds):
    # case 5: 1k-10k objects stalled SensFuse for seconds
    problem = inputs.problem_of_estimate(bounds, estimate(objects=[Untouchable()] * 10000), NOW)
    assert "objects: 10000 items" in problem


def test_ten_thousand_detections_are_refused_before_one_is_read(bounds):
    # case 4: blocked the MotionOptimizer's lock for about two minutes
    found, problem, _ = inputs.detections(bounds, detections([Untouchable()] * 10000), NOW)
    assert found == [] and "detections: 10000 items" in problem


@pytest.mark.parametrize(
    "fields,field",
    [
        (dict(position=xyz(1e155, 0.0, 5.0)), "position"),  # case 1: raised in hungarian_assignment
        (dict(slot_index=2147483647), "slot_index"),
        (dict(formation_radius=1e200), "formation_radius"),
        (dict(search_phase=-1e10), "search_phase"),
        (dict(header=header(1.0)), "stamp"),
    ],
)
def test_absurd_claims_are_refused_naming_the_field(bounds, fields, field):
    problem = inputs.problem_of_claim(bounds, claim(**fields), 3, NOW)
    assert problem is not None and field in problem


def test_a_frame_drops_single_bad_detections_and_keeps_the_rest(bounds):
    items = [detection(), detection((2.0, 2.0, 10.0)), detection(color=""), detection((math.nan, 0.0, 0.0))]
    found, problem, dropped = inputs.detections(bounds, detections(items), NOW)
    assert problem is None and len(found) == 1
    assert "detections[1]" in dropped and "max_object_height" in dropped


def test_a_frame_with_a_bad_stamp_or_camera_position_is_dropped_whole(bounds):
    for fields in (dict(header=header(4294967295.0)), dict(camera_position=xyz(1e200, 0.0, 5.0))):
        found, problem, _ = inputs.detections(bounds, detections([detection()], **fields), NOW)
        assert found == [] and problem is not None


def camera_info(**fields):
    msg = NS(K=[300.0, 0, 160.0, 0, 300.0, 120.0, 0, 0, 1], D=[0.0] * 5, width=320, height=240)
    msg.__dict__.update(fields)
    return msg


def test_camera_info_opencv_would_refuse_is_refused(bounds):
    # case 3: 1000 coefficients made cv2.undistortPoints raise inside the synchroniser's lock
    assert inputs.problem_of_camera_info(bounds, camera_info()) is None
    assert "D: 1000 items" in inputs.problem_of_camera_info(bounds, camera_info(D=[0.001] * 1000))
    assert "OpenCV" in inputs.problem_of_camera_info(bounds, camera_info(D=[0.01] * 3))
    assert "focal" in inputs.problem_of_camera_info(bounds, camera_info(K=[1e150, 0, 160, 0, 1e150, 120, 0, 0, 1]))


def image(**fields):
    msg = NS(header=header(), encoding="rgb8", width=320, height=240, step=960, data=b"\0" * (960 * 240))
    msg.__dict__.update(fields)
    return msg


def test_an_image_stamp_tf2_cannot_handle_is_refused_before_the_lookup(bounds):
    # case 2: a 4294967295 s stamp made tf2 throw std::runtime_error and abort the process
    assert inputs.problem_of_image_stamp(bounds, image(), NOW) is None
    assert "future" in inputs.problem_of_image_stamp(bounds, image(header=header(4294967295.0)), NOW)
    assert "old" in inputs.problem_of_image_stamp(bounds, image(header=header(1.0)), NOW)


def test_images_that_do_not_match_their_fields_or_the_camera_are_refused(bounds):
    encodings = ("rgb8", "bgr8")
    assert inputs.problem_of_image(bounds, image(), encodings, (320, 240)) is None
    assert "encoding" in inputs.problem_of_image(bounds, image(encoding="banana"), encodings, (320, 240))
    assert "data" in inputs.problem_of_image(bounds, image(data=b"\0" * 10), encodings, (320, 240))
    assert "differs" in inputs.problem_of_image(bounds, image(width=48, height=32, step=144), encodings, (320, 240))


def odometry(position=(0.0, 0.0, 5.0), orientation=(0.0, 0.0, 0.0, 1.0), stamp=NOW - 0.05):
    q = NS(x=orientation[0], y=orientation[1], z=orientation[2], w=orientation[3])
    return NS(
        header=header(stamp),
        pose=NS(pose=NS(position=xyz(*position), orientation=q)),
        twist=NS(twist=NS(linear=xyz(), angular=xyz())),
    )


def test_odometry_out_of_the_area_or_with_a_bad_orientation_or_stamp_is_refused(bounds):
    assert inputs.problem_of_odometry(bounds, odometry(), NOW) is None
    assert "position" in inputs.problem_of_odometry(bounds, odometry(position=(1e150, 0.0, 5.0)), NOW)
    assert "quaternion" in inputs.problem_of_odometry(bounds, odometry(orientation=(0.0, 0.0, 0.0, 0.0)), NOW)
    assert "stamp" in inputs.problem_of_odometry(bounds, odometry(stamp=4294967295.0), NOW)


def test_goals_with_an_absurd_radius_or_centroid_or_a_future_stamp_are_refused(bounds):
    def goal(**fields):
        msg = NS(header=header(NOW - 30.0), centroid=xyz(6.0, 5.7, 0.0), formation_radius=4.0)
        msg.__dict__.update(fields)
        return msg

    assert inputs.problem_of_goal(bounds, goal(), NOW) is None  # resting on a measurement 30 s old
    assert "formation_radius" in inputs.problem_of_goal(bounds, goal(formation_radius=1e200), NOW)
    assert "centroid" in inputs.problem_of_goal(bounds, goal(centroid=xyz(1e155, 0.0, 0.0)), NOW)
    assert "stamp" in inputs.problem_of_goal(bounds, goal(header=header(4294967295.0)), NOW)
