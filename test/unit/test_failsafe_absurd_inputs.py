"""Issue 18, cases 1 and 5: one finite but absurd neighbour message must neither raise in the formation geometry
nor leave the fused estimate non-finite, and a huge one must not stall the fusion."""

import math
import time

import numpy as np
import pytest

from perception_formation.control.formation import (
    FormationInputError,
    greedy_slot,
    hungarian_assignment,
    slot_positions,
)
from perception_formation.fusion.centroid_fusion import CentroidFusion, FusionConfig
from perception_formation.fusion.formation_radius import FormationRadius
from perception_formation.fusion.network_filter import INFORMATION, MEAN, NetworkFilter, SharedEstimate, usable
from perception_formation.fusion.object_map import MapObject, ObjectMap, merge_maps

NAMES = ["uav1", "uav2", "uav3"]


# -- case 1: the formation geometry ------------------------------------------------------------------------------
def test_a_spread_of_1e200_gives_a_valid_assignment():
    radius = FormationRadius(4.0, 0.5)(1e200)  # what SensFuse makes of a neighbour's spread_radius = 1e200
    slots = slot_positions((6.0, 5.7), radius, 3)
    assert np.all(np.isfinite(slots))
    result = hungarian_assignment({"uav1": (0.0, 0.0), "uav2": (5.0, 0.0), "uav3": (0.0, 5.0)}, slots)
    assert sorted(result.values()) == [0, 1, 2]


def test_a_claim_position_of_1e155_gives_a_valid_assignment():
    slots = slot_positions((0.0, 0.0), 4.0, 3)
    result = hungarian_assignment({"uav1": (4.0, 0.0), "uav2": (1e155, 0.0), "uav3": (-2.0, -3.4)}, slots)
    assert sorted(result.values()) == [0, 1, 2]
    assert result["uav3"] == 2  # the drones with sane positions keep their nearest slots
    assert greedy_slot((1e155, 0.0), slots) in (0, 1, 2)


def test_the_assignment_is_unchanged_for_sane_inputs_and_exact_for_huge_ones():
    slots = slot_positions((0.0, 0.0), 4.0, 3)
    positions = {"uav1": (-2.0, 3.0), "uav2": (4.5, 0.2), "uav3": (-1.0, -4.0)}
    assert hungarian_assignment(positions, slots) == {"uav1": 1, "uav2": 0, "uav3": 2}
    scale = 1e200  # the same geometry scaled: the same minimiser
    big = {n: (p[0] * scale, p[1] * scale) for n, p in positions.items()}
    assert hungarian_assignment(big, slots * scale) == {"uav1": 1, "uav2": 0, "uav3": 2}
    near_limit = {"uav1": (1.7e308, 0.0), "uav2": (-1.7e308, 0.0)}
    assert hungarian_assignment(near_limit, [[-1.7e308, 0.0], [1.7e308, 0.0]]) == {"uav1": 1, "uav2": 0}


@pytest.mark.parametrize(
    "call",
    [
        lambda: slot_positions((0.0, 0.0), math.inf, 3),
        lambda: slot_positions((math.nan, 0.0), 4.0, 3),
        lambda: slot_positions((1.7e308, 0.0), 1.7e308, 3),  # slots beyond the float range
        lambda: hungarian_assignment({"uav1": (math.inf, 0.0)}, [[0.0, 0.0]]),
    ],
)
def test_only_non_finite_or_unrepresentable_input_raises_a_catchable_error(call):
    with pytest.raises(FormationInputError):
        call()
    assert issubclass(FormationInputError, ValueError)


# -- case 5: the network filter ----------------------------------------------------------------------------------
def shared(name, stamp, position, covariance=None, spread=1.0):
    covariance = 0.01 * np.eye(6) if covariance is None else covariance
    return SharedEstimate(name, stamp, np.r_[position, 0.0, 0.0, 0.0], covariance, True, spread, 3)


def make(averaging=INFORMATION):
    return NetworkFilter("uav1", NAMES, q=1e-3, r=1e-3, p0=1.0, averaging=averaging)


