"""FormationOptimizer (perception_formation.control.optimizer): the corrected iRPROP+ and the legacy_v2 quirks."""

import copy
import math

import numpy as np
import pytest

from perception_formation.control.cost import ORIGINAL_WEIGHTS, CostWeights
from perception_formation.control.optimizer import FormationOptimizer, LegacyV2Optimiser, _LowestCost


def closed_loop(opt, start, neighbours, goal, ticks):
    """Perfect tracking: the drone is where the last reference was."""
    p = np.array(start, dtype=float)
    for _ in range(ticks):
        p = np.array(opt.step(p, neighbours, goal))
    return p


@pytest.mark.parametrize("variant", ["irprop_plus", "legacy_v2"])
def test_both_variants_settle_on_the_goal_with_perfect_tracking(variant):
    opt = FormationOptimizer(variant=variant)
    p = closed_loop(opt, (0.0, 0.0), [(3.0, 3.0), (-3.0, 0.0)], (10.0, 5.0), 60)
    assert np.linalg.norm(p - [10.0, 5.0]) < 0.05
    assert opt.deltas.shape == (2,)


def test_irprop_plus_minimises_the_tick_cost():
    # the original's weights: the tick's minimum lies 0.2 m away, well within 25 iterations' reach
    opt = FormationOptimizer(weights=CostWeights(**ORIGINAL_WEIGHTS))
    own, nbs, goal = (0.0, 0.0), [(1.0, 0.5)], (4.0, 1.0)
    x = np.array(opt.step(own, nbs, goal))
    cost = opt.cost(own, nbs, goal)
    # a local minimum of the tick's fixed cost: small gradient, and nothing better nearby
    assert np.linalg.norm(cost(x)[1]) < 0.5
    for d in ((0.05, 0), (-0.05, 0), (0, 0.05), (0, -0.05)):
        assert cost(x)[0] <= cost(x + np.array(d))[0] + 1e-6


def test_irprop_plus_returns_the_lowest_cost_point_of_the_tick_never_worse_than_its_start():
    """iRPROP+ is not monotone; the tick returns the best point it evaluated, the last iterate included."""
    rng = np.random.default_rng(3)
    strictly_better = 0
    for _ in range(200):
        opt = FormationOptimizer()
        own, goal = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        nbs = [tuple(rng.uniform(-4, 4, 2)) for _ in range(2)]
        for _ in range(int(rng.integers(0, 4))):  # persisted step sizes of earlier ticks
            own = np.array(opt.step(own, nbs, goal))
        cost = opt.cost(own, nbs, goal)
        last = copy.deepcopy(opt._rprop).minimize(cost, own, opt.iterations)
        x = np.array(opt.step(own, nbs, goal))
        assert cost(x)[0] <= cost(last)[0] + 1e-12
        assert cost(x)[0] <= cost(own)[0] + 1e-12
        strictly_better += cost(x)[0] < cost(last)[0] - 1e-9
    assert strictly_better > 0  # the rule matters in some ticks


def test_a_nan_cost_ranks_last():
    calls = iter([float("nan"), 2.0, 1.0, float("nan")])
    lowest = _LowestCost(lambda x: (next(calls), np.zeros(2)))
    for x in ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)):
        lowest(np.array(x))
    np.testing.assert_allclose(lowest.x, [2.0, 0.0])


def test_irprop_plus_stays_at_equilibrium_but_legacy_takes_the_forced_negative_step():
    # own = goal, no neighbour: every gradient is 0. iRPROP+ (sign(0) = 0) does not move; the original's
    # zero-product branch steps by -sign(0) * delta = -0.5 on both axes (sign(0) = +1).
    fixed = FormationOptimizer()
    assert fixed.step((2.0, 3.0), [], (2.0, 3.0)) == (2.0, 3.0)
    legacy = LegacyV2Optimiser()
    w = legacy.step(np.array([0.0, 0.0]), [], np.array([0.0, 0.0]), iterations=1)
    np.testing.assert_allclose(w, [-0.5, -0.5])


