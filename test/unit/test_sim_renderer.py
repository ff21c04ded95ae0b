"""Rendering: objects appear where the pinhole model puts them, with detectable colours and true depth;
bare grass holds no pixel any HSV range of the blob detector accepts."""

import cv2
import numpy as np
import pytest

from perception_formation.perception.sensor_model import RGBDSensorModel
from perception_formation.sim.flight import rotation_from_tilt
from perception_formation.sim.renderer import (
    TEXTURE_RESOLUTION,
    CameraPose,
    Face,
    RGBDRenderer,
    footprint_shift,
    make_grass_texture,
)
from perception_formation.sim.world import GROUND_HSV_RANGES, parse_world

SENSOR = RGBDSensorModel.realsense_d435()
OFFSET = (0.05, 0.0, -0.08)


def _world(objects):
    return parse_world(
        {
            "name": "unit",
            "origin": {"latitude": 0.0, "longitude": 0.0},
            "ground": {"size": [250, 250], "texture": "grass", "seed": 4},
            "objects": objects,
            "spawns": [[0.0, 0.0, 0.0]],
            "safety_area": {
                "polygon": [[-30, -30], [30, -30], [30, 30], [-30, 30]],
                "min_height": 0.5,
                "max_height": 10.0,
            },
        }
    )


