"""RViz markers of the nodelets: one colour per drone, the few marker shapes they draw, and the marker arrays of
MotionOptimizer (slot, goal, reference) and SensFuse (covariance ellipsoids).

A drone's colour depends only on its name and the fleet (its index in the sorted `uav_names`), so the stub
simulator's body and footprint markers and the drone's own slot, goal and reference markers agree.
"""

from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

from perception_formation.fusion.ellipsoid import covariance_ellipsoid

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
#: Sizes [m] of a drone's formation markers: slot sphere diameter, goal cube edge, reference arrow (shaft diameter,
#: head diameter, head length).
SLOT_SIZE = 1.0
GOAL_SIZE = 0.3
ARROW_SIZE = (0.1, 0.25, 0.3)
#: (r, g, b, a) of SensFuse's ellipsoids: the shared estimate, the goal, the own detections of the last frame.
ESTIMATE_RGBA = (1.0, 1.0, 0.0, 0.5)
GOAL_RGBA = (0.0, 1.0, 0.0, 0.3)
DETECTION_RGBA = (1.0, 0.0, 1.0, 0.6)
#: [m] smallest drawn width of a detection's ellipsoid: a centimetre-sized one hides inside its 0.3 m object
DETECTION_MIN_DIAMETER = 0.45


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


def formation_markers(frame_id, stamp, uav_name, uav_names, slot, goal, own, reference):
    """MotionOptimizer's markers, in the drone's colour, marker id = its index: the claimed slot (sphere, ns `slot`),
    the goal point (cube, `goal`), the arrow from the drone `own` to the last reference (`reference`). Points are
    (x, y, z); a None one is left out (its marker expires)."""
    index = drone_index(uav_name, uav_names)
    out = MarkerArray()
    if slot is not None:
        color = drone_color(uav_name, uav_names, 0.35)
        out.markers.append(
            at(make_marker(frame_id, stamp, "slot", index, Marker.SPHERE, color, (SLOT_SIZE,) * 3), slot)
        )
    if goal is not None:
        color = drone_color(uav_name, uav_names, 0.9)
        out.markers.append(at(make_marker(frame_id, stamp, "goal", index, Marker.CUBE, color, (GOAL_SIZE,) * 3), goal))
    if reference is not None:
        color = drone_color(uav_name, uav_names)
        arrow = make_marker(frame_id, stamp, "reference", index, Marker.ARROW, color, ARROW_SIZE)
        out.markers.append(through(arrow, [own, reference]))
    return out


def ellipsoid(frame_id, stamp, ns, marker_id, position, covariance, confidence_scale, rgba, min_diameter=1e-3):
    """A SPHERE scaled and turned to the covariance ellipsoid of `confidence_scale`, each axis at least
    `min_diameter` (no lifetime: replaced on every publication)."""
    diameters, q = covariance_ellipsoid(covariance, confidence_scale)
    scale = [max(float(d), min_diameter) for d in diameters]
    m = at(make_marker(frame_id, stamp, ns, marker_id, Marker.SPHERE, rgba, scale, lifetime=0.0), position)
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = (float(v) for v in q)
    return m


def fusion_markers(frame_id, stamp, confidence_scale, estimate, goal, detections):
    """SensFuse's markers: everything earlier deleted, then the ellipsoids of the estimate (ns `estimate`), the goal
    (`goal`) and each own detection of the last frame (`detections`). estimate and goal: (position, covariance) or
    None; detections: [(position, covariance)]."""
    out = MarkerArray()
    clear = Marker()
    clear.header.frame_id = frame_id
    clear.header.stamp = stamp
    clear.action = Marker.DELETEALL
    out.markers.append(clear)
    if estimate is not None:
        out.markers.append(ellipsoid(frame_id, stamp, "estimate", 0, *estimate, confidence_scale, ESTIMATE_RGBA))
    if goal is not None:
        out.markers.append(ellipsoid(frame_id, stamp, "goal", 0, *goal, confidence_scale, GOAL_RGBA))
    for i, (position, covariance) in enumerate(detections):
        out.markers.append(
            ellipsoid(
                frame_id,
                stamp,
                "detections",
                i,
                position,
                covariance,
                confidence_scale,
                DETECTION_RGBA,
                DETECTION_MIN_DIAMETER,
            )
        )
    return out
