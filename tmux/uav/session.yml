# perception_formation on a real drone (field deployment, one session per drone), like the MRS real-UAV sessions.
# Start with ./start.sh (attached) or ./start.sh --detached (or PF_TMUX_DETACHED=1); stop with ../kill.sh.
# The MRS windows (nimbro, core, sensors, status, automatic start) run the usual MRS commands of the chosen
# profile; they need the MRS UAV System installed and are not exercised by this package's tests.
# Environment:
#   UAV_NAME        this drone (required; equals the hostname on MRS drones), must be one of PF_UAV_NAMES
#   PF_UAV_NAMES    the team, default "uav1 uav2 uav3"
#   PF_MRS_PROFILE  1.0 (default: mrs_uav_general, odometry/odom_main) or 1.5 (mrs_uav_core, estimation_manager)
#   NETWORK_CONFIG  MRS network config with network.robot_names (default: written by start.sh from PF_UAV_NAMES)
#   PF_CUSTOM_CONFIG  YAML layered over this package's config (uav.launch custom_config)
#   PF_ROSBAG=0     do not record (default: record everything except images, like MRS)
#   PF_TMUX_SESSION (default pf_uav), PF_TMUX_SOCKET, PF_SETUP (setup.bash sourced in every pane)
<%
  uav = ENV["UAV_NAME"].to_s
  raise "UAV_NAME is not set: export UAV_NAME=<this drone> (see tmux/uav/session.yml)" if uav.empty?
  uavs = (ENV["PF_UAV_NAMES"] || "uav1 uav2 uav3").split(/[\s,]+/).reject(&:empty?)
  raise "UAV_NAME=#{uav} is not in PF_UAV_NAMES=#{uavs.join(' ')}" unless uavs.include?(uav)
  uav_list = "[" + uavs.join(",") + "]"
  profile = ENV["PF_MRS_PROFILE"] || "1.0"
  # what differs between MRS 1.0 and 1.5 comes from the package's one table (perception_formation.mrs_profile)
  mrs = IO.popen(["/usr/bin/python3", "-m", "perception_formation.mrs_profile", profile, "odometry_topic", "run_type", "nimbro_package"], err: [:child, :out], &:read)
  raise "PF_MRS_PROFILE=#{profile}: #{mrs.strip}" unless $?.success?
  odom, run_type, nimbro = mrs.split("\n")
  network = ENV["NETWORK_CONFIG"].to_s
  setup = ENV["PF_SETUP"].to_s.empty? ? "" : "source #{ENV['PF_SETUP']}; "
  custom = ENV["PF_CUSTOM_CONFIG"].to_s
  socket = ENV["PF_TMUX_SOCKET"].to_s
%>
name: <%= ENV["PF_TMUX_SESSION"] || "pf_uav" %>
root: ./
<% unless socket.empty? %>
socket_name: <%= socket %>
<% end %>
startup_window: commander
pre_window: <%= setup %>source ../pf_shell_additions.sh; export UAV_NAME=<%= uav %>; export RUN_TYPE=<%= run_type %>; export PF_UAV_LIST="<%= uav_list %>"; export NETWORK_CONFIG=<%= network %>
windows:
  - roscore:
      panes:
        - roscore
  - nimbro:
      panes:
        - pf_wait_for_ros; rosrun <%= nimbro %> run_nimbro.py $NETWORK_CONFIG ./nimbro.yaml
<% if profile == "1.0" %>
  - sensors:
      panes:
        - export SENSORS="garmin_down,realsense_down"; pf_wait_for_ros; roslaunch mrs_uav_general sensors.launch
  - core:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_general core.launch config_uav_names:=$NETWORK_CONFIG
  - automatic_start:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_general automatic_start.launch
<% else %>
  - hw_api:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_px4_api api.launch
  - sensors:
      panes:
        - pf_wait_for_ros; ROS_NAMESPACE=$UAV_NAME roslaunch realsense2_camera rs_camera.launch camera:=rgbd_down tf_prefix:=$UAV_NAME/rgbd_down align_depth:=true
  - core:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_core core.launch platform_config:=$PLATFORM_CONFIG custom_config:=$CUSTOM_CONFIG world_config:=$WORLD_CONFIG network_config:=$NETWORK_CONFIG
  - automatic_start:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_autostart automatic_start.launch
<% end %>
  - status:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_status status.launch
  - perception_formation:
      panes:
        - pf_wait_for_topic /$UAV_NAME/<%= odom %>; roslaunch perception_formation uav.launch UAV_NAME:=$UAV_NAME RUN_TYPE:=uav uav_names:="$PF_UAV_LIST" mrs_profile:=<%= profile %><%= custom.empty? ? "" : " custom_config:=#{custom}" %>
  - diagnostics:
      panes:
        - pf_wait_for_ros; roslaunch perception_formation diagnostics.launch
  - commander:
      panes:
        - pf_wait_for_ros; ROS_NAMESPACE=$UAV_NAME rosrun perception_formation mode_commander _uav_names:="$PF_UAV_LIST" --wait 120
  - rosbag:
      panes:
<% if ENV["PF_ROSBAG"] == "0" %>
        - echo "rosbag disabled (PF_ROSBAG=0)"
<% else %>
        - pf_wait_for_ros; mkdir -p ~/bag_files; rosbag record -o ~/bag_files/pf_$UAV_NAME -a -x '(.*)compressed(.*)|(.*)image_raw(.*)|(.*)theora(.*)|(.*)h264(.*)'
<% end %>
