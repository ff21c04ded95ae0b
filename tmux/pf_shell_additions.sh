# Shell helpers of the perception_formation tmux sessions: the waits are sourced in every pane (pre_window) and
# stand in for the MRS waitFor* helpers, which need the MRS stack (every wait polls once a second); the pf_start_*
# helpers below are the common part of the start.sh scripts.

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

# ---- used by the start.sh scripts, which source this file first ----

# the options of every start.sh: -d/--detached (or PF_TMUX_DETACHED=1) sets PF_DETACHED=1, -h/--help prints the
# script's header comment; anything else exits with 2
pf_start_options() {
  PF_DETACHED=${PF_TMUX_DETACHED:-0}
  local arg
  for arg in "$@"; do
    case $arg in
      -d|--detached) PF_DETACHED=1 ;;
      -h|--help) sed -n '2,/^[^#]/{/^#/p}' "$(basename "$0")"; exit 0 ;;  # start.sh runs in its own folder
      *) echo "start.sh: unknown option $arg (use --detached)" >&2; exit 2 ;;
    esac
  done
}

# exit 1 unless a workspace with this package is sourced
pf_require_package() {
  if ! rospack find perception_formation >/dev/null 2>&1; then
    echo "start.sh: package perception_formation not found: source your workspace's setup.bash first" >&2
    exit 1
  fi
}

# unless NETWORK_CONFIG is set: write the MRS network config that run_nimbro.py and the MPC collision avoidance
# read (network.robot_names = the team of PF_UAV_NAMES) to $TMPDIR/pf_network_config_$1.yaml; export it
pf_network_config() {
  if [ -z "${NETWORK_CONFIG:-}" ]; then
    NETWORK_CONFIG=${TMPDIR:-/tmp}/pf_network_config_$1.yaml
    printf 'network:\n  robot_names: [%s]\n' \
      "$(echo ${PF_UAV_NAMES:-uav1 uav2 uav3} | tr ' ,' '\n\n' | grep -v '^$' | paste -sd, -)" >"$NETWORK_CONFIG"
    export NETWORK_CONFIG
  fi
}

# start the session.yml of the current directory, detached when PF_DETACHED=1
pf_start_session() {
  if [ "${PF_DETACHED:-0}" = 1 ]; then
    exec tmuxinator start -p session.yml --no-attach
  fi
  exec tmuxinator start -p session.yml
}
