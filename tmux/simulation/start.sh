#!/bin/bash
# Start the simulation session (tmuxinator, like the MRS simulation sessions).
#   ./start.sh              attach to the session (detach with Ctrl-b d)
#   ./start.sh --detached   start in the background (also PF_TMUX_DETACHED=1); attach later with
#                           tmux [-L $PF_TMUX_SOCKET] attach -t ${PF_TMUX_SESSION:-pf_simulation}
# Environment: see session.yml. Stop with ../kill.sh.
set -eu
cd "$(dirname "$0")"
detached=${PF_TMUX_DETACHED:-0}
for arg in "$@"; do
  case $arg in
    -d|--detached) detached=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "start.sh: unknown option $arg (use --detached)" >&2; exit 2 ;;
  esac
done
if ! rospack find perception_formation >/dev/null 2>&1; then
  echo "start.sh: package perception_formation not found: source your workspace's setup.bash first" >&2
  exit 1
fi
if [ "$detached" = 1 ]; then
  exec tmuxinator start -p session.yml --no-attach
fi
exec tmuxinator start -p session.yml
