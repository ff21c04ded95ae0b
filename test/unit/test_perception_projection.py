"""Back-projection against hand-computed geometry, distortion, and the covariance the fusion relies on."""

import math

import numpy as np
import pytest

from perception_formation.perception.projection import (
    CameraIntrinsics,
    RGBDCamera,
    quaternion_to_rotation,
    split_transform,
)

FX, FY, CX, CY, W, H = 615.0, 610.0, 319.5, 239.5, 640, 480
K = [FX, 0, CX, 0, FY, CY, 0, 0, 1]
D_REALSENSE_LIKE = [-0.12, 0.05, 0.001, -0.0015, -0.01]  # k1 k2 p1 p2 k3 (plumb_bob)

# Down-looking camera of a drone heading along world +x: optical z = world -z, image "up" (optical -y) = forward
# (world +x), optical x (image right) = world -y. Columns are the optical axes in world coordinates.
R_NADIR = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def camera(d=None, **noise):
    return RGBDCamera(CameraIntrinsics(K, d or [0.0] * 5, W, H), **noise)


def test_nadir_camera_by_hand():
    cam = camera()
    pos = np.array([10.0, -3.0, 5.0])
    u, v, depth = CX + 100.0, CY - 50.0, 4.85
    points, _ = cam.locate([u], [v], [depth], R_NADIR, pos)
    # optical (x, y, z) = (100 d / fx, -50 d / fy, d); world x = -y_opt, y = -x_opt, z = -z_opt
    expected = [10.0 + 50.0 * depth / FY, -3.0 - 100.0 * depth / FX, 5.0 - depth]
    assert points[0] == pytest.approx(expected, abs=1e-12)


def test_depth_is_along_the_axis_not_along_the_ray():
    """The original's pitfall in Python: image_geometry's unit ray times depth shortens off-axis points."""
    cam = camera()
    points, _ = cam.locate([0.0], [0.0], [5.0], np.eye(3), np.zeros(3))
    assert points[0][2] == pytest.approx(5.0)
    assert np.linalg.norm(points[0]) > 5.0 + 0.3


@pytest.mark.parametrize("tilt_deg, alpha_deg", [(30.0, 0.0), (30.0, 10.0), (20.0, -15.0)])
def test_tilted_camera_hits_the_ground_where_trigonometry_says(tilt_deg, alpha_deg):
    """Camera at height h pitched forward by tilt from nadir; the pixel on the vertical centre line whose ray is
    alpha further forward sees the ground at x = h tan(tilt + alpha), at depth h cos(alpha) / cos(tilt + alpha)."""
    tilt, alpha, h = math.radians(tilt_deg), math.radians(alpha_deg), 5.0
    # pitching forward = rotating the nadir camera about world y by -tilt (optical axis towards +x)
    rot = rot_y(-tilt) @ R_NADIR
    assert rot[:, 2] == pytest.approx([math.sin(tilt), 0.0, -math.cos(tilt)])
    v = CY - FY * math.tan(alpha)  # image up = forward
    depth = h * math.cos(alpha) / math.cos(tilt + alpha)
    points, _ = camera().locate([CX], [v], [depth], rot, [2.0, 1.0, h])
    assert points[0] == pytest.approx([2.0 + h * math.tan(tilt + alpha), 1.0, 0.0], abs=1e-9)


def distort(xn, yn, d):
    """Plumb-bob model by hand: normalised undistorted -> distorted pixel."""
    k1, k2, p1, p2, k3 = d
    r2 = xn * xn + yn * yn
    radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2**3
    xd = xn * radial + 2 * p1 * xn * yn + p2 * (r2 + 2 * xn * xn)
    yd = yn * radial + p1 * (r2 + 2 * yn * yn) + 2 * p2 * xn * yn
    return FX * xd + CX, FY * yd + CY


@pytest.mark.parametrize("xn, yn", [(0.0, 0.0), (0.3, -0.2), (-0.45, 0.3), (0.5, 0.37)])
def test_distortion_is_removed(xn, yn):
    u, v = distort(xn, yn, D_REALSENSE_LIKE)
    depth = 4.0
    points, _ = camera(D_REALSENSE_LIKE).locate([u], [v], [depth], np.eye(3), np.zeros(3))
    assert points[0] == pytest.approx([xn * depth, yn * depth, depth], abs=2e-3)  # 2 mm at 4 m
    if xn or yn:
        naive, _ = camera().locate([u], [v], [depth], np.eye(3), np.zeros(3))
        assert np.linalg.norm(naive[0] - points[0]) > 0.01  # ignoring D would be off by more than 1 cm


def test_zero_distortion_skips_undistortion_and_unknown_model_is_refused():
    assert not CameraIntrinsics(K, [0.0] * 5, W, H).has_distortion
    assert not CameraIntrinsics(K, [], W, H).has_distortion
    with pytest.raises(ValueError, match="equidistant"):
        CameraIntrinsics(K, [0.1, 0, 0, 0], W, H, distortion_model="equidistant")
    with pytest.raises(ValueError, match="focal"):
        CameraIntrinsics([0.0] * 9, [], W, H)
    with pytest.raises(ValueError, match="finite"):
        CameraIntrinsics([FX, 0, CX, 0, FY, float("nan"), 0, 0, 1], [], W, H)


