"""RViz marker helpers shared by the nodelets: one colour per drone, and the few marker shapes they draw.

A drone's colour depends only on its name and the fleet (its index in the sorted `uav_names`), so the stub
simulator's body and footprint markers and the drone's own slot, goal and reference markers agree.
"""

from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker

#: Distinct colours (r, g, b) for drones by their index in the sorted fleet, repeated beyond its length.
DRONE_PALETTE = (
    (0.12, 0.47, 0.71),
    (1.0, 0.5, 0.05),
    (0.58, 0.4, 0.74),
    (0.09, 0.75, 0.81),
    (0.84, 0.15, 0.16),
    (0.55, 0.34, 0.29),
    (0.89, 0.47, 0.76),
    (0.74, 0.74, 0.13),
)
#: Seconds a marker stays after its last update: long enough to bridge a few missed ticks, short enough that a
#: drone whose node stopped disappears from the view.
MARKER_LIFETIME = 3.0


def drone_index(name, uav_names):
    """Index of `name` in the sorted fleet (-1 when it is not part of it)."""
    ordered = sorted(uav_names)
    return ordered.index(name) if name in ordered else -1


def drone_color(name, uav_names, alpha=1.0):
    """(r, g, b, a) of a drone; a name outside the fleet is grey."""
    index = drone_index(name, uav_names)
    r, g, b = DRONE_PALETTE[index % len(DRONE_PALETTE)] if index >= 0 else (0.5, 0.5, 0.5)
    return (r, g, b, float(alpha))


def make_marker(frame_id, stamp, ns, marker_id, kind, rgba, scale, lifetime=MARKER_LIFETIME):
    """A Marker with ADD action, identity orientation and the given type, colour, (x, y, z) scale and lifetime."""
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns = ns
    m.id = int(marker_id)
    m.type = kind
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = (float(v) for v in scale)
    m.color.r, m.color.g, m.color.b, m.color.a = (float(v) for v in rgba)
    m.lifetime.secs = int(lifetime)
    m.lifetime.nsecs = int(round((lifetime - int(lifetime)) * 1e9))
    return m


def at(marker, xyz):
    """`marker` placed at the point xyz (returned for chaining)."""
    marker.pose.position = Point(*(float(v) for v in xyz))
    return marker


def through(marker, points):
    """`marker` with its points set (ARROW from points[0] to points[1], LINE_STRIP along them)."""
    marker.points = [Point(*(float(v) for v in p)) for p in points]
    return marker
