"""Observation term (perception_formation.control.observation): footprint, fused covariance, gradient vs FD."""

import math

import numpy as np
import pytest

from perception_formation.control.cost import CostWeights, FormationCost
from perception_formation.control.observation import ObservationModel, rotation_world_optical
from perception_formation.perception.sensor_model import RGBDSensorModel

SENSOR = RGBDSensorModel.realsense_d435()
OBJECTS = np.array([[1.0, 0.5, 0.0], [2.5, -1.0, 0.3], [0.0, 2.0, 0.0]])


def numeric_gradient(term, w, h=1e-5):
    return np.array(
        [(term.value_and_gradient(w + h * e)[0] - term.value_and_gradient(w - h * e)[0]) / (2 * h) for e in np.eye(2)]
    )


def test_rotation_looks_down_and_is_proper():
    for heading in (0.0, 0.7, -2.0):
        rot = rotation_world_optical(heading)
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        np.testing.assert_allclose(rot[:, 2], [0.0, 0.0, -1.0])


def test_object_below_the_camera_has_the_sensor_models_covariance():
    model = ObservationModel(SENSOR, 5.0, softness_px=0.0)
    info = model.information((0.0, 0.0), (0.0, 0.0, 0.0))
    cov = np.linalg.inv(info)
    lateral = (5.0 * SENSOR.pixel_sigma / SENSOR.fx) ** 2
    assert cov[0, 0] == pytest.approx(lateral, rel=1e-3)
    assert cov[2, 2] == pytest.approx(SENSOR.depth_sigma(5.0) ** 2, rel=1e-3)


def test_objects_outside_the_footprint_give_nothing():
    hard = ObservationModel(SENSOR, 5.0, softness_px=0.0)
    soft = ObservationModel(SENSOR, 5.0, softness_px=20.0)
    far = (20.0, 0.0)
    assert not np.any(hard.information(far, (0.0, 0.0, 0.0)))
    assert np.max(np.abs(soft.information(far, (0.0, 0.0, 0.0)))) < 1e-12
    # with nobody seeing it, the object keeps the prior; the centroid of one object then has the prior covariance
    np.testing.assert_allclose(hard.fused_centroid_covariance([far], [(0.0, 0.0, 0.0)]), np.eye(3))


def test_fused_centroid_covariance_is_mean_of_information_fusion():
    model = ObservationModel(SENSOR, 5.0, softness_px=0.0, prior_sigma=2.0)
    cams = [(0.0, 0.0), (1.0, 0.5)]
    sigma = model.fused_centroid_covariance(cams, OBJECTS)
    expected = np.zeros((3, 3))
    for obj in OBJECTS:
        total = np.eye(3) / 4.0
        for cam in cams:
            rot = rotation_world_optical(0.0)
            p_opt = rot.T @ (obj - np.array([cam[0], cam[1], 5.0]))
            cov = SENSOR.point_covariance_world(p_opt, rot)
            if cov is not None:
                total += np.linalg.inv(cov)
        expected += np.linalg.inv(total)
    np.testing.assert_allclose(sigma, expected / 9.0, rtol=1e-9)
    # a second camera can only add information
    assert np.trace(sigma) <= np.trace(model.fused_centroid_covariance(cams[:1], OBJECTS)) + 1e-15


@pytest.mark.parametrize("measure", ["trace", "logdet"])
@pytest.mark.parametrize("heading", [0.0, 0.4])
def test_gradient_matches_finite_differences(measure, heading):
    model = ObservationModel(SENSOR, 5.0, measure=measure)
    term = model.term(OBJECTS, [(4.0, 0.0), (-2.0, 1.0)], heading, [heading, -1.1])
    # inside, near the image border (soft footprint active) and outside
    for w in ([0.5, 0.2], [3.0, 2.0], [-1.5, 0.9], [1.0, 3.6], [4.0, -2.5]):
        w = np.array(w)
        value, grad = term.value_and_gradient(w)
        fd = numeric_gradient(term, w)
        np.testing.assert_allclose(grad, fd, rtol=1e-4, atol=1e-6 * max(1.0, abs(value)))


def test_term_value_is_score_of_predicted_covariance():
    model = ObservationModel(SENSOR, 5.0, measure="logdet")
    term = model.term(OBJECTS, [(4.0, 0.0)])
    w = np.array([1.0, 0.0])
    sigma = term.covariance(w)
    assert term.value_and_gradient(w)[0] == pytest.approx(math.log(np.linalg.det(sigma)))
    assert model.score(sigma) == pytest.approx(math.log(np.linalg.det(sigma)))


def test_weighted_term_in_formation_cost_matches_finite_differences_and_pulls_over_the_objects():
    model = ObservationModel(SENSOR, 5.0, measure="logdet")
    term = model.term(OBJECTS, [])
    cost = FormationCost(CostWeights(observation=2.0), (3.0, 0.0), (3.0, 0.0), [], observation=term)
    w = np.array([3.0, 0.0])
    value, grad = cost(w)
    h = 1e-5
    fd = np.array([(cost(w + h * e)[0] - cost(w - h * e)[0]) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(grad, fd, rtol=1e-4)
    assert grad[0] > 0  # descending moves towards the objects (smaller x)
    names, values = cost.term_values(w)
    assert values[names.index("observation")] == pytest.approx(2.0 * term.value_and_gradient(w)[0])


@pytest.mark.parametrize(
    "kwargs", [dict(measure="det"), dict(height=0.0), dict(prior_sigma=0.0), dict(softness_px=-1.0)]
)
def test_bad_parameters_are_refused(kwargs):
    args = dict(sensor=SENSOR, height=5.0)
    args.update(kwargs)
    with pytest.raises(ValueError):
        ObservationModel(**args)
