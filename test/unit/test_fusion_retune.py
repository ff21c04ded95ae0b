"""CentroidFusion.retune (SensFuse's dynamic_reconfigure): the new tunables act at once, the estimate and the map
stay, and a refused config changes nothing."""

import numpy as np
import pytest

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.network_filter import SharedEstimate

NAMES = ["uav1", "uav2"]
OBJECTS = [("red", (0.0, 0.0, 0.0)), ("blue", (2.0, 0.0, 0.0))]


def fed(seconds=3.0):
    rng = np.random.RandomState(0)
    fusion = CentroidFusion("uav1", NAMES, FusionConfig())
    cov = 0.02**2 * np.eye(3)
    for k in range(int(seconds * 30)):
        detections = [(c, np.asarray(p) + rng.normal(0.0, 0.02, 3), cov) for c, p in OBJECTS]
        fusion.add_detections(detections, k / 30.0)
    return fusion


def test_retune_applies_gate_timeout_noise_and_averaging_and_keeps_the_estimate():
    fusion = fed()
    before = fusion.estimate()
    objects = len(fusion.map.confirmed())
    assert before.valid and objects == 2
    fusion.retune(FusionConfig(gate_chi2=9.0, confirm_count=3, neighbour_timeout=0.5, q=0.01, averaging="mean"))
    after = fusion.estimate()
    np.testing.assert_allclose(after.x, before.x)
    assert len(fusion.map.confirmed()) == objects
    f = fusion.filter
    assert (f.gate.chi2, f.gate.confirm_count, fusion.map.gate_chi2) == (9.0, 3, 9.0)
    assert f.neighbour_timeout == 0.5 and f.averaging == "mean"
    np.testing.assert_allclose(f.kf.Q, 0.01 * np.eye(6))
    # the new neighbour timeout decides which estimates are fresh
    t = before.stamp
    f.set_neighbour(SharedEstimate("uav2", t - 1.0, before.x, before.P))
    assert [e.name for e in f.fresh_sources(t)] == ["uav1"]


@pytest.mark.parametrize(
    "bad",
    [dict(gate_chi2=-1.0), dict(confirm_count=0), dict(neighbour_timeout=0.0), dict(q=-1.0), dict(averaging="median")],
)
def test_a_refused_config_changes_nothing(bad):
    fusion = fed(1.0)
    config, gate = fusion.config, fusion.filter.gate
    with pytest.raises(ValueError):
        fusion.retune(FusionConfig(**bad))
    assert fusion.config is config and fusion.filter.gate is gate
    assert fusion.filter.neighbour_timeout == config.neighbour_timeout and fusion.filter.averaging == config.averaging
