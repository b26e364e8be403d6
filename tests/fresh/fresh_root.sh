#!/usr/bin/env bash
# tests/fresh/fresh_root.sh — the README's `make test` (or other targets) in a bare Debian 12 root
# made for this run, as on a user's new machine: nothing installed but what `make deps` installs.
#
#   tests/fresh/fresh_root.sh [--src DIR] [--keep] [TARGET...]     (default TARGET: test)
#
# The root is Debian's mmdebstrap --variant=apt (apt and the essential packages) plus make, from
# this machine's own apt sources. The source tree is a `git clone` of DIR (default: the repository
# this script is in), so it tests what is committed. /proc, /sys, /dev, /dev/pts and /dev/shm are
# bind-mounted (the root on itself too); everything is unmounted and the root removed at the end,
# also when a test fails or the run is interrupted (--keep leaves the root for a look, and says
# where). The root's build/test-results, build/demo and build/plots are copied back to
# DIR/build/fresh/. Needs root (mmdebstrap, chroot, mount).
# Prints how long each stage took; the exit status is make's.
set -euo pipefail

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
src=$(cd "$(dirname "$0")/../.." && pwd)
keep=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --src) [ $# -ge 2 ] || { echo "fresh_root: --src needs a directory" >&2; exit 2; }
           src=$(cd "$2" && pwd); shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "fresh_root: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(test)
[ "$(id -u)" = 0 ] || { echo "fresh_root: needs root (mmdebstrap, chroot, mount); try sudo" >&2; exit 2; }
git -C "$src" rev-parse --git-dir >/dev/null 2>&1 ||
  { echo "fresh_root: $src is not a git repository" >&2; exit 2; }
if [ -n "$(git -C "$src" status --porcelain --untracked-files=no)" ]; then
  echo "fresh_root: note: $src has uncommitted changes; the fresh root tests HEAD only"
fi

t_start=$(date +%s)
stamp() { echo "fresh_root: [$(( $(date +%s) - t_start ))s] $*"; }

# mmdebstrap on the host (the only package the host itself needs for this).
if ! command -v mmdebstrap >/dev/null; then
  stamp "installing mmdebstrap on the host"
  apt-get update -q >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends mmdebstrap >/dev/null
fi

# The host's apt sources, pasted into the root in the same order (one-line and deb822 .sources
# files are both MIRROR arguments of mmdebstrap).
sources=()
[ -s /etc/apt/sources.list ] && grep -qE '^\s*deb\s' /etc/apt/sources.list && sources+=(/etc/apt/sources.list)
for f in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] && sources+=("$f")
done
[ ${#sources[@]} -gt 0 ] || { echo "fresh_root: no apt sources on this machine" >&2; exit 2; }

root=$(mktemp -d /var/tmp/stride-fresh.XXXXXX)
mounts=()        # mounted points inside the root, in mount order

# Every process whose root is the chroot (qemu, Xvfb, a test) ends before the unmount.
kill_inside() {
  local sig=$1 pid r found=0
  for pid in $(ls /proc | grep -E '^[0-9]+$'); do
    r=$(readlink "/proc/$pid/root" 2>/dev/null) || continue
    if [ "$r" = "$root" ]; then kill "-$sig" "$pid" 2>/dev/null && found=1; fi
  done
  return $((1 - found))
}

# Long steps run in the background and are waited for, so that a signal reaches the trap at once.
child=
# run_bg [--log FILE] CMD...: the output goes to FILE inside, not around the call (a trap would
# inherit a redirection of the call).
run_bg() {
  # setsid: its own process group, so that the cleanup stops the whole tree
  if [ "$1" = --log ]; then
    local out=$2
    shift 2
    setsid "$@" > "$out" 2>&1 &
  else
    setsid "$@" &
  fi
  child=$!
  local rc=0
  wait "$child" || rc=$?
  child=
  return $rc
}

mounted_under() { awk -v r="$root" '$2 == r || $2 ~ "^" r "/" { f = 1 } END { exit !f }' /proc/mounts; }

cleanup() {
  local rc=$? i
  trap - EXIT
  trap '' INT TERM HUP      # a second Ctrl-C must not cut the cleanup short
  if [ -n "$child" ]; then
    kill -TERM -- "-$child" 2>/dev/null
    for i in $(seq 50); do kill -0 "$child" 2>/dev/null || break; sleep 0.2; done
    kill -KILL -- "-$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
  fi
  if kill_inside TERM; then sleep 2; kill_inside KILL || true; sleep 1; fi
  # network namespaces a test left: their bind mounts live under the root's /run/netns
  awk -v r="$root" '$2 ~ "^" r "/" {print $2}' /proc/mounts | sort -r | while read -r m; do
    umount -l "$m" 2>/dev/null || true
  done
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done
  rm -f "$root.mmdebstrap.log"
  if mounted_under; then
    echo "fresh_root: something is still mounted under $root; not removing it" >&2
    awk -v r="$root" '$2 == r || $2 ~ "^" r "/"' /proc/mounts >&2
    [ $rc -ne 0 ] || rc=1
  elif [ $keep = 1 ]; then
    echo "fresh_root: root kept at $root (rm -rf --one-file-system $root)"
  else
    rm -rf --one-file-system "$root"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'echo "fresh_root: interrupted" >&2; exit 130' INT TERM HUP

# ---- stage 1: the bare root ---------------------------------------------------------------------
stamp "root: mmdebstrap --variant=apt bookworm into $root"
t0=$(date +%s)
log=$root.mmdebstrap.log
run_bg --log "$log" mmdebstrap --quiet --variant=apt --include=make bookworm "$root" "${sources[@]}" ||
  { cat "$log" >&2; exit 1; }
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
# The root is a mount point of its own, as / is on a machine ("ip netns exec" remounts / as a
# slave, which needs a mount point).
mount --bind "$root" "$root"
mounts+=("$root")
for m in proc sys dev dev/pts dev/shm; do
  mkdir -p "$root/$m"
  mount --bind "/$m" "$root/$m"
  mounts+=("$root/$m")
done
mkdir -p "$root/work"
git clone -q "$src" "$root/work/stride"
t_root=$(( $(date +%s) - t0 ))
stamp "root ready in ${t_root}s: $(chroot "$root" dpkg-query -W -f='.\n' | wc -l) packages"

# ---- stage 2: make TARGET... inside it, as a user would ------------------------------------------
# The environment a user's login shell would have, not this machine's.
inside=(chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
        LANG=C.UTF-8 TERM="${TERM:-dumb}" CI="${CI:-}" /bin/sh -c)
stamp "make ${targets[*]} (inside the root)"
t0=$(date +%s)
rc=0
run_bg "${inside[@]}" "cd /work/stride && make ${targets[*]}" || rc=$?
t_make=$(( $(date +%s) - t0 ))
# What a person looks at afterwards: the test results (screenshots, plots) and the pictures.
rm -rf "$src/build/fresh"
for d in test-results demo plots stage-times.txt; do
  if [ -e "$root/work/stride/build/$d" ]; then
    mkdir -p "$src/build/fresh" && cp -a "$root/work/stride/build/$d" "$src/build/fresh/" || true
  fi
done
times=$(grep -h '^stage times:' "$root/work/stride/build/stage-times.txt" 2>/dev/null || true)
echo
stamp "stage times: root ${t_root}s, make ${targets[*]} ${t_make}s${times:+ (${times#stage times: })}, total $(( $(date +%s) - t_start ))s"
stamp "make ${targets[*]} exited with status $rc"
exit $rc
