"""Simulated worlds: a grass plane with coloured objects, drone spawns, safety area and origin, read from YAML.

A world file is checked field by field; any missing or wrong field raises ValueError naming the field path
(e.g. ``objects[3].color``), so a typo never turns into a silently empty world. The world also answers the
ground-truth questions later stages ask: where the objects truly are and which of them the blob detector's
default HSV ranges can see at all.
"""

import math
import os

import cv2
import numpy as np
import yaml

from perception_formation.safety_area import SafetyArea

#: Default HSV ranges of the blob detector's `ground` colour set (OpenCV scale: H 0-180, S and V 0-255).
GROUND_HSV_RANGES = {
    "red": (((0, 50, 200), (10, 255, 255)), ((170, 50, 200), (180, 255, 255))),
    "blue": (((75, 75, 177), (130, 255, 255)),),
    "purple": (((140, 50, 200), (170, 255, 255)),),
}

SHAPES = ("cube", "square", "disc")

#: Thickness [m] of a plate (square or disc) when the world file does not give one.
DEFAULT_PLATE_THICKNESS = 0.01


def hsv_color_class(rgb_u8, ranges=None):
    """Name of the colour class whose HSV ranges accept an RGB colour (0-255 each), or None."""
    ranges = GROUND_HSV_RANGES if ranges is None else ranges
    pixel = np.array([[rgb_u8]], dtype=np.uint8)
    hsv = cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV)
    for name, bands in ranges.items():
        for lower, upper in bands:
            if cv2.inRange(hsv, np.array(lower, np.uint8), np.array(upper, np.uint8))[0, 0]:
                return name
    return None


def hsv_accept_mask(image_rgb, ranges=None):
    """Mask (uint8 0/255) of the pixels of an RGB image that any of the HSV ranges accept."""
    ranges = GROUND_HSV_RANGES if ranges is None else ranges
    hsv = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2HSV)
    mask = np.zeros(image_rgb.shape[:2], np.uint8)
    for bands in ranges.values():
        for lower, upper in bands:
            mask |= cv2.inRange(hsv, np.array(lower, np.uint8), np.array(upper, np.uint8))
    return mask


class WorldObject:
    """A static object: a cube, or a flat square or disc plate; `position` is the centre of its body [m]."""

    def __init__(self, name, shape, size, color, position, yaw=0.0, thickness=None):
        self.name = name
        self.shape = shape
        self.size = float(size)
        self.color = tuple(float(c) for c in color)
        self.position = np.array(position, dtype=float)
        self.yaw = float(yaw)
        if thickness is None:
            thickness = self.size if shape == "cube" else DEFAULT_PLATE_THICKNESS
        self.thickness = float(thickness)

    @property
    def top_z(self):
        """Height [m] of the top face."""
        return float(self.position[2] + 0.5 * self.thickness)

    @property
    def top_center(self):
        """Centre of the top face: the point a downward camera sees of the object."""
        return np.array([self.position[0], self.position[1], self.top_z])

    @property
    def color_u8(self):
        return tuple(int(round(255.0 * c)) for c in self.color)

    def footprint(self, n_disc=32):
        """Horizontal outline (k x 2 array, counter-clockwise) of the object in world coordinates."""
        if self.shape == "disc":
            angles = np.linspace(0.0, 2.0 * math.pi, n_disc, endpoint=False) + self.yaw
            local = 0.5 * self.size * np.stack([np.cos(angles), np.sin(angles)], axis=1)
            return local + self.position[:2]
        h = 0.5 * self.size
        local = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + self.position[:2]

    def color_class(self, ranges=None):
        """Colour class of the lit top face under the HSV ranges (None: the detector cannot see it)."""
        return hsv_color_class(self.color_u8, ranges)

    def to_dict(self):
        return {
            "name": self.name,
            "shape": self.shape,
            "size": self.size,
            "thickness": self.thickness,
            "color": list(self.color),
            "position": [float(v) for v in self.position],
            "yaw": self.yaw,
            "top_center": [float(v) for v in self.top_center],
            "color_class": self.color_class(),
        }


