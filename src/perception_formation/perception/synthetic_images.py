"""Synthetic camera images for tests and benchmarks: grass-like texture with coloured plates drawn on it.

The grass is per-pixel noise of dark greens and browns, blotched at a coarser scale, with a few bright but
unsaturated straw specks: hues that overlap the red/orange/yellow/green bands of the colour table but with the
value or saturation just below their thresholds, so a correct detector must reject it.
"""

import cv2
import numpy as np

#: BGR colours of plates that fall well inside the default HSV table's bands
PLATE_BGR = {
    "red": (0, 0, 255),  # H 0
    "blue": (255, 0, 0),  # H 120
    "purple": (200, 0, 255),  # H 157
    "orange": (0, 150, 255),  # H 18
    "yellow": (0, 255, 255),  # H 30
    "green": (0, 255, 0),  # H 60
}


def grass(height, width, seed=0):
    """H x W x 3 uint8 BGR grass texture (deterministic for a seed)."""
    rng = np.random.RandomState(seed)
    shape = (height, width)
    brown = rng.rand(*shape) < 0.35
    hue = np.where(brown, rng.uniform(5, 22, shape), rng.uniform(36, 72, shape))
    sat = np.where(brown, rng.uniform(80, 200, shape), rng.uniform(60, 220, shape))
    coarse = cv2.resize(rng.uniform(0.55, 1.0, (max(1, height // 16), max(1, width // 16))), (width, height))
    val = np.where(brown, rng.uniform(50, 175, shape), rng.uniform(50, 190, shape)) * coarse
    straw = rng.rand(*shape) < 0.02
    hue = np.where(straw, rng.uniform(20, 30, shape), hue)
    sat = np.where(straw, rng.uniform(15, 45, shape), sat)
    val = np.where(straw, rng.uniform(180, 230, shape), val)
    hsv = np.stack([hue, sat, val], axis=-1).round().astype(np.uint8)
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)


def draw_square(image, centre, half_size, bgr, hole_half_size=0, background=None):
    """Draw a filled axis-aligned square plate of side 2*half_size+1 px centred on integer pixel `centre`.

    With `hole_half_size` > 0 a centred square hole is cut out; it shows `background` (an image of the same size,
    e.g. the grass) or black.
    """
    u, v = centre
    cv2.rectangle(image, (u - half_size, v - half_size), (u + half_size, v + half_size), bgr, -1)
    if hole_half_size:
        y0, y1 = max(0, v - hole_half_size), v + hole_half_size + 1
        x0, x1 = max(0, u - hole_half_size), u + hole_half_size + 1
        image[y0:y1, x0:x1] = 0 if background is None else background[y0:y1, x0:x1]
    return image


#: optical axes (columns) in the world frame of a camera looking straight down from a drone heading along +x:
#: optical z = world -z, image right (optical x) = world -y, image down (optical y) = world -x
R_WORLD_OPTICAL_NADIR = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def render_nadir(plates, camera_position, fx, fy, cx, cy, width, height, plate_top=0.15, plate_size=0.3, seed=0):
    """(BGR image, depth [m] float64) of square plates seen by a camera looking straight down (R_WORLD_OPTICAL_NADIR).

    `plates` is a list of (colour name of PLATE_BGR, (x, y)) with plate tops at height `plate_top` [m]; the
    ground is the plane z = 0. Corners are drawn with sub-pixel precision.
    """
    img = grass(height, width, seed=seed)
    cam = np.asarray(camera_position, dtype=float)
    depth = np.full((height, width), cam[2], np.float64)
    plate_depth = cam[2] - plate_top
    half_u, half_v = 0.5 * plate_size * fx / plate_depth, 0.5 * plate_size * fy / plate_depth
    for name, (x, y) in plates:
        p_opt = R_WORLD_OPTICAL_NADIR.T @ (np.array([x, y, plate_top]) - cam)
        u, v = fx * p_opt[0] / p_opt[2] + cx, fy * p_opt[1] / p_opt[2] + cy
        corners = np.array(
            [[u - half_u, v - half_v], [u + half_u, v - half_v], [u + half_u, v + half_v], [u - half_u, v + half_v]]
        )
        poly = [np.round(corners * 16).astype(np.int32)]
        cv2.fillPoly(img, poly, PLATE_BGR[name], shift=4)
        mask = np.zeros((height, width), np.uint8)
        cv2.fillPoly(mask, poly, 1, shift=4)
        depth[mask > 0] = plate_depth
    return img, depth
