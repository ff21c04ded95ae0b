"""The mission bag: which topics a mission records, and reading them back into plain Python lists.

One table of topics serves both sides: the mission's recorder records `mission_topics(...)` and the report reads
the same names. Messages are turned into lists of floats by `BagData.add` without any ROS import, so the report's
analysis and figures can be tested on hand-made data; only `read_bag` needs rosbag.
"""

import json
import re

from perception_formation import mrs_profile

#: Odometry topic of a drone (relative to its namespace) in each MRS UAV System profile, from the one profile table.
ODOMETRY_TOPICS = {name: mrs_profile.profile(name).odometry_topic for name in mrs_profile.NAMES}

#: Per-drone topics other than odometry (relative to the drone's namespace) -> kind.
DRONE_STACK_TOPICS = {
    "blob_det/detections": "detections",
    "sens_fuse/estimate": "estimate",
    "sens_fuse/goal": "goal",
    "motion_optimizer/state": "state",
    "motion_optimizer/claim": "claim",
    "motion_optimizer/reference": "reference",
    "motion_optimizer/coverage": "coverage",
}

#: Every per-drone topic the report reads: suffix -> kind.
DRONE_TOPICS = dict({topic: "odom" for topic in ODOMETRY_TOPICS.values()}, **DRONE_STACK_TOPICS)
_DRONE_TOPIC_RE = re.compile(r"^/([^/]+)/(%s)$" % "|".join(re.escape(k) for k in DRONE_TOPICS))

EVENTS_TOPIC = "/mission/events"
TRUTH_OBJECTS_TOPIC = "/stub_sim/ground_truth/objects"
TRUTH_WORLD_TOPIC = "/stub_sim/ground_truth/world"
COLLISIONS_TOPIC = "/stub_sim/collisions"
RTF_TOPIC = "/stub_sim/real_time_factor"
#: every drone's true pose (PoseArray in the simulator's drone order, its world description's uav_names)
TRUTH_POSES_TOPIC = "/stub_sim/ground_truth/uav_poses"

GLOBAL_TOPICS = (EVENTS_TOPIC, TRUTH_OBJECTS_TOPIC, TRUTH_WORLD_TOPIC, TRUTH_POSES_TOPIC, COLLISIONS_TOPIC, RTF_TOPIC)

#: Global topics the mission records (the world description too: latched, it carries the safety area when the
#: start event is missing).
RECORDED_GLOBAL_TOPICS = (
    EVENTS_TOPIC,
    TRUTH_OBJECTS_TOPIC,
    TRUTH_WORLD_TOPIC,
    TRUTH_POSES_TOPIC,
    COLLISIONS_TOPIC,
    RTF_TOPIC,
)

#: Marker namespace of the simulator's objects that no colour class accepts.
UNDETECTABLE_NS = "undetectable"


def mission_topics(uavs, profile):
    """The topics a mission records for the report (no images): the global ones, then each drone's."""
    topics = list(RECORDED_GLOBAL_TOPICS)
    for uav in uavs:
        topics += ["/%s/%s" % (uav, t) for t in [ODOMETRY_TOPICS[profile]] + list(DRONE_STACK_TOPICS)]
    return topics


class DroneRecord:
    """Everything one drone published, as lists of plain values (times in sim seconds)."""

    def __init__(self):
        self.odom_t, self.odom_p = [], []
        self.det_t, self.det_count, self.det_points, self.det_colors = [], [], [], []
        self.det_receive_t = []
        self.est_t, self.est_p, self.est_cov, self.est_valid, self.est_num_objects = [], [], [], [], []
        self.est_receive_t = []
        self.goal_t, self.goal_c, self.goal_r, self.goal_valid = [], [], [], []
        self.goal_receive_t = []
        self.state_t, self.state_cost, self.state_mode = [], [], []
        self.claim_t, self.claim_slot, self.claim_index = [], [], []
        self.ref_receive_t, self.ref_stamp, self.ref_p, self.ref_frame = [], [], [], []
        self.cov_t, self.cov_fraction, self.cov_region_area, self.cov_summaries = [], [], [], []

    def add(self, uav, kind, msg, bag_t):
        """Append one message of `kind` (a value of DRONE_TOPICS) received at bag time `bag_t` [s]."""
        if kind == "odom":
            self.odom_t.append(_stamp_or(msg.header, bag_t))
            self.odom_p.append(_xyz(msg.pose.pose.position))
        elif kind == "detections":
            self.det_t.append(_stamp_or(msg.header, bag_t))
            self.det_receive_t.append(bag_t)
            self.det_count.append(len(msg.detections))
            for d in msg.detections:
                self.det_points.append(_xyz(d.position))
                self.det_colors.append(d.color)
        elif kind == "estimate":
            if msg.uav_name and msg.uav_name != uav:
                return  # only the drone's own estimate counts
            self.est_t.append(_stamp_or(msg.header, bag_t))
            self.est_receive_t.append(bag_t)
            self.est_p.append(_xyz(msg.position))
            self.est_cov.append(list(msg.covariance))
            self.est_valid.append(bool(msg.valid))
            self.est_num_objects.append(int(msg.num_objects))  # of the drone's merged map (SensFuse)
        elif kind == "goal":
            self.goal_t.append(_stamp_or(msg.header, bag_t))
            self.goal_receive_t.append(bag_t)
            self.goal_c.append(_xyz(msg.centroid))
            self.goal_r.append(msg.formation_radius)
            self.goal_valid.append(bool(msg.valid))
        elif kind == "state":
            self.state_t.append(_stamp_or(msg.header, bag_t))
            self.state_cost.append(msg.cost)
            self.state_mode.append(msg.mode)
        elif kind == "claim":
            self.claim_t.append(_stamp_or(msg.header, bag_t))
            self.claim_slot.append(_xyz(msg.slot_position))
            self.claim_index.append(msg.slot_index)
        elif kind == "reference":
            self.ref_receive_t.append(bag_t)
            self.ref_stamp.append(msg.header.stamp.to_sec())
            self.ref_p.append(_xyz(msg.reference.position))
            self.ref_frame.append(msg.header.frame_id)
        elif kind == "coverage":
            self.cov_t.append(_stamp_or(msg.header, bag_t))
            self.cov_fraction.append(msg.coverage_fraction)
            self.cov_region_area.append(msg.region_area)
            seen = msg.seen if isinstance(msg.seen, bytes) else bytes(bytearray(msg.seen))
            self.cov_summaries.append((msg.cell_size, msg.origin_i, msg.origin_j, msg.size_i, msg.size_j, seen))


