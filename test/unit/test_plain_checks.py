"""fusion.plain_checks: InputBounds decides plain tuples of floats (its fast path) exactly as numpy arrays of the
same values (its numpy path), also at the bounds, and SafetyArea.contains_xy's plain even-odd test agrees with the
numpy one."""

import math
import random

import numpy as np
import pytest

from perception_formation import safety_area
from perception_formation.fusion import plain_checks
from perception_formation.fusion.input_validation import InputBounds
from perception_formation.safety_area import SafetyArea

POLYGON = [[-20.0, -20.0], [20.0, -20.0], [25.0, 5.0], [20.0, 20.0], [-20.0, 20.0]]
SPECIAL = [math.nan, math.inf, -math.inf, 1e4, -1e4, 1e4 * (1 + 1e-15), 1e300, 0.0, -0.0, 1e-9, 5e-324]


def _number(rng):
    r = rng.random()
    if r < 0.1:
        return rng.choice(SPECIAL)
    if r < 0.4:
        return rng.uniform(-40.0, 40.0)
    if r < 0.6:
        return rng.uniform(-1.6, 1.6)
    if r < 0.7:
        return rng.uniform(-2e4, 2e4)
    return rng.gauss(0.0, 5.0)


def _covariance(rng):
    """9 floats: mostly rotated diagonals with eigenvalues at, just inside and just outside the default bounds."""
    if rng.random() < 0.1:
        return tuple(_number(rng) for _ in range(9))
    edges = [1e-9, 1e-9 * (1 + 1e-12), 1e-9 * (1 - 1e-12), 1e4, 1e4 * (1 - 1e-13), 1e4 * (1 + 1e-13), 0.0, -1e-9]
    eig = [rng.choice(edges) if rng.random() < 0.3 else 10 ** rng.uniform(-10, 4.1) for _ in range(3)]
    if rng.random() < 0.3:
        m = np.diag(eig)
    else:
        q = np.linalg.qr(np.array([[rng.gauss(0, 1) for _ in range(3)] for _ in range(3)]))[0]
        m = q @ np.diag(eig) @ q.T
        if rng.random() < 0.2:  # slightly asymmetric
            m = m + np.triu(np.full((3, 3), rng.choice([1e-13, 1e-9, 1e-5, 1.0])), 1)
    return tuple(float(v) for v in m.reshape(9))


def _quaternion(rng):
    q = [rng.gauss(0.0, 1.0) for _ in range(4)]
    n = math.sqrt(sum(v * v for v in q))
    scale = rng.choice([1.0, 1.01, 0.99, 1.0100000000000002, 0.9899999999999999, 1.02, 1.005, math.nan])
    return tuple(v / n * scale for v in q)


@pytest.mark.parametrize("area", [None, SafetyArea(POLYGON, -1.0, 10.0)])
def test_plain_floats_are_decided_as_numpy_arrays(area):
    rng, bounds = random.Random(7), InputBounds(area)
    decided = {"plain": 0, "numpy": 0}
    for _ in range(3000):
        p, v = tuple(_number(rng) for _ in range(3)), tuple(_number(rng) for _ in range(3))
        xy, c, q = (_number(rng), _number(rng)), _covariance(rng), _quaternion(rng)
        k = tuple(
            rng.choice([500.0, 1e5, -1.0, math.nan]) if rng.random() < 0.3 else rng.uniform(-700, 1400)
            for _ in range(9)
        )
        d = tuple(_number(rng) for _ in range(rng.choice([0, 4, 5])))
        decided[
            "plain" if plain_checks.covariance3_within(c, bounds.min_variance, bounds.max_variance) else "numpy"
        ] += 1
        for check, args in (
            (bounds.problem_of_position, (p,)),
            (bounds.problem_of_xy, (xy,)),
            (bounds.problem_of_covariance, (c, 3)),
            (bounds.problem_of_vector, (v, 20.0, "m/s", "velocity")),
            (bounds.problem_of_detection, ("red", p, c)),
            (bounds.problem_of_odometry, (p, q, v, v)),
            (bounds.problem_of_camera_info, (k, d, 640, 480)),
        ):
            arrays = tuple(np.array(a, dtype=float) if isinstance(a, tuple) else a for a in args)
            assert check(*args) == check(*arrays), (check.__name__, args)
    assert decided["plain"] > 300 and decided["numpy"] > 300  # both paths ran


def test_plain_even_odd_agrees_with_numpy():
    rng = random.Random(3)
    for polygon in (POLYGON, [[0, 0], [10, 0], [10, 10], [5, 3], [0, 10]], [[0, 0], [1e-3, 0], [1e-3, 1e-3]]):
        area = SafetyArea(polygon, 0.0, 5.0)
        xs, ys = sorted({float(c[0]) for c in polygon}), sorted({float(c[1]) for c in polygon})
        for _ in range(5000):
            if rng.random() < 0.3:  # on the vertices' coordinates, where the edges' straddle test flips
                x = rng.choice(xs) + rng.choice([0.0, 1e-12, -1e-12])
                y = rng.choice(ys) + rng.choice([0.0, 1e-12, -1e-12])
            else:
                x, y = rng.uniform(xs[0] - 5, xs[-1] + 5), rng.uniform(ys[0] - 5, ys[-1] + 5)
            plain = safety_area._even_odd_point(x, y, area._edges)
            assert plain == bool(safety_area._even_odd(np.array([[x, y]]), area._a, area._b)[0]), (polygon, x, y)


def test_plain_takes_only_flat_python_floats():
    assert plain_checks.plain((1.0, 2.0, 3.0), 3) == (1.0, 2.0, 3.0)
    assert plain_checks.plain([1.0, 2.0], 2) == [1.0, 2.0]
    for other in ((1.0, 2.0), (1, 2.0, 3.0), (True, 2.0, 3.0), np.zeros(3), ((1.0, 2.0, 3.0),), "abc"):
        assert plain_checks.plain(other, 3) is None
