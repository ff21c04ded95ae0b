"""ConstantVelocityKF: invariants and the original's logged covariances (thesis Tables 5.1-5.4)."""

import numpy as np
import pytest

from perception_formation.fusion.kalman import ConstantVelocityKF, transition

# Thesis Tables 5.1-5.4 (UAV 8): the three distinct numbers of each isotropic matrix: position variance,
# position-velocity covariance, velocity variance; printed with 6 significant digits.
TABLE_5_1 = (4.09255, 1.69626, 1.05069)  # P(t|t-1), beginning of the experiment
TABLE_5_2 = (2.2505, 0.932776, 0.734244)  # P(t|t), same step
TABLE_5_3 = (0.947005, 0.760002, 3.44158)  # P(t|t-1), end of the experiment
TABLE_5_4 = (0.796203, 0.638979, 3.34445)  # P(t|t), same step


def half_unit_of_last_digit(printed):
    """Half a unit of the last printed digit of a number printed with 6 significant digits."""
    return 0.5 * 10.0 ** (np.floor(np.log10(abs(printed))) - 5)


def assert_table(P, table):
    pos, cross, vel = table
    expected = np.zeros((6, 6))
    expected[:3, :3] = pos * np.eye(3)
    expected[3:, 3:] = vel * np.eye(3)
    expected[:3, 3:] = expected[3:, :3] = cross * np.eye(3)
    tol = np.where(expected == 0.0, 1e-12, 0.0)
    for value in table:
        tol[np.isclose(expected, value)] = half_unit_of_last_digit(value)
    assert np.all(np.abs(P - expected) <= tol), (P, table)


def thesis_filter():
    return ConstantVelocityKF(q=0.1, r=5.0, p0=1.0)


def test_tables_5_1_and_5_2_second_step_of_the_1hz_neighbour_stream():
    # Neighbour points arrive at ~1 Hz (nimbro throttle); the tables are the second predict/correct after P0 = I,
    # with the two inter-message periods 1.03472 s and 1.025324 s (the only free numbers: 2 periods, 6 entries).
    kf = thesis_filter()
    kf.predict(1.03472)
    kf.update(np.zeros(3))
    kf.predict(1.025324)
    assert_table(kf.P, TABLE_5_1)
    kf.update(np.zeros(3))
    assert_table(kf.P, TABLE_5_2)


def test_tables_5_3_and_5_4_own_camera_stream():
    # Own camera stream at ~27 Hz: 65 frames 36.684 ms apart, then 4 frames 36.155 ms apart (frame-period jitter).
    kf = thesis_filter()
    for _ in range(65):
        kf.predict(0.0366839804)
        kf.update(np.zeros(3))
    for _ in range(3):
        kf.predict(0.0361548006)
        kf.update(np.zeros(3))
    kf.predict(0.0361548006)
    assert_table(kf.P, TABLE_5_3)
    kf.update(np.zeros(3))
    assert_table(kf.P, TABLE_5_4)


def test_table_5_4_is_the_correction_of_table_5_3_with_r_5():
    kf = thesis_filter()
    pos, cross, vel = TABLE_5_3
    kf.P = np.block([[pos * np.eye(3), cross * np.eye(3)], [cross * np.eye(3), vel * np.eye(3)]])
    kf.update(np.zeros(3))
    assert_table(kf.P, TABLE_5_4)


def test_the_velocity_variance_grows_with_camera_rate_and_shrinks_at_1hz():
    # Behaviour visible in the tables: at 1 Hz velocity is observable (vel var < pos var after a few steps), at
    # camera rate the per-step process noise dominates velocity (vel var > pos var).
    slow, fast = thesis_filter(), thesis_filter()
    for _ in range(20):
        slow.predict(1.0)
        slow.update(np.zeros(3))
    for _ in range(70):
        fast.predict(0.0366)
        fast.update(np.zeros(3))
    assert slow.P[3, 3] < slow.P[0, 0]
    assert fast.P[3, 3] > fast.P[0, 0]


def test_predict_is_constant_velocity_with_q_per_step():
    kf = ConstantVelocityKF(q=0.1, r=5.0, p0=1.0)
    kf.x = np.array([1.0, 2.0, 3.0, 0.5, -1.0, 0.0])
    kf.predict(2.0)
    np.testing.assert_allclose(kf.x, [2.0, 0.0, 3.0, 0.5, -1.0, 0.0])
    a = transition(2.0)
    np.testing.assert_allclose(kf.P, a.dot(np.eye(6)).dot(a.T) + 0.1 * np.eye(6))


def test_update_moves_towards_the_measurement_by_the_gain():
    kf = ConstantVelocityKF(q=0.1, r=5.0, p0=1.0)
    kf.update([6.0, 0.0, 0.0])
    # prior variance 1, measurement variance 5: gain 1/6
    np.testing.assert_allclose(kf.x[:3], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(kf.P[0, 0], 5.0 / 6.0)


def test_given_measurement_covariance_replaces_r():
    kf = ConstantVelocityKF(q=0.1, r=5.0, p0=1.0)
    kf.update([2.0, 0.0, 0.0], R=np.eye(3))
    np.testing.assert_allclose(kf.x[0], 1.0)


def test_covariance_stays_symmetric_positive_definite():
    rng = np.random.RandomState(3)
    kf = ConstantVelocityKF(q=1e-6, r=1e-6, p0=1e3)
    for _ in range(2000):
        kf.predict(rng.uniform(0.0, 2.0))
        a = rng.normal(size=(3, 3))
        kf.update(rng.normal(size=3) * 100.0, R=a.dot(a.T) * 10.0 ** rng.uniform(-8, 2) + 1e-9 * np.eye(3))
        assert np.array_equal(kf.P, kf.P.T)
        assert np.all(np.linalg.eigvalsh(kf.P) > 0.0)


@pytest.mark.parametrize("args", [(0.0, 5.0, 1.0), (0.1, -1.0, 1.0), (0.1, 5.0, float("nan"))])
def test_bad_parameters_are_refused(args):
    with pytest.raises(ValueError):
        ConstantVelocityKF(*args)


def test_bad_inputs_are_refused():
    kf = ConstantVelocityKF(0.1, 5.0, 1.0)
    with pytest.raises(ValueError):
        kf.predict(-0.1)
    with pytest.raises(ValueError):
        kf.update([0.0, float("inf"), 0.0])
