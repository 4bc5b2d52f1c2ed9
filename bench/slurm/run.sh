#!/usr/bin/env bash
# The Slurm recipe of docs/clusters.md, run for real on this one machine: installs Debian's
# slurm-wlm and munge when missing, configures a single-node cluster (this host, its CPUs),
# starts munged, slurmctld and slurmd, submits docs/slurm/suite-array.sbatch as an 8-task
# array over the tabletop suite and docs/slurm/merge.sbatch with a dependency on it, waits,
# and checks the merge against a single-machine run of the same suite, run for run (the same
# ids, outcomes, plan lengths and plan digests; times differ). Needs root (apt, daemons).
#
#   bench/slurm/run.sh [SEEDS]      # default 1 seed; WORK=/tmp/migu-slurm
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
seeds=${1:-1}
work=${WORK:-/tmp/migu-slurm}
suite="$root/domains/tabletop/scenes"
host=$(hostname -s)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
(cd "$root" && cargo build --release -q)
export MIGU="$root/target/release/migu"

# munge: a key, and the daemon.
[[ -s /etc/munge/munge.key ]] || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
mkdir -p /run/munge && chown munge:munge /run/munge
pgrep -x munged >/dev/null || su -s /bin/sh munge -c /usr/sbin/munged

# Slurm: one node, this host, every CPU; state under $work.
rm -rf "$work" && mkdir -p "$work"/{spool,state,results} && chown -R slurm:slurm "$work"/spool "$work"/state
cpus=$(nproc)
memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=migu-bench
SlurmctldHost=$host
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
pkill -x slurmctld 2>/dev/null || true
pkill -x slurmd 2>/dev/null || true
sleep 1
slurmctld -i
slurmd
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo

cd "$work"
start=$(date +%s.%N)
array=$(sbatch --parsable --array=1-8 "$root/docs/slurm/suite-array.sbatch" "$suite" "$work/results" --seeds "$seeds")
merge=$(sbatch --parsable --dependency="afterok:$array" "$root/docs/slurm/merge.sbatch" "$work/results" "$work/merged.json" "$work/report.html")
echo "submitted array $array (8 tasks) and merge $merge (afterok:$array)"
while squeue -h -j "$array,$merge" 2>/dev/null | grep -q .; do sleep 2; done
end=$(date +%s.%N)
state=$(sacct -n -X -j "$merge" -o State 2>/dev/null | head -1 | tr -d ' ' || true)
[[ -s "$work/merged.json" ]] || { echo "the merge wrote nothing (state: ${state:-unknown}); see $work/migu-merge-$merge.out" >&2; cat "$work"/migu-merge-*.out >&2 || true; exit 1; }
echo "array and merge done in $(echo "$end - $start" | bc) s"
for k in $(seq 8); do printf 'shard %s: %s runs\n' "$k" "$(ls "$work/results/shard-$k" | grep -vc manifest.json)"; done

"$MIGU" suite "$suite" --seeds "$seeds" --jobs "$cpus" --json > "$work/single.json" || true
python3 - "$work/single.json" "$work/merged.json" <<'PY'
import json, sys
def runs(path):
    out = {}
    for r in json.load(open(path))["runs"]:
        r = dict(r); r.pop("seconds")
        out[r["id"]] = r
    return out
single, merged = runs(sys.argv[1]), runs(sys.argv[2])
same = [i for i in single if merged.get(i) == single[i]]
print(f"single machine: {len(single)} runs; merged shards: {len(merged)} runs; equal run for run: {len(same)}")
differ = sorted(set(single) ^ set(merged)) + [i for i in single if i in merged and merged[i] != single[i]]
if differ:
    print("differ:", differ[:10]); sys.exit(1)
PY
"$MIGU" suite merge "$work"/results/shard-* | tail -n +1
