"""The observation term: how well the formation, with this drone at a candidate position, would see the objects.

Every drone carries the same downward RGB-D camera at the formation height. For a camera at (x, y, h) and an
object at p, the sensor model (`RGBDSensorModel`, the one BlobDet uses) gives the covariance C of the measured
point; its information C^-1 counts only when the object is inside the camera footprint. The predicted fused
covariance of object j is P_j = (I_prior + sum_i s_ij C_ij^-1)^-1 over all drones i (the prior stands for the
memory of an object that nobody sees now), and the centroid of M independent objects has covariance
Sigma = (1/M^2) sum_j P_j. The cost is trace(Sigma) or log det(Sigma).

With `softness_px` > 0 the footprint indicator s_ij is a product of logistic functions of the pixel coordinates
(soft image borders, differentiable); with 0 it is the sensor model's hard footprint (for evaluation). Since the
camera height is fixed, depth does not depend on (x, y) and the pixel coordinates are affine in (x, y), which makes
the analytic gradient short: dC/du = R (dJ/du N J^T + J N dJ/du^T) R^T, d(C^-1) = -C^-1 dC C^-1.

Each camera has its own heading (the one its drone's reference carries: the fixed heading, or towards the
formation centre in `face_centroid` mode). The image is wider than high, so the heading decides which objects a
camera sees; the model therefore takes a heading per camera and has none of its own.
"""

import math

import numpy as np

MEASURES = ("trace", "logdet")


def rotation_world_optical(heading):
    """Rotation mapping optical-frame vectors to the world for a camera looking straight down at `heading`.

    Optical x (image right) points to the drone's right, optical y (image down) backwards, optical z down.
    """
    c, s = math.cos(heading), math.sin(heading)
    forward = np.array([c, s, 0.0])
    left = np.array([-s, c, 0.0])
    return np.column_stack([-left, -forward, np.array([0.0, 0.0, -1.0])])


def _logistic(x):
    if x >= 0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


class ObservationModel:
    """Predicts the fused centroid covariance for given camera positions; builds the bound cost term."""

    def __init__(self, sensor, height, measure="logdet", prior_sigma=1.0, softness_px=20.0):
        if measure not in MEASURES:
            raise ValueError("measure must be one of %s, got %r" % (MEASURES, measure))
        if not (math.isfinite(height) and height > 0):
            raise ValueError("height must be finite and > 0, got %r" % (height,))
        if not (math.isfinite(prior_sigma) and prior_sigma > 0):
            raise ValueError("prior_sigma must be finite and > 0, got %r" % (prior_sigma,))
        if not (math.isfinite(softness_px) and softness_px >= 0):
            raise ValueError("softness_px must be finite and >= 0, got %r" % (softness_px,))
        self.sensor = sensor
        self.height = float(height)
        self.measure = measure
        self.prior_information = np.eye(3) / prior_sigma**2
        self.softness_px = float(softness_px)

    # -- one camera, one object -----------------------------------------------------------------------------
    def information(self, camera_xy, obj, heading=0.0, with_gradient=False):
        """Information matrix (3x3, weighted by the footprint) of `obj` from a camera at camera_xy facing `heading`.

        With `with_gradient`, also the two derivatives d(information)/dx, d(information)/dy (soft footprint only).
        """
        sensor, rot = self.sensor, rotation_world_optical(float(heading))
        cam = np.array([camera_xy[0], camera_xy[1], self.height])
        p_opt = rot.T @ (np.asarray(obj, dtype=float) - cam)
        depth = float(p_opt[2])
        zero = np.zeros((3, 3))
        if not (sensor.min_depth <= depth <= sensor.max_depth) or depth <= 0:
            return (zero, [zero, zero]) if with_gradient else zero
        if self.softness_px == 0:
            cov = sensor.point_covariance_world(p_opt, rot)
            info = zero if cov is None else np.linalg.inv(cov)
            return (info, [zero, zero]) if with_gradient else info
        u, v = sensor.project(p_opt)
        k = self.softness_px
        su = (_logistic(u / k), _logistic((sensor.width - u) / k))
        sv = (_logistic(v / k), _logistic((sensor.height - v) / k))
        weight = su[0] * su[1] * sv[0] * sv[1]
        cov = sensor.covariance_world(u, v, depth, rot)
        info = np.linalg.inv(cov)
        if not with_gradient:
            return weight * info
        # Pixel coordinates are affine in the camera position: d p_opt / d cam_xy = -R^T[:, :2].
        dp = -rot.T[:, :2]
        du = sensor.fx * dp[0] / depth
        dv = sensor.fy * dp[1] / depth
        dweight_du = weight * ((1 - su[0]) / k - (1 - su[1]) / k)
        dweight_dv = weight * ((1 - sv[0]) / k - (1 - sv[1]) / k)
        jac = np.array(
            [
                [depth / sensor.fx, 0.0, (u - sensor.cx) / sensor.fx],
                [0.0, depth / sensor.fy, (v - sensor.cy) / sensor.fy],
                [0.0, 0.0, 1.0],
            ]
        )
        noise = np.diag([sensor.pixel_sigma**2, sensor.pixel_sigma**2, sensor.depth_sigma(depth) ** 2])
        dinfo_dpix = []
        for row, scale in ((0, sensor.fx), (1, sensor.fy)):
            djac = np.zeros((3, 3))
            djac[row, 2] = 1.0 / scale
            dcov = rot @ (djac @ noise @ jac.T + jac @ noise @ djac.T) @ rot.T
            dinfo_dpix.append(-info @ dcov @ info)
        grads = []
        for axis in range(2):
            dw = dweight_du * du[axis] + dweight_dv * dv[axis]
            grads.append(dw * info + weight * (dinfo_dpix[0] * du[axis] + dinfo_dpix[1] * dv[axis]))
        return weight * info, grads

    # -- the formation --------------------------------------------------------------------------------------
    def fused_centroid_covariance(self, camera_positions, objects, headings=0.0):
        """Sigma (3x3) of the centroid of `objects` (M x 3) seen by cameras at `camera_positions` (K x 2) facing
        `headings` (one per camera, or one for all)."""
        objs = np.asarray(objects, dtype=float).reshape(-1, 3)
        cams = np.asarray(camera_positions, dtype=float).reshape(-1, 2)
        heads = _per_camera(headings, len(cams))
        sigma = np.zeros((3, 3))
        for obj in objs:
            total = self.prior_information.copy()
            for cam, heading in zip(cams, heads):
                total += self.information(cam, obj, heading)
            sigma += np.linalg.inv(total)
        return sigma / max(1, len(objs)) ** 2

    def score(self, sigma):
        """The scalar the cost uses: trace or log det of a centroid covariance."""
        if self.measure == "trace":
            return float(np.trace(sigma))
        return float(np.linalg.slogdet(sigma)[1])

    def term(self, objects, neighbour_positions, own_heading=0.0, neighbour_headings=0.0):
        """The cost term for this drone's position (its camera facing `own_heading`), with the neighbours' cameras
        (at `neighbour_positions`, facing `neighbour_headings`: one per neighbour or one for all) and the objects
        fixed."""
        return ObservationTerm(self, objects, neighbour_positions, own_heading, neighbour_headings)