class World:
    """A ground plane with objects, spawns for the drones, a safety area and the world origin."""

    def __init__(self, name, ground_size, grass_seed, objects, spawns, safety_area, origin):
        self.name = name
        self.ground_size = (float(ground_size[0]), float(ground_size[1]))
        self.grass_seed = int(grass_seed)
        self.objects = list(objects)
        self.spawns = [np.array(s, dtype=float) for s in spawns]
        self.safety_area = safety_area
        self.origin = dict(origin)

    def object_positions(self):
        """True centres of all objects (n x 3)."""
        return np.array([o.position for o in self.objects], dtype=float).reshape(-1, 3)

    def detectable_objects(self, ranges=None):
        """Objects whose colour the HSV ranges accept, each paired with its colour class."""
        found = []
        for obj in self.objects:
            cls = obj.color_class(ranges)
            if cls is not None:
                found.append((obj, cls))
        return found

    def spawn_for(self, index):
        """Spawn position of the index-th drone of uav_names; refuses when the world has too few."""
        if index >= len(self.spawns):
            raise ValueError("world %s has %d spawns, drone #%d has none" % (self.name, len(self.spawns), index + 1))
        return self.spawns[index].copy()

    def to_dict(self):
        return {
            "name": self.name,
            "ground": {"size": list(self.ground_size), "grass_seed": self.grass_seed},
            "objects": [o.to_dict() for o in self.objects],
            "spawns": [[float(v) for v in s] for s in self.spawns],
            "safety_area": {
                "polygon": self.safety_area.polygon.tolist(),
                "min_height": self.safety_area.min_z,
                "max_height": self.safety_area.max_z,
            },
            "origin": self.origin,
        }


# -- loading and validation -----------------------------------------------------------------------------------


