#!/bin/bash
# Stop a perception_formation tmux session cleanly: Ctrl-C in every pane (roslaunch stops its nodes, rosbag closes
# its bag), wait until only the shells are left (at most PF_KILL_TIMEOUT s, default 20), then kill the session.
#   ./kill.sh [SESSION]   SESSION default: $PF_TMUX_SESSION, else the session this runs in, else pf_simulation
# PF_TMUX_SOCKET selects the tmux socket (tmux -L) as in the start.sh scripts.
set -u
tmux_cmd=(tmux)
[ -n "${PF_TMUX_SOCKET:-}" ] && tmux_cmd=(tmux -L "$PF_TMUX_SOCKET")
session=${1:-${PF_TMUX_SESSION:-}}
if [ -z "$session" ] && [ -n "${TMUX:-}" ]; then
  session=$("${tmux_cmd[@]}" display-message -p '#S')
fi
session=${session:-pf_simulation}
if ! "${tmux_cmd[@]}" has-session -t "$session" 2>/dev/null; then
  echo "kill.sh: no tmux session $session" >&2
  exit 1
fi
own_pane=${TMUX_PANE:-}
for pane in $("${tmux_cmd[@]}" list-panes -s -t "$session" -F '#{pane_id}'); do
  [ "$pane" = "$own_pane" ] || "${tmux_cmd[@]}" send-keys -t "$pane" C-c
done
deadline=$((SECONDS + ${PF_KILL_TIMEOUT:-20}))
while [ $SECONDS -lt $deadline ]; do
  busy=$("${tmux_cmd[@]}" list-panes -s -t "$session" -F '#{pane_id} #{pane_current_command}' |
    awk -v own="$own_pane" '$1 != own && $2 != "bash" && $2 != "zsh" && $2 != "sh"' | wc -l)
  [ "$busy" -eq 0 ] && break
  sleep 1
done
"${tmux_cmd[@]}" kill-session -t "$session"
