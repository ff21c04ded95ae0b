"""The stub simulator's MRS command interface of one drone: control-manager and UAV-manager services, and the
control manager's diagnostics (ControlManagerDiagnostics 1.0.4 on control_manager/diagnostics, 10 Hz as MRS's
status timer; the last refused command, which MRS says only in its answer, on the stub's ~<uav>/last_refusal)."""

import rospy
from mrs_msgs.msg import ControlManagerDiagnostics, ReferenceStamped
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvResponse, String, StringResponse, Vec4, Vec4Response
from std_msgs.msg import String as StringMsg
from std_srvs.srv import Trigger, TriggerResponse

from perception_formation.sim.control_interface import AVAILABLE_TRACKERS, CONTROLLER

#: MRS control manager's status_timer_rate [Hz]
DIAGNOSTICS_RATE = 10.0


class DiagnosticsWire:
    """control_manager/diagnostics of one drone, and the stub's last_refusal topic (latched, on change)."""

    def __init__(self, sim_node, name):
        self.name = name
        self.pub = rospy.Publisher("/%s/control_manager/diagnostics" % name, ControlManagerDiagnostics, queue_size=2)
        self.refusal_pub = rospy.Publisher(
            sim_node.private("%s/last_refusal" % name), StringMsg, queue_size=1, latch=True
        )
        self._refusal = None

    def publish(self, stamp, status):
        """Publish a control_interface.ControlStatus (None: a failed drone, silent)."""
        if status is None:
            return
        msg = ControlManagerDiagnostics()
        msg.stamp = stamp
        msg.uav_name = self.name
        msg.motors = status.motors
        msg.flying_normally = status.flying_normally
        msg.active_tracker = status.active_tracker
        msg.tracker_status.active = True
        msg.tracker_status.callbacks_enabled = True
        msg.tracker_status.have_goal = status.have_goal
        msg.active_controller = status.active_controller
        msg.controller_status.active = True
        msg.available_controllers = [CONTROLLER]
        msg.available_trackers = list(AVAILABLE_TRACKERS)
        msg.human_switchable_controllers = [True]
        msg.human_switchable_trackers = [t not in ("NullTracker", "LandoffTracker") for t in AVAILABLE_TRACKERS]
        self.pub.publish(msg)
        if status.last_refusal != self._refusal:
            self._refusal = status.last_refusal
            self.refusal_pub.publish(StringMsg(data=status.last_refusal))


def advertise_control(sim_node, name):
    """Services and reference subscriber of one drone's MRS control manager and UAV manager; every call is answered
    at once by the Simulation under the node's lock. Returns (services, subscriber)."""

    def answer(kind, result):
        ok, msg = result
        if not ok:
            rospy.logwarn_throttle(1.0, "[%s] %s %s refused: %s" % (sim_node.name, name, kind, msg))
        return ok, msg

    def reference_srv(req):
        with sim_node.lock:
            ok, msg = answer(
                "reference",
                sim_node.sim.reference(name, req.header.frame_id, _point(req.reference), req.reference.heading),
            )
        return ReferenceStampedSrvResponse(success=ok, message=msg)

    def reference_topic(msg):
        if not sim_node.is_initialized:
            return
        with sim_node.lock:
            answer(
                "reference (topic)",
                sim_node.sim.reference(name, msg.header.frame_id, _point(msg.reference), msg.reference.heading),
            )

    def goto_srv(req):
        with sim_node.lock:
            ok, msg = answer("goto", sim_node.sim.goto(name, list(req.goal)))
        return Vec4Response(success=ok, message=msg)

    def goto_relative_srv(req):
        with sim_node.lock:
            ok, msg = answer("goto_relative", sim_node.sim.goto_relative(name, list(req.goal)))
        return Vec4Response(success=ok, message=msg)

    def takeoff_srv(_req):
        with sim_node.lock:
            ok, msg = answer("takeoff", sim_node.sim.takeoff(name))
        return TriggerResponse(success=ok, message=msg)

    def hover_srv(_req):
        with sim_node.lock:
            ok, msg = answer("hover", sim_node.sim.hover(name))
        return TriggerResponse(success=ok, message=msg)

    def switch_tracker_srv(req):
        with sim_node.lock:
            ok, msg = answer("switch_tracker", sim_node.sim.switch_tracker(name, req.value))
        return StringResponse(success=ok, message=msg)

    def land_srv(_req):
        with sim_node.lock:
            ok, msg = answer("land", sim_node.sim.land(name))
        return TriggerResponse(success=ok, message=msg)

    base = "/" + name
    services = [
        rospy.Service(base + "/control_manager/reference", ReferenceStampedSrv, reference_srv),
        rospy.Service(base + "/control_manager/goto", Vec4, goto_srv),
        rospy.Service(base + "/control_manager/goto_relative", Vec4, goto_relative_srv),
        rospy.Service(base + "/control_manager/hover", Trigger, hover_srv),
        rospy.Service(base + "/control_manager/switch_tracker", String, switch_tracker_srv),
        rospy.Service(base + "/uav_manager/takeoff", Trigger, takeoff_srv),
        rospy.Service(base + "/uav_manager/land", Trigger, land_srv),
    ]
    subscriber = rospy.Subscriber(
        base + "/control_manager/reference",
        ReferenceStamped,
        sim_node.guarded(reference_topic, "the callback of %s/control_manager/reference" % base),
        queue_size=10,
    )
    return services, subscriber


def _point(reference):
    p = reference.position
    return [p.x, p.y, p.z]
