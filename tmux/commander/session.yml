# Ground station: only the ModeCommander, talking to every drone over nimbro_network (like the original's
# tmux_commander.sh). run_nimbro.py starts only receivers and service clients when the hostname is not a drone.
# Start with ./start.sh (attached) or ./start.sh --detached (or PF_TMUX_DETACHED=1); stop with ../kill.sh.
# Environment:
#   PF_UAV_NAMES    the drones, default "uav1 uav2 uav3"
#   UAV_NAME        default: the hostname (run_nimbro.py requires it; not a drone, so `q` stops nothing)
#   PF_MRS_PROFILE  1.0 (default, run_nimbro.py of mrs_uav_general) or 1.5 (mrs_uav_deployment)
#   NETWORK_CONFIG  MRS network config with network.robot_names (default: written by start.sh from PF_UAV_NAMES)
#   PF_TMUX_SESSION (default pf_commander), PF_TMUX_SOCKET, PF_SETUP (setup.bash sourced in every pane)
<%
  uavs = (ENV["PF_UAV_NAMES"] || "uav1 uav2 uav3").split(/[\s,]+/).reject(&:empty?)
  uav_list = "[" + uavs.join(",") + "]"
  profile = ENV["PF_MRS_PROFILE"] || "1.0"
  # what differs between MRS 1.0 and 1.5 comes from the package's one table (perception_formation.mrs_profile)
  mrs = IO.popen(["/usr/bin/python3", "-m", "perception_formation.mrs_profile", profile, "nimbro_package"], err: [:child, :out], &:read)
  raise "PF_MRS_PROFILE=#{profile}: #{mrs.strip}" unless $?.success?
  nimbro = mrs.strip
  setup = ENV["PF_SETUP"].to_s.empty? ? "" : "source #{ENV['PF_SETUP']}; "
  station = ENV["UAV_NAME"].to_s.empty? ? `hostname`.strip : ENV["UAV_NAME"]
  socket = ENV["PF_TMUX_SOCKET"].to_s
%>
name: <%= ENV["PF_TMUX_SESSION"] || "pf_commander" %>
root: ./
<% unless socket.empty? %>
socket_name: <%= socket %>
<% end %>
startup_window: commander
pre_window: <%= setup %>source ../pf_shell_additions.sh; export UAV_NAME=<%= station %>; export PF_UAV_LIST="<%= uav_list %>"; export NETWORK_CONFIG=<%= ENV["NETWORK_CONFIG"] %>
windows:
  - roscore:
      panes:
        - roscore
  - nimbro:
      panes:
        - pf_wait_for_ros; rosrun <%= nimbro %> run_nimbro.py $NETWORK_CONFIG ../uav/nimbro.yaml
  - commander:
      panes:
        - pf_wait_for_ros; rosrun perception_formation mode_commander _uav_names:="$PF_UAV_LIST" --wait 120
