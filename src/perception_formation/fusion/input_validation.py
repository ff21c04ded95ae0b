"""Checks on what arrives from the network and the camera: finite numbers and physical bounds on every field that
feeds a computation (`InputBounds`, per field and per message kind; the bounds' defaults and loading are in
fusion.input_bounds, the stamp and clock checks in fusion.stamps).

Finite is not enough: a finite but absurd value (a spread of 1e200 m, a covariance of 1e-320 I) overflows later
in the filter or the assignment, far from the message that carried it. Every bound is a parameter with a default.
Flat tuples and lists of floats (what messages hold) are checked in plain float math (fusion.plain_checks), anything
else and every decision rounding could change with numpy: the same inputs are accepted and refused either way.
"""

import math

import numpy as np

from perception_formation.fusion import plain_checks as pc
from perception_formation.fusion.input_bounds import BoundValues
from perception_formation.fusion.stamps import ClockWatch, StampPolicy

#: ClockWatch and StampPolicy live in fusion.stamps; they are imported from here as well.
__all__ = [
    "IMAGE_BYTES_PER_PIXEL",
    "OPENCV_DISTORTION_COUNTS",
    "ClockWatch",
    "InputBounds",
    "StampPolicy",
    "all_finite",
    "is_covariance",
]


def all_finite(*values):
    return all(np.all(np.isfinite(np.asarray(v, dtype=float))) for v in values)


def is_covariance(matrix):
    """Finite, symmetric and positive definite."""
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or not np.all(np.isfinite(m)):
        return False
    if not np.allclose(m, m.T, rtol=1e-6, atol=1e-12):
        return False
    try:
        np.linalg.cholesky(m)
    except np.linalg.LinAlgError:
        return False
    return True


#: Distortion coefficient counts cv2.undistortPoints accepts (0 = no distortion).
OPENCV_DISTORTION_COUNTS = (0, 4, 5, 8, 12, 14)
#: Bytes per pixel of the image encodings the package's cameras send.
IMAGE_BYTES_PER_PIXEL = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1, "mono16": 2, "16UC1": 2, "32FC1": 4}


def _first(problems):
    for problem in problems:
        if problem is not None:
            return problem
    return None


