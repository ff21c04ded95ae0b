"""Formation slots and assignment (perception_formation.control.formation)."""

import math

import numpy as np
import pytest

from perception_formation.control.formation import greedy_slot, hungarian_assignment, slot_positions


def test_three_slots_are_the_originals_angles():
    slots = slot_positions((1.0, 2.0), 4.0, 3)
    angles = [math.atan2(s[1] - 2.0, s[0] - 1.0) for s in slots]
    np.testing.assert_allclose(angles, [0.0, 2.0944, -2.0944], atol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(slots - [1.0, 2.0], axis=1), 4.0)
    # regular triangle: side radius * sqrt(3) = 6.93 m
    assert np.linalg.norm(slots[0] - slots[1]) == pytest.approx(4.0 * math.sqrt(3.0))


def test_angle_offset_rotates_every_slot():
    base = slot_positions((0, 0), 2.0, 5)
    rotated = slot_positions((0, 0), 2.0, 5, angle_offset=math.pi / 5)
    rot = np.array([[math.cos(math.pi / 5), -math.sin(math.pi / 5)], [math.sin(math.pi / 5), math.cos(math.pi / 5)]])
    np.testing.assert_allclose(rotated, base @ rot.T, atol=1e-12)


def test_greedy_takes_the_nearest_free_slot_and_ties_go_to_the_later_index():
    slots = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 5.0]])
    assert greedy_slot((0.1, 0.0), slots) == 0
    assert greedy_slot((0.1, 0.0), slots, taken={0}) == 1
    assert greedy_slot((1.0, 0.0), slots) == 1  # equidistant to 0 and 1
    assert greedy_slot((1.0, 0.0), slots, taken={0, 1, 2}) == -1


def test_greedy_can_conflict_when_drones_decide_at_once():
    slots = slot_positions((0, 0), 4.0, 3)
    # two drones next to slot 0, neither has seen the other's claim yet
    assert greedy_slot((3.5, 0.3), slots) == greedy_slot((3.5, -0.3), slots) == 0


def test_hungarian_is_conflict_free_and_identical_from_every_drones_perspective():
    rng = np.random.default_rng(42)
    for trial in range(200):
        n = int(rng.integers(2, 9))
        names = ["uav%d" % (k + 1) for k in range(n)]
        positions = {name: rng.uniform(-10, 10, 2) for name in names}
        if trial % 5 == 0:  # also symmetric configurations full of ties
            positions = {name: np.zeros(2) for name in names}
        slots = slot_positions(rng.uniform(-5, 5, 2), rng.uniform(1, 8), n, rng.uniform(0, 2 * math.pi))
        results = []
        for me in names:
            # each drone builds its own dictionary (its own first, others in its own order), as the nodelet does
            others = [o for o in names if o != me]
            rng.shuffle(others)
            view = {me: positions[me].copy()}
            view.update({o: positions[o].copy() for o in others})
            results.append(hungarian_assignment(view, slots))
        assert all(r == results[0] for r in results)
        assigned = list(results[0].values())
        assert sorted(assigned) == list(range(n))


def test_hungarian_minimises_the_total_squared_distance():
    slots = slot_positions((0, 0), 4.0, 3)
    # uav1 is nearest to every slot, but the optimum puts each drone on its own nearest slot
    positions = {"uav1": slots[1] * 0.9, "uav2": slots[0] * 1.1, "uav3": slots[2] * 1.2}
    assert hungarian_assignment(positions, slots) == {"uav1": 1, "uav2": 0, "uav3": 2}


def test_hungarian_with_more_drones_than_slots_leaves_the_rest_without_slot():
    slots = slot_positions((0, 0), 4.0, 2)
    result = hungarian_assignment({"a": (4, 0), "b": (-4, 0), "c": (0, 20)}, slots)
    assert result == {"a": 0, "b": 1, "c": -1}


def test_bad_slot_parameters_are_refused():
    with pytest.raises(ValueError):
        slot_positions((0, 0), -1.0, 3)
    with pytest.raises(ValueError):
        slot_positions((0, 0), 1.0, 0)
