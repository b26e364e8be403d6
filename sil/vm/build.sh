#!/usr/bin/env bash
# sil/vm/build.sh — build the SIL VM's initramfs (busybox-static + the CAN and 9p modules).
#
#   sil/vm/build.sh OUT.cpio.gz KERNEL
#
# KERNEL is a Debian kernel image (/boot/vmlinuz-<version>); its modules are taken from
# /lib/modules/<version>. Writes OUT.cpio.gz and, beside it, vm.env (KERNEL=, KVER=, INITRD=)
# which sil/run reads. The modules are stored uncompressed (busybox insmod takes plain .ko
# files), in the order sil/vm/init loads them (modules.list). Exit status 0, or 1 with a reason.
set -euo pipefail

die() { echo "sil/vm/build.sh: $*" >&2; exit 1; }

[ $# -eq 2 ] || die "usage: sil/vm/build.sh OUT.cpio.gz KERNEL"
out=$1 kernel=$2
here=$(cd "$(dirname "$0")" && pwd)

[ -r "$kernel" ] || die "kernel image '$kernel' is missing or unreadable (Debian package linux-image-amd64)"
kver=$(basename "$kernel"); kver=${kver#vmlinuz-}
moddir=/lib/modules/$kver
[ -d "$moddir" ] || die "no modules for kernel $kver in $moddir"
busybox=$(command -v busybox) || die "busybox not found (Debian package busybox-static)"
# ldd fails on a static binary; the initramfs has no shared libraries.
if ldd "$busybox" > /dev/null 2>&1; then die "$busybox is not statically linked (install busybox-static)"; fi

# Load order matters: each module after the ones it depends on.
modules="can can-raw can-dev vcan virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev
         virtio_pci netfs fscache 9pnet 9pnet_virtio 9p"

stage=$(mktemp -d "${TMPDIR:-/tmp}/stride-vm-build.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,dev,proc,sys,host,ctl,lib/modules,tmp}

cp "$busybox" "$stage/bin/busybox"
for applet in $("$busybox" --list); do
  [ "$applet" = busybox ] || ln -s busybox "$stage/bin/$applet"
done

: > "$stage/modules.list"
for m in $modules; do
  path=$(modinfo -k "$kver" -n "$m" 2>/dev/null) || path=""
  if [ -z "$path" ] || [ ! -e "$path" ]; then
    path=$(find "$moddir" \( -name "$m.ko" -o -name "$m.ko.*" -o -name "${m//-/_}.ko" \
           -o -name "${m//-/_}.ko.*" \) -print -quit)
  fi
  [ -n "$path" ] && [ -e "$path" ] || die "module $m not found under $moddir"
  dst="$stage/lib/modules/$m.ko"
  case "$path" in
    *.ko)     cp "$path" "$dst" ;;
    *.ko.xz)  xz -dc "$path" > "$dst" ;;
    *.ko.zst) zstd -qdc "$path" > "$dst" ;;
    *.ko.gz)  gzip -dc "$path" > "$dst" ;;
    *) die "module $m: unknown file type $path" ;;
  esac
  echo "$m" >> "$stage/modules.list"
done

install -m 0755 "$here/init" "$stage/init"
# The console node lets init talk before devtmpfs is mounted (only root can create it; init
# mounts devtmpfs and reopens the console either way).
mknod -m 600 "$stage/dev/console" c 5 1 2>/dev/null || true

mkdir -p "$(dirname "$out")"
(cd "$stage" && find . -print0 | LC_ALL=C sort -z | cpio --null -o -H newc --quiet -R 0:0) \
  | gzip -9n > "$out.tmp"
mv "$out.tmp" "$out"

envf=$(dirname "$out")/vm.env
{
  echo "KERNEL=$kernel"
  echo "KVER=$kver"
  echo "INITRD=$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
} > "$envf.tmp"
mv "$envf.tmp" "$envf"
echo "sil/vm/build.sh: $out ($(stat -c %s "$out") bytes, kernel $kver, $(wc -l < "$stage/modules.list") modules)"