@pytest.mark.parametrize("averaging", [INFORMATION, MEAN])
@pytest.mark.parametrize(
    "poison",
    [
        shared("uav2", 10.0, [1e308, 0.0, 0.0]),
        shared("uav2", 10.0, [1.0, 1.0, 0.0], 1e-320 * np.eye(6)),
        shared("uav2", 10.0, [1.0, 1.0, 0.0], spread=1e200),
        shared("uav2", 10.0, [1e150, 0.0, 0.0]),
    ],
)
def test_a_poisoned_neighbour_never_makes_the_fused_estimate_non_finite(averaging, poison):
    f = make(averaging)
    f.set_neighbour(shared("uav3", 9.0, [1.0, 1.0, 0.0]))
    assert f.propagate(9.1)
    problem = f.set_neighbour(poison)
    assert problem is not None
    f.propagate(10.1)  # no own measurement: the drone follows the network
    f.correct([1.0, 1.0, 0.0], 0.01 * np.eye(3), 10.2)
    e = f.estimate()
    assert usable(e.x, e.P) and abs(e.x[0] - 1.0) < 0.1 and e.spread < 10.0


@pytest.mark.parametrize("averaging", [INFORMATION, MEAN])
def test_an_average_that_would_be_unusable_is_rejected_and_the_estimate_kept(averaging):
    f = make(averaging)
    f.correct([1.0, 1.0, 0.0], 0.01 * np.eye(3), 9.0)
    before = f.estimate()
    f.neighbours["uav2"] = shared("uav2", 9.5, [1e308, 0.0, 0.0], 1e-320 * np.eye(6))  # past any input check
    assert not f.propagate(9.6)
    assert f.correct([1.0, 1.0, 0.0], 0.01 * np.eye(3), 9.7) == "reject"
    e = f.estimate()
    assert usable(e.x, e.P) and np.array_equal(e.x, before.x) and f.num_unusable == 2


def test_an_estimate_already_unusable_is_reset():
    f = make()
    f.correct([1.0, 1.0, 0.0], 0.01 * np.eye(3), 9.0)
    f.kf.x[0] = math.nan
    assert f.correct([2.0, 1.0, 0.0], 0.01 * np.eye(3), 9.1) == "initialised"
    np.testing.assert_allclose(f.estimate().x[:3], [2.0, 1.0, 0.0])


@pytest.mark.parametrize("z", [[1e200, 0.0, 0.0], [math.nan, 0.0, 0.0]])
def test_an_own_measurement_out_of_bounds_is_rejected_not_raised(z):
    f = make()
    f.correct([1.0, 1.0, 0.0], 0.01 * np.eye(3), 9.0)
    assert f.correct(z, 0.01 * np.eye(3), 9.1) == "reject"
    assert f.correct([1.0, 1.0, 0.0], 1e-320 * np.eye(3), 9.2) == "reject"
    np.testing.assert_allclose(f.estimate().x[:3], [1.0, 1.0, 0.0])


def test_the_fused_goal_stays_finite_while_a_neighbour_is_poisoned():
    fusion = CentroidFusion("uav1", NAMES, FusionConfig())
    fusion.add_neighbour(shared("uav2", 10.0, [2.0, 2.0, 0.0]))
    fusion.tick(10.1)
    for poison in (shared("uav3", 10.2, [1e308, 0.0, 0.0]), shared("uav3", 10.3, [2.0, 2.0, 0.0], 1e-320 * np.eye(6))):
        assert fusion.add_neighbour(poison) is not None
        fusion.tick(10.4)
    goal = fusion.goal()
    assert goal.valid and np.all(np.isfinite(goal.centroid)) and np.all(np.isfinite(goal.covariance))
    assert math.isfinite(goal.radius) and goal.radius < 10.0


# -- case 5: huge object maps ------------------------------------------------------------------------------------
def test_a_neighbour_map_of_10000_objects_is_merged_in_bounded_time():
    rng = np.random.default_rng(5)
    own = [MapObject(i, "red", [i, 0.0, 0.0], 0.01 * np.eye(3), 10, True) for i in range(5)]
    huge = [
        MapObject(i, "red", [rng.uniform(-50, 50), rng.uniform(-50, 50), 0.0], 0.01 * np.eye(3), 10, True)
        for i in range(10000)
    ]
    start = time.process_time()
    merged = merge_maps([own, huge], 16.27, 0.0625)
    assert time.process_time() - start < 0.5
    assert len(merged) <= 5 + 64


def test_a_frame_of_10000_detections_is_fused_in_bounded_time():
    m = ObjectMap(16.27, 5, 1.0, 1e-4, 2.0, 0.0025)
    rng = np.random.default_rng(6)
    frame = [("red", [rng.uniform(-50, 50), rng.uniform(-50, 50), 0.0], 0.01 * np.eye(3)) for _ in range(10000)]
    start = time.process_time()
    for k in range(3):
        m.add_detections(frame, 10.0 + 0.1 * k)
    assert time.process_time() - start < 2.0
    assert len(m.objects) <= 64