class BagData:
    """The bag's content grouped by drone, plus events, ground truth and collisions."""

    def __init__(self):
        self.drones = {}
        self.events = []
        self.truth_objects = None
        self.truth_pose_t, self.truth_pose_p = [], []  # sim time, every drone's true (x, y, z) in drone order
        self.world = {}
        self.collisions = []
        self.last_rtf = None
        self.bag_start = None
        self.bag_end = None

    def drone(self, name):
        if name not in self.drones:
            self.drones[name] = DroneRecord()
        return self.drones[name]

    @staticmethod
    def wanted(topic):
        """Whether the report reads `topic`."""
        return bool(_DRONE_TOPIC_RE.match(topic)) or topic in GLOBAL_TOPICS

    def add(self, topic, msg, bag_t):
        """Sort one message into its place; malformed JSON events and world descriptions are skipped."""
        m = _DRONE_TOPIC_RE.match(topic)
        if m:
            self.drone(m.group(1)).add(m.group(1), DRONE_TOPICS[m.group(2)], msg, bag_t)
        elif topic == EVENTS_TOPIC:
            event = _json_or_none(msg.data)
            if isinstance(event, dict):
                event["_bag_time"] = bag_t
                self.events.append(event)
        elif topic == TRUTH_OBJECTS_TOPIC:
            self.truth_objects = marker_objects(msg)
        elif topic == TRUTH_WORLD_TOPIC:
            world = _json_or_none(msg.data)
            if isinstance(world, dict):
                self.world = world
        elif topic == TRUTH_POSES_TOPIC:
            self.truth_pose_t.append(_stamp_or(msg.header, bag_t))
            self.truth_pose_p.append([_xyz(pose.position) for pose in msg.poses])
        elif topic == RTF_TOPIC:
            self.last_rtf = msg.data
        elif topic == COLLISIONS_TOPIC:
            collision = _json_or_none(msg.data)
            self.collisions.append({"raw": msg.data} if collision is None else collision)


def read_bag(path):
    """Read every topic the report knows from a mission bag into a BagData."""
    import rosbag

    data = BagData()
    with rosbag.Bag(path) as bag:
        data.bag_start, data.bag_end = bag.get_start_time(), bag.get_end_time()
        topics = [name for name in bag.get_type_and_topic_info().topics if BagData.wanted(name)]
        for topic, msg, t in bag.read_messages(topics=topics):
            data.add(topic, msg, t.to_sec())
    return data


def marker_objects(msg):
    """Detectable objects of the simulator's ground-truth MarkerArray (namespace = colour class)."""
    return [
        {"color": mk.ns, "position": _xyz(mk.pose.position)} for mk in msg.markers if mk.ns and mk.ns != UNDETECTABLE_NS
    ]


def world_objects(world):
    """Detectable objects of the simulator's world description (objects with a colour class)."""
    return [
        {"color": o["color_class"], "position": list(o["position"])}
        for o in world.get("objects", [])
        if isinstance(o, dict) and o.get("color_class") and "position" in o
    ]


def _json_or_none(text):
    try:
        return json.loads(text)
    except ValueError:
        return None


def _stamp_or(header, fallback):
    """Header stamp [s], or the bag time when the stamp is zero."""
    s = header.stamp.to_sec()
    return s if s > 0 else fallback


def _xyz(point):
    return [point.x, point.y, point.z]
