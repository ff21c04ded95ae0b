"""What every component shares: its own private namespace, checked parameters, an is_initialized guard.

A component is the rospy counterpart of an MRS nodelet. It never uses rospy's '~' names, because several
components share one process in the nodelet manager; instead every private name is resolved against the
component's own name (e.g. /uav1/blob_det), so topics and parameters are identical whether the component runs
alone (`rosrun perception_formation blob_det`) or inside the manager.
"""

import sys
import threading

import rospy

from perception_formation import mrs_profile
from perception_formation.params import REQUIRED, Param, ParamError, Rule, load, non_empty, one_of

__all__ = ["Component", "ParamError", "run_standalone"]


def _lookup(full):
    return (True, rospy.get_param(full)) if rospy.has_param(full) else (False, None)


class Component:
    """Base class of BlobDet, SensFuse, MotionOptimizer, ModeCommander and StubSim."""

    #: default node name when run standalone
    default_name = "component"

    def __init__(self, name):
        self.name = rospy.names.resolve_name(name) if not name.startswith("/") else name
        self.namespace = rospy.names.namespace(self.name)
        self.is_initialized = False
        self.lock = threading.RLock()

    # -- names -------------------------------------------------------------------------------------------------
    def private(self, relative):
        """Absolute name of a private topic/parameter/service of this component."""
        return rospy.names.ns_join(self.name, relative)

    def relative(self, name):
        """Absolute name of `name` resolved in this component's namespace (the drone namespace)."""
        if name.startswith("/"):
            return name
        return rospy.names.ns_join(self.namespace, name)

    # -- parameters --------------------------------------------------------------------------------------------
    def params(self, table):
        """{name: value} of every row of a params table, loaded from the private namespace and checked."""
        return load(table, _lookup, self.private)

    def param(self, key, default=REQUIRED, kind=None, check=None, why=""):
        """One private parameter (see params.checked); `check` a predicate on the value, `why` its description."""
        rule = Rule(lambda v, _: check(v), why) if check is not None else None
        return self.params([Param(key, kind, default, rule)])[key]

    def global_param(self, key, default=REQUIRED):
        """A parameter searched upwards from the component's namespace (e.g. uav_names, shared by all nodes)."""
        found = rospy.search_param(key) if not key.startswith("/") else key
        for candidate in (self.private(key), found):
            if candidate and rospy.has_param(candidate):
                return rospy.get_param(candidate)
        if default is REQUIRED:
            raise ParamError("parameter %s is required (searched from %s) but not set" % (key, self.name))
        return default

    def load_identity(self):
        """Load `uav_name` (default: the first component of the namespace) and `mrs_profile`; set uav_name,
        mrs_profile and world_frame (`<uav>/gps_origin` in the 1.0 profile, `<uav>/world_origin` in 1.5)."""
        identity = self.params(
            (
                Param("uav_name", str, self.namespace.strip("/").split("/")[0], non_empty("a non-empty drone name")),
                Param("mrs_profile", str, mrs_profile.DEFAULT, one_of(mrs_profile.NAMES)),
            )
        )
        self.uav_name, self.mrs_profile = identity["uav_name"], identity["mrs_profile"]
        self.world_frame = mrs_profile.world_frame(self.uav_name, self.mrs_profile)

    def is_world_frame(self, frame_id):
        """True when a message's frame_id is the shared world frame (see mrs_profile.is_world_frame)."""
        return mrs_profile.is_world_frame(frame_id, self.mrs_profile)

    def load_uav_names(self):
        """`uav_names` (searched upwards), refused unless a non-empty list of distinct drone names."""
        names = self.global_param("uav_names")
        if not (isinstance(names, list) and names and all(isinstance(n, str) and n and "/" not in n for n in names)):
            raise ParamError("parameter uav_names must be a non-empty list of drone names, got %r" % (names,))
        if len(set(names)) != len(names):
            raise ParamError("parameter uav_names lists a drone twice: %r" % (names,))
        return list(names)

    def load_team(self):
        """load_uav_names, also refused without the own name (load_identity first)."""
        names = self.load_uav_names()
        if self.uav_name not in names:
            raise ParamError(
                "parameter %s = %r (UAV_NAME) is not in uav_names %r" % (self.private("uav_name"), self.uav_name, names)
            )
        return names

    def subscribe_to_others(self, topic, msg_class, callback, queue_size=1):
        """One subscriber to /<other>/<topic> per other drone of self.uav_names; callback(msg, other's name)."""
        return [
            rospy.Subscriber("/%s/%s" % (other, topic), msg_class, callback, callback_args=other, queue_size=queue_size)
            for other in self.uav_names
            if other != self.uav_name
        ]

    # -- life cycle --------------------------------------------------------------------------------------------
    def initialize(self):
        """Load and check every parameter, then create publishers, subscribers, services and timers."""
        raise NotImplementedError

    def shutdown(self):
        """Stop timers and unregister; called on node shutdown."""


def run_standalone(component_class, argv=None):
    """Run one component as its own node (what each scripts/<component> executable does)."""
    argv = rospy.myargv(argv=sys.argv if argv is None else argv)
    rospy.init_node(component_class.default_name)
    component = component_class(rospy.get_name())
    try:
        component.initialize()
    except ParamError as err:
        rospy.logfatal("[%s] refusing to start: %s", component.name, err)
        sys.exit(2)
    component.is_initialized = True
    rospy.on_shutdown(component.shutdown)
    rospy.loginfo("[%s] initialized", component.name)
    rospy.spin()
