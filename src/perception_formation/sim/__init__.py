"""ROS-free core: sim."""
