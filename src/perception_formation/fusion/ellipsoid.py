"""Covariance ellipsoid for RViz (thesis §3.7): axes along the covariance eigenvectors, half-axes sqrt(k lambda_i).

k is the chi-square quantile of the wanted confidence for 3 degrees of freedom, so that the ellipsoid contains the
point with that probability.
"""

import numpy as np
from scipy.stats import chi2


def confidence_scale(confidence, dof=3):
    """k with P(chi2_dof <= k) = confidence."""
    if not 0.0 < confidence < 1.0:
        raise ValueError("confidence must be in (0, 1), got %r" % (confidence,))
    return float(chi2.ppf(confidence, dof))


def rotation_to_quaternion(r):
    """(x, y, z, w) of a proper rotation matrix (Shepperd's method: stable also for 180 degree rotations)."""
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    elif r[0, 0] >= r[1, 1] and r[0, 0] >= r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    elif r[1, 1] >= r[2, 2]:
        s = 2.0 * np.sqrt(1.0 - r[0, 0] + r[1, 1] - r[2, 2])
        q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 - r[0, 0] - r[1, 1] + r[2, 2])
        q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def covariance_ellipsoid(covariance, scale):
    """(diameters (3,), orientation quaternion (x, y, z, w)) of the ellipsoid x^T C^-1 x <= scale."""
    values, vectors = np.linalg.eigh(np.asarray(covariance, dtype=float).reshape(3, 3))
    if np.linalg.det(vectors) < 0.0:
        vectors[:, 2] = -vectors[:, 2]
    diameters = 2.0 * np.sqrt(np.clip(values, 0.0, None) * scale)
    return diameters, rotation_to_quaternion(vectors)
