#!/usr/bin/env bash
# Creates <repo>/.venv38: Python 3.8 with Ubuntu 20.04's library versions (python3-numpy 1.17.4, python3-opencv 4.2,
# python3-scipy 1.3.3, python3-matplotlib 3.1.2, python3-yaml 5.3.1, python3-hypothesis 5.5.4), to run the ROS-free
# unit tests (test/unit: core, report figures, mission CLI) as a Noetic user's machine would.
# Prints "absent" and exits 3 when no Python 3.8 is found.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=$repo/.venv38
reqs="numpy==1.17.4 opencv-python-headless==4.2.0.34 scipy==1.3.3 matplotlib==3.1.2 PyYAML==5.3.1 hypothesis==5.5.4 pytest==7.4.4"
py38=""
for c in python3.8 "$HOME/.pyenv/versions/3.8"*/bin/python3.8 /usr/bin/python3.8; do
  if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys; assert sys.version_info[:2] == (3, 8)' 2>/dev/null; then
    py38=$c; break
  fi
done
[ -n "$py38" ] || { echo "absent"; exit 3; }
if [ -f "$venv/.reqs" ] && [ "$(cat "$venv/.reqs")" = "$reqs" ]; then exit 0; fi
rm -rf "$venv"
"$py38" -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check $reqs
echo "$reqs" > "$venv/.reqs"