def test_legacy_hand_traced_iterations():
    """own (1, 2), goal (0, 0), no obstacle, fresh step sizes (0.5, 0.5).

    Initial gradient with swapped arguments: at point (1, 1) with previous (2, 2): both components
    16 (1 - 2) + 2 + 0.4 exp(-2/25) < 0, while the true gradient at (1, 2) is positive on both axes.
    it 1: sign change on both axes, cost equal (not higher): no move, deltas 0.25, gradient memory 0.
    it 2: zero product: step by -sign(previous gradient = 0) = -1 times 0.25 on both axes -> (0.75, 1.75).
    it 3: x: gradient 16 (-0.25) + 1.5 + 0.3 exp(-3.625/25) < 0 after a positive one: sign change, cost fell
          (5.30 < 5.91): no move, delta 0.125; y: 16 (-0.25) + 3.5 + 0.7 exp(-3.625/25) > 0: grow to 0.3, y 1.45.
    """
    own, goal = np.array([1.0, 2.0]), np.array([0.0, 0.0])
    g0 = LegacyV2Optimiser.gradient(1.0, 1.0, 2.0, 2.0, None, None, goal)
    assert g0[0] == pytest.approx(-14.0 + 0.4 * math.exp(-2.0 / 25.0))
    expected = {1: ([1.0, 2.0], [0.25, 0.25]), 2: ([0.75, 1.75], [0.25, 0.25]), 3: ([0.75, 1.45], [0.125, 0.3])}
    for k, (w, delta) in expected.items():
        opt = LegacyV2Optimiser()
        np.testing.assert_allclose(opt.step(own, [], goal, iterations=k), w, atol=1e-12)
        np.testing.assert_allclose(opt.delta, delta, atol=1e-12)


def test_legacy_back_tracking_continues_in_the_previous_direction():
    """own (0.1, 4.5), goal (-3.6, 4.5), obstacle (-1.9, -0.8); on y:
    it 1: tiny negative obstacle gradient, same sign as the swapped initial one: grow to 0.6, y 4.5 -> 5.1;
    it 2: gradient now positive (sign change) and the cost rose: the original moves by -sign(previous) * 0.6,
          i.e. FURTHER to 5.7, where iRPROP+ would revert to 4.5."""
    own, goal, obs = np.array([0.1, 4.5]), np.array([-3.6, 4.5]), [np.array([-1.9, -0.8])]
    record = []
    w = LegacyV2Optimiser().step(own, obs, goal, iterations=2, record=record)
    assert record[0][5][1] == pytest.approx(5.1)
    cost, cost_prev, g_prev, g_cur, _, _, branches = record[1]
    assert branches[1] == "shrink" and cost > cost_prev and g_prev[1] < 0 < g_cur[1]
    assert w[1] == pytest.approx(5.7)


def test_legacy_second_obstacle_has_weight_1_in_the_cost_and_25_in_the_gradient():
    goal = np.array([5.0, 0.0])
    a, b = np.array([1.0, 0.0]), np.array([0.0, 1.5])
    j_ab = LegacyV2Optimiser.cost(0.0, 0.0, 0.0, 0.0, a, b, goal)
    j_ba = LegacyV2Optimiser.cost(0.0, 0.0, 0.0, 0.0, b, a, goal)
    assert j_ab - j_ba == pytest.approx(24 * (math.exp(-0.25) - math.exp(-2.25 / 4)))
    np.testing.assert_allclose(
        LegacyV2Optimiser.gradient(0.0, 0.0, 0.0, 0.0, a, b, goal),
        LegacyV2Optimiser.gradient(0.0, 0.0, 0.0, 0.0, b, a, goal),
    )


def test_legacy_sees_only_two_neighbours_and_starts_from_half_metre_steps():
    opt = FormationOptimizer(variant="legacy_v2")
    np.testing.assert_allclose(opt.deltas, [0.5, 0.5])
    two = FormationOptimizer(variant="legacy_v2").step((0, 0), [(1, 1), (2, 0)], (5, 5))
    three = FormationOptimizer(variant="legacy_v2").step((0, 0), [(1, 1), (2, 0), (0.5, 0.5)], (5, 5))
    assert two == three
    fixed_two = FormationOptimizer().step((0, 0), [(1, 1), (2, 0)], (5, 5))
    fixed_three = FormationOptimizer().step((0, 0), [(1, 1), (2, 0), (0.5, 0.5)], (5, 5))
    assert fixed_two != fixed_three


def test_step_sizes_persist_across_ticks():
    for variant in ("irprop_plus", "legacy_v2"):
        opt = FormationOptimizer(variant=variant)
        closed_loop(opt, (0.0, 0.0), [], (3.0, 2.0), 40)
        assert np.all(opt.deltas < 0.1)
        opt.reset()
        np.testing.assert_allclose(opt.deltas, [0.5, 0.5])


def test_bad_variant_is_refused():
    with pytest.raises(ValueError):
        FormationOptimizer(variant="rprop")
    with pytest.raises(ValueError):
        FormationOptimizer(iterations=0)
