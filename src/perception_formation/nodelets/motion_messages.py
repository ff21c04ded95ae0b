"""The messages MotionOptimizer publishes about itself: its claim, its MotionState, its cost terms, and the
reference it sends (ReferenceStamped or the service request). Unknown points are NaN, never a made-up zero.

`motion_optimizer/cost` is a std_msgs/Float64MultiArray: data = [total, smoothness, attraction, goal_dip,
neighbours, observation], the labels in layout.dim[0].label (comma separated), for plotting.
"""

import rospy
from geometry_msgs.msg import Point
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from perception_formation.control.cost import TERM_NAMES
from perception_formation.msg import FormationClaim, MotionState

_NAN = float("nan")


def point(xyz):
    return Point(*(float(v) for v in xyz)) if xyz is not None else Point(_NAN, _NAN, _NAN)


def with_reference(msg, position, heading):
    """`msg` (ReferenceStamped or its service request) carrying the reference."""
    msg.reference.position = point(position)
    msg.reference.heading = heading
    return msg


def _at_height(xy, height):
    return None if xy is None else (xy[0], xy[1], height)


def _own(msg, node):
    """`msg` stamped now in the node's world frame, with the node's drone name."""
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = node.world_frame
    msg.uav_name = node.uav_name
    return msg


def claim_message(node, own, result):
    """The drone's claim for the others: position, slot, phase and the last reference it sent."""
    msg = _own(FormationClaim(), node)
    msg.slot_index = result.slot_index
    msg.num_slots = result.num_slots
    msg.formation_radius = result.formation_radius
    msg.search_phase = node.controller.search_phase
    msg.position = point(own)
    msg.slot_position = point(_at_height(result.slot_position, node.controller.formation_height))
    msg.has_reference = node.last_reference is not None
    if msg.has_reference:
        msg.reference = point(node.last_reference)
    return msg


def cost_message(result):
    msg = Float64MultiArray()
    labels = ["total"] + list(TERM_NAMES)
    msg.layout.dim = [MultiArrayDimension(label=",".join(labels), size=len(labels), stride=len(labels))]
    msg.data = [result.cost] + list(result.term_values)
    return msg


def state_message(node):
    """The MotionState of the node (called under its lock): modes, last tick's result, failures, hold reason."""
    modes = node.controller.modes
    msg = _own(MotionState(), node)
    msg.mode = modes.mode
    msg.motion_enabled = modes.motion_enabled
    msg.ignore_detections = modes.ignore_detections
    msg.recording_centroid = modes.recording
    msg.automatic_search = modes.automatic
    msg.search_center = Point(modes.search_center[0], modes.search_center[1], 0.0)
    msg.search_radius = modes.search_radius
    cov = node.controller.coverage
    msg.search_mode = "circle" if cov is None else "coverage"
    msg.coverage_fraction = _NAN if cov is None else cov.fraction
    msg.searched_area = _NAN if cov is None or cov.map is None else cov.map.seen_area_m2
    msg.coverage_epoch = 0 if cov is None else cov.epoch
    msg.coverage_complete = cov is not None and cov.complete
    res = node.last_result
    msg.slot_index = res.slot_index if res is not None else -1
    msg.goal = point(None if res is None else _at_height(res.goal_point, node.controller.formation_height))
    msg.last_reference = point(node.last_reference)
    msg.last_reference_accepted = node.sender.accepted if node.sender is not None else node.last_reference is not None
    msg.cost = res.cost if res is not None else _NAN
    msg.cost_term_names = list(res.term_names) if res is not None else list(TERM_NAMES)
    msg.cost_terms = list(res.term_values) if res is not None else [0.0] * len(TERM_NAMES)
    msg.tick_failures = node.tick_failures
    msg.consecutive_tick_failures = node.consecutive_tick_failures
    msg.callback_failures = node.callback_failures
    msg.failsafe_hovers = node.failsafe_hovers
    msg.last_error = node.last_error
    msg.hold_reason = node.hold_reason
    msg.motion_off_reason = "" if node.controller.modes.motion_enabled else getattr(node, "motion_off_reason", "")
    msg.last_reconfigure = node.reconfigure.last if getattr(node, "reconfigure", None) is not None else ""
    return msg
