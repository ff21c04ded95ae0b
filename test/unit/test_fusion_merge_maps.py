"""merge_maps (batched distances) gives the clusters of the sequential pairwise rule it replaced."""

import numpy as np
import pytest

from perception_formation.fusion.gating import mahalanobis_squared
from perception_formation.fusion.kalman import symmetrise
from perception_formation.fusion.object_map import MapObject, merge_maps

COLORS = ("red", "blue", "green")


def reference_merge(maps, gate_chi2, localisation_noise):
    """The pairwise rule: each object, in map order and by trace, joins the nearest admissible cluster."""
    extra = float(localisation_noise) * np.eye(3)
    clusters = []
    for source, objects in enumerate(maps):
        for obj in sorted(objects, key=lambda o: np.trace(o.covariance)):
            obj_cov = obj.covariance + extra
            best, best_d2 = None, gate_chi2
            for cluster in clusters:
                if cluster["color"] != obj.color or source in cluster["sources"]:
                    continue
                cov = np.linalg.inv(cluster["info"])
                d2 = mahalanobis_squared(obj.position - cov.dot(cluster["vector"]), cov + obj_cov)
                if d2 <= best_d2:
                    best, best_d2 = cluster, d2
            info = np.linalg.inv(obj_cov)
            if best is None:
                clusters.append(
                    {"color": obj.color, "sources": {source}, "info": info, "vector": info.dot(obj.position),
                     "hits": obj.hits}
                )  # fmt: skip
            else:
                best["sources"].add(source)
                best["info"] = best["info"] + info
                best["vector"] = best["vector"] + info.dot(obj.position)
                best["hits"] += obj.hits
    out = []
    for c in clusters:
        cov = symmetrise(np.linalg.inv(c["info"]))
        out.append((c["color"], cov.dot(c["vector"]), cov, c["hits"]))
    return out


def random_maps(rng, drones, objects, spread):
    truth = [(COLORS[k % len(COLORS)], rng.uniform(-10, 10, 3) * [1, 1, 0]) for k in range(objects)]
    maps = []
    for _ in range(drones):
        seen = []
        for k, (color, position) in enumerate(truth):
            if rng.random() < 0.8:
                a = rng.normal(0, 0.05, (3, 3))
                cov = a @ a.T + 0.001 * np.eye(3)
                seen.append(MapObject(k, color, position + rng.normal(0, spread, 3), cov, int(rng.integers(5, 50))))
        maps.append(seen)
    return maps


@pytest.mark.parametrize("seed", range(20))
@pytest.mark.parametrize("spread", [0.05, 0.5])
def test_same_clusters_as_the_pairwise_rule(seed, spread):
    rng = np.random.default_rng(seed)
    maps = random_maps(rng, drones=int(rng.integers(1, 8)), objects=int(rng.integers(1, 12)), spread=spread)
    got = merge_maps(maps, 16.27, 0.0625)
    want = reference_merge(maps, 16.27, 0.0625)
    assert len(got) == len(want)
    for obj, (color, position, cov, hits) in zip(got, want):
        assert obj.color == color
        assert obj.hits == hits
        np.testing.assert_allclose(obj.position, position, atol=1e-9)
        np.testing.assert_allclose(obj.covariance, cov, atol=1e-12)
        assert obj.confirmed


def test_empty_maps_merge_to_nothing():
    assert merge_maps([], 16.27, 0.0) == []
    assert merge_maps([[], []], 16.27, 0.0) == []


def test_two_objects_of_one_map_never_merge():
    a = MapObject(0, "red", [0.0, 0.0, 0.0], 0.01 * np.eye(3))
    b = MapObject(1, "red", [0.01, 0.0, 0.0], 0.01 * np.eye(3))
    c = MapObject(0, "red", [0.005, 0.0, 0.0], 0.01 * np.eye(3))
    merged = merge_maps([[a, b], [c]], 16.27, 0.0)
    assert len(merged) == 2
    assert sum(o.hits for o in merged) == 3
