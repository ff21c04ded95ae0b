#!/usr/bin/env bash
# Installs what perception_formation needs, creates its catkin workspace and builds it with the ROS interpreter.
# What it installs is the manifest tools/dependencies.tsv (its "core" rows); `bootstrap.sh --list [debian12|ubuntu2004]`
# prints those packages. Idempotent: when nothing changed it only checks and returns within seconds.
#   Debian 12: ROS 1 (Noetic code base) from Debian's own packages, interpreter /usr/bin/python3.
#   Ubuntu 20.04: ROS Noetic from /opt/ros/noetic (packages ros-noetic-*), interpreter /usr/bin/python3.
# Environment: PF_WS (workspace, default <repo>/.catkin_ws), PF_SKIP_APT=1 (never call apt-get).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
ws=${PF_WS:-$repo/.catkin_ws}
ros_python=/usr/bin/python3
log() { printf '[bootstrap] %s\n' "$*"; }

manifest=$repo/tools/dependencies.tsv
# The packages of the manifest's core rows for one system: column 4 (debian12) or 5 (ubuntu2004), '-' skipped.
manifest_packages() {
  awk -F'\t' -v col="$1" '!/^#/ && NF >= 7 && $3 == "core" && $col != "-" { n = split($col, p, " ");
    for (i = 1; i <= n; i++) if (!seen[p[i]]++) print p[i] }' "$manifest"
}

if [ "${1:-}" = --list ] && [ -n "${2:-}" ]; then
  case "$2" in
    debian12) manifest_packages 4 ;;
    ubuntu2004) manifest_packages 5 ;;
    *) log "--list: debian12 or ubuntu2004, not $2"; exit 2 ;;
  esac
  exit 0
fi

. /etc/os-release
case "${ID}:${VERSION_ID:-}" in
  debian:12*) system=debian12; column=4; ros_setup="" ;;
  ubuntu:20.04*) system=ubuntu2004; column=5; ros_setup=/opt/ros/noetic/setup.bash ;;
  *)
    log "unsupported system ${PRETTY_NAME:-$ID}: supported are Debian 12 and Ubuntu 20.04 + ROS Noetic"
    exit 1
    ;;
esac
[ "${1:-}" = --list ] && { manifest_packages "$column"; exit 0; }
mapfile -t pkgs < <(manifest_packages "$column")

# One dpkg-query for all packages: fast when nothing is missing.
declare -A installed=()
while read -r name state; do
  [ "$state" = installed ] && installed[$name]=1
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${pkgs[@]}" 2>/dev/null || true)
missing=()
for p in "${pkgs[@]}"; do
  [ -n "${installed[$p]:-}" ] || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "${PF_SKIP_APT:-0}" = 1 ]; then
    log "missing system packages (PF_SKIP_APT=1, not installing): ${missing[*]}"; exit 1
  fi
  sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
  if [ "${ID}" = ubuntu ] && [ ! -f /etc/apt/sources.list.d/ros-latest.list ] && [ ! -d /opt/ros/noetic ]; then
    log "ROS Noetic apt source missing: see http://wiki.ros.org/noetic/Installation/Ubuntu"; exit 1
  fi
  log "installing ${#missing[@]} system packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}" >/dev/null
fi

[ -n "$ros_setup" ] && { set +u; . "$ros_setup"; set -u; }

# The workspace: this package, plus the wire-identical compat/mrs_msgs only when no real mrs_msgs exists.
# The package directory links each top-level entry of the repository, not the repository itself: a link to the
# root would make the workspace contain itself and rosrun would find every executable several times.
mkdir -p "$ws/src"
pkg_dir="$ws/src/perception_formation"
[ -L "$pkg_dir" ] && rm -f "$pkg_dir"
mkdir -p "$pkg_dir"
for entry in "$repo"/*; do
  name=$(basename "$entry")
  case "$name" in output) continue ;; esac
  ln -sfn "$entry" "$pkg_dir/$name"
done
find "$pkg_dir" -maxdepth 1 -xtype l -delete
if env -u ROS_PACKAGE_PATH ${ros_setup:+ROS_PACKAGE_PATH=/opt/ros/noetic/share} rospack find mrs_msgs >/dev/null 2>&1 \
   && [ ! -L "$ws/src/mrs_msgs" ]; then
  log "real mrs_msgs found: $(rospack find mrs_msgs); compat/mrs_msgs is not built"
  rm -f "$ws/src/mrs_msgs"
else
  ln -sfn "$repo/compat/mrs_msgs" "$ws/src/mrs_msgs"
fi

# Rebuild only when something that the build reads changed (Python sources are used in place by devel space).
stamp_file="$ws/.pf_build_stamp"
stamp=$(cd "$repo" && { ls . scripts msg srv cfg test/integration compat/mrs_msgs/msg compat/mrs_msgs/srv 2>/dev/null;
  cat CMakeLists.txt package.xml setup.py compat/mrs_msgs/CMakeLists.txt compat/mrs_msgs/package.xml msg/* srv/* cfg/* \
      compat/mrs_msgs/msg/* compat/mrs_msgs/srv/*; echo "$ws"; } | md5sum | cut -d' ' -f1)
if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ] && [ -f "$ws/devel/setup.bash" ]; then
  log "workspace up to date: $ws"
  exit 0
fi

log "building $ws with $ros_python"
cd "$ws"
catkin_make --force-cmake -DPYTHON_EXECUTABLE="$ros_python" -DCMAKE_BUILD_TYPE=Release > "$ws/build.log" 2>&1 || {
  tail -n 40 "$ws/build.log"; log "build failed, full log: $ws/build.log"; exit 1; }
echo "$stamp" > "$stamp_file"
log "built; source $ws/devel/setup.bash"
