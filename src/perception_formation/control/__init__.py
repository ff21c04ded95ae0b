"""ROS-free core: control."""
