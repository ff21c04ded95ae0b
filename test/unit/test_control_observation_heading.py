"""The observation term sees through the cameras the drones actually point: the heading each reference carries.

The expected covariances are built here from the sensor model alone (hard footprint), so the test does not rest on
the ObservationModel's own rotation. The camera's image is wider (640 px) than high (480 px): at 5 m it covers
+-2.6 m to the drone's right and left but only +-1.95 m forwards and backwards, so an object 2.3 m beside the
drone is seen or not depending on the heading.
"""

import math

import numpy as np
import pytest

from perception_formation.control import motion_modes as mm
from perception_formation.control.cost import CostWeights
from perception_formation.control.formation_controller import FormationController, FormationTarget, Neighbour
from perception_formation.control.observation import ObservationModel, rotation_world_optical
from perception_formation.control.optimizer import FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea

SENSOR = RGBDSensorModel.realsense_d435()
HEIGHT = 5.0
AREA = SafetyArea([(-100, -100), (100, -100), (100, 100), (-100, 100)], 0.5, 10.0)
UAVS = ["uav1", "uav2", "uav3"]
GOAL = FormationTarget((10.0, 0.0, 0.0), 4.0)
# Beside each drone along x: inside the footprint only when the image's long side lies along x, i.e. when the
# drone faces along y (towards the goal centroid), not at heading 0.
OBJECTS = np.array([[12.3, 4.0, 0.0], [7.7, -4.0, 0.0]])


def expected_logdet(cameras):
    """log det of the predicted centroid covariance for cameras [(x, y, heading)], prior sigma 1 m."""
    sigma = np.zeros((3, 3))
    for obj in OBJECTS:
        total = np.eye(3)
        for x, y, heading in cameras:
            rot = rotation_world_optical(heading)
            cov = SENSOR.point_covariance_world(rot.T @ (obj - np.array([x, y, HEIGHT])), rot)
            if cov is not None:
                total += np.linalg.inv(cov)
        sigma += np.linalg.inv(total)
    return math.log(np.linalg.det(sigma / len(OBJECTS) ** 2))


def controller(heading_mode, heading=0.0):
    model = ObservationModel(SENSOR, HEIGHT, measure="logdet", prior_sigma=1.0, softness_px=0.0)
    optimizer = FormationOptimizer(weights=CostWeights(observation=1.0))
    ctrl = FormationController(
        "uav1",
        UAVS,
        optimizer,
        SafetyFilter(AREA, 1.5, 3.0),
        heading_mode=heading_mode,
        heading=heading,
        formation_height=HEIGHT,
        observation_model=model,
    )
    ctrl.modes.set_mode(mm.FORM_FORMATION)
    return ctrl


NEIGHBOURS = [Neighbour("uav2", (10.0, -4.0)), Neighbour("uav3", (6.0, 0.5))]


def observation_value(res):
    return res.term_values[res.term_names.index("observation")]


def test_face_centroid_term_uses_the_headings_towards_the_centroid():
    res = controller("face_centroid").tick((10.0, 4.0, HEIGHT), NEIGHBOURS, GOAL, [], 0.2, OBJECTS)
    assert res.heading == pytest.approx(-math.pi / 2)
    x, y = res.target
    facing = [(x, y, -math.pi / 2), (10.0, -4.0, math.pi / 2), (6.0, 0.5, math.atan2(-0.5, 4.0))]
    assert observation_value(res) == pytest.approx(expected_logdet(facing), rel=1e-9)
    # what the fixed heading 0 would predict is far off: both objects fall outside every footprint
    wrong = [(x, y, 0.0), (10.0, -4.0, 0.0), (6.0, 0.5, 0.0)]
    assert abs(expected_logdet(wrong) - expected_logdet(facing)) > 1.0


def test_fixed_mode_term_uses_the_fixed_heading_for_every_camera():
    res = controller("fixed", heading=math.pi / 2).tick((10.0, 4.0, HEIGHT), NEIGHBOURS, GOAL, [], 0.2, OBJECTS)
    assert res.heading == pytest.approx(math.pi / 2)
    x, y = res.target
    cams = [(x, y, math.pi / 2), (10.0, -4.0, math.pi / 2), (6.0, 0.5, math.pi / 2)]
    assert observation_value(res) == pytest.approx(expected_logdet(cams), rel=1e-9)
