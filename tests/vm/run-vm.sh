#!/usr/bin/env bash
# Runs a job script against real SocketCAN: in a qemu-system-x86_64 VM (software emulation, no KVM)
# booting Debian's kernel (fetch-kernel.sh), with the host root shared read-only over 9p and a
# writable results folder. On a host that already has vcan0 and vcan1 it runs the job directly.
#
#   run-vm.sh --out DIR --job SCRIPT [--timeout SECONDS] [-- ARGS for the job]
#
# The job runs as `sh SCRIPT OUT ARGS...` inside the chroot (same paths as on the host) and its
# output goes to OUT/guest.log; its exit status is this script's exit status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out="" job="" timeout_s=240
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --job) job=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "run-vm: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] && [ -f "$job" ] || { echo "usage: run-vm.sh --out DIR --job SCRIPT [-- ARGS]" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
job=$(cd "$(dirname "$job")" && pwd)/$(basename "$job")
# The job wrapper the guest runs: the arguments baked in, so the kernel command line stays short.
{
  echo "#!/bin/sh"
  printf 'exec /bin/sh %q %q' "$job" "$out"
  for a in "$@"; do printf ' %q' "$a"; done
  echo
} > "$out/job.sh"

if [ -z "${LSPS_VM_FORCE:-}" ] && ip link show vcan0 >/dev/null 2>&1 && ip link show vcan1 >/dev/null 2>&1; then
  echo "run-vm: this host has vcan0 and vcan1: running the job directly"
  set +e
  LSPS_VCAN_READY=1 sh "$out/job.sh" > "$out/guest.log" 2>&1
  rc=$?
  set -e
  cat "$out/guest.log"
  exit $rc
fi

kroot=$(bash "$here/fetch-kernel.sh" | tail -n1)
abi=$(ls "$kroot/lib/modules" | head -n1)
initrd="$out/initramfs.cpio.gz"
bash "$here/build-initramfs.sh" "$kroot" "$initrd"
command -v qemu-system-x86_64 >/dev/null || { echo "run-vm: qemu-system-x86_64 missing (qemu-system-x86)" >&2; exit 1; }

echo "run-vm: booting $abi under qemu (TCG), job $(basename "$job"), timeout ${timeout_s}s"
start_ns=$(date +%s%N)
set +e
timeout --kill-after=10 "$timeout_s" qemu-system-x86_64 \
  -accel tcg -cpu max -m 1024 -smp 1 -nographic -no-reboot -monitor none -serial stdio -nic none \
  -kernel "$kroot/boot/vmlinuz-$abi" -initrd "$initrd" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3 lsps.out=$out" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$out",mount_tag=out,security_model=none,id=out \
  > "$out/console.log" 2>&1
qemu_rc=$?
set -e
grep -a 'lsps-vm' "$out/console.log" || true
echo "run-vm: VM wall time $(( ($(date +%s%N) - start_ns) / 1000000 )) ms (qemu exit $qemu_rc)"
if [ -f "$out/guest.log" ]; then
  cat "$out/guest.log"
fi
if [ ! -f "$out/status" ]; then
  echo "run-vm: the job did not report a status (timeout or boot failure); console:" >&2
  tail -n 40 "$out/console.log" >&2
  exit 1
fi
exit "$(cat "$out/status")"
