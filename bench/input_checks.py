#!/usr/bin/python3
"""Microseconds per InputBounds check of one usual input, as a message holds it (tuples of floats: the plain float
path, fusion.plain_checks) and as numpy arrays of the same values (the numpy path, what every input took before).
Safety area: a five-sided polygon. Prints one JSON object. Run with the ROS interpreter (PYTHONPATH=src)."""

import json
import timeit

import numpy as np

from perception_formation.fusion.input_validation import InputBounds
from perception_formation.safety_area import SafetyArea

POLYGON = [[-20.0, -20.0], [20.0, -20.0], [25.0, 5.0], [20.0, 20.0], [-20.0, 20.0]]
POSITION = (1.2, -3.4, 0.05)
COVARIANCE = tuple(float(v) for v in (np.diag([4e-4, 4e-4, 2.5e-3]) + 1e-5).reshape(9))
CAMERA = (1.0, 2.0, 3.0)
QUATERNION = (0.0, 0.0, 0.0, 1.0)
VELOCITY = (0.1, 0.2, 0.3)
K = (500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0)
D = (0.0, 0.0, 0.0, 0.0, 0.0)


def _checks(b, arrays):
    f = (lambda v: np.array(v, dtype=float)) if arrays else (lambda v: v)
    return {
        "detection": lambda: b.problem_of_detection("red", f(POSITION), f(COVARIANCE)),
        "frame_header": lambda: b.problem_of_detections((), 10.0, 10.01, f(CAMERA)),
        "odometry": lambda: b.problem_of_odometry(f(POSITION), f(QUATERNION), f(VELOCITY), f(VELOCITY), 10.0, 10.01),
        "camera_info": lambda: b.problem_of_camera_info(f(K), f(D), 640, 480),
    }


def main(number=5000):
    bounds = InputBounds(SafetyArea(POLYGON, -1.0, 10.0))
    out = {}
    for path, arrays in (("plain", False), ("numpy", True)):
        for name, check in _checks(bounds, arrays).items():
            assert check() is None
            out.setdefault(name, {})[path + "_us"] = round(
                min(timeit.repeat(check, number=number, repeat=3)) / number * 1e6, 2
            )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
