"""Measurement noise of a downward RGB-D camera, shared by BlobDet and the controller's observation term.

A detection is a pixel (u, v) with a depth d along the optical axis. Its position in the optical frame is
p = ((u - cx) d / fx, (v - cy) d / fy, d). First-order propagation of independent pixel noise (sigma_px on u and v)
and depth noise sigma_d(d) = depth_sigma0 + depth_sigma_k * d**2 (stereo depth error grows with the square of
the distance) gives the 3x3 covariance in the optical frame; rotating it by the camera's orientation gives it in
the world frame. Lateral error is then about d * sigma_px / f, as the thesis' model asks.
"""

import math

import numpy as np


class RGBDSensorModel:
    """Noise model of one RGB-D camera (pinhole intrinsics + depth and pixel noise)."""

    def __init__(
        self,
        fx,
        fy,
        cx,
        cy,
        width,
        height,
        pixel_sigma=1.0,
        depth_sigma0=0.005,
        depth_sigma_k=0.002,
        min_depth=0.2,
        max_depth=15.0,
    ):
        for name, value in (("fx", fx), ("fy", fy), ("pixel_sigma", pixel_sigma), ("width", width), ("height", height)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError("%s must be finite and > 0, got %r" % (name, value))
        for name, value in (("depth_sigma0", depth_sigma0), ("depth_sigma_k", depth_sigma_k)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError("%s must be finite and >= 0, got %r" % (name, value))
        if not (0 <= min_depth < max_depth):
            raise ValueError("need 0 <= min_depth < max_depth, got %r, %r" % (min_depth, max_depth))
        self.fx, self.fy, self.cx, self.cy = float(fx), float(fy), float(cx), float(cy)
        self.width, self.height = int(width), int(height)
        self.pixel_sigma = float(pixel_sigma)
        self.depth_sigma0 = float(depth_sigma0)
        self.depth_sigma_k = float(depth_sigma_k)
        self.min_depth, self.max_depth = float(min_depth), float(max_depth)

    def depth_sigma(self, depth):
        """Standard deviation [m] of the depth measured at `depth` metres."""
        return self.depth_sigma0 + self.depth_sigma_k * depth * depth

    def backproject(self, u, v, depth):
        """Point in the optical frame (x right, y down, z forward) of pixel (u, v) at `depth` along z."""
        return np.array([(u - self.cx) * depth / self.fx, (v - self.cy) * depth / self.fy, depth], dtype=float)

    def project(self, p_optical):
        """Pixel (u, v) of a point in the optical frame; None behind the camera."""
        x, y, z = p_optical
        if z <= 1e-9:
            return None
        return self.fx * x / z + self.cx, self.fy * y / z + self.cy

    def covariance_optical(self, u, v, depth):
        """3x3 covariance [m^2] of the back-projected point in the optical frame."""
        jac = np.array(
            [
                [depth / self.fx, 0.0, (u - self.cx) / self.fx],
                [0.0, depth / self.fy, (v - self.cy) / self.fy],
                [0.0, 0.0, 1.0],
            ]
        )
        noise = np.diag([self.pixel_sigma**2, self.pixel_sigma**2, self.depth_sigma(depth) ** 2])
        return jac @ noise @ jac.T

    def covariance_world(self, u, v, depth, rotation_world_optical):
        """3x3 covariance [m^2] in the world frame; `rotation_world_optical` maps optical to world vectors."""
        rot = np.asarray(rotation_world_optical, dtype=float)
        cov = rot @ self.covariance_optical(u, v, depth) @ rot.T
        return 0.5 * (cov + cov.T)

    def point_covariance_world(self, p_optical, rotation_world_optical):
        """Covariance of a known point (optical frame) as this camera would measure it, or None if unseen."""
        pix = self.project(p_optical)
        if pix is None:
            return None
        u, v = pix
        depth = float(p_optical[2])
        if not (0 <= u < self.width and 0 <= v < self.height and self.min_depth <= depth <= self.max_depth):
            return None
        return self.covariance_world(u, v, depth, rotation_world_optical)

    @classmethod
    def realsense_d435(cls, width=640, height=480, **noise):
        """RealSense D435 colour intrinsics at 640x480 (fx = fy = 615 px: 55 x 43 deg), scaled to width x height."""
        fx = 615.0 * width / 640.0
        fy = 615.0 * height / 480.0
        return cls(fx, fy, (width - 1) / 2.0, (height - 1) / 2.0, width, height, **noise)
