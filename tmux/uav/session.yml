# perception_formation on a real drone (field deployment, one session per drone), like the MRS real-UAV sessions.
# Start with ./start.sh (attached) or ./start.sh --detached (or PF_TMUX_DETACHED=1); stop with ../kill.sh.
# The MRS windows (nimbro, sensors, core, status, automatic start; 1.5: hw_api) run the usual MRS commands of the
# chosen profile; they need the MRS UAV System installed. test/ros/test_field_session_wiring.py renders every
# variant and checks that each input of this package has a publisher here and each MRS launch file exists.
# Environment of this session:
#   UAV_NAME        this drone (required; equals the hostname on MRS drones), must be one of PF_UAV_NAMES
#   PF_UAV_NAMES    the team, default "uav1 uav2 uav3"
#   PF_MRS_PROFILE  1.0 (default: mrs_uav_general, odometry/odom_main, RUN_TYPE=uav, config/uav.yaml) or
#                   1.5 (mrs_uav_core, estimation_manager, RUN_TYPE=realworld, config/realworld.yaml)
#   NETWORK_CONFIG  MRS network config with network.robot_names (default: written by start.sh from PF_UAV_NAMES)
#   PF_CUSTOM_CONFIG  YAML layered over this package's config (uav.launch custom_config)
#   PF_CAMERA_MOUNT YAML like config/camera_mount.yaml (default that file): the RealSense's name and body mount
#   PF_ROSBAG=0     do not record (default: record everything except images, like MRS)
#   PF_TMUX_SESSION (default pf_uav), PF_TMUX_SOCKET, PF_SETUP (setup.bash sourced in every pane)
# Environment the MRS launch files read (MRS drones set them in ~/.bashrc; see README "Field deployment"):
#   1.0: UAV_TYPE, ODOMETRY_TYPE, WORLD_NAME (mrs_uav_general core.launch reads them itself)
#   1.5: PLATFORM_CONFIG (default `rospack find mrs_uav_deployment`/config/mrs_uav_system/$UAV_TYPE.yaml),
#        WORLD_CONFIG (default `rospack find mrs_uav_deployment`/config/worlds/world_$WORLD_NAME.yaml), both
#        required one way or the other; CUSTOM_CONFIG (MRS's own custom config, optional; not PF_CUSTOM_CONFIG)
# The RealSense is started here (realsense2_camera, camera:=<camera of PF_CAMERA_MOUNT>), not by MRS's
# sensors.launch (SENSORS has no realsense_*), so that one transform, camera_mount.launch's, joins it to the body.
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
  require "yaml"
  mount_file = ENV["PF_CAMERA_MOUNT"].to_s.empty? ? File.expand_path("../../config/camera_mount.yaml", Dir.pwd) : File.expand_path(ENV["PF_CAMERA_MOUNT"])
  camera = ((YAML.load_file(mount_file) || {})["camera_mount"] || {})["camera"].to_s
  raise "#{mount_file}: camera_mount/camera is not set (see config/camera_mount.yaml)" if camera.empty?
  if profile == "1.5"
    # a variable the drone's ~/.bashrc set, else MRS's deployment default, else a message naming what is missing
    mrs_config = lambda do |var, fallback, needs|
      next "$#{var}" unless ENV[var].to_s.empty?
      missing = needs.select { |n| ENV[n].to_s.empty? }
      raise "#{var} is not set and neither is #{missing.join(', ')} (see tmux/uav/session.yml)" unless missing.empty?
      fallback
    end
    platform_config = mrs_config.call("PLATFORM_CONFIG", "`rospack find mrs_uav_deployment`/config/mrs_uav_system/$UAV_TYPE.yaml", ["UAV_TYPE"])
    world_config = mrs_config.call("WORLD_CONFIG", "`rospack find mrs_uav_deployment`/config/worlds/world_$WORLD_NAME.yaml", ["WORLD_NAME"])
  end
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
        - export SENSORS="garmin_down"; pf_wait_for_ros; roslaunch mrs_uav_general sensors.launch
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
        - export SENSORS="garmin_down"; pf_wait_for_ros; roslaunch mrs_uav_deployment sensors.launch
  - core:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_core core.launch platform_config:=<%= platform_config %> world_config:=<%= world_config %> custom_config:=$CUSTOM_CONFIG network_config:=$NETWORK_CONFIG
  - automatic_start:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_autostart automatic_start.launch
<% end %>
  - camera:
      panes:
        - pf_wait_for_ros; ROS_NAMESPACE=$UAV_NAME roslaunch realsense2_camera rs_camera.launch camera:=<%= camera %> tf_prefix:=$UAV_NAME/<%= camera %> align_depth:=true
        - pf_wait_for_ros; roslaunch perception_formation camera_mount.launch UAV_NAME:=$UAV_NAME config:=<%= mount_file %>
  - status:
      panes:
        - pf_wait_for_ros; roslaunch mrs_uav_status status.launch
  - perception_formation:
      panes:
        - pf_wait_for_topic /$UAV_NAME/<%= odom %>; roslaunch perception_formation uav.launch UAV_NAME:=$UAV_NAME RUN_TYPE:=$RUN_TYPE uav_names:="$PF_UAV_LIST" mrs_profile:=<%= profile %><%= custom.empty? ? "" : " custom_config:=#{custom}" %>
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