class InputBounds(BoundValues):
    """Physical bounds on every input field, each a parameter (fusion.input_bounds has the defaults and units).

    `problem_of_*` take plain values (the nodelets only unpack their messages) and return None when the input is
    usable, else a sentence naming the first field out of bounds. Positions must lie within the safety area plus
    `area_margin` when an area is given, and always within `max_coordinate`. Stamps are checked only when `now` is
    given. Array lengths are checked before any element, so the work per message is bounded.
    """

    # -- single fields ---------------------------------------------------------------------------------------------
    def problem_of_stamp(self, stamp, now, field="stamp"):
        if now is None:
            return None
        problem = self.stamps.problem(float(stamp), float(now))
        return None if problem is None else "%s: %s" % (field, problem)

    def _problem_of_vector(self, p, size, field):
        """`p` (an array, or `size` plain floats) has `size` finite values, each within `max_coordinate`."""
        if type(p) is tuple or type(p) is list:
            if not pc.finite(p):
                return "%s is not finite" % field
            if pc.max_abs(p) > self.max_coordinate:
                return "%s %s is beyond %g m" % (field, _fmt(p), self.max_coordinate)
            return None
        if p.size != size:
            return "%s has %d values, not %d" % (field, p.size, size)
        if not np.all(np.isfinite(p)):
            return "%s is not finite" % field
        if np.max(np.abs(p)) > self.max_coordinate:
            return "%s %s is beyond %g m" % (field, _fmt(p), self.max_coordinate)
        return None

    def problem_of_position(self, point, field="position"):
        p = pc.plain(point, 3)
        if p is None:
            p = np.asarray(point, dtype=float).reshape(-1)
        problem = self._problem_of_vector(p, 3, field)
        if problem is not None:
            return problem
        area = self.safety_area
        if area is not None:
            m = self.area_margin
            if not area.min_z - m <= p[2] <= area.max_z + m:
                return "%s z %g m is outside the height band [%g, %g] m" % (field, p[2], area.min_z - m, area.max_z + m)
        return self._problem_of_area_xy(p[0], p[1], field)

    def problem_of_xy(self, point, field="position"):
        """A horizontal position (x, y): finite, within `max_coordinate`, and within `area_margin` of the area."""
        p = pc.plain(point, 2)
        if p is None:
            p = np.asarray(point, dtype=float).reshape(-1)
        return self._problem_of_vector(p, 2, field) or self._problem_of_area_xy(p[0], p[1], field)

    def _problem_of_area_xy(self, x, y, field):
        area = self.safety_area
        if area is not None and not area.contains_xy(x, y) and area.distance_to_border_xy(x, y) > self.area_margin:
            return "%s %s is more than %g m outside the safety area" % (field, _fmt((x, y)), self.area_margin)
        return None

    def problem_of_vector(self, vector, limit, unit, field):
        """A vector (velocity, angular rate) whose norm must be finite and at most `limit`."""
        v = pc.plain(vector, 3)
        if v is not None:
            if not pc.finite(v):
                return "%s is not 3 finite values" % field
            norm = pc.norm(v, limit)
        else:
            v = np.asarray(vector, dtype=float).reshape(-1)
            if v.size != 3 or not np.all(np.isfinite(v)):
                return "%s is not 3 finite values" % field
            norm = float(np.linalg.norm(v))
        return None if norm <= limit else "%s norm %g %s is above %g %s" % (field, norm, unit, limit, unit)

    def problem_of_covariance(self, matrix, size, field="covariance"):
        """Symmetric positive definite, eigenvalues in [min_variance, max_variance]."""
        if size == 3 and pc.plain(matrix, 9) and pc.covariance3_within(matrix, self.min_variance, self.max_variance):
            return None
        m = np.asarray(matrix, dtype=float)
        if m.size != size * size:
            return "%s has %d values, not %d" % (field, m.size, size * size)
        m = m.reshape(size, size)
        if not np.all(np.isfinite(m)):
            return "%s is not finite" % field
        if np.max(np.abs(m)) > self.max_variance:
            return "%s has an entry above %g" % (field, self.max_variance)
        if not np.allclose(m, m.T, rtol=1e-6, atol=1e-12):
            return "%s is not symmetric" % field
        eig = np.linalg.eigvalsh(0.5 * (m + m.T))
        if eig[0] < self.min_variance or eig[-1] > self.max_variance:
            return "%s eigenvalues [%g, %g] are outside [%g, %g]" % (
                field,
                eig[0],
                eig[-1],
                self.min_variance,
                self.max_variance,
            )
        return None

    def problem_of_count(self, count, limit, field):
        return None if count <= limit else "%s: %d items, at most %d" % (field, count, limit)

    def problem_of_radius(self, radius, field="formation_radius"):
        lo, hi = self.min_formation_radius, self.max_formation_radius
        if not (math.isfinite(radius) and lo <= radius <= hi):
            return "%s %r m is outside [%g, %g] m" % (field, radius, lo, hi)
        return None

    # -- messages --------------------------------------------------------------------------------------------------
    def problem_of_object(self, color, position, covariance, field="object"):
        """One object or detection: a colour, a bounded position and a bounded 3x3 covariance."""
        if not color:
            return "%s has no colour" % field
        return _first(
            (
                self.problem_of_position(position, field + " position"),
                self.problem_of_covariance(covariance, 3, field + " covariance"),
            )
        )

    def problem_of_objects(self, objects, field="objects"):
        """`objects`: sequence of (colour, position (3,), covariance 3x3).

        A neighbour's map arrives many times a second from every neighbour: the usual case, every object usable, is
        decided for all objects at once (`_all_usable`); only a map that fails it is checked object by object, which
        names the first problem."""
        problem = self.problem_of_count(len(objects), self.max_objects, field)
        if problem is None and self._all_usable(objects):
            return None
        for i, (color, position, covariance) in enumerate(objects):
            if problem is not None:
                break
            problem = self.problem_of_object(color, position, covariance, "%s[%d]" % (field, i))
        return problem

    def _all_usable(self, objects):
        """True when every (colour, position, covariance) passes problem_of_object (the same bounds, batched); False
        when any may not, or when the values do not stack into (K, 3) positions and (K, 3, 3) covariances."""
        if not objects:
            return True
        if not all(color for color, _, _ in objects):
            return False
        try:
            p = np.array([position for _, position, _ in objects], dtype=float).reshape(len(objects), 3)
            m = np.array([covariance for _, _, covariance in objects], dtype=float).reshape(len(objects), 3, 3)
        except (TypeError, ValueError):
            return False
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(m))):
            return False
        if np.max(np.abs(p), initial=0.0) > self.max_coordinate or np.max(np.abs(m), initial=0.0) > self.max_variance:
            return False
        area = self.safety_area
        if area is not None:
            margin = self.area_margin
            if np.any(p[:, 2] < area.min_z - margin) or np.any(p[:, 2] > area.max_z + margin):
                return False
            if not np.all(area.near_xy(p[:, :2], margin)):
                return False
        mt = np.swapaxes(m, 1, 2)
        if not np.all(np.abs(m - mt) <= 1e-12 + 1e-6 * np.abs(mt)):  # np.allclose(m, m.T, rtol=1e-6, atol=1e-12)
            return False
        eig = np.linalg.eigvalsh(0.5 * (m + mt))
        return bool(np.all(eig[:, 0] >= self.min_variance) and np.all(eig[:, -1] <= self.max_variance))

    def problem_of_estimate(self, position, velocity, covariance, spread, num_objects, objects=(), stamp=0, now=None):
        """A neighbour's shared estimate: centroid, velocity, 6x6 covariance, spread, object count and map."""
        if not (math.isfinite(spread) and 0.0 <= spread <= self.max_spread):
            return "spread_radius %r m is outside [0, %g] m" % (spread, self.max_spread)
        return _first(
            (
                self.problem_of_stamp(stamp, now),
                self.problem_of_position(position),
                self.problem_of_vector(velocity, self.max_speed, "m/s", "velocity"),
                self.problem_of_covariance(covariance, 6),
                self.problem_of_count(num_objects, self.max_merged_objects, "num_objects"),
            )
        ) or self.problem_of_objects(objects)

    def problem_of_claim(self, position, slot_index, num_slots, formation_radius, search_phase, stamp=0, now=None):
        """A neighbour's formation claim; `num_slots` is the team size, the slot index must be -1 or below it; a
        formation radius of 0 (a drone holding without a goal) is always accepted."""
        if not -1 <= slot_index < num_slots:
            return "slot_index %d is outside [-1, %d)" % (slot_index, num_slots)
        if not (math.isfinite(search_phase) and 0.0 <= search_phase <= 2.0 * math.pi):
            return "search_phase %r rad is outside [0, 2 pi]" % (search_phase,)
        return _first(
            (
                self.problem_of_stamp(stamp, now),
                self.problem_of_position(position),
                None if formation_radius == 0.0 else self.problem_of_radius(formation_radius),
            )
        )

    def problem_of_goal(self, centroid, covariance, formation_radius, stamp=0, now=None):
        """The own SensFuse goal: centroid, its 3x3 covariance and the formation radius."""
        return _first(
            (
                self.problem_of_stamp(stamp, now),
                self.problem_of_position(centroid, "centroid"),
                self.problem_of_covariance(covariance, 3, "centroid_covariance"),
                self.problem_of_radius(formation_radius),
            )
        )

    def problem_of_detection(self, color, position, covariance, field="detection"):
        """One detection; also refused when higher than `max_object_height` (no object lying on the ground)."""
        problem = self.problem_of_object(color, position, covariance, field)
        if problem is None and position[2] > self.max_object_height:
            problem = "%s z %g m is above max_object_height %g m" % (field, position[2], self.max_object_height)
        return problem

    def problem_of_detections(self, detections, stamp=0, now=None, camera_position=None):
        """A frame of detections: (colour, position, covariance) each, the frame stamp and the camera position."""
        problem = _first(
            (
                self.problem_of_stamp(stamp, now),
                self.problem_of_count(len(detections), self.max_detections, "detections"),
                None if camera_position is None else self.problem_of_position(camera_position, "camera_position"),
            )
        )
        if problem is None and self._all_usable(detections):
            if all(float(position[2]) <= self.max_object_height for _, position, _ in detections):
                return None
        for i, (color, position, covariance) in enumerate(detections):
            if problem is not None:
                break
            problem = self.problem_of_detection(color, position, covariance, "detections[%d]" % i)
        return problem

    def problem_of_odometry(self, position, orientation, linear_velocity, angular_velocity, stamp=0, now=None):
        """Odometry: bounded position and velocities, a unit quaternion (x, y, z, w)."""
        q = pc.plain(orientation, 4)
        if q is not None:
            unit = pc.finite(q) and abs(pc.norm(q, 1.0 - 1e-2, 1.0 + 1e-2) - 1.0) <= 1e-2
        else:
            q = np.asarray(orientation, dtype=float).reshape(-1)
            unit = q.size == 4 and np.all(np.isfinite(q)) and abs(float(np.linalg.norm(q)) - 1.0) <= 1e-2
        if not unit:
            return "orientation %s is not a unit quaternion" % _fmt(q)
        return _first(
            (
                self.problem_of_stamp(stamp, now),
                self.problem_of_position(position),
                self.problem_of_vector(linear_velocity, self.max_speed, "m/s", "linear velocity"),
                self.problem_of_vector(angular_velocity, self.max_angular_rate, "rad/s", "angular velocity"),
            )
        )

    def problem_of_camera_info(self, k, d, width, height):
        """Intrinsics: K finite with positive, bounded focal lengths; D of a length OpenCV accepts, bounded."""
        problem = self._problem_of_size(width, height)
        if problem is not None:
            return problem
        if len(d) not in OPENCV_DISTORTION_COUNTS:
            return "D has %d coefficients, OpenCV accepts %s" % (len(d), ", ".join(map(str, OPENCV_DISTORTION_COUNTS)))
        if pc.plain(d, len(d)) is not None:
            bounded = pc.finite(d) and not (d and pc.max_abs(d) > self.max_distortion)
        else:
            d = np.asarray(d, dtype=float)
            bounded = np.all(np.isfinite(d)) and not (d.size and np.max(np.abs(d)) > self.max_distortion)
        if not bounded:
            return "D %s is not finite or has a coefficient beyond %g" % (_fmt(d), self.max_distortion)
        if pc.plain(k, 9) is None:
            k = np.asarray(k, dtype=float).reshape(-1)
            if k.size != 9 or not np.all(np.isfinite(k)):
                return "K is not 9 finite values"
        elif not pc.finite(k):
            return "K is not 9 finite values"
        fx, fy, cx, cy = k[0], k[4], k[2], k[5]
        if not (0.0 < fx <= self.max_focal_length and 0.0 < fy <= self.max_focal_length):
            return "K focal lengths fx %g, fy %g px are outside (0, %g] px" % (fx, fy, self.max_focal_length)
        if not (-width <= cx <= 2 * width and -height <= cy <= 2 * height):
            return "K principal point (%g, %g) px is far outside the %dx%d image" % (cx, cy, width, height)
        return None

    def problem_of_image(self, encoding, width, height, step, data_length, encodings, expected_size=None):
        """An image: one of `encodings`, a sane size (equal to `expected_size` (width, height) when given), a step
        holding a row, and exactly step * height bytes of data."""
        if encoding not in encodings or encoding not in IMAGE_BYTES_PER_PIXEL:
            return "encoding %r is not one of %s" % (
                encoding,
                ", ".join(e for e in encodings if e in IMAGE_BYTES_PER_PIXEL),
            )
        problem = self._problem_of_size(width, height)
        if problem is not None:
            return problem
        if expected_size is not None and (width, height) != tuple(expected_size):
            return "image size %dx%d differs from the camera's %dx%d" % ((width, height) + tuple(expected_size))
        row = width * IMAGE_BYTES_PER_PIXEL[encoding]
        if not row <= step <= 2 * row:
            return "step %d bytes does not fit a row of %d bytes" % (step, row)
        if data_length != step * height:
            return "data has %d bytes, step * height is %d" % (data_length, step * height)
        return None

    def _problem_of_size(self, width, height):
        if not (0 < width <= self.max_image_side and 0 < height <= self.max_image_side):
            return "image size %dx%d is outside 1..%d px" % (width, height, self.max_image_side)
        return None


def _fmt(values):
    values = np.asarray(values, dtype=float).reshape(-1)
    shown = ", ".join("%.4g" % v for v in values[:4])
    return "(%s%s)" % (shown, ", ..." if values.size > 4 else "")
