"""Covariance ellipsoids of the RViz markers (thesis §3.7)."""

import numpy as np
import pytest

from perception_formation.fusion.ellipsoid import confidence_scale, covariance_ellipsoid


def quaternion_to_matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_scale_is_the_chi_square_quantile():
    assert confidence_scale(0.95) == pytest.approx(7.814728, rel=1e-6)
    with pytest.raises(ValueError):
        confidence_scale(1.0)


def test_axes_follow_the_eigenvectors():
    angle = 0.7
    rot = np.array([[np.cos(angle), -np.sin(angle), 0.0], [np.sin(angle), np.cos(angle), 0.0], [0.0, 0.0, 1.0]])
    cov = rot.dot(np.diag([0.01, 0.04, 0.09])).dot(rot.T)
    diameters, q = covariance_ellipsoid(cov, 4.0)
    np.testing.assert_allclose(diameters, [0.4, 0.8, 1.2])
    m = quaternion_to_matrix(q)
    np.testing.assert_allclose(m.dot(np.diag((diameters / 2.0) ** 2 / 4.0)).dot(m.T), cov, atol=1e-12)


def test_random_covariances_are_reproduced():
    rng = np.random.RandomState(0)
    for _ in range(200):
        a = rng.normal(size=(3, 3))
        cov = a.dot(a.T) + 1e-3 * np.eye(3)
        diameters, q = covariance_ellipsoid(cov, 2.0)
        m = quaternion_to_matrix(q)
        np.testing.assert_allclose(m.dot(np.diag((diameters / 2.0) ** 2 / 2.0)).dot(m.T), cov, atol=1e-9)
