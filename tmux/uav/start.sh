#!/bin/bash
# Start the field session of this drone (tmuxinator). UAV_NAME must be set (MRS drones set it in ~/.bashrc).
#   ./start.sh              attach to the session (detach with Ctrl-b d)
#   ./start.sh --detached   start in the background (also PF_TMUX_DETACHED=1)
# Environment: see session.yml. Stop with ../kill.sh.
set -eu
cd "$(dirname "$0")"
detached=${PF_TMUX_DETACHED:-0}
for arg in "$@"; do
  case $arg in
    -d|--detached) detached=1 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "start.sh: unknown option $arg (use --detached)" >&2; exit 2 ;;
  esac
done
if [ -z "${UAV_NAME:-}" ]; then
  echo "start.sh: UAV_NAME is not set: export UAV_NAME=<this drone> (MRS: in ~/.bashrc, equal to the hostname)" >&2
  exit 1
fi
names=${PF_UAV_NAMES:-uav1 uav2 uav3}
case " ${names//,/ } " in
  *" $UAV_NAME "*) ;;
  *) echo "start.sh: UAV_NAME=$UAV_NAME is not in PF_UAV_NAMES=\"$names\"" >&2; exit 1 ;;
esac
if ! rospack find perception_formation >/dev/null 2>&1; then
  echo "start.sh: package perception_formation not found: source your workspace's setup.bash first" >&2
  exit 1
fi
if [ -z "${NETWORK_CONFIG:-}" ]; then
  # the MRS network config run_nimbro.py and the MPC collision avoidance read: the team's names
  NETWORK_CONFIG=${TMPDIR:-/tmp}/pf_network_config_$UAV_NAME.yaml
  printf 'network:\n  robot_names: [%s]\n' "$(echo $names | tr ' ,' '\n\n' | grep -v '^$' | paste -sd, -)" >"$NETWORK_CONFIG"
  export NETWORK_CONFIG
fi
if [ "$detached" = 1 ]; then
  exec tmuxinator start -p session.yml --no-attach
fi
exec tmuxinator start -p session.yml
