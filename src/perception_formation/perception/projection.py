"""Pixel + depth -> point and covariance in the world frame.

The ray is computed by hand as (x_n, y_n, 1) with normalised coordinates x_n = (u - cx) / fx, y_n = (v - cy) / fy,
and scaled by the depth along the optical axis (rospy's image_geometry returns a UNIT ray, which would shorten
every point). When the camera has lens distortion (non-zero D) the pixel is first undistorted with
cv2.undistortPoints (the original applied the inverse, unrectify). The point is then moved into the world frame
with the rotation and translation of world <- optical given by the caller (tf at the image's stamp). The
covariance comes from the shared RGBDSensorModel: built in the optical frame at the undistorted pixel, rotated
into the world frame.
"""

import cv2
import numpy as np

from perception_formation.perception.sensor_model import RGBDSensorModel

#: distortion models whose D cv2.undistortPoints understands (ROS camera_info names)
DISTORTION_MODELS = ("plumb_bob", "rational_polynomial")


def quaternion_to_rotation(x, y, z, w):
    """3x3 rotation matrix of quaternion (x, y, z, w); ValueError when it is non-finite or far from unit length."""
    q = np.array([x, y, z, w], dtype=float)
    if not np.all(np.isfinite(q)):
        raise ValueError("non-finite quaternion %r" % (q.tolist(),))
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > 1e-3:
        raise ValueError("quaternion %r is not a unit quaternion (norm %.6f)" % (q.tolist(), norm))
    x, y, z, w = q / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def split_transform(transform):
    """(rotation 3x3, translation 3) of a 4x4 homogeneous transform; ValueError if non-finite or not rigid."""
    t = np.asarray(transform, dtype=float)
    if t.shape != (4, 4) or not np.all(np.isfinite(t)):
        raise ValueError("expected a finite 4x4 transform, got %r" % (t.tolist(),))
    rot = t[:3, :3]
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
        raise ValueError("the 3x3 block of the transform is not a rotation")
    return rot, t[:3, 3].copy()


class CameraIntrinsics:
    """Pinhole intrinsics (K) and lens distortion (D) of one camera, as a ROS CameraInfo gives them."""

    def __init__(self, k, d, width, height, distortion_model="plumb_bob"):
        k = np.asarray(k, dtype=float).reshape(-1)
        if k.size != 9 or not np.all(np.isfinite(k)):
            raise ValueError("K must be 9 finite numbers, got %r" % (k.tolist(),))
        fx, fy, cx, cy = k[0], k[4], k[2], k[5]
        if not (fx > 0 and fy > 0):
            raise ValueError("K has non-positive focal length(s) fx=%r fy=%r (camera not calibrated?)" % (fx, fy))
        if int(width) <= 0 or int(height) <= 0:
            raise ValueError("image size must be positive, got %r x %r" % (width, height))
        d = np.asarray(d if d is not None else [], dtype=float).reshape(-1)
        if not np.all(np.isfinite(d)):
            raise ValueError("D must be finite, got %r" % (d.tolist(),))
        self.has_distortion = bool(np.any(d != 0.0))
        if self.has_distortion and distortion_model not in DISTORTION_MODELS:
            raise ValueError(
                "distortion model %r is not supported (supported: %s)"
                % (distortion_model, ", ".join(DISTORTION_MODELS))
            )
        self.fx, self.fy, self.cx, self.cy = float(fx), float(fy), float(cx), float(cy)
        self.width, self.height = int(width), int(height)
        self.k = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
        self.d = d
        self.distortion_model = distortion_model

    def normalized(self, u, v):
        """Undistorted normalised image coordinates (x_n, y_n) of pixels (arrays of u = column, v = row)."""
        u = np.asarray(u, dtype=float).reshape(-1)
        v = np.asarray(v, dtype=float).reshape(-1)
        if not self.has_distortion:
            return (u - self.cx) / self.fx, (v - self.cy) / self.fy
        pts = np.stack([u, v], axis=-1).reshape(-1, 1, 2)
        und = cv2.undistortPoints(pts, self.k, self.d).reshape(-1, 2)
        return und[:, 0], und[:, 1]


class RGBDCamera:
    """An RGB-D camera: intrinsics plus the shared noise model, locating pixels with depth in the world frame."""

    def __init__(
        self, intrinsics, pixel_sigma=1.0, depth_sigma0=0.005, depth_sigma_k=0.002, min_depth=0.2, max_depth=15.0
    ):
        self.intrinsics = intrinsics
        self.model = RGBDSensorModel(
            intrinsics.fx,
            intrinsics.fy,
            intrinsics.cx,
            intrinsics.cy,
            intrinsics.width,
            intrinsics.height,
            pixel_sigma=pixel_sigma,
            depth_sigma0=depth_sigma0,
            depth_sigma_k=depth_sigma_k,
            min_depth=min_depth,
            max_depth=max_depth,
        )

    def locate(self, u, v, depth, rotation, translation):
        """(N x 3 points, N x 3 x 3 covariances) in the world frame of pixels (u, v) at `depth` [m].

        `rotation` (3x3) and `translation` (3) map optical-frame points into the world frame.
        """
        rot = np.asarray(rotation, dtype=float)
        trans = np.asarray(translation, dtype=float).reshape(3)
        if not (np.all(np.isfinite(rot)) and np.all(np.isfinite(trans))):
            raise ValueError("non-finite camera pose")
        depth = np.asarray(depth, dtype=float).reshape(-1)
        xn, yn = self.intrinsics.normalized(u, v)
        p_opt = np.stack([xn * depth, yn * depth, depth], axis=-1)
        points = p_opt @ rot.T + trans
        return points, self.covariances_world(xn, yn, depth, rot)

    def covariances_world(self, xn, yn, depth, rotation):
        """N x 3 x 3 world covariances of undistorted normalised pixels (xn, yn) at `depth` [m].

        The sensor model's first-order propagation (RGBDSensorModel.covariance_world at the undistorted pixel
        u = fx xn + cx, v = fy yn + cy), evaluated for all detections at once: J = [[d/fx, 0, xn], [0, d/fy, yn],
        [0, 0, 1]], C = J diag(sp^2, sp^2, sd(d)^2) J^T, then R C R^T. A unit test checks it against the model.
        """
        m = self.model
        depth = np.asarray(depth, dtype=float)
        sd = m.depth_sigma(depth)
        # J diag(sp, sp, sd): then C = (J S)(J S)^T and the world covariance is (R J S)(R J S)^T
        js = np.zeros((depth.size, 3, 3))
        js[:, 0, 0] = depth * (m.pixel_sigma / m.fx)
        js[:, 1, 1] = depth * (m.pixel_sigma / m.fy)
        js[:, 0, 2] = xn * sd
        js[:, 1, 2] = yn * sd
        js[:, 2, 2] = sd
        a = rotation @ js
        cov = a @ a.transpose(0, 2, 1)
        return 0.5 * (cov + cov.transpose(0, 2, 1))  # exactly symmetric, as the model's
