"""What every component shares: its own private namespace, checked parameters, an is_initialized guard.

A component is the rospy counterpart of an MRS nodelet. It never uses rospy's '~' names, because several
components share one process in the nodelet manager; instead every private name is resolved against the
component's own name (e.g. /uav1/blob_det), so topics and parameters are identical whether the component runs
alone (`rosrun perception_formation blob_det`) or inside the manager.

Fail-safe (issue 18): every subscriber callback, timer and worker runs through `guarded`, so nothing it raises
escapes (a rospy Timer ends its thread, a message_filters synchroniser stays locked), and input that fails its
bounds is dropped with `drop`, a warning throttled per topic that names the topic and the field.
"""

import sys
import threading
import time
import traceback

import rospy

from perception_formation import mrs_profile
from perception_formation.fusion.input_validation import InputBounds
from perception_formation.params import REQUIRED, Param, ParamError, Rule, load, non_empty, one_of, refused

__all__ = ["Component", "NewestWorker", "ParamError", "Throttle", "guarded", "run_standalone"]

#: [s] between two warnings of the same kind (per component and topic or callback)
WARN_PERIOD = 5.0


class Throttle:
    """True at most once per `period` [s] of wall time per key. rospy's *_throttle keys on the calling line, so
    one shared logging helper would throttle every topic's warning together."""

    def __init__(self, period=WARN_PERIOD):
        self.period = period
        self._last = {}
        self._lock = threading.Lock()

    def __call__(self, key):
        now = time.monotonic()
        with self._lock:
            last = self._last.get(key)
            if last is not None and now - last < self.period:
                return False
            self._last[key] = now
            return True


_THROTTLE = Throttle()
#: serialized bytes a message may take besides its array (header, names, fixed fields), and per array element (a
#: Detection or ObjectEstimate is about 110-135 bytes plus its colour name); see Component.subscribe_bounded
MESSAGE_BYTES = 4096
ITEM_BYTES = 256


def guarded(callback, what, log_name, on_error=None, on_success=None):
    """`callback` wrapped so that no exception escapes it: one is logged (throttled per `what`, with its
    traceback) and passed to on_error(err, text) (the component counts it); a normal return calls on_success()."""

    def run(*args, **kwargs):
        try:
            result = callback(*args, **kwargs)
        except Exception as err:  # everything: an escaping exception stops a timer or locks a synchroniser
            text = "%s: %s" % (type(err).__name__, err)
            if _THROTTLE((log_name, what)):
                rospy.logerr("[%s] %s failed (%s)\n%s" % (log_name, what, text, traceback.format_exc()))
            if on_error is not None:
                try:
                    on_error(err, text)
                except Exception:  # the handler must not undo the guard
                    if _THROTTLE((log_name, what, "on_error")):
                        rospy.logerr(
                            "[%s] handling the failure of %s failed\n%s" % (log_name, what, traceback.format_exc())
                        )
            return None
        if on_success is not None:
            on_success()
        return result

    return run


def bounded_callback(msg_class, callback, max_items, drop):
    """The rospy.AnyMsg callback of Component.subscribe_bounded: callback(message) when the serialized message is
    at most MESSAGE_BYTES + max_items * ITEM_BYTES long, else drop(why) without deserializing it."""
    limit = MESSAGE_BYTES + max_items * ITEM_BYTES

    def raw(any_msg):
        size = len(any_msg._buff)
        if size > limit:
            drop("%d bytes, more than the %d of %d array elements" % (size, limit, max_items))
            return
        callback(msg_class().deserialize(any_msg._buff))

    return raw


class NewestWorker:
    """A thread that runs `work(*item)` on the newest item handed to it: an item handed while the previous one
    is still being worked on replaces any that waits (a queue of one, the oldest dropped), so a slow consumer skips
    stale frames and the thread that hands them over never waits for the work."""

    def __init__(self, work, name):
        self._work = work
        self._cond = threading.Condition()
        self._item = None
        self._closed = False
        self.dropped = 0
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def put(self, *item):
        with self._cond:
            if self._item is not None:
                self.dropped += 1
            self._item = item
            self._cond.notify()

    def close(self):
        with self._cond:
            self._closed = True
            self._cond.notify()

    def _run(self):
        while True:
            with self._cond:
                while self._item is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                item, self._item = self._item, None
            self._work(*item)


def publish_unless_shutting_down(publisher, message):
    """Publish; a publisher that rospy's shutdown has closed (or a component's shutdown unregistered) is ignored.
    rospy runs the on_shutdown hooks before is_shutdown() turns true, so threads still running then see
    ROSException on publish; at any other time it propagates."""
    try:
        publisher.publish(message)
    except rospy.ROSException:
        if not rospy.core.is_shutdown_requested():
            raise


