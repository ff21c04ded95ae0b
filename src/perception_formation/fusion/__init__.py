"""ROS-free core: fusion."""
