"""The package's input messages unpacked into InputBounds' checks (fusion.input_validation), one function per type.

Each returns None when the message is usable, else a sentence naming the first field out of bounds. Array lengths
are checked before any element is unpacked, so a huge message costs no more than a short one. Only message fields
are read (no rospy), so the unit tests use plain stand-ins. Shared estimates and goals are stamped with the time of
the measurement they rest on, which may lie long in the past (a drone that sees nothing new keeps its estimate), so
only their future is bounded; claims, odometry, detections and images must lie within the stamp window of now.
"""

import numpy as np


def _xyz(p):
    return (p.x, p.y, p.z)


def _future(bounds, stamp, now, field="stamp"):
    if now is not None and not stamp <= now + bounds.max_future:
        return "%s %.3f s is more than %g s ahead of now %.3f s" % (field, stamp, bounds.max_future, now)
    return None


def _counts(bounds, checks):
    for count, limit, field in checks:
        problem = bounds.problem_of_count(count, limit, field)
        if problem is not None:
            return problem
    return None


def estimate_objects(msg):
    """[(colour, position, covariance)] of a CentroidEstimate's objects (check their count first)."""
    return [(o.color, _xyz(o.position), o.position_covariance) for o in msg.objects]


def problem_of_estimate(bounds, msg, now):
    """A neighbour's CentroidEstimate (valid or not; an invalid one carries no numbers to check)."""
    problem = _counts(
        bounds,
        (
            (len(msg.objects), bounds.max_objects, "objects"),
            (msg.num_objects, bounds.max_merged_objects, "num_objects"),
        ),
    ) or _future(bounds, msg.header.stamp.to_sec(), now)
    if problem is not None or not msg.valid:
        return problem
    return bounds.problem_of_estimate(
        _xyz(msg.position),
        _xyz(msg.velocity),
        msg.covariance,
        msg.spread_radius,
        msg.num_objects,
        estimate_objects(msg),
    )


def problem_of_claim(bounds, msg, num_slots, now):
    """A neighbour's FormationClaim; `num_slots` the team size."""
    return bounds.problem_of_claim(
        _xyz(msg.position),
        msg.slot_index,
        num_slots,
        msg.formation_radius,
        msg.search_phase,
        msg.header.stamp.to_sec(),
        now,
    )


def problem_of_goal(bounds, msg, now):
    """The own SensFuse's valid FormationGoal: its centroid and radius (its covariance feeds nothing downstream)."""
    return (
        _future(bounds, msg.header.stamp.to_sec(), now)
        or bounds.problem_of_position(_xyz(msg.centroid), "centroid")
        or bounds.problem_of_radius(msg.formation_radius)
    )


def problem_of_odometry(bounds, msg, now):
    """nav_msgs/Odometry: position, orientation, twist and stamp."""
    pose, twist = msg.pose.pose, msg.twist.twist
    q = pose.orientation
    return bounds.problem_of_odometry(
        _xyz(pose.position),
        (q.x, q.y, q.z, q.w),
        _xyz(twist.linear),
        _xyz(twist.angular),
        msg.header.stamp.to_sec(),
        now,
    )


def detections(bounds, msg, now):
    """(detections, problem, dropped) of a DetectionArray: the usable detections as the cores' tuples (colour,
    position (3,), covariance 3x3); `problem` why the
    whole message is unusable (stamp, count, camera position; detections then empty); `dropped` the first problem
    of the single detections left out (bounded position and covariance, a colour, at most max_object_height)."""
    problem = _counts(bounds, ((len(msg.detections), bounds.max_detections, "detections"),)) or (
        bounds.problem_of_detections((), msg.header.stamp.to_sec(), now, _xyz(msg.camera_position))
    )
    if problem is not None:
        return [], problem, None
    out, dropped = [], None
    for i, d in enumerate(msg.detections):
        item = (d.color, _xyz(d.position), d.position_covariance)
        why = bounds.problem_of_detection(item[0], item[1], item[2], "detections[%d]" % i)
        if why is None:
            out.append((item[0], np.array(item[1], dtype=float), np.reshape(np.asarray(item[2], dtype=float), (3, 3))))
        elif dropped is None:
            dropped = why
    return out, None, dropped


def problem_of_camera_info(bounds, msg):
    """sensor_msgs/CameraInfo: size, K and D (what RGBDCamera and cv2.undistortPoints accept)."""
    return _counts(bounds, ((len(msg.D), 14, "D"),)) or bounds.problem_of_camera_info(
        msg.K, msg.D, msg.width, msg.height
    )


def problem_of_image(bounds, msg, encodings, expected_size=None):
    """sensor_msgs/Image: encoding, size (the camera's when given), step and data length."""
    return bounds.problem_of_image(
        msg.encoding, msg.width, msg.height, msg.step, len(msg.data), encodings, expected_size
    )


def problem_of_image_stamp(bounds, msg, now):
    """The stamp window, checked before any tf2 call: tf2's C++ core aborts the process on a stamp it cannot
    turn into a duration (4294967295 s)."""
    return bounds.problem_of_stamp(msg.header.stamp.to_sec(), now, "image stamp")
