"""The input bounds' values: every bound's default and unit (BOUND_DEFAULTS) and which values a parameter may give
it (fusion.input_validation's InputBounds checks the messages against them).

Each bound is a parameter with a default; a value that is not a finite number, not an integer where a count is
meant, negative, or zero where only a margin or a minimum may be 0 is refused with a ValueError naming the bound,
as is a minimum above its maximum.
"""

import math

from perception_formation.fusion.object_map import MAX_DETECTIONS, MAX_OBJECTS
from perception_formation.fusion.stamps import StampPolicy

BOUND_DEFAULTS = (
    ("area_margin", 10.0),  # [m] how far outside the safety area (and its height band) a position may lie
    ("max_coordinate", 1e4),  # [m] largest |x|, |y|, |z| of any position (the only position bound without an area)
    ("max_speed", 50.0),  # [m/s] largest velocity (odometry, estimate)
    ("max_angular_rate", 20.0),  # [rad/s] largest odometry angular velocity
    ("min_variance", 1e-9),  # [m^2] smallest eigenvalue of any covariance
    ("max_variance", 1e4),  # [m^2] largest eigenvalue of any covariance
    ("min_formation_radius", 0.0),  # [m] formation radius of a goal or a claim
    ("max_formation_radius", 100.0),
    ("max_spread", 200.0),  # [m] horizontal spread of the objects around the centroid
    ("max_object_height", 1.5),  # [m] above the world origin: higher is no object lying on the ground
    ("max_objects", MAX_OBJECTS),  # objects in one estimate (what an own object map holds at most)
    ("max_merged_objects", 1024),  # objects a centroid rests on (every drone's map merged)
    ("max_detections", MAX_DETECTIONS),  # detections in one frame
    ("max_future", 0.5),  # [s] a stamp may lie this far ahead of now
    ("max_age", 2.0),  # [s] and this far behind it
    ("max_image_side", 8192),  # [px] width and height of images and camera_info
    ("max_focal_length", 1e5),  # [px]
    ("max_distortion", 1e3),  # largest |coefficient| of D
)


class BoundValues:
    """The bounds as attributes (one per BOUND_DEFAULTS row), the safety area and the StampPolicy of the stamps."""

    def __init__(self, safety_area=None, **values):
        unknown = sorted(set(values) - {k for k, _ in BOUND_DEFAULTS})
        if unknown:
            raise ValueError("unknown input bound(s) %s" % ", ".join(unknown))
        for key, default in BOUND_DEFAULTS:
            value = values.get(key, default)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError("input bound %s must be a finite number, got %r" % (key, value))
            if isinstance(default, int) and int(value) != value:
                raise ValueError("input bound %s must be an integer, got %r" % (key, value))
            if value < 0 or (value == 0 and key not in ("area_margin", "min_formation_radius", "max_future")):
                raise ValueError("input bound %s must be > 0 (>= 0 for margins and minima), got %r" % (key, value))
            setattr(self, key, type(default)(value))
        if not self.min_variance < self.max_variance:
            raise ValueError("input bounds need min_variance < max_variance")
        if not self.min_formation_radius <= self.max_formation_radius:
            raise ValueError("input bounds need min_formation_radius <= max_formation_radius")
        self.safety_area = safety_area
        self.stamps = StampPolicy(self.max_future, self.max_age)

    @classmethod
    def from_dict(cls, values, safety_area=None):
        """Bounds from a parameter dictionary (missing keys keep their defaults); ValueError names a bad key."""
        if not isinstance(values, dict):
            raise ValueError("input bounds must be a dictionary, got %r" % (values,))
        return cls(safety_area, **values)
