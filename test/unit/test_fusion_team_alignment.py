"""Map alignment along the team's chains: a wrong two-object match on a lattice gives way to stronger ones, and a
neighbour that shares no object with the own map is aligned through another's."""

import numpy as np
import pytest
from test_fusion_map_alignment import estimate_offset

from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.map_alignment import Transform
from perception_formation.fusion.network_filter import SharedEstimate
from perception_formation.fusion.object_map import MapObject
from perception_formation.fusion.team_alignment import (
    TeamAlignment,
    chain_transforms,
    compose,
    inverse,
    offsets_from,
    team_transforms,
    widest_paths,
)

ALIGN = (0.7, 2, 10.5)  # inlier radius, min_shared, max_offset: the defaults

# The three drones' confirmed maps (own frames) at the end of a mission_offsets_coverage.test run (2026-12-24, seed
# 0: uav2 is off uav1 by (-0.57, 1.64) m, uav3 by (-0.32, -1.62) m). The default world's boxes lie on a 1 m lattice.
UAV1 = [
    ("blue", (8.62, 2.97)),
    ("blue", (9.52, 4.85)),
    ("blue", (7.61, 7.85)),
    ("blue", (9.52, 7.85)),
    ("red", (5.66, 8.85)),
    ("blue", (5.68, 5.86)),
]
UAV2 = [("red", (2.06, 6.46)), ("blue", (3.05, 6.46)), ("red", (3.05, 8.45)), ("blue", (5.05, 7.45))]
UAV3 = [
    ("blue", (5.29, 4.2)),
    ("red", (3.29, 5.2)),
    ("blue", (3.33, 3.2)),
    ("red", (5.35, 7.22)),
    ("red", (2.29, 3.2)),
    ("blue", (7.33, 6.27)),
]
TRUE_INTO_UAV1 = {"uav2": (0.57, -1.64), "uav3": (0.32, 1.62)}


def test_compose_and_inverse():
    a, b = Transform(0.3, (1.0, -2.0)), Transform(-0.1, (0.5, 0.25))
    p = np.array([[0.4, 7.0], [-3.0, 1.0]])
    assert compose(a, b).apply(p) == pytest.approx(a.apply(b.apply(p)))
    assert inverse(a).apply(a.apply(p)) == pytest.approx(p)


def test_the_widest_path_beats_a_weak_direct_edge_and_ties_go_to_fewer_steps():
    paths = widest_paths({("a", "b"): 2, ("a", "c"): 3, ("b", "c"): 4, ("c", "d"): 3}, "a")
    assert paths["b"] == (3, 2, ["a", "c", "b"])
    assert paths["c"] == (3, 1, ["a", "c"])
    assert paths["d"] == (3, 2, ["a", "c", "d"])
    assert widest_paths({("a", "b"): 3, ("a", "c"): 3, ("b", "c"): 3}, "a")["c"] == (3, 1, ["a", "c"])
    assert "e" not in widest_paths({("a", "b"): 3, ("d", "e"): 5}, "a")


def test_a_wrong_two_object_match_on_the_lattice_gives_way_to_the_chain():
    direct, shared = estimate_offset(UAV1, UAV2, *ALIGN)
    assert shared == 2 and np.linalg.norm(direct - TRUE_INTO_UAV1["uav2"]) > 2.0  # one lattice step off
    offsets = offsets_from(team_transforms({"uav1": UAV1, "uav2": UAV2, "uav3": UAV3}, "uav1", *ALIGN))
    for name, truth in TRUE_INTO_UAV1.items():
        assert offsets[name] == pytest.approx(truth, abs=0.1)


def test_a_neighbour_sharing_nothing_with_the_own_map_is_reached_through_another():
    lone = [(c, (x + 1.2, y - 0.7)) for c, (x, y) in UAV3 if x < 4.0]  # uav3's west part, seen by a fourth drone
    maps = {"uav1": UAV1, "uav3": UAV3, "uav4": lone}
    assert estimate_offset(UAV1, lone, *ALIGN)[0] is None
    chains = team_transforms(maps, "uav1", *ALIGN)
    assert chains["uav4"][0].t == pytest.approx(np.add(TRUE_INTO_UAV1["uav3"], (-1.2, 0.7)), abs=0.1)
    assert chains["uav4"][1] == 3  # the weakest match on its path (uav3's three objects in uav1's map)