def _mask(rgb, color):
    """The blob detector's test: cv2.cvtColor to HSV, then cv2.inRange with the table's bounds."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    mask = np.zeros(rgb.shape[:2], np.uint8)
    for lower, upper in GROUND_HSV_RANGES[color]:
        mask |= cv2.inRange(hsv, np.array(lower, np.uint8), np.array(upper, np.uint8))
    return mask


def _pose(position, tilt=(0.0, 0.0), heading=0.0):
    thrust = np.array([tilt[0], tilt[1], 9.81])
    return CameraPose.from_body(position, rotation_from_tilt(thrust, heading), OFFSET)


def _optical(pose, point):
    return pose.rotation.T @ (np.asarray(point, float) - pose.position)


PLATE = {
    "name": "plate",
    "shape": "square",
    "size": 0.3,
    "color": [0.85, 0.08, 0.1],
    "position": [1.0, 0.5, 0.005],
    "thickness": 0.01,
    "yaw": 0.3,
}


@pytest.mark.parametrize(
    "position, tilt, heading",
    [
        ((1.0, 0.5, 3.0), (0.0, 0.0), 0.0),
        ((0.6, 0.8, 2.5), (1.5, -1.0), 0.7),
        ((1.8, -0.2, 5.0), (-2.0, 0.5), -2.0),
    ],
)
def test_plate_appears_where_the_pinhole_model_puts_it(position, tilt, heading):
    world = _world([PLATE])
    renderer = RGBDRenderer(world, SENSOR, seed=1)
    pose = _pose(position, tilt, heading)
    rgb, depth = renderer.render(pose)
    center = world.objects[0].top_center
    p_opt = _optical(pose, center)
    u, v = SENSOR.project(p_opt)
    mask = _mask(rgb, "red")
    assert _mask(rgb, "blue").sum() == 0 and _mask(rgb, "purple").sum() == 0
    moments = cv2.moments(mask, binaryImage=True)
    assert moments["m00"] > 0.8 * (0.3 * SENSOR.fx / p_opt[2]) ** 2  # nearly all of the plate passes the ranges
    assert moments["m10"] / moments["m00"] == pytest.approx(u, abs=2.0)
    assert moments["m01"] / moments["m00"] == pytest.approx(v, abs=2.0)
    # depth under the plate centre: the true distance along the optical axis, within the noise
    d = depth[int(round(v)), int(round(u))] / 1000.0
    sigma = SENSOR.depth_sigma(p_opt[2])
    assert d == pytest.approx(p_opt[2], abs=4 * sigma + 0.002) or d == 0.0
    patch = depth[int(v) - 3 : int(v) + 4, int(u) - 3 : int(u) + 4].astype(float) / 1000.0
    patch = patch[patch > 0]
    assert abs(np.median(patch) - p_opt[2]) < sigma + 0.003


def test_depth_without_noise_is_exact_for_ground_and_cube():
    world = _world([{"name": "cube", "shape": "cube", "size": 0.3, "color": [0, 0, 1], "position": [0.5, 0.0, 0.0]}])
    renderer = RGBDRenderer(world, SENSOR)
    pose = _pose((0.0, 0.0, 3.0), (0.5, 0.8), 0.2)
    rgb, depth = renderer.render(pose, noise=False)
    # ground pixel: ray-plane intersection
    for u, v in ((20, 30), (600, 450), (320, 400)):
        ray = pose.rotation @ np.array([(u - SENSOR.cx) / SENSOR.fx, (v - SENSOR.cy) / SENSOR.fy, 1.0])
        z = -pose.position[2] / ray[2]
        assert depth[v, u] == pytest.approx(1000.0 * z, abs=1.0)
    # cube top
    top = _optical(pose, [0.5, 0.0, 0.15])
    u, v = SENSOR.project(top)
    assert depth[int(round(v)), int(round(u))] == pytest.approx(1000.0 * top[2], abs=1.5)
    assert _mask(rgb, "blue")[int(round(v)), int(round(u))] == 255
    # a side face of the cube shows (darker) on the side facing the camera, at a depth beyond the top
    assert _mask(rgb, "blue").sum() // 255 > (0.3 * SENSOR.fx / top[2]) ** 2


def test_bare_grass_has_no_pixel_any_range_accepts():
    texture = make_grass_texture(7)
    assert _all_ranges(texture).sum() == 0
    renderer = RGBDRenderer(_world([]), SENSOR, image_sigma=4.0, seed=2)
    for position, tilt, heading in [((0, 0, 2.5), (0, 0), 0), ((13, -7, 6.0), (2, 1), 1.0), ((50, 40, 1.0), (0, 3), 3)]:
        rgb, depth = renderer.render(_pose(position, tilt, heading))
        assert rgb.dtype == np.uint8 and rgb.shape == (480, 640, 3)
        assert _all_ranges(rgb).sum() == 0
        assert rgb.std() > 5.0  # textured, not flat
        assert depth.dtype == np.uint16 and (depth > 0).mean() > 0.97


@pytest.mark.parametrize(
    "position, tilt, heading, fits",
    [
        ((0.0, 0.0, 5.0), (0.0, 0.0), 0.0, True),  # the formation height over the origin
        ((-23.7, 41.2, 4.0), (1.5, -2.0), 2.5, True),  # far out, negative texel coordinates
        ((7.9, -3.3, 9.0), (0.5, 0.3), -1.0, True),
        ((3.0, 2.0, 25.0), (0.0, 0.0), 0.0, False),  # the footprint is wider than one texture period
        ((0.0, 0.0, 2.0), (0.0, 40.0), 0.4, False),  # tilted until the horizon is in view
    ],
)
def test_the_shifted_ground_warp_gives_the_pixels_of_the_wrapped_texture(position, tilt, heading, fits):
    renderer = RGBDRenderer(_world([]), SENSOR, seed=5)
    pose = _pose(position, tilt, heading)
    r_cw = pose.rotation.T
    t_cw = -r_cw @ pose.position
    rgb, _ = renderer._ground(pose, r_cw, t_cw)
    m = np.column_stack([r_cw[:, 0] * TEXTURE_RESOLUTION, r_cw[:, 1] * TEXTURE_RESOLUTION, t_cw])
    h = np.linalg.inv(renderer.k @ m)
    _, inside = footprint_shift(h, renderer.corners, renderer.texture_period, renderer.texture.shape[1])
    assert inside == fits
    expected = cv2.warpPerspective(
        make_grass_texture(4), h, (640, 480), flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_WRAP
    )
    above = ~np.all(rgb == (150, 190, 235), axis=2)  # the sky the renderer paints over the horizon
    assert np.array_equal(rgb[above], expected[above])


def _all_ranges(rgb):
    return sum(_mask(rgb, c).astype(np.int64) for c in GROUND_HSV_RANGES)


def test_missing_depth_and_depth_noise_follow_the_parameters():
    renderer = RGBDRenderer(_world([]), SENSOR, missing_depth_fraction=0.1, seed=3)
    pose = _pose((0.0, 0.0, 4.0))
    _, depth = renderer.render(pose)
    assert (depth == 0).mean() == pytest.approx(0.1, abs=0.01)
    _, exact = RGBDRenderer(_world([]), SENSOR).render(pose, noise=False)
    valid = depth > 0
    err = (depth[valid].astype(float) - exact[valid]) / 1000.0
    assert err.std() == pytest.approx(SENSOR.depth_sigma(pose.position[2]), rel=0.2)


def test_camera_fixed_face_is_a_false_positive_in_front_of_the_lens():
    renderer = RGBDRenderer(_world([]), SENSOR)
    face = Face([[0.25, 0.15, 1.0], [0.35, 0.15, 1.0], [0.35, 0.25, 1.0], [0.25, 0.25, 1.0]], (255, 0, 0))
    rgb, depth = renderer.render(_pose((0, 0, 3.0)), noise=False, camera_faces=[face])
    u, v = SENSOR.project([0.3, 0.2, 1.0])
    assert _mask(rgb, "red")[int(v), int(u)] == 255
    assert depth[int(v), int(u)] == 1000
