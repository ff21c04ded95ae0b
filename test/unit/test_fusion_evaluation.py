"""The scripted simulation behind docs/fusion.md: the defaults are the better choices (short runs)."""

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, OBJECT_MAP, FusionConfig
from perception_formation.fusion.evaluation import run
from perception_formation.fusion.network_filter import INFORMATION, MEAN


def test_object_map_beats_centroid_memory_when_drones_see_different_subsets():
    thesis = FusionConfig(q=0.1, r=5.0)  # centroid_memory's best setting (the thesis values)
    memory = run(CENTROID_MEMORY, INFORMATION, duration=20.0, settle=8.0, config=thesis)
    objects = run(OBJECT_MAP, INFORMATION, duration=20.0, settle=8.0)
    assert objects["goal_rmse"] < 0.2 * memory["goal_rmse"]
    assert objects["disagreement"] < 0.05 < memory["disagreement"]


def test_information_averaging_is_not_worse_than_the_mean():
    m = run(CENTROID_MEMORY, MEAN, duration=20.0, settle=5.0, scenario="one_target", localisation_sigma=0.0)
    i = run(CENTROID_MEMORY, INFORMATION, duration=20.0, settle=5.0, scenario="one_target", localisation_sigma=0.0)
    assert i["estimate_rmse"] <= m["estimate_rmse"]
    assert i["disagreement"] <= m["disagreement"]