def test_chain_transforms_reads_each_pair_in_either_direction():
    t_ab = Transform(0.0, (1.0, 0.0))  # b -> a
    t_bc = Transform(0.0, (0.0, 2.0))  # c -> b
    chains = chain_transforms({("a", "b"): (t_ab, 3), ("b", "c"): (t_bc, 3)}, "c")
    assert chains["a"][0].t == pytest.approx((-1.0, -2.0))
    assert chains["b"][0].t == pytest.approx((0.0, -2.0))


def test_team_alignment_moves_by_bounded_steps_and_refreshes_the_neighbours_pairs_at_its_rate():
    align = TeamAlignment("uav1", refresh=1.0, max_step=0.5)
    maps = {"uav2": UAV2, "uav3": UAV3}
    first = align.update_team("uav2", UAV1, maps, 0.0)
    assert 0.49 <= np.linalg.norm(first.t) <= 0.5  # one bounded step towards the chain's target
    made = dict(align._made)
    align.update_team("uav3", UAV1, maps, 0.5)
    assert align._made[("uav2", "uav3")] == made[("uav2", "uav3")]  # within the refresh: not estimated again
    for k in range(20):
        align.update_team("uav2" if k % 2 else "uav3", UAV1, maps, 1.0 + k)
    for name, truth in TRUE_INTO_UAV1.items():
        assert align.offset(name) == pytest.approx(truth, abs=0.1)
    assert align.shared["uav2"] == 3


@pytest.mark.parametrize("refresh", [-1.0, float("nan"), float("inf")])
def test_a_bad_refresh_is_refused(refresh):
    with pytest.raises(ValueError, match="refresh"):
        TeamAlignment("uav1", refresh=refresh)


def test_centroid_fusion_merges_the_lattice_maps_without_duplicates():
    """uav1's SensFuse with uav2's and uav3's maps as they sent them: the nine distinct objects, in uav1's frame."""
    cov = 0.01 * np.eye(3)
    own = CentroidFusion("uav1", ["uav1", "uav2", "uav3"], FusionConfig(alignment=True))
    detections = [(c, np.array([x, y, 0.0]), cov) for c, (x, y) in UAV1]
    for step in range(1, 80):
        t = 0.2 * step
        own.add_detections(detections, t)
        for name, objects in (("uav2", UAV2), ("uav3", UAV3)):
            sent = [MapObject(i, c, np.array([x, y, 0.0]), cov, 50, True) for i, (c, (x, y)) in enumerate(objects)]
            centre = np.r_[np.mean([p for _, p in objects], axis=0), 0.0, 0.0, 0.0, 0.0]
            estimate = SharedEstimate(name, t, centre, 0.01 * np.eye(6), True, 2.0, len(objects))
            own.add_neighbour(estimate, sent)
    merged = own.merged_map()
    truth = [(c, (x, y)) for c, (x, y) in UAV1]
    truth += [(c, (x + 0.57, y - 1.64)) for c, (x, y) in UAV2] + [(c, (x + 0.32, y + 1.62)) for c, (x, y) in UAV3]
    distinct = []
    for c, p in truth:
        if not any(c == d and np.hypot(p[0] - q[0], p[1] - q[1]) < 0.3 for d, q in distinct):
            distinct.append((c, p))
    assert len(merged) == len(distinct)
    for o in merged:  # the direct match alone put two of them 0.31 and 0.51 m off
        assert min(np.hypot(o.position[0] - p[0], o.position[1] - p[1]) for c, p in distinct if c == o.color) < 0.15
    truth_centre = np.mean([p for _, p in distinct], axis=0)
    assert own.goal().centroid[:2] == pytest.approx(truth_centre, abs=0.03)  # direct match: 0.05 m off
