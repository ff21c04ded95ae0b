"""Camera footprint: the part of the ground plane a simulated camera sees, for visualisation.

The image's outer pixel edges (u in [-0.5, width - 0.5], v in [-0.5, height - 0.5] with the pinhole model's
cx, cy) are cast as rays through the camera pose the renderer uses and cut with the plane z = ground_z. At nadir
from height h the footprint is width * h / fx by height * h / fy.
"""

import numpy as np


def image_corner_rays(sensor):
    """4 x 3 rays (optical frame, z = 1) through the image corners: top-left, top-right, bottom-right, bottom-left."""
    left, right = -0.5, sensor.width - 0.5
    top, bottom = -0.5, sensor.height - 0.5
    corners = ((left, top), (right, top), (right, bottom), (left, bottom))
    return np.array([[(u - sensor.cx) / sensor.fx, (v - sensor.cy) / sensor.fy, 1.0] for u, v in corners])


def ground_footprint(pose, sensor, ground_z=0.0):
    """4 x 3 world points where the image corners of a camera at `pose` (renderer.CameraPose) meet the ground.

    None when a corner's ray does not reach the ground ahead of the camera (looking at or above the horizon, or
    the lens at or below the ground), since the footprint is then unbounded.
    """
    rays_world = image_corner_rays(sensor) @ pose.rotation.T
    height = pose.position[2] - ground_z
    down = -rays_world[:, 2]
    if height <= 0.0 or np.any(down <= 1e-9):
        return None
    return pose.position + rays_world * (height / down)[:, None]