def test_covariance_grows_with_distance_as_the_model_says():
    cam = camera(pixel_sigma=1.0, depth_sigma0=0.005, depth_sigma_k=0.002)
    previous = None
    for depth in (1.0, 2.5, 5.0, 10.0):
        _, covs = cam.locate([CX], [CY], [depth], np.eye(3), np.zeros(3))
        cov = covs[0]
        # at the principal point the optical covariance is diagonal: lateral d sigma_px / f, depth sigma0 + k d^2
        assert cov == pytest.approx(np.diag([(depth / FX) ** 2, (depth / FY) ** 2, (0.005 + 0.002 * depth**2) ** 2]))
        if previous is not None:
            assert np.all(np.diag(cov) > np.diag(previous))
        previous = cov
    # 5 m: lateral 8.1 mm, depth 55 mm
    _, covs = cam.locate([CX], [CY], [5.0], np.eye(3), np.zeros(3))
    assert math.sqrt(covs[0][0, 0]) == pytest.approx(5.0 / 615.0) and math.sqrt(covs[0][2, 2]) == pytest.approx(0.055)


def test_covariance_off_axis_couples_lateral_and_depth():
    cam = camera()
    _, covs = cam.locate([CX + 200.0], [CY], [5.0], np.eye(3), np.zeros(3))
    sd = 0.005 + 0.002 * 25.0
    assert covs[0][0, 0] == pytest.approx((5.0 / FX) ** 2 + (200.0 / FX * sd) ** 2)
    assert covs[0][0, 2] == pytest.approx(200.0 / FX * sd**2)


def test_covariance_is_rotated_into_the_world_frame():
    cam = camera()
    u, v, depth = CX + 200.0, CY + 30.0, 5.0
    _, (cov_nadir,) = cam.locate([u], [v], [depth], R_NADIR, np.zeros(3))
    _, (cov_opt,) = cam.locate([u], [v], [depth], np.eye(3), np.zeros(3))
    assert cov_nadir == pytest.approx(R_NADIR @ cov_opt @ R_NADIR.T)
    # nadir: depth noise is world-vertical, optical x (image right) is world -y
    assert cov_nadir[2, 2] == pytest.approx(cov_opt[2, 2])
    assert cov_nadir[1, 1] == pytest.approx(cov_opt[0, 0])
    # a 90 deg yaw of the drone swaps the world x and y variances
    _, (cov_yawed,) = cam.locate([u], [v], [depth], rot_z(math.pi / 2) @ R_NADIR, np.zeros(3))
    assert cov_yawed[0, 0] == pytest.approx(cov_nadir[1, 1])
    assert cov_yawed[1, 1] == pytest.approx(cov_nadir[0, 0])
    assert cov_yawed[0, 1] == pytest.approx(-cov_nadir[0, 1])
    assert cov_yawed[2, 2] == pytest.approx(cov_nadir[2, 2])
    assert np.linalg.eigvalsh(cov_yawed) == pytest.approx(np.linalg.eigvalsh(cov_opt))
    assert cov_yawed == pytest.approx(cov_yawed.T)


def test_several_pixels_at_once():
    cam = camera()
    points, covs = cam.locate([CX, CX + 10.0], [CY, CY], [2.0, 3.0], R_NADIR, [1.0, 2.0, 3.0])
    assert points.shape == (2, 3) and covs.shape == (2, 3, 3)
    assert points[0] == pytest.approx([1.0, 2.0, 1.0])
    assert points[1] == pytest.approx([1.0, 2.0 - 30.0 / FX, 0.0])


def test_non_finite_pose_is_refused():
    with pytest.raises(ValueError, match="non-finite"):
        camera().locate([CX], [CY], [2.0], np.eye(3), [0.0, float("nan"), 0.0])


def test_quaternion_to_rotation():
    assert quaternion_to_rotation(0, 0, 0, 1) == pytest.approx(np.eye(3))
    s = math.sqrt(0.5)
    assert quaternion_to_rotation(0, 0, s, s) == pytest.approx(rot_z(math.pi / 2))
    # the down camera of R_NADIR as a quaternion: 180 deg about (1, -1, 0) / sqrt 2
    assert quaternion_to_rotation(s, -s, 0, 0) == pytest.approx(R_NADIR)
    with pytest.raises(ValueError, match="non-finite"):
        quaternion_to_rotation(0, 0, float("inf"), 1)
    with pytest.raises(ValueError, match="unit"):
        quaternion_to_rotation(0, 0, 0, 0)


def test_split_transform():
    t = np.eye(4)
    t[:3, :3] = R_NADIR
    t[:3, 3] = [1, 2, 3]
    rot, trans = split_transform(t)
    assert rot == pytest.approx(R_NADIR) and trans == pytest.approx([1, 2, 3])
    t[0, 0] = 2.0
    with pytest.raises(ValueError, match="rotation"):
        split_transform(t)
    t[0, 0] = float("nan")
    with pytest.raises(ValueError, match="finite"):
        split_transform(t)


def test_batched_covariances_equal_the_sensor_model_point_by_point():
    cam = camera(pixel_sigma=1.5, depth_sigma0=0.01, depth_sigma_k=0.003)
    rng = np.random.RandomState(4)
    u, v, depth = rng.uniform(0, W, 20), rng.uniform(0, H, 20), rng.uniform(0.5, 12.0, 20)
    rot = rot_z(0.7) @ rot_y(-0.3) @ R_NADIR
    _, covs = cam.locate(u, v, depth, rot, np.zeros(3))
    for i in range(20):
        assert covs[i] == pytest.approx(cam.model.covariance_world(u[i], v[i], depth[i], rot), rel=1e-9, abs=1e-15)
    distorted = camera(D_REALSENSE_LIKE, pixel_sigma=1.5, depth_sigma0=0.01, depth_sigma_k=0.003)
    _, covs_d = distorted.locate(u, v, depth, rot, np.zeros(3))
    xn, yn = distorted.intrinsics.normalized(u, v)
    for i in range(20):  # with distortion the model is evaluated at the undistorted pixel
        expected = cam.model.covariance_world(FX * xn[i] + CX, FY * yn[i] + CY, depth[i], rot)
        assert covs_d[i] == pytest.approx(expected, rel=1e-9, abs=1e-15)
