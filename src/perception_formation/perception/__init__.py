"""ROS-free core: perception."""
