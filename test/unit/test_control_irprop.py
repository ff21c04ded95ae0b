"""iRPROP+ (perception_formation.control.irprop): convergence, back-tracking, zero products, persisting steps."""

import numpy as np
import pytest

from perception_formation.control.irprop import IRpropPlus


def quadratic(x):
    a = np.diag([1.0, 10.0, 100.0])
    target = np.array([1.0, -2.0, 3.0])
    d = x - target
    return float(d @ a @ d), 2.0 * a @ d


def rosenbrock(x):
    a, b = x
    return (1 - a) ** 2 + 100 * (b - a * a) ** 2, np.array([-2 * (1 - a) - 400 * a * (b - a * a), 200 * (b - a * a)])


def test_converges_on_an_ill_conditioned_quadratic():
    opt = IRpropPlus(3, delta_min=1e-12)
    x = opt.minimize(quadratic, [10.0, 10.0, 10.0], 200)
    np.testing.assert_allclose(x, [1.0, -2.0, 3.0], atol=1e-6)


def test_converges_on_rosenbrock_from_the_standard_start():
    opt = IRpropPlus(2, delta_min=1e-12, delta0=0.1)
    x = opt.minimize(rosenbrock, [-1.2, 1.0], 5000)
    np.testing.assert_allclose(x, [1.0, 1.0], atol=1e-3)
    assert rosenbrock(x)[0] < 1e-6


def test_step_sizes_grow_by_eta_plus_and_are_capped():
    opt = IRpropPlus(1, delta_max=1.0, delta0=0.5)
    opt.minimize(lambda x: (float(-x[0]), np.array([-1.0])), [0.0], 1)
    assert opt.deltas[0] == pytest.approx(0.5)  # first iteration: no gradient memory, step with delta0
    x = opt.minimize(lambda x: (float(-x[0]), np.array([-1.0])), [0.0], 3)
    # steps 0.5, 0.6, 0.72 along +x (the gradient is -1 everywhere)
    assert x[0] == pytest.approx(0.5 + 0.6 + 0.72)
    opt.minimize(lambda x: (float(-x[0]), np.array([-1.0])), [0.0], 20)
    assert opt.deltas[0] == pytest.approx(1.0)


def test_back_tracking_reverts_the_last_step_when_the_cost_rose():
    # Minimum at 0.1, slope 1 on the left and 10 on the right: the first step of 0.5 from 0 overshoots to 0.5 and
    # raises the cost from 0.1 to 4.0; the sign change with a higher cost must then revert the step.
    def f(x):
        return float(abs(x[0] - 0.1) * (1.0 if x[0] < 0.1 else 10.0)), np.array([-1.0 if x[0] < 0.1 else 10.0])

    opt = IRpropPlus(1, delta0=0.5)
    x1 = opt.minimize(f, [0.0], 1)
    assert x1[0] == pytest.approx(0.5)  # cost 0.1 -> 4.0
    opt.reset()
    x2 = opt.minimize(f, [0.0], 2)
    # second iteration: sign change and cost rose (0.1 -> 4.0): undo the step back to 0, delta halves
    assert x2[0] == pytest.approx(0.0)
    assert opt.deltas[0] == pytest.approx(0.25)
    opt.reset()
    x3 = opt.minimize(f, [0.0], 3)
    # third iteration: gradient memory was zeroed, so a plain step of 0.25 along -sign(grad) = +
    assert x3[0] == pytest.approx(0.25)


def test_no_revert_when_the_cost_fell_after_a_sign_change():
    # |x - 0.4| with slope 1 on both sides: 0 -> 0.5 lowers the cost from 0.4 to 0.1, sign changes: stay at 0.5.
    def f(x):
        return float(abs(x[0] - 0.4)), np.array([np.sign(x[0] - 0.4)])

    opt = IRpropPlus(1, delta0=0.5)
    x = opt.minimize(f, [0.0], 2)
    assert x[0] == pytest.approx(0.5)
    assert opt.deltas[0] == pytest.approx(0.25)


def test_zero_gradient_means_no_step():
    opt = IRpropPlus(2)
    x = opt.minimize(lambda x: (0.0, np.zeros(2)), [1.0, 2.0], 10)
    np.testing.assert_array_equal(x, [1.0, 2.0])
    np.testing.assert_allclose(opt.deltas, [0.5, 0.5])


def test_step_sizes_persist_between_calls_and_reset_restores_delta0():
    opt = IRpropPlus(2, delta_min=1e-9)
    opt.minimize(quadratic_2d, [5.0, 5.0], 60)
    small = opt.deltas.copy()
    assert np.all(small < 0.01)
    x = opt.minimize(quadratic_2d, [0.0, 0.0], 1)
    assert np.all(np.abs(x) <= small + 1e-12)  # the first step of the next call uses the persisted sizes
    opt.reset()
    np.testing.assert_allclose(opt.deltas, [0.5, 0.5])


def quadratic_2d(x):
    return float(x @ x), 2.0 * x


@pytest.mark.parametrize(
    "kwargs",
    [dict(eta_plus=1.0), dict(eta_minus=1.0), dict(delta_min=2.0), dict(delta0=5.0), dict(delta_max=float("nan"))],
)
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        IRpropPlus(2, **kwargs)
