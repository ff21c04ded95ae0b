#!/bin/bash
# Start the simulation session (tmuxinator, like the MRS simulation sessions).
#   ./start.sh              attach to the session (detach with Ctrl-b d)
#   ./start.sh --detached   start in the background (also PF_TMUX_DETACHED=1); attach later with
#                           tmux [-L $PF_TMUX_SOCKET] attach -t ${PF_TMUX_SESSION:-pf_simulation}
# Environment: see session.yml. Stop with ../kill.sh.
set -eu
cd "$(dirname "$0")"
source ../pf_shell_additions.sh
pf_start_options "$@"
pf_require_package
pf_start_session
