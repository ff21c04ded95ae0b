"""The stub simulator's MRS command interface of one drone: control-manager and UAV-manager services."""

import rospy
from mrs_msgs.msg import ReferenceStamped
from mrs_msgs.srv import ReferenceStampedSrv, ReferenceStampedSrvResponse, Vec4, Vec4Response
from std_srvs.srv import Trigger, TriggerResponse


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
