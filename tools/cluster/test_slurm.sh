#!/usr/bin/env bash
# End-to-end test of labelling on a real one-node Slurm cluster (Debian's slurm-wlm and munge, installed
# when missing). It starts munged, slurmctld and slurmd on this machine with a configuration of its own,
# labels the `small` preset in 4 array shards plus a merge job, and compares labels.safetensors byte for
# byte with a single-process `mpao label`. Then it runs the array again, requeues one shard mid-run (as
# preemption does) and cancels another mid-run (scancel) and resubmits it, and compares again. Every
# daemon it started is stopped by pid on exit. Needs root (the daemons run as root here).
#   tools/cluster/test_slurm.sh [path/to/mpao]      (default: target/release/mpao)
set -euo pipefail
here=$(dirname "$(realpath "$0")")
mpao=${1:-target/release/mpao}
[ -x "$mpao" ] || { echo "test_slurm: $mpao is not an executable (build it: cargo build --release -p mpao-cli)" >&2; exit 2; }
mpao=$(realpath "$mpao")
if [ "$(id -u)" -ne 0 ]; then
  echo "test_slurm: FAILED: needs root (it installs packages and runs slurmctld, slurmd and munged as root)" >&2
  exit 1
fi
start=$(date +%s)
log() { printf '[slurm-test %3ds] %s\n' "$(( $(date +%s) - start ))" "$*"; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  if ! { timeout 120 apt-get update -qq && timeout 180 apt-get install -y -qq slurm-wlm munge >/dev/null; }; then
    echo "test_slurm: FAILED: could not install slurm-wlm and munge with apt-get" >&2
    exit 1
  fi
fi

work=$(mktemp -d /tmp/mpao-slurm.XXXXXX)
pids=()
cleanup() {
  # Jobs first, so that no job step outlives the daemons; then the daemons, by pid; then the files.
  if [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --full "--user=$(id -un)" 2>/dev/null || true
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for pid in $(pgrep -f "slurmstepd" 2>/dev/null); do
    if { tr '\0' ' ' < "/proc/$pid/environ"; } 2>/dev/null | grep -q "SLURM_CONF=$work/"; then kill -9 "$pid" 2>/dev/null || true; fi
  done
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  pkill -9 -f "$work" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work"/{munge,state,spool,logs,jobs}
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --foreground --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/logs/munged.log" \
  --seed-file="$work/munge/munged.seed" >/dev/null 2>&1 &
pids+=($!)
port=$(( 20000 + RANDOM % 20000 ))
cat > "$work/slurm.conf" <<CONF
ClusterName=mpaotest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket,cred_expire=10
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/logs/slurmctld.log
SlurmdLogFile=$work/logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "test_slurm: FAILED: munged did not start" >&2; cat "$work/logs/munged.log" >&2 || true; exit 1; }
slurmctld -D -i -f "$SLURM_CONF" >"$work/logs/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/logs/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
if [ "$state" != idle ]; then
  echo "test_slurm: FAILED: the node is not idle (state: ${state:-none})" >&2
  tail -20 "$work"/logs/*.log "$work"/logs/*.out >&2 || true
  exit 1
fi
log "cluster up: node $host, $cpus CPUs, daemons ${pids[*]}"

world="$work/world"
"$mpao" world generate --preset small --seed 0 --out "$world" 2>"$work/logs/setup.log"
"$mpao" theta select --world "$world" >/dev/null 2>>"$work/logs/setup.log" || { cat "$work/logs/setup.log" >&2; exit 1; }
log "reference: single-process mpao label"
"$mpao" label --world "$world" --out "$work/reference" 2>>"$work/logs/setup.log" || { cat "$work/logs/setup.log" >&2; exit 1; }
"$mpao" label merge --out "$work/reference" 2>>"$work/logs/setup.log"

# Waits until job $1 (and its array tasks) left the queue, at most $2 seconds; fails unless every one
# of them COMPLETED.
wait_done() {
  local job=$1 limit=$2 t0
  t0=$(date +%s)
  while [ -n "$(squeue -h -j "$job" 2>/dev/null)" ]; do
    if [ $(( $(date +%s) - t0 )) -gt "$limit" ]; then
      echo "test_slurm: FAILED: job $job still queued after ${limit}s" >&2
      squeue >&2; exit 1
    fi
    sleep 0.5
  done
  local states
  states=$(scontrol -o show job "$job" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c)
  log "job $job: $(echo $states)"
  if echo "$states" | grep -v -q 'JobState=COMPLETED'; then
    echo "test_slurm: FAILED: job $job did not complete" >&2; exit 1
  fi
}

same() {  # $1: labels to check, $2: the reference (default: the single-process run)
  local reference=${2:-$work/reference}
  if cmp -s "$reference/labels.safetensors" "$1/labels.safetensors"; then
    log "labels.safetensors byte-identical to the single-process run ($(stat -c %s "$1/labels.safetensors") bytes)"
  else
    echo "test_slurm: FAILED: $1/labels.safetensors differs from $reference's" >&2; exit 1
  fi
}

cd "$work/jobs"
log "run 1: array of 4 shards, then the merge (afterok)"
ids=$("$here/submit_label.sh" "$mpao" "$world" "$work/run1" 4)
array=$(echo "$ids" | awk '$1 == "array" {print $2}')
merge=$(echo "$ids" | awk '$1 == "merge" {print $2}')
log "array $array, merge $merge"
wait_done "$array" 120
wait_done "$merge" 60
same "$work/run1"

log "run 2: an array labelling the slow way (--no-early-rejection, so a shard can be caught mid-run), one shard requeued and one cancelled mid-run"
export MPAO_LABEL_ARGS=--no-early-rejection
"$mpao" label --world "$world" --out "$work/reference_slow" $MPAO_LABEL_ARGS 2>/dev/null
"$mpao" label merge --out "$work/reference_slow" 2>/dev/null
out2="$work/run2"
ids=$("$here/submit_label.sh" "$mpao" "$world" "$out2" 4)
array=$(echo "$ids" | awk '$1 == "array" {print $2}')
merge=$(echo "$ids" | awk '$1 == "merge" {print $2}')
# Objects of the small world in each shard: index modulo 4.
objects=$("$mpao" world stats "$world" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["total"]["objects"])')
in_shard() { echo $(( (objects - $1 + 3) / 4 )); }
done_in_shard() {  # objects of shard $1 written so far
  python3 - "$out2" "$1" <<'PY'
import json, os, sys
out, shard = sys.argv[1], int(sys.argv[2])
names = json.load(open(os.path.join(out, "manifest.json")))["objects"] if os.path.exists(os.path.join(out, "manifest.json")) else []
print(sum(1 for k, n in enumerate(names) if k % 4 == shard and os.path.exists(os.path.join(out, "objects", n + ".safetensors"))))
PY
}
mid_run() {  # waits until shard $1 is running with some but not all of its objects written
  local t0; t0=$(date +%s)
  while :; do
    local n; n=$(done_in_shard "$1")
    if [ "$n" -ge 1 ] && [ "$n" -lt "$(in_shard "$1")" ]; then echo "$n"; return; fi
    if [ "$n" -ge "$(in_shard "$1")" ] || [ $(( $(date +%s) - t0 )) -gt 120 ]; then
      echo "test_slurm: FAILED: shard $1 was never caught mid-run ($n of $(in_shard "$1") written)" >&2; exit 1
    fi
    sleep 0.05
  done
}
n=$(mid_run 1)
scontrol requeue "${array}_1"
log "requeued shard 1 mid-run ($n of $(in_shard 1) objects written): its rerun resumes"
n=$(mid_run 2)
scancel "${array}_2"
log "cancelled shard 2 mid-run ($n of $(in_shard 2) objects written)"
# The merge waits on a cancelled shard forever (DependencyNeverSatisfied): cancel it, resubmit shard 2
# as an array of one task, wait for it and for the requeued shard (Slurm holds a requeued job for the
# credential lifetime, cred_expire=10 s here), then merge.
scancel "$merge"
redo=$(MPAO_SHARDS=4 MPAO="$mpao" WORLD="$world" OUT="$out2" sbatch --parsable --export=ALL --array=2 "$here/label_array.sbatch")
log "resubmitted shard 2 as job $redo"
t0=$(date +%s)
while [ -n "$(squeue -h -j "$array" 2>/dev/null)" ]; do
  [ $(( $(date +%s) - t0 )) -le 180 ] || { echo "test_slurm: FAILED: array $array still queued" >&2; squeue >&2; exit 1; }
  sleep 0.5
done
for task in 0 1 2 3; do
  state=$(scontrol -o show job "${array}_$task" | grep -o 'JobState=[A-Z_]*' | head -1)
  restarts=$(scontrol -o show job "${array}_$task" | grep -o 'Restarts=[0-9]*' | head -1)
  log "shard $task: $state $restarts"
  case "$task:$state:$restarts" in
    1:JobState=COMPLETED:Restarts=1 | [03]:JobState=COMPLETED:* | 2:JobState=CANCELLED:*) ;;
    *) echo "test_slurm: FAILED: shard $task ended $state $restarts" >&2; exit 1 ;;
  esac
done
wait_done "$redo" 120
merge=$(MPAO="$mpao" OUT="$out2" sbatch --parsable --export=ALL "$here/merge.sbatch")
log "merge $merge"
wait_done "$merge" 60
same "$out2" "$work/reference_slow"
if ls "$out2"/objects/*.tmp >/dev/null 2>&1; then
  log "temporaries left by the killed tasks: $(ls "$out2"/objects/*.tmp | wc -l) (cleared by a later run after ten minutes)"
fi
log "PASSED in $(( $(date +%s) - start )) s"