def _ros_time():
    """rospy.get_time(), 0 before the node has a clock (tests that build a component without a node)."""
    return rospy.get_time() if rospy.rostime.is_rostime_initialized() else 0.0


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
        self.last_problem = None  # (ROS time, text) of the last warning or failure, for the diagnostics

    # -- names -------------------------------------------------------------------------------------------------
    def private(self, relative):
        """Absolute name of a private topic/parameter/service of this component."""
        return rospy.names.ns_join(self.name, relative)

    def relative(self, name):
        """Absolute name of `name` resolved in this component's namespace (the drone namespace)."""
        if name.startswith("/"):
            return name
        return rospy.names.ns_join(self.namespace, name)

    # -- fail-safe ---------------------------------------------------------------------------------------------
    def guarded(self, callback, what, on_error=None, on_success=None):
        """guarded(callback, what) logged under this component's name; a failure is the last problem."""

        def noted(err, text):
            self.last_problem = (_ros_time(), "%s failed: %s" % (what, text))
            if on_error is not None:
                on_error(err, text)

        return guarded(callback, what, self.name, noted, on_success)

    def warn(self, key, text):
        """A warning throttled per (component, key); also when throttled, it is the last problem."""
        self.last_problem = (_ros_time(), text)
        if _THROTTLE((self.name, key)):
            rospy.logwarn("[%s] %s" % (self.name, text))

    def drop(self, topic, problem):
        """Log (throttled per topic) that a message on `topic` is dropped and why (`problem` names the field)."""
        self.warn(("drop", topic), "dropping a message on %s: %s" % (topic, problem))

    # -- parameters --------------------------------------------------------------------------------------------
    def params(self, table):
        """{name: value} of every row of a params table, loaded from the private namespace and checked."""
        return load(table, _lookup, self.private)

    def param(self, key, default=REQUIRED, kind=None, check=None, why=""):
        """One private parameter (see params.checked); `check` a predicate on the value, `why` its description."""
        rule = Rule(lambda v, _: check(v), why) if check is not None else None
        return self.params([Param(key, kind, default, rule)])[key]

    def load_input_bounds(self, safety_area=None, **fixed):
        """InputBounds of the private dict parameter `input_bounds` (bound name -> value; the others keep their
        defaults, see fusion.input_validation). `fixed`: bounds that another parameter of the component sets, so
        refused in the dict (each fact in one place)."""
        values = self.params([Param("input_bounds", dict, {})])["input_bounds"]
        taken = sorted(set(values) & set(fixed))
        if taken:
            raise ParamError(
                "parameter %s sets %s, which other parameters of %s set"
                % (self.private("input_bounds"), ", ".join(taken), self.name)
            )
        try:
            return InputBounds.from_dict(dict(values, **fixed), safety_area)
        except ValueError as err:
            raise refused(self.private("input_bounds"), err)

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

    def subscribe_bounded(self, topic, msg_class, callback, max_items, queue_size=1):
        """A guarded subscriber that deserializes a message only when its size could hold at most `max_items`
        array elements: rospy deserializes in Python with the GIL held, and a message of 10 000 objects takes about
        a second of a loaded machine before any callback could refuse it, stalling every component of the process.
        A larger message is dropped unread (warning naming the topic)."""
        raw = bounded_callback(msg_class, callback, max_items, lambda problem: self.drop(topic, problem))
        return rospy.Subscriber(
            topic, rospy.AnyMsg, self.guarded(raw, "the callback of %s" % topic), queue_size=queue_size
        )

    def subscribe_to_others(self, topic, msg_class, callback, queue_size=1, max_items=None):
        """One subscriber to /<other>/<topic> per other drone of self.uav_names; callback(msg, other's name), guarded
        (nodelets.base.guarded); with `max_items`, bounded (subscribe_bounded)."""
        if max_items is not None:
            return [
                self.subscribe_bounded(
                    "/%s/%s" % (other, topic),
                    msg_class,
                    lambda msg, other=other: callback(msg, other),
                    max_items,
                    queue_size,
                )
                for other in self.uav_names
                if other != self.uav_name
            ]
        return [
            rospy.Subscriber(
                "/%s/%s" % (other, topic),
                msg_class,
                self.guarded(callback, "the callback of /%s/%s" % (other, topic)),
                callback_args=other,
                queue_size=queue_size,
            )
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
