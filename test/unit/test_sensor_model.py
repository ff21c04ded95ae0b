import numpy as np
import pytest

from perception_formation.perception.sensor_model import RGBDSensorModel


def _model():
    return RGBDSensorModel(
        600.0, 600.0, 320.0, 240.0, 640, 480, pixel_sigma=1.0, depth_sigma0=0.01, depth_sigma_k=0.002
    )


def test_centre_pixel_covariance_is_lateral_d_sigma_over_f_and_depth_sigma():
    model = _model()
    for depth in (1.0, 5.0, 10.0):
        cov = model.covariance_optical(320.0, 240.0, depth)
        assert np.sqrt(cov[0, 0]) == pytest.approx(depth * 1.0 / 600.0)
        assert np.sqrt(cov[1, 1]) == pytest.approx(depth * 1.0 / 600.0)
        assert np.sqrt(cov[2, 2]) == pytest.approx(0.01 + 0.002 * depth**2)
        assert cov[0, 1] == pytest.approx(0.0)


def test_covariance_grows_with_distance_and_is_psd():
    model = _model()
    traces = [np.trace(model.covariance_optical(400.0, 300.0, d)) for d in (1.0, 2.0, 4.0, 8.0)]
    assert all(b > a for a, b in zip(traces, traces[1:]))
    eig = np.linalg.eigvalsh(model.covariance_optical(600.0, 50.0, 6.0))
    assert np.all(eig > 0)


def test_off_axis_pixel_correlates_lateral_and_depth_error():
    cov = _model().covariance_optical(620.0, 240.0, 5.0)
    assert cov[0, 2] > 0  # right of the axis: a longer depth moves the point further right


def test_rotation_into_world_frame():
    model = _model()
    down = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=float)  # optical z down, y flipped: nadir camera
    cov_w = model.covariance_world(320.0, 240.0, 5.0, down)
    cov_c = model.covariance_optical(320.0, 240.0, 5.0)
    assert cov_w[2, 2] == pytest.approx(cov_c[2, 2])  # depth error becomes vertical error
    yaw90 = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], dtype=float) @ down
    cov_y = model.covariance_world(420.0, 240.0, 5.0, yaw90)
    cov_o = model.covariance_world(420.0, 240.0, 5.0, down)
    assert cov_y[0, 0] == pytest.approx(cov_o[1, 1])
    assert cov_y[1, 1] == pytest.approx(cov_o[0, 0])


def test_point_outside_footprint_gives_nothing():
    model = _model()
    identity = np.eye(3)
    assert model.point_covariance_world(np.array([0.0, 0.0, 5.0]), identity) is not None
    assert model.point_covariance_world(np.array([10.0, 0.0, 5.0]), identity) is None  # u = 1520 px
    assert model.point_covariance_world(np.array([0.0, 0.0, -1.0]), identity) is None


def test_backproject_inverts_project():
    model = _model()
    p = model.backproject(100.0, 400.0, 4.0)
    assert model.project(p) == pytest.approx((100.0, 400.0))
    assert p[2] == 4.0  # z is the depth, not the length of a unit ray


@pytest.mark.parametrize("kwargs", [dict(fx=0.0), dict(pixel_sigma=-1.0), dict(depth_sigma_k=float("nan"))])
def test_bad_parameters_refused(kwargs):
    args = dict(fx=600.0, fy=600.0, cx=320.0, cy=240.0, width=640, height=480)
    args.update(kwargs)
    with pytest.raises(ValueError):
        RGBDSensorModel(**args)
