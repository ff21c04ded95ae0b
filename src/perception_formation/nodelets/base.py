"""What every component shares: its own private namespace, checked parameters, an is_initialized guard.

A component is the rospy counterpart of an MRS nodelet. It never uses rospy's '~' names, because several
components share one process in the nodelet manager; instead every private name is resolved against the
component's own name (e.g. /uav1/blob_det), so topics and parameters are identical whether the component runs
alone (`rosrun perception_formation blob_det`) or inside the manager.
"""

import math
import sys
import threading

import rospy

_REQUIRED = object()

#: the shared world frame of each MRS profile (all drones' origins coincide)
WORLD_FRAMES = {"1.0": "gps_origin", "1.5": "world_origin"}


class ParamError(ValueError):
    """A parameter is missing or has a bad value; the message names the full parameter name."""


class Component:
    """Base class of BlobDet, SensFuse, MotionOptimizer and StubSim."""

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
    def param(self, key, default=_REQUIRED, kind=None, check=None, why=""):
        """Load private parameter `key`; raise ParamError naming it when missing, of the wrong kind or refused.

        `kind` is a type or tuple of types (int is accepted for float); `check` a predicate on the value; `why`
        describes the admissible values for the error message.
        """
        full = self.private(key)
        if rospy.has_param(full):
            value = rospy.get_param(full)
        elif default is _REQUIRED:
            raise ParamError("parameter %s is required but not set" % full)
        else:
            value = default
        if kind is not None:
            kinds = kind if isinstance(kind, tuple) else (kind,)
            if float in kinds and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if isinstance(value, bool) and bool not in kinds:
                raise ParamError("parameter %s must be %s, got %r" % (full, _kind_names(kinds), value))
            if not isinstance(value, kinds):
                raise ParamError("parameter %s must be %s, got %r" % (full, _kind_names(kinds), value))
            if isinstance(value, float) and not math.isfinite(value):
                raise ParamError("parameter %s must be finite, got %r" % (full, value))
        if check is not None and not check(value):
            raise ParamError("parameter %s = %r is refused%s" % (full, value, (": " + why) if why else ""))
        return value

    def global_param(self, key, default=_REQUIRED):
        """A parameter searched upwards from the component's namespace (e.g. uav_names, shared by all nodes)."""
        found = rospy.search_param(key) if not key.startswith("/") else key
        for candidate in (self.private(key), found):
            if candidate and rospy.has_param(candidate):
                return rospy.get_param(candidate)
        if default is _REQUIRED:
            raise ParamError("parameter %s is required (searched from %s) but not set" % (key, self.name))
        return default

    def load_identity(self):
        """Load `uav_name` (default: the first component of the namespace) and `mrs_profile`; set uav_name,
        mrs_profile and world_frame (`<uav>/gps_origin` in the 1.0 profile, `<uav>/world_origin` in 1.5)."""
        default_uav = self.namespace.strip("/").split("/")[0]
        self.uav_name = self.param("uav_name", default_uav, kind=str, check=bool, why="a non-empty drone name")
        self.mrs_profile = self.param(
            "mrs_profile",
            "1.0",
            kind=str,
            check=lambda p: p in WORLD_FRAMES,
            why="one of %s" % ", ".join(sorted(WORLD_FRAMES)),
        )
        self.world_frame = "%s/%s" % (self.uav_name, WORLD_FRAMES[self.mrs_profile])

    def load_team(self):
        """`uav_names` (searched upwards), refused when empty, malformed, duplicated or without the own name."""
        names = self.global_param("uav_names")
        if not (isinstance(names, list) and names and all(isinstance(n, str) and n for n in names)):
            raise ParamError("parameter uav_names must be a non-empty list of drone names, got %r" % (names,))
        if len(set(names)) != len(names):
            raise ParamError("parameter uav_names lists a drone twice: %r" % (names,))
        if self.uav_name not in names:
            raise ParamError(
                "parameter %s = %r (UAV_NAME) is not in uav_names %r" % (self.private("uav_name"), self.uav_name, names)
            )
        return list(names)

    # -- life cycle --------------------------------------------------------------------------------------------
    def initialize(self):
        """Load and check every parameter, then create publishers, subscribers, services and timers."""
        raise NotImplementedError

    def shutdown(self):
        """Stop timers and unregister; called on node shutdown."""


def _kind_names(kinds):
    return " or ".join(k.__name__ for k in kinds)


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
