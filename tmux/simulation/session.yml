# perception_formation in the stub simulator: one ROS master, the simulator, one window per drone, the commander.
# Start with ./start.sh (attached) or ./start.sh --detached (or PF_TMUX_DETACHED=1); stop with ../kill.sh.
# Environment (all optional):
#   PF_UAV_NAMES  drones, default "uav1 uav2 uav3" (one window each; any number)
#   PF_WORLD (default grass_plane_color_boxes), PF_RTF (real-time factor, 1.0), PF_MRS_PROFILE (1.0 or 1.5)
#   PF_STANDALONE=true: one process per component instead of one manager per drone
#   PF_COMPONENTS: the components each drone runs (uav.launch components), default all three
#   PF_ROSBAG=1: record the mission topics into ~/bag_files/;  PF_RVIZ=1: RViz with rviz/simulation.rviz
#   PF_TMUX_SESSION (default pf_simulation), PF_TMUX_SOCKET (tmux -L socket; default: the default server)
#   PF_SETUP: a setup.bash sourced in every pane (default: the environment start.sh was called in)
#   ROS_MASTER_URI: the roscore of the session listens on its port (default 11311)
<%
  uavs = (ENV["PF_UAV_NAMES"] || "uav1 uav2 uav3").split(/[\s,]+/).reject(&:empty?)
  uav_list = "[" + uavs.join(",") + "]"
  master = ENV["ROS_MASTER_URI"].to_s.empty? ? "http://localhost:11311" : ENV["ROS_MASTER_URI"]
  port = master[/:(\d+)\/?\z/, 1] || "11311"
  profile = ENV["PF_MRS_PROFILE"] || "1.0"
  # what differs between MRS 1.0 and 1.5 comes from the package's one table (perception_formation.mrs_profile)
  mrs = IO.popen(["/usr/bin/python3", "-m", "perception_formation.mrs_profile", profile, "odometry_topic"], err: [:child, :out], &:read)
  raise "PF_MRS_PROFILE=#{profile}: #{mrs.strip}" unless $?.success?
  odom = mrs.strip
  standalone = ENV["PF_STANDALONE"] || "false"
  components = ENV["PF_COMPONENTS"].to_s.empty? ? "" : " components:=\"#{ENV['PF_COMPONENTS']}\""
  setup = ENV["PF_SETUP"].to_s.empty? ? "" : "source #{ENV['PF_SETUP']}; "
  socket = ENV["PF_TMUX_SOCKET"].to_s
  bag_topics = "-e '/(#{uavs.join('|')})/(blob_det/detections|sens_fuse/estimate|sens_fuse/goal|motion_optimizer/state|motion_optimizer/claim|#{odom})|/stub_sim/.*' -x '.*image.*'"
%>
name: <%= ENV["PF_TMUX_SESSION"] || "pf_simulation" %>
root: ./
<% unless socket.empty? %>
socket_name: <%= socket %>
<% end %>
startup_window: commander
pre_window: <%= setup %>source ../pf_shell_additions.sh; export ROS_MASTER_URI=<%= master %>; export RUN_TYPE=simulation; export UAV_TYPE=f450; export PF_UAV_LIST="<%= uav_list %>"
windows:
  - roscore:
      panes:
        - roscore -p <%= port %>
  - simulator:
      panes:
        - pf_wait_for_ros; roslaunch perception_formation simulation.launch uav_names:="$PF_UAV_LIST" world:=<%= ENV["PF_WORLD"] || "grass_plane_color_boxes" %> rtf:=<%= ENV["PF_RTF"] || "1.0" %> mrs_profile:=<%= profile %> start_uavs:=false
<% uavs.each do |uav| %>
  - <%= uav %>:
      panes:
        - export UAV_NAME=<%= uav %>; pf_wait_for_clock; roslaunch perception_formation uav.launch UAV_NAME:=$UAV_NAME uav_names:="$PF_UAV_LIST" RUN_TYPE:=simulation mrs_profile:=<%= profile %> standalone:=<%= standalone %><%= components %>
<% end %>
  - commander:
      panes:
        - export UAV_NAME=<%= uavs.first %>; pf_wait_for_clock; ROS_NAMESPACE=$UAV_NAME rosrun perception_formation mode_commander _uav_names:="$PF_UAV_LIST" --wait 120
  - rosbag:
      panes:
<% if ENV["PF_ROSBAG"] == "1" %>
        - pf_wait_for_clock; mkdir -p ~/bag_files; rosbag record -o ~/bag_files/pf_simulation <%= bag_topics %>
<% else %>
        - echo "rosbag disabled (start with PF_ROSBAG=1 to record)"
<% end %>
<% if ENV["PF_RVIZ"] == "1" %>
  - rviz:
      panes:
        - pf_wait_for_clock; rosrun rviz rviz -d $(rospack find perception_formation)/rviz/simulation.rviz
<% end %>
