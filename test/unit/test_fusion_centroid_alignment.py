"""CentroidFusion with map alignment: a neighbour whose frame is turned and shifted merges without duplicates."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.network_filter import SharedEstimate

OBJECTS = [
    ("blue", (5.0, 5.0, 0.0)),
    ("blue", (8.0, 2.0, 0.0)),
    ("cyan", (7.0, 7.0, 0.0)),
    ("teal", (3.0, 4.0, 0.0)),
    ("red", (5.0, 8.0, 0.0)),
    ("red", (2.0, 4.0, 0.0)),
    ("pink", (9.0, 10.0, 0.0)),
]
COVARIANCE = 0.01 * np.eye(3)


def _frame(theta, shift):
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return [(colour, R @ np.array(p) + np.r_[shift, 0.0]) for colour, p in OBJECTS]


def _fly(max_rotation, theta, shift, steps=60):
    """Own drone in the true frame, neighbour in a turned and shifted one; both see every object at 5 Hz."""
    cfg = FusionConfig(alignment=True, align_max_rotation=max_rotation)
    own, other = CentroidFusion("a", ["a", "b"], cfg), CentroidFusion("b", ["a", "b"], cfg)
    seen = [(c, np.array(p), COVARIANCE) for c, p in OBJECTS], [(c, p, COVARIANCE) for c, p in _frame(theta, shift)]
    for step in range(1, steps + 1):
        t = 0.2 * step
        own.add_detections(seen[0], t)
        other.add_detections(seen[1], t)
        e = other.estimate()
        if e.valid:
            own.add_neighbour(
                SharedEstimate(e.name, e.stamp, e.x, e.P, e.valid, e.spread, e.num_objects), other.shared_objects()
            )
    return own


def _worst_object_error(fusion):
    return max(min(np.linalg.norm(o.position[:2] - np.array(p[:2])) for _, p in OBJECTS) for o in fusion.merged_map())


@pytest.mark.parametrize("max_rotation, theta", [(0.0, 0.0), (0.1, 0.06)])
def test_a_shifted_or_turned_neighbour_merges_without_duplicates(max_rotation, theta):
    own = _fly(max_rotation, theta, [2.5, -1.8])
    assert len(own.merged_map()) == len(OBJECTS)
    assert _worst_object_error(own) <= 0.05
    truth = np.mean([p for _, p in OBJECTS], axis=0)
    assert own.goal().centroid[:2] == pytest.approx(truth[:2], abs=0.05)
    # the neighbour's shared centroid estimate, moved into the own frame, is the own one
    assert own.filter.neighbours["b"].x[:2] == pytest.approx(truth[:2], abs=0.05)


def test_a_turned_neighbour_aligned_by_translation_only_stays_off():
    turned = _fly(0.0, 0.06, [2.5, -1.8])
    assert _worst_object_error(turned) >= 3.0 * _worst_object_error(_fly(0.1, 0.06, [2.5, -1.8]))