def _number(value, path, positive=False, nonneg=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError("world field %s must be a finite number, got %r" % (path, value))
    if positive and value <= 0:
        raise ValueError("world field %s must be > 0, got %r" % (path, value))
    if nonneg and value < 0:
        raise ValueError("world field %s must be >= 0, got %r" % (path, value))
    return float(value)


def _vector(value, path, length):
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise ValueError("world field %s must be a list of %d numbers, got %r" % (path, length, value))
    return [_number(v, "%s[%d]" % (path, i)) for i, v in enumerate(value)]


def _field(mapping, key, path):
    if not isinstance(mapping, dict):
        raise ValueError("world field %s must be a mapping, got %r" % (path or "<root>", mapping))
    if key not in mapping:
        raise ValueError("world field %s is missing" % ((path + "." if path else "") + key))
    return mapping[key]


def _check_keys(mapping, allowed, path):
    unknown = sorted(set(mapping) - set(allowed))
    if unknown:
        raise ValueError("world field %s has unknown key(s) %s" % (path or "<root>", ", ".join(unknown)))


def parse_world(data):
    """Build a World from the parsed YAML mapping; ValueError names the first bad field."""
    _check_keys(
        data if isinstance(data, dict) else {}, ("name", "origin", "ground", "objects", "spawns", "safety_area"), ""
    )
    name = _field(data, "name", "")
    if not isinstance(name, str) or not name:
        raise ValueError("world field name must be a non-empty string, got %r" % (name,))

    origin = _field(data, "origin", "")
    _check_keys(origin if isinstance(origin, dict) else {}, ("latitude", "longitude"), "origin")
    origin = {
        "latitude": _number(_field(origin, "latitude", "origin"), "origin.latitude"),
        "longitude": _number(_field(origin, "longitude", "origin"), "origin.longitude"),
    }

    ground = _field(data, "ground", "")
    _check_keys(ground if isinstance(ground, dict) else {}, ("size", "texture", "seed"), "ground")
    size = _vector(_field(ground, "size", "ground"), "ground.size", 2)
    for i, v in enumerate(size):
        _number(v, "ground.size[%d]" % i, positive=True)
    texture = _field(ground, "texture", "ground")
    if texture != "grass":
        raise ValueError("world field ground.texture must be 'grass', got %r" % (texture,))
    seed = ground.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ValueError("world field ground.seed must be an integer, got %r" % (seed,))

    raw_objects = _field(data, "objects", "")
    if not isinstance(raw_objects, list):
        raise ValueError("world field objects must be a list, got %r" % (raw_objects,))
    objects = [_parse_object(o, "objects[%d]" % i, size) for i, o in enumerate(raw_objects)]
    names = [o.name for o in objects]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise ValueError("world field objects[%d].name %r is used twice" % (i, n))

    raw_spawns = _field(data, "spawns", "")
    if not isinstance(raw_spawns, list) or not raw_spawns:
        raise ValueError("world field spawns must be a non-empty list of [x, y, z], got %r" % (raw_spawns,))
    spawns = [_vector(s, "spawns[%d]" % i, 3) for i, s in enumerate(raw_spawns)]

    area = _field(data, "safety_area", "")
    _check_keys(area if isinstance(area, dict) else {}, ("polygon", "min_height", "max_height"), "safety_area")
    polygon = _field(area, "polygon", "safety_area")
    if not isinstance(polygon, list) or len(polygon) < 3:
        raise ValueError("world field safety_area.polygon must be a list of >= 3 [x, y] points, got %r" % (polygon,))
    polygon = [_vector(p, "safety_area.polygon[%d]" % i, 2) for i, p in enumerate(polygon)]
    min_h = _number(_field(area, "min_height", "safety_area"), "safety_area.min_height")
    max_h = _number(_field(area, "max_height", "safety_area"), "safety_area.max_height")
    if not min_h < max_h:
        raise ValueError("world field safety_area.max_height (%r) must exceed min_height (%r)" % (max_h, min_h))
    safety = SafetyArea(polygon, min_h, max_h)
    for i, s in enumerate(spawns):
        if not safety.contains_xy(s[0], s[1]):
            raise ValueError("world field spawns[%d] = %r lies outside safety_area.polygon" % (i, s))
    return World(name, size, seed, objects, spawns, safety, origin)


def _parse_object(raw, path, ground_size):
    if not isinstance(raw, dict):
        raise ValueError("world field %s must be a mapping, got %r" % (path, raw))
    _check_keys(raw, ("name", "shape", "size", "color", "position", "yaw", "thickness"), path)
    name = _field(raw, "name", path)
    if not isinstance(name, str) or not name:
        raise ValueError("world field %s.name must be a non-empty string, got %r" % (path, name))
    shape = _field(raw, "shape", path)
    if shape not in SHAPES:
        raise ValueError("world field %s.shape must be one of %s, got %r" % (path, ", ".join(SHAPES), shape))
    size = _number(_field(raw, "size", path), path + ".size", positive=True)
    color = _vector(_field(raw, "color", path), path + ".color", 3)
    for i, c in enumerate(color):
        if not 0.0 <= c <= 1.0:
            raise ValueError("world field %s.color[%d] must be in [0, 1] (RGB), got %r" % (path, i, c))
    position = _vector(_field(raw, "position", path), path + ".position", 3)
    for i in range(2):
        if abs(position[i]) > 0.5 * ground_size[i]:
            raise ValueError("world field %s.position[%d] = %r lies off the ground plane" % (path, i, position[i]))
    yaw = _number(raw.get("yaw", 0.0), path + ".yaw")
    thickness = raw.get("thickness")
    if thickness is not None:
        if shape == "cube":
            raise ValueError("world field %s.thickness is only for square and disc plates" % path)
        thickness = _number(thickness, path + ".thickness", positive=True)
    return WorldObject(name, shape, size, color, position, yaw, thickness)


def load_world(path):
    """Load and validate a world YAML file."""
    with open(path) as handle:
        try:
            data = yaml.safe_load(handle)
        except yaml.YAMLError as err:
            raise ValueError("world file %s is not valid YAML: %s" % (path, err))
    try:
        return parse_world(data)
    except ValueError as err:
        raise ValueError("%s: %s" % (path, err))


def resolve_world_path(world, worlds_dir):
    """A path to a world file, or a bare name (with or without .yaml) looked up in `worlds_dir`."""
    if os.path.isfile(world):
        return world
    candidate = os.path.join(worlds_dir, world if world.endswith(".yaml") else world + ".yaml")
    if os.path.sep not in world and os.path.isfile(candidate):
        return candidate
    raise ValueError("world %r is neither a file nor a world in %s" % (world, worlds_dir))
