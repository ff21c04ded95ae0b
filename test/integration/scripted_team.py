"""Steps shared by the rostests that fly stub-simulator drones on scripted SensFuse goals: publish the goals, wait
for a condition while publishing them, take off, and switch to form formation with motion on."""

import time

import rospy
from std_srvs.srv import Trigger

from perception_formation.msg import FormationGoal
from perception_formation.srv import SetFlag, SetFlagRequest, SetMode, SetModeRequest


def goal_message(uav, centre, radius, num_objects=4):
    """A valid SensFuse goal for `uav` in its world frame, stamped now."""
    goal = FormationGoal()
    goal.header.stamp = rospy.Time.now()
    goal.header.frame_id = "%s/gps_origin" % uav
    goal.valid = True
    goal.centroid.x, goal.centroid.y = centre
    goal.formation_radius = radius
    goal.num_objects = num_objects
    return goal


def wait_while(test, publish, predicate, timeout, what, describe=lambda: ""):
    """Calls publish() every 0.2 s until predicate() holds under test.lock; fails the test after timeout [s]."""
    deadline = time.time() + timeout
    while time.time() < deadline and not rospy.is_shutdown():
        publish()
        with test.lock:
            if predicate():
                return
        time.sleep(0.2)
    with test.lock:
        test.fail("timed out after %.0f s waiting for %s; %s" % (timeout, what, describe()))


def take_off(test, uavs, timeout=30.0):
    """Waits for each drone's take-off and MotionOptimizer services, then takes every drone off."""
    for uav in uavs:
        rospy.wait_for_service("/%s/uav_manager/takeoff" % uav, timeout)
        rospy.wait_for_service("/%s/motion_optimizer/set_flag" % uav, timeout)
    for uav in uavs:
        test.assertTrue(rospy.ServiceProxy("/%s/uav_manager/takeoff" % uav, Trigger)().success)


def set_mode(test, uav, mode):
    """SetMode on one drone; returns the state it answers with."""
    answer = rospy.ServiceProxy("/%s/motion_optimizer/set_mode" % uav, SetMode)(SetModeRequest(mode=mode))
    test.assertTrue(answer.success)
    test.assertEqual(answer.state.mode, mode)
    return answer.state


def motion_on(test, uav):
    flag = rospy.ServiceProxy("/%s/motion_optimizer/set_flag" % uav, SetFlag)(
        SetFlagRequest(flag=SetFlagRequest.FLAG_MOTION, value=True)
    )
    test.assertTrue(flag.success and flag.state.motion_enabled)
