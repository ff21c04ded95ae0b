"""How much the observation term lowers the fused centroid covariance and the centroid error (ROS-free).

Three drones (the same FormationController as on the drones, perfect tracking of each reference) form the
formation of radius 3 m and 4 m (the original's) around the centroid of four objects spread 1.6 m around it,
once without and once with the observation term (logdet, weight 3). At the converged positions the hard camera
footprint of the sensor model decides who sees which object. Compared are the predicted fused covariance of the
centroid and, by Monte Carlo, the centroid error: every drone that sees an object measures it with the sensor
model's covariance, the measurements are fused by information weighting, and an object no drone sees keeps an
estimate with the prior's error (1 m per axis, the memory of an object nobody sees now).
"""

import numpy as np

from perception_formation.control.cost import CostWeights
from perception_formation.control.formation_controller import FormationController, FormationTarget, Neighbour
from perception_formation.control.motion_modes import FORM_FORMATION
from perception_formation.control.observation import ObservationModel
from perception_formation.control.optimizer import FormationOptimizer
from perception_formation.control.safety_filter import SafetyFilter
from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.safety_area import SafetyArea

CENTROID = np.array([10.0, 5.0, 0.0])
OBJECTS = CENTROID + np.array([[1.6, 0.0, 0.0], [-1.6, 0.0, 0.0], [0.0, 1.6, 0.0], [0.0, -1.6, 0.0]])
RADII = (3.0, 4.0)
HEIGHT = 5.0
UAVS = ["uav1", "uav2", "uav3"]
START = {"uav1": (0.0, 0.0), "uav2": (0.0, 4.0), "uav3": (4.0, 0.0)}
TICKS = 120
TRIALS = 1000
OBSERVATION_WEIGHT = 3.0


def _fly(observation_weight, sensor, radius):
    model = ObservationModel(sensor, HEIGHT, measure="logdet", prior_sigma=1.0)
    area = SafetyArea([(-50, -50), (50, -50), (50, 50), (-50, 50)], 0.5, 10.0)
    controllers = {}
    for name in UAVS:
        optimizer = FormationOptimizer(weights=CostWeights(observation=observation_weight))
        ctrl = FormationController(
            name,
            UAVS,
            optimizer,
            SafetyFilter(area, 1.5, 3.0),
            formation_height=HEIGHT,
            observation_model=model if observation_weight > 0 else None,
        )
        ctrl.modes.set_mode(FORM_FORMATION)
        controllers[name] = ctrl
    pos = {n: np.array(START[n]) for n in UAVS}
    goal = FormationTarget(CENTROID, radius)
    for _ in range(TICKS):
        new = {}
        for name, ctrl in controllers.items():
            nbs = [Neighbour(o, pos[o], controllers[o].slot_index) for o in UAVS if o != name]
            res = ctrl.tick((pos[name][0], pos[name][1], HEIGHT), nbs, goal, [], 0.2, objects=OBJECTS)
            new[name] = res.reference[:2]
        pos = new
    return np.array([pos[n] for n in UAVS])


def _centroid_error(positions, sensor, rng):
    hard = ObservationModel(sensor, HEIGHT, prior_sigma=1.0, softness_px=0.0)
    infos = [[hard.information(cam, obj) for cam in positions] for obj in OBJECTS]
    errors = np.empty(TRIALS)
    for t in range(TRIALS):
        estimate = np.zeros(3)
        for j, obj in enumerate(OBJECTS):
            seen = [info for info in infos[j] if np.any(info)]
            if not seen:
                estimate += obj + rng.normal(0.0, 1.0, 3)
                continue
            total = np.zeros((3, 3))
            weighted = np.zeros(3)
            for info in seen:
                cov = np.linalg.inv(info)
                z = rng.multivariate_normal(obj, cov)
                total += info
                weighted += info @ z
            estimate += np.linalg.solve(total, weighted)
        errors[t] = np.linalg.norm(estimate / len(OBJECTS) - CENTROID)
    return float(np.sqrt(np.mean(errors**2))), hard.fused_centroid_covariance(positions, OBJECTS)


def run():
    sensor = RGBDSensorModel.realsense_d435()
    rng = np.random.default_rng(7)
    out = {}
    for radius in RADII:
        tag = "r%d" % radius
        for label, weight in (("without", 0.0), ("with", OBSERVATION_WEIGHT)):
            positions = _fly(weight, sensor, radius)
            rms, sigma = _centroid_error(positions, sensor, rng)
            out["%s_trace_cov_%s_m2" % (tag, label)] = float(np.trace(sigma))
            out["%s_centroid_rms_error_%s_m" % (tag, label)] = rms
            out["%s_mean_distance_to_centroid_%s_m" % (tag, label)] = float(
                np.mean(np.linalg.norm(positions - CENTROID[:2], axis=1))
            )
        out["%s_trace_cov_ratio" % tag] = out["%s_trace_cov_with_m2" % tag] / out["%s_trace_cov_without_m2" % tag]
        out["%s_centroid_rms_error_ratio" % tag] = (
            out["%s_centroid_rms_error_with_m" % tag] / out["%s_centroid_rms_error_without_m" % tag]
        )
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print("%s: %.6g" % (key, value))
