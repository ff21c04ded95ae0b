"""perception_formation: perception-driven multi-drone formation control (ROS 1 Noetic, rospy).

The sub-packages perception, fusion, control and sim are the ROS-free core; nodelets holds the rospy glue.
"""
