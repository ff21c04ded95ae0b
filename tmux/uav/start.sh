#!/bin/bash
# Start the field session of this drone (tmuxinator). UAV_NAME must be set (MRS drones set it in ~/.bashrc).
#   ./start.sh              attach to the session (detach with Ctrl-b d)
#   ./start.sh --detached   start in the background (also PF_TMUX_DETACHED=1)
# Environment: see session.yml. Stop with ../kill.sh.
set -eu
cd "$(dirname "$0")"
source ../pf_shell_additions.sh
pf_start_options "$@"
if [ -z "${UAV_NAME:-}" ]; then
  echo "start.sh: UAV_NAME is not set: export UAV_NAME=<this drone> (MRS: in ~/.bashrc, equal to the hostname)" >&2
  exit 1
fi
names=${PF_UAV_NAMES:-uav1 uav2 uav3}
case " ${names//,/ } " in
  *" $UAV_NAME "*) ;;
  *) echo "start.sh: UAV_NAME=$UAV_NAME is not in PF_UAV_NAMES=\"$names\"" >&2; exit 1 ;;
esac
pf_require_package
pf_network_config "$UAV_NAME"
pf_start_session
