# What must cross between the drones of a perception_formation team (nimbro_network, started by
# `run_nimbro.py <network config> nimbro.yaml`, which adds the network.robot_names list from the network config).
# Topics: a relative name is this drone's (/<own>/<name>); `rate` [Hz] is nimbro's throttle; `compress` = bz2.
# Services: a relative name is forwarded to /<peer>/<name> for every peer (the commander's calls to other drones).
topics:
  # --- perception_formation (these are the only inputs a drone takes from the others) ---
  - name: "sens_fuse/estimate"          # SensFuse: every drone fuses the others' centroid estimates
    compress: true
    rate: 5.0
  - name: "motion_optimizer/claim"      # MotionOptimizer: neighbours' positions and slot claims
    compress: true
    rate: 5.0
  - name: "motion_optimizer/coverage"   # MotionOptimizer, coverage search: the neighbours' coverage maps
    compress: true
    rate: 2.0
  - name: "motion_optimizer/state"      # ModeCommander's table (its get_state calls are the primary source)
    compress: true
    rate: 1.0
  # --- MRS core: MpcTracker's inter-drone collision avoidance (the real safety net) and mrs_uav_status ---
  - name: "control_manager/mpc_tracker/predicted_trajectory"
    compress: true
    rate: 2.0
  - name: "control_manager/diagnostics"
    compress: true
    rate: 1.0
  - name: "uav_manager/diagnostics"
    compress: true
    rate: 1.0
  - name: "mrs_uav_status/uav_status_short"
    compress: true
    rate: 1.0
# odometry/slow_odom is not listed: neighbour positions travel in motion_optimizer/claim.
services:
  # the explicit-state commands the ModeCommander sends to every drone
  - name: "motion_optimizer/set_mode"
    type: perception_formation/SetMode
  - name: "motion_optimizer/set_flag"
    type: perception_formation/SetFlag
  - name: "motion_optimizer/set_search_circle"
    type: perception_formation/SetSearchCircle
  - name: "motion_optimizer/get_state"
    type: perception_formation/GetState
  # the original's toggles (kept for scripts written for the original system)
  - name: "trigger_motion"
    type: std_srvs/Trigger
  - name: "trigger_mode"
    type: std_srvs/Trigger
  - name: "record_centroid"
    type: std_srvs/Trigger
  - name: "increase_radius"
    type: std_srvs/Trigger
  - name: "decrease_radius"
    type: std_srvs/Trigger
  - name: "trigger_ignore"
    type: std_srvs/Trigger
  - name: "trigger_increase_x"
    type: std_srvs/Trigger
  - name: "trigger_decrease_x"
    type: std_srvs/Trigger
  - name: "trigger_increase_y"
    type: std_srvs/Trigger
  - name: "trigger_decrease_y"
    type: std_srvs/Trigger
  - name: "trigger_automatic_control"
    type: std_srvs/Trigger
