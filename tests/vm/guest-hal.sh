#!/bin/sh
# The hal job inside the VM (or on a host with vcan): create vcan0/vcan1 and run the SocketCAN tests
# against lsps-drive-emu with can-utils as the peer. Arguments: OUT VCAN_TEST_BINARY
out=$1
test_bin=$2
set -u
mkdir -p "${TMPDIR:-/run/lsps-scratch}"  # scratch (a tmpfs in the VM; see build-initramfs.sh)
if [ -z "${LSPS_VCAN_READY:-}" ]; then
  for i in vcan0 vcan1; do
    ip link add dev "$i" type vcan || exit 10
    ip link set "$i" up || exit 11
  done
fi
echo "guest: $(uname -r); $(ip -o link show vcan0 | sed 's/  */ /g')"
echo "guest: socket buffers: wmem_default=$(cat /proc/sys/net/core/wmem_default) rmem_default=$(cat /proc/sys/net/core/rmem_default)"
export LSPS_VCAN_TMP="${TMPDIR:-/run/lsps-scratch}" LSPS_VM_FIGURES="$out/figures.txt"
: > "$LSPS_VM_FIGURES"
start=$(date +%s)
"$test_bin" --gtest_output="xml:$out/vcan-tests.xml" --gtest_color=no
rc=$?
echo "guest: vcan tests exit $rc in $(( $(date +%s) - start )) s"
echo "guest: figures:"
cat "$LSPS_VM_FIGURES"
exit $rc
