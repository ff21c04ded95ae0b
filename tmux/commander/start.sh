#!/bin/bash
# Start the ground-station session: the ModeCommander for every drone, over nimbro_network (tmuxinator).
#   ./start.sh              attach to the session (detach with Ctrl-b d)
#   ./start.sh --detached   start in the background (also PF_TMUX_DETACHED=1)
# Environment: see session.yml. Stop with ../kill.sh.
set -eu
cd "$(dirname "$0")"
source ../pf_shell_additions.sh
pf_start_options "$@"
pf_require_package
pf_network_config commander
pf_start_session
