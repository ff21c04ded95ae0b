# Shell helpers sourced in every pane of the perception_formation tmux sessions (pre_window).
# They stand in for the MRS waitFor* helpers, which need the MRS stack; every wait polls once a second.

# until the ROS master answers
pf_wait_for_ros() {
  until rosparam get /run_id >/dev/null 2>&1; do sleep 1; done
}

# until /clock is published (the simulator is up and /use_sim_time is set)
pf_wait_for_clock() {
  pf_wait_for_ros
  until timeout 5 rostopic echo -n 1 /clock >/dev/null 2>&1; do sleep 1; done
}

# until a topic has a publisher and delivers one message: pf_wait_for_topic /uav1/odometry/odom_main
pf_wait_for_topic() {
  pf_wait_for_ros
  until timeout 5 rostopic echo -n 1 "$1" >/dev/null 2>&1; do sleep 1; done
}
