#!/usr/bin/env bash
# CI stage: a sweep executed for real by the engines labs use, then merged by `lsps report`:
#  1. GNU parallel on this machine (two jobs at a time), the runs addressed by index;
#  2. a single-node Slurm (Debian's slurm-wlm + munge, started here on localhost with a config this
#     script writes) running the same manifest as a job array (SLURM_ARRAY_TASK_ID indexes it).
# Each report is checked against the runs' own curve.csv files by an independent computation
# (tests/stages/check_report.py), the two engines' runs against each other (same seeds, same
# settings: byte-identical policies), and a missing run must be named by the report.
#
#   LSPS_BIN     the lsps command (default build/release/apps/lsps)
#   LSPS_SWEEP   work folder (default build/sweep-stage)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
lsps=${LSPS_BIN:-$root/build/release/apps/lsps}
work=${LSPS_SWEEP:-$root/build/sweep-stage}
[ -x "$lsps" ] || { echo "sweeps: $lsps missing (build the release preset first)" >&2; exit 1; }
command -v parallel >/dev/null || { echo "sweeps: GNU parallel missing (Debian package parallel)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"

manifest() {  # out-folder
  cat <<EOF
out = "$1"
config = "$root/apps/configs/arm-ik.toml"
seeds = { from = 1, to = 3 }
set = ["run.iterations=6", "run.rollouts_per_iteration=12", "arm.joints=8", "policy.features=9"]
[axes]
"run.algorithm" = ["peppcer", "power"]
"policy.latent" = [2, 4]
EOF
}

echo "sweeps: GNU parallel"
manifest "$work/parallel" > "$work/parallel.toml"
n=$("$lsps" sweep "$work/parallel.toml" --count)
[ "$n" -eq 12 ] || { echo "sweeps: expected 12 runs, the manifest has $n" >&2; exit 1; }
start=$(date +%s.%N)
parallel --halt now,fail=1 -j 2 "$lsps" sweep "$work/parallel.toml" --index {} ::: $(seq 0 $((n - 1)))
end=$(date +%s.%N)
echo "sweeps: GNU parallel ran $n runs in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s (2 jobs)"
"$lsps" report --manifest "$work/parallel.toml"
/usr/bin/python3 tests/stages/check_report.py "$work/parallel.toml" "$work/parallel/report/report.csv"
# Re-running an index is a no-op (the run finished); a removed run is named by the report (exit 4).
"$lsps" sweep "$work/parallel.toml" --index 0 | grep -q "already finished"
mv "$work/parallel/latent-2_algorithm-power_seed-3" "$work/moved-away"
set +e
"$lsps" report --manifest "$work/parallel.toml" --out "$work/report-missing" 2> "$work/report-missing.err"
rc=$?
set -e
mv "$work/moved-away" "$work/parallel/latent-2_algorithm-power_seed-3"
[ "$rc" -eq 4 ] || { echo "sweeps: report with a missing run exited $rc, expected 4" >&2; exit 1; }
grep -q "latent-2_algorithm-power_seed-3 missing" "$work/report-missing.err"
grep -q "| latent-2_algorithm-power_seed-3 | missing |" "$work/report-missing/report.md"

echo "sweeps: Slurm (single node on localhost)"
for exe in munged slurmctld slurmd sbatch; do
  command -v "$exe" >/dev/null || [ -x "/usr/sbin/$exe" ] || { echo "sweeps: $exe missing (Debian slurm-wlm, munge)" >&2; exit 1; }
done
slurm="$work/slurm-conf"
mkdir -p "$slurm/state" "$slurm/spool" "$slurm/munge"
host=$(hostname -s)
cat > "$slurm/slurm.conf" <<EOF
ClusterName=lsps-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$slurm/state
SlurmdSpoolDir=$slurm/spool
SlurmctldPidFile=$slurm/slurmctld.pid
SlurmdPidFile=$slurm/slurmd.pid
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SlurmctldLogFile=$slurm/slurmctld.log
SlurmdLogFile=$slurm/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$slurm/slurm.conf"
# munge with a key of its own and its own socket, so that a munged already running is left alone.
dd if=/dev/urandom of="$slurm/munge/munge.key" bs=1 count=1024 status=none
chmod 0400 "$slurm/munge/munge.key"
sock="$slurm/munge/munge.socket"
/usr/sbin/munged --force --key-file="$slurm/munge/munge.key" --socket="$sock" \
  --pid-file="$slurm/munge/munged.pid" --log-file="$slurm/munge/munged.log" --seed-file="$slurm/munge/seed"
cat >> "$slurm/slurm.conf" <<EOF
AuthInfo=socket=$sock
EOF
cleanup() {
  for pid in "$slurm/slurmd.pid" "$slurm/slurmctld.pid" "$slurm/munge/munged.pid"; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
}
trap cleanup EXIT
/usr/sbin/slurmctld
/usr/sbin/slurmd
for _ in $(seq 1 30); do
  sinfo -h -o '%t' 2>/dev/null | grep -Eq '^(idle|mix|alloc)' && break
  sleep 1
done
sinfo -h -o '%t' | grep -Eq '^(idle|mix|alloc)' || {
  echo "sweeps: the Slurm node did not come up" >&2
  tail -20 "$slurm/slurmctld.log" "$slurm/slurmd.log" >&2
  exit 1
}
manifest "$work/slurm" > "$work/slurm.toml"
"$lsps" sweep "$work/slurm.toml" --slurm-script "$work/slurm-job.sh"
start=$(date +%s.%N)
sbatch --wait "$work/slurm-job.sh"
end=$(date +%s.%N)
echo "sweeps: Slurm ran $n runs in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s (a job array on one node of $(nproc) CPUs)"
"$lsps" report --manifest "$work/slurm.toml"
/usr/bin/python3 tests/stages/check_report.py "$work/slurm.toml" "$work/slurm/report/report.csv"
# The same manifest on two engines: the same runs, byte for byte.
for d in "$work"/parallel/*_seed-*; do
  cmp "$d/policy.lsps" "$work/slurm/$(basename "$d")/policy.lsps"
done
echo "sweeps: GNU parallel and Slurm gave byte-identical policies for all $n runs"
