#!/usr/bin/env bash
# Fetches Debian's own amd64 kernel (which, unlike this host's kernel, has CAN and vcan modules) as a
# Debian package and unpacks it into a cache folder for the VM bench (tests/vm/run-vm.sh).
# Idempotent: does nothing when the unpacked kernel is already there.
#
#   LSPS_VM_CACHE  cache folder (default /var/cache/lsps-vm, or ~/.cache/lsps-vm if not writable)
#
# Prints the unpacked root (containing boot/vmlinuz-* and lib/modules/*) on the last line.
set -euo pipefail

cache=${LSPS_VM_CACHE:-/var/cache/lsps-vm}
if ! mkdir -p "$cache" 2>/dev/null || [ ! -w "$cache" ]; then
  cache=${XDG_CACHE_HOME:-$HOME/.cache}/lsps-vm
  mkdir -p "$cache"
fi

# The ABI name (6.1.0-N-amd64) the metapackage currently points at.
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null |
      sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n1)
if [ -z "$pkg" ]; then
  # An installed-and-unpacked kernel from an earlier run is good enough when apt has no lists.
  existing=$(ls -d "$cache"/linux-image-*-amd64 2>/dev/null | sort -V | tail -n1 || true)
  if [ -n "$existing" ] && [ -f "$existing/.complete" ]; then echo "$existing"; exit 0; fi
  echo "fetch-kernel: apt-cache cannot resolve linux-image-amd64 (run apt-get update)" >&2
  exit 1
fi
abi=${pkg#linux-image-}
root="$cache/$pkg"
if [ -f "$root/.complete" ]; then
  echo "fetch-kernel: $pkg already unpacked in $root" >&2
  echo "$root"
  exit 0
fi

work=$(mktemp -d "$cache/.fetch.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo "fetch-kernel: downloading $pkg with apt-get download" >&2
(cd "$work" && apt-get download -q "$pkg" >&2)
deb=$(ls "$work"/*.deb | head -n1)
echo "fetch-kernel: unpacking $(basename "$deb")" >&2
mkdir -p "$work/root"
dpkg -x "$deb" "$work/root"
# Keep only what the VM needs (kernel image, module tree); the rest of the package is large.
test -f "$work/root/boot/vmlinuz-$abi"
test -d "$work/root/lib/modules/$abi/kernel/net/can"
rm -rf "$root"
mkdir -p "$root/boot" "$root/lib/modules"
mv "$work/root/boot/vmlinuz-$abi" "$root/boot/"
mv "$work/root/lib/modules/$abi" "$root/lib/modules/"
touch "$root/.complete"
echo "fetch-kernel: kernel $abi ready in $root" >&2
echo "$root"
