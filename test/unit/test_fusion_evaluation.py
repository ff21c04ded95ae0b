"""The scripted simulation behind docs/fusion.md: the defaults are the better choices (short runs)."""

from perception_formation.fusion.centroid_fusion import CENTROID_MEMORY, OBJECT_MAP
from perception_formation.fusion.evaluation import run
from perception_formation.fusion.network_filter import INFORMATION, MEAN


def test_object_map_beats_centroid_memory_when_drones_see_different_subsets():
    memory = run(CENTROID_MEMORY, INFORMATION, duration=20.0, settle=8.0)  # its defaults: the thesis values
    objects = run(OBJECT_MAP, INFORMATION, duration=20.0, settle=8.0)
    assert objects["goal_rmse"] < 0.2 * memory["goal_rmse"]
    assert objects["disagreement"] < 0.05 < memory["disagreement"]


def test_information_averaging_is_not_worse_than_the_mean():
    kwargs = dict(duration=20.0, settle=5.0, scenario="one_target", localisation_sigma=0.0, filter_values=(1e-3, 1e-3))
    m = run(CENTROID_MEMORY, MEAN, **kwargs)
    i = run(CENTROID_MEMORY, INFORMATION, **kwargs)
    assert i["estimate_rmse"] <= m["estimate_rmse"]
    assert i["disagreement"] <= m["disagreement"]