def _per_camera(headings, count):
    """One heading per camera from a sequence of `count` headings or a single one."""
    heads = np.asarray(headings, dtype=float).reshape(-1)
    if heads.size == 1:
        return np.full(count, float(heads[0]))
    if heads.size != count:
        raise ValueError("%d headings for %d cameras" % (heads.size, count))
    return heads


class ObservationTerm:
    """value_and_gradient(w): score of the predicted fused centroid covariance with this drone's camera at w."""

    def __init__(self, model, objects, neighbour_positions, own_heading=0.0, neighbour_headings=0.0):
        self.model = model
        self.own_heading = float(own_heading)
        self.objects = np.asarray(objects, dtype=float).reshape(-1, 3)
        cams = np.asarray(neighbour_positions, dtype=float).reshape(-1, 2)
        heads = _per_camera(neighbour_headings, len(cams))
        # The neighbours' information does not depend on w: sum it once per tick.
        self.base_information = []
        for obj in self.objects:
            total = model.prior_information.copy()
            for cam, heading in zip(cams, heads):
                total += model.information(cam, obj, heading)
            self.base_information.append(total)

    def covariance(self, w):
        """Predicted fused centroid covariance with this drone at w."""
        sigma = np.zeros((3, 3))
        for obj, base in zip(self.objects, self.base_information):
            sigma += np.linalg.inv(base + self.model.information(w, obj, self.own_heading))
        return sigma / max(1, len(self.objects)) ** 2

    def value_and_gradient(self, w):
        """(score, d score / d w) at the candidate position w."""
        m = max(1, len(self.objects))
        sigma = np.zeros((3, 3))
        dsigma = [np.zeros((3, 3)), np.zeros((3, 3))]
        for obj, base in zip(self.objects, self.base_information):
            info, dinfo = self.model.information(w, obj, self.own_heading, with_gradient=True)
            p = np.linalg.inv(base + info)
            sigma += p
            for axis in range(2):
                dsigma[axis] -= p @ dinfo[axis] @ p
        sigma /= m * m
        dsigma = [d / (m * m) for d in dsigma]
        if self.model.measure == "trace":
            return float(np.trace(sigma)), np.array([np.trace(d) for d in dsigma])
        inv = np.linalg.inv(sigma)
        return float(np.linalg.slogdet(sigma)[1]), np.array([np.trace(inv @ d) for d in dsigma])
