#!/usr/bin/env bash
# Builds the VM bench's initramfs: busybox-static, an /init that loads the CAN, virtio and 9p
# modules in dependency order, mounts the host root read-only over 9p, chroots into it and runs
# the job script the host wrote (see run-vm.sh). Built at test time; nothing is downloaded.
#
#   build-initramfs.sh KERNEL_ROOT OUT.cpio.gz
set -euo pipefail
kroot=$1
out=$2
abi=$(ls "$kroot/lib/modules" | head -n1)
mods="$kroot/lib/modules/$abi"
busybox=$(command -v busybox)
file -L "$busybox" 2>/dev/null | grep -q 'statically linked' || [ -x /bin/busybox ] || {
  echo "build-initramfs: busybox-static is needed" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work"/{bin,proc,sys,dev,host,lib/modules,tmp}
cp "$busybox" "$work/bin/busybox"
ln -s busybox "$work/bin/sh"

# Module name -> file, from modules.order (names compare with '-' and '_' folded).
declare -A path_of
while read -r rel; do
  name=$(basename "$rel" .ko); name=${name//-/_}
  path_of[$name]=$rel
done < "$mods/modules.order"
declare -A builtin
while read -r rel; do
  name=$(basename "$rel" .ko); builtin[${name//-/_}]=1
done < "$mods/modules.builtin"

depends_of() {  # the depends= field of a module's .modinfo section
  objcopy -O binary --only-section=.modinfo "$mods/${path_of[$1]}" /dev/stdout 2>/dev/null |
    tr '\0' '\n' | sed -n 's/^depends=//p' | tr ',' ' '
}
order=()
declare -A seen
visit() {  # depth-first: dependencies before the module
  local m=${1//-/_}
  [ -n "${seen[$m]:-}" ] && return
  seen[$m]=1
  if [ -n "${builtin[$m]:-}" ]; then return; fi
  [ -n "${path_of[$m]:-}" ] || { echo "build-initramfs: no module $m in $abi" >&2; exit 1; }
  local d
  for d in $(depends_of "$m"); do visit "$d"; done
  order+=("$m")
}
for m in virtio_pci 9pnet_virtio 9p can_raw vcan can_dev; do visit "$m"; done
: > "$work/modules.load"
for m in "${order[@]}"; do
  cp "$mods/${path_of[$m]}" "$work/lib/modules/"
  echo "$(basename "${path_of[$m]}")" >> "$work/modules.load"
done

cat > "$work/init" <<'INIT'
#!/bin/sh
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in $(cat /modules.load); do
  insmod /lib/modules/$m || echo "lsps-vm: insmod $m failed"
done
out=""; job=""
for arg in $(cat /proc/cmdline); do
  case "$arg" in
    lsps.out=*) out=${arg#lsps.out=} ;;
  esac
done
if ! mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144 host /host; then
  echo "lsps-vm: cannot mount the host root"; poweroff -f
fi
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
# Scratch space on a tmpfs at /run, NOT over /tmp: the source and build trees may live under the
# host's /tmp (CI clones anywhere), and a tmpfs there would hide them from the guest.
mount -t tmpfs run /host/run 2>/dev/null
mkdir -p /host/run/lsps-scratch
export TMPDIR=/run/lsps-scratch
# The results share goes on top, at its host path (which exists on the host).
mkdir -p "/host$out" 2>/dev/null
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 out "/host$out" || echo "lsps-vm: no out share"
echo "lsps-vm: kernel $(uname -r), modules: $(cat /modules.load | tr '\n' ' ')"
chroot /host /bin/sh "$out/job.sh" "$out" > "/host$out/guest.log" 2>&1
echo $? > "/host$out/status"
sync
umount "/host$out"
echo "lsps-vm: job finished with status $(cat /host$out/status 2>/dev/null || echo '?')"
poweroff -f
INIT
chmod +x "$work/init"
(cd "$work" && find . | busybox cpio -o -H newc 2>/dev/null | gzip -1) > "$out"
echo "build-initramfs: $out (${#order[@]} modules: ${order[*]})" >&2
