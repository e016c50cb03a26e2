#!/usr/bin/env bash
# Run a small study through a real single-node SLURM on this machine and check that
# reports/top6.csv equals a local run's. Called by .ci/run after the unit tests.
# Installs slurm-wlm and munge from Debian's packages, starts munged, slurmctld and
# slurmd without systemd, and stops them (by pid file) however the run ends.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/.venv/bin"

skip() { echo "=== SLURM TEST SKIPPED: $* ==="; exit 0; }
[ "$(id -u)" = 0 ] || skip "not root, cannot install and start SLURM here"
command -v apt-get >/dev/null || skip "no apt-get on this machine"

echo "=== installing slurm-wlm and munge ==="
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
"$bin/python" -m pip install --quiet -e "$root[cluster]"

work="$(mktemp -d /tmp/psr-slurm.XXXXXX)"
state="$work/state"
mkdir -p "$state/ctld" "$state/d" "$state/log"
cleanup() {
  status=$?
  for pid in "$state/slurmd.pid" "$state/slurmctld.pid" /run/munge/munged.pid; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
  sleep 1
  if [ $status -ne 0 ]; then
    echo "--- slurmctld log ---"; tail -20 "$state/log/slurmctld.log" 2>/dev/null || true
    echo "--- slurmd log ---"; tail -20 "$state/log/slurmd.log" 2>/dev/null || true
  fi
  rm -rf "$work"
  exit $status
}
trap cleanup EXIT

echo "=== starting munged, slurmctld, slurmd ==="
mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
chmod 0400 /etc/munge/munge.key
[ -f /run/munge/munged.pid ] && kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
runuser -u munge -- /usr/sbin/munged --force

# squeue status checks need finished jobs kept at least 3x the first-check delay (5 s)
init_s=5
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=psrci
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=$((4 * init_s))
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=16000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld
slurmd -N localhost
for _ in $(seq 30); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo

echo "=== a small study: locally, then through SLURM ==="
cat > "$work/small.yaml" <<YAML
slider_grid: {heights: 60}
designs:
  arm_length: {start: 0.95, stop: 1.0, step: 0.05}
  platform_edge: {start: 1.1, stop: 1.15, step: 0.05}
ball_joint:
  mounting_angle_deg: {start: 28, stop: 32, step: 2}
YAML
for run in local slurm; do
  mkdir -p "$work/$run"
  cp "$root/Snakefile" "$root/config.yaml" "$work/$run/"
  cp -rL "$root/workflow" "$work/$run/"
done
(cd "$work/local" && "$bin/snakemake" reports/top6.csv -j2 --quiet rules --configfile ../small.yaml)
(cd "$work/slurm" && PATH="$bin:$PATH" timeout -s INT 900 "$bin/snakemake" reports/top6.csv --profile workflow/profiles/slurm --jobs 4 \
    --slurm-status-command squeue --slurm-init-seconds-before-status-checks "$init_s" --slurm-no-account \
    --default-resources slurm_partition=debug runtime=10 mem_mb=1000 --configfile ../small.yaml)
echo "=== SLURM jobs seen by slurmctld ==="
grep -E "_job_complete|sched: Allocate" "$state/log/slurmctld.log" | tail -10 || true

"$bin/python" - "$work/local/reports/top6.csv" "$work/slurm/reports/top6.csv" <<'PY'
import sys

import numpy as np
import pandas as pd

local, slurm = (pd.read_csv(p) for p in sys.argv[1:])
same_keys = local[["table", "rank", "l", "d"]].equals(slurm[["table", "rank", "l", "d"]])
close = np.allclose(local["area_deg2"], slurm["area_deg2"], rtol=1e-12, atol=0) and \
    np.allclose(local["gamma_deg"], slurm["gamma_deg"], equal_nan=True)
print(slurm.to_string(index=False))
if not (same_keys and close and len(local) > 0):
    sys.exit("SLURM run's reports/top6.csv differs from the local run's")
print(f"SLURM check: reports/top6.csv equals the local run's ({len(local)} rows)")
PY
