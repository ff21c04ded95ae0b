"""Formation cost terms (perception_formation.control.cost): original defaults, gradients vs finite differences."""

import math

import numpy as np
import pytest

from perception_formation.control import cost as c


def numeric_gradient(fun, w, h=1e-6):
    w = np.asarray(w, dtype=float)
    return np.array([(fun(w + h * e)[0] - fun(w - h * e)[0]) / (2 * h) for e in np.eye(2)])


POINTS = [np.array([0.3, -0.7]), np.array([2.0, 1.5]), np.array([-3.1, 4.2]), np.array([10.0, 5.0])]


@pytest.mark.parametrize("w", POINTS)
def test_every_term_gradient_matches_finite_differences(w):
    terms = [
        lambda x: c.smoothness(x, (1.0, 2.0), 8.0),
        lambda x: c.attraction(x, (10.0, 5.0), 1.0),
        lambda x: c.goal_dip(x, (10.0, 5.0), 5.0, 25.0),
        lambda x: c.neighbour_bumps(x, [(1.0, 1.0), (2.5, 0.5), (-3.0, 4.0)], 25.0, 4.0),
        lambda x: c.neighbour_bumps(x, np.zeros((0, 2)), 25.0, 4.0),
    ]
    for term in terms:
        np.testing.assert_allclose(term(w)[1], numeric_gradient(term, w), rtol=1e-6, atol=1e-7)


def test_total_cost_gradient_matches_finite_differences():
    cost = c.FormationCost(
        c.CostWeights(),
        anchor=(1.0, 0.5),
        goal=(4.0, -2.0),
        neighbours=[(2.0, 0.0), (1.0, 1.5), (3.0, -1.0), (0.0, 0.0)],
    )
    for w in POINTS:
        np.testing.assert_allclose(cost(w)[1], numeric_gradient(cost, w), rtol=1e-6, atol=1e-7)


def test_original_values():
    # Original J at w = w_prev = own, one neighbour 1 m away, goal 3 m away (Optimiser.cpp L1018-1043, 3.3):
    # 8*0 + 9 + 5 - 5 exp(-9/25) + 25 exp(-1/4).
    cost = c.FormationCost(c.CostWeights(), anchor=(0.0, 0.0), goal=(3.0, 0.0), neighbours=[(0.0, 1.0)])
    expected = 9.0 + 5.0 - 5.0 * math.exp(-9.0 / 25.0) + 25.0 * math.exp(-0.25)
    assert cost((0.0, 0.0))[0] == pytest.approx(expected)
    # at the goal with no motion and no neighbour the coded cost is 0 (5 - 5)
    assert c.FormationCost(c.CostWeights(), (3.0, 0.0), (3.0, 0.0), [])((3.0, 0.0))[0] == pytest.approx(0.0)


def test_every_neighbour_gets_the_same_bump():
    one = c.neighbour_bumps((0.0, 0.0), [(1.0, 0.0)])
    two = c.neighbour_bumps((0.0, 0.0), [(1.0, 0.0), (0.0, 1.0)])
    assert two[0] == pytest.approx(2 * one[0])
    assert one[0] == pytest.approx(25 * math.exp(-0.25))


def test_term_values_are_reported_in_a_fixed_order():
    cost = c.FormationCost(c.CostWeights(**c.ORIGINAL_WEIGHTS), (0.0, 0.0), (1.0, 0.0), [(0.0, 2.0)])
    names, values = cost.term_values((0.5, 0.0))
    assert names == list(c.TERM_NAMES)
    assert values[0] == pytest.approx(8 * 0.25)
    assert values[1] == pytest.approx(0.25)
    assert values[4] == 0.0
    assert sum(values) == pytest.approx(cost((0.5, 0.0))[0])


@pytest.mark.parametrize("kwargs", [dict(smoothness=-1.0), dict(goal_width=0.0), dict(obstacle_weight=float("inf"))])
def test_bad_weights_are_refused(kwargs):
    with pytest.raises(ValueError):
        c.CostWeights(**kwargs)
