#!/usr/bin/env bash
# `make cleanroom`: runs a README command on a brand-new minimal Debian 12, to prove that the bootstrap installs
# everything (a green run on a used machine cannot show a missing install step).
#   - builds (once; cached) a Debian 12 root with mmdebstrap from Debian's packages: apt, ca-certificates, make, git
#   - adds what every installed Debian has and mmdebstrap leaves out: /etc/hosts, the host's /etc/resolv.conf (and
#     the host's local CAs of /usr/local/share/ca-certificates, for a network that intercepts TLS)
#   - clones the current commit (HEAD; uncommitted changes are not in it) to /work/main, ../shared beside it
#   - runs CLEANROOM_CMD (default `make test`) there with chroot as root, /proc /sys /dev /dev/pts /dev/shm bound
#   - prints its output and a summary, always unmounts and removes the root, exits with the command's status
# Environment: CLEANROOM_CMD, PF_CLEANROOM_CACHE (base tarball directory, default ~/.cache/perception_formation),
#   PF_CLEANROOM_REFRESH=1 (rebuild the base), PF_CLEANROOM_SHARED (the ../shared to copy), TMPDIR (where the root is).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cmd=${CLEANROOM_CMD:-make test}
cache=${PF_CLEANROOM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/perception_formation}
packages=apt,ca-certificates,make,git
base=$cache/debian12-bookworm-${packages//,/-}.tar
log() { printf '[cleanroom] %s\n' "$*"; }

if [ "$(id -u)" != 0 ]; then
  log "chroot and mount need root: re-running with sudo"
  exec sudo --preserve-env=CLEANROOM_CMD,PF_CLEANROOM_CACHE,PF_CLEANROOM_REFRESH,PF_CLEANROOM_SHARED,TMPDIR \
    bash "${BASH_SOURCE[0]}" "$@"
fi
commit=$(git -C "$repo" rev-parse HEAD)
[ -z "$(git -C "$repo" status --porcelain --untracked-files=no)" ] ||
  log "warning: uncommitted changes in $repo are not in the clean room (it clones $commit)"
shared=${PF_CLEANROOM_SHARED:-}
if [ -z "$shared" ]; then
  for candidate in "$repo/../shared" "$(git -C "$repo" rev-parse --path-format=absolute --git-common-dir)/../../shared"; do
    [ -d "$candidate" ] && { shared=$(cd "$candidate" && pwd); break; }
  done
fi

if ! command -v mmdebstrap >/dev/null; then
  log "installing mmdebstrap on this host"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -o DPkg::Lock::Timeout=600 --no-install-recommends mmdebstrap >/dev/null
fi

# The root reaches the Debian mirror this host uses (the first one named in its apt sources), else deb.debian.org.
mirror_of() {
  cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null |
    grep -v '^\s*#' | grep -oE "https?://[^ ]+/$1/?( |$)" | head -n 1 | tr -d ' ' | sed 's:/$::' || true
}
debian=$(mirror_of debian)
security=$(mirror_of debian-security)
debian=${debian:-http://deb.debian.org/debian}
security=${security:-http://deb.debian.org/debian-security}

mkdir -p "$cache"
if [ ! -s "$base" ] || [ "${PF_CLEANROOM_REFRESH:-0}" = 1 ]; then
  log "building the Debian 12 base ($packages) from $debian into $base"
  partial=${base%.tar}.partial.tar  # mmdebstrap writes a tarball when the name ends in .tar
  mmdebstrap --quiet --variant=apt --include="${packages#apt,}" bookworm "$partial" \
    "deb $debian bookworm main" "deb $debian bookworm-updates main" "deb $security bookworm-security main"
  mv "$partial" "$base"
else
  log "reusing the Debian 12 base $base ($(date -r "$base" '+%F %T'))"
fi

root=$(mktemp -d "${TMPDIR:-/var/tmp}/pf-cleanroom.XXXXXX")
mounted=()
cleanup() {
  local status=$? pid
  for pid in /proc/[0-9]*; do  # processes the command left behind (a roscore, a rosbag) keep mounts busy
    [ "$(readlink "$pid/root" 2>/dev/null)" = "$root" ] && kill -9 "${pid#/proc/}" 2>/dev/null
  done
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount "${mounted[i]}" 2>/dev/null || umount -l "${mounted[i]}" || true
  done
  if grep -qF " $root/" /proc/mounts; then
    log "still mounted under $root, not removing it:"; grep -F " $root/" /proc/mounts >&2
    exit 1
  fi
  rm -rf --one-file-system "$root"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

tar -C "$root" -xf "$base"
printf '127.0.0.1\tlocalhost\n127.0.1.1\t%s\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' "$(hostname)" \
  >"$root/etc/hosts"
cp -L /etc/resolv.conf "$root/etc/resolv.conf"
echo force-unsafe-io >"$root/etc/dpkg/dpkg.cfg.d/pf-cleanroom-speed"  # no fsync: the root is thrown away
mkdir -p "$root/work"
git clone --quiet --no-checkout "$repo" "$root/work/main"
git -C "$root/work/main" checkout --quiet --detach "$commit"
if [ -n "$shared" ]; then
  cp -a "$shared" "$root/work/shared"
else
  log "warning: no ../shared found beside $repo; the clean room has none"
fi
for fs in proc sys dev dev/pts dev/shm; do
  mkdir -p "$root/$fs"
  mount --bind "/$fs" "$root/$fs"
  mounted+=("$root/$fs")
done
# A network that intercepts TLS (a proxy's CA added to /usr/local/share/ca-certificates) needs its CA in the root
# too, as the root's resolv.conf comes from the host: network configuration, not software.
if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
  cp /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/"
  chroot "$root" update-ca-certificates >/dev/null 2>&1 || log "warning: update-ca-certificates failed in the root"
fi

log "commit $commit; running in a clean Debian 12 root ($root): $cmd"
output=$cache/cleanroom-$(date +%Y%m%d-%H%M%S)-$$.log  # runs at the same time do not share a log
start=$SECONDS
set +e
# In the background, so that INT or TERM reaches the trap at once (bash runs traps only between foreground
# commands): the cleanup then kills what runs in the root and unmounts it.
(
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    bash -c 'cd /work/main && eval "$1"' cleanroom "$cmd" 2>&1 | tee "$output"
  exit "${PIPESTATUS[0]}"
) &
wait $!
status=$?
set -e

echo
echo "==================== clean room summary ===================="
echo "commit:   $commit"
echo "command:  $cmd"
echo "time:     $(((SECONDS - start) / 60)) min $(((SECONDS - start) % 60)) s"
echo "log:      $output"
if grep -q '==== make test summary ====' "$output"; then
  sed -n '/==== make test summary ====/,$p' "$output"
else
  tail -n 15 "$output"
fi
echo "exit status: $status"
exit "$status"
