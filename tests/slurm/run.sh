#!/usr/bin/env bash
# A real Slurm on this one machine learns an experiment as a job array of shards
# (`egc learn --run-index`) and merges it in a job that depends on the array; the result
# must be what one `egc learn` of all runs writes (docs/cluster.md). Then the same for an
# evolution (`egc evolve --run-index`).
#
# It installs Slurm and MUNGE where it can (Debian's slurm-wlm and munge, as root), and
# starts munged, slurmctld and slurmd for itself only: its own key, socket, ports,
# state and configuration in a temporary directory, no containers, no cgroups
# (proctrack/linuxproc, task/none). What it started it stops. Where Slurm cannot be
# had or started it says so and exits 0; once Slurm runs, any difference fails it.
#
# EGC names the binary [default: the test profile's build, as `cargo test` made it];
# RUNS and EVALUATIONS the experiment [default: 5 runs of 60 evaluations].
set -euo pipefail
cd "$(dirname "$0")/../.."

# A budget CI can afford; larger ones show what the array gains.
RUNS=${RUNS:-5}
EVALUATIONS=${EVALUATIONS:-60}
FILE=$PWD/examples/hop.egraph

skip() {
  echo "slurm test skipped: $*"
  echo "slurm: 0 passed, 0 failed, 1 skipped"
  exit 0
}

if [ -z "${EGC:-}" ]; then
  cargo build --quiet --profile test --bin egc
  EGC=$PWD/target/debug/egc
fi
[ "$(id -u)" = 0 ] || skip "installing and starting Slurm needs root"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
  ! command -v munged >/dev/null; then
  command -v apt-get >/dev/null || skip "no slurm-wlm or munge, and no apt-get to install them"
  echo "== installing slurm-wlm and munge"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurm-wlm munge >/dev/null) || skip "slurm-wlm and munge could not be installed"
fi

STATE=$(mktemp -d /tmp/egc-slurm.XXXXXX)
chmod 711 "$STATE"
PIDS=()
stop() {
  for pid in "${PIDS[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${PIDS[@]}"; do
    wait "$pid" 2>/dev/null || true
  done
  rm -rf "$STATE"
}
trap stop EXIT
logs() {
  for f in "$STATE"/*.log "$STATE"/*.stderr "$STATE"/*.out; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  return 0
}

fail() {
  echo "slurm test failed: $*"
  logs
  echo "slurm: 0 passed, 1 failed"
  exit 1
}

# MUNGE: a key of our own, a daemon on our own socket.
dd if=/dev/urandom of="$STATE/munge.key" bs=1024 count=1 status=none
chmod 400 "$STATE/munge.key"
munged --foreground --force --socket="$STATE/munge.socket" --key-file="$STATE/munge.key" \
  --log-file="$STATE/munged.log" --pid-file="$STATE/munged.pid" \
  --seed-file="$STATE/munged.seed" 2>"$STATE/munged.stderr" &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$STATE/munge.socket" ] && break; sleep 0.1; done
[ -S "$STATE/munge.socket" ] || { logs; skip "munged did not start"; }

# Slurm: this machine is the controller and the one node, with its real CPUs and memory.
HOST=$(hostname -s)
NODE=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*/NodeName=$HOST NodeAddr=127.0.0.1/")
export SLURM_CONF=$STATE/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=egc-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
$NODE State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "$STATE/ctld" "$STATE/spool"
slurmctld -D -i -f "$SLURM_CONF" 2>"$STATE/slurmctld.stderr" &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" 2>"$STATE/slurmd.stderr" &
PIDS+=($!)
up=
for _ in $(seq 120); do
  if [ "$(sinfo -h -o %T 2>/dev/null)" = idle ]; then up=1; break; fi
  sleep 0.5
done
[ -n "$up" ] || { logs; skip "slurmctld and slurmd did not bring the node up"; }
echo "== Slurm $(sinfo -V | cut -d' ' -f2) is up: $NODE"

# KIND (learn or evolve) of FILE with the budget BUDGET..., twice: in one process of
# all runs (the reference), and as a job array of one shard a run with a merge job that
# depends on it. Every file must be alike, and none more, but summary.json's wall time
# and thread count.
experiment() {
  local kind=$1 file=$2
  shift 2
  local budget=("$@") work=$STATE/$kind
  mkdir -p "$work"
  local t0 t1 t2 t3
  t0=$(date +%s.%N)
  "$EGC" "$kind" "$file" "${budget[@]}" --out "$work/single" --jobs 2 --quiet 2>"$STATE/$kind-single.log" ||
    fail "the single-process $kind failed"
  t1=$(date +%s.%N)
  cat >"$STATE/$kind.sbatch" <<JOB
#!/bin/bash
#SBATCH --job-name=egc-$kind-shards
#SBATCH --array=0-$((RUNS - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$STATE/$kind-shard-%a.out
exec "$EGC" $kind "$file" ${budget[*]} --run-index "\$SLURM_ARRAY_TASK_ID" \\
  --out "$work/sharded" --jobs 1 --quiet
JOB
  t2=$(date +%s.%N)
  local array merge state
  array=$(sbatch --parsable --chdir="$work" "$STATE/$kind.sbatch")
  merge=$(sbatch --parsable --chdir="$work" --job-name=egc-$kind-merge --dependency="afterok:$array" \
    --kill-on-invalid-dep=yes --output="$STATE/$kind-merge.out" --wrap="exec '$EGC' merge '$work/sharded'")
  for _ in $(seq 1200); do
    [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
    sleep 0.25
  done
  t3=$(date +%s.%N)
  [ -z "$(squeue -h -j "$array,$merge")" ] || fail "the $kind jobs did not end within 5 minutes"
  state=$(scontrol show job --oneliner "$merge" | grep -o 'JobState=[A-Z_]* .*ExitCode=[0-9:]*' || true)
  case $state in
  JobState=COMPLETED*ExitCode=0:0) ;;
  *) fail "the $kind merge job did not succeed: ${state:-unknown}" ;;
  esac
  diff -rq --exclude=summary.json "$work/single" "$work/sharded" || fail "the merged $kind results differ"
  local machine='^  "(wall_time_s|jobs)": '
  diff <(grep -Ev "$machine" "$work/single/summary.json") \
    <(grep -Ev "$machine" "$work/sharded/summary.json") || fail "the $kind summary.json differs"
  printf '%s: single process (2 threads): %.1f s; job array of %d shards + merge, submit to end: %.1f s\n' \
    "$kind" "$(awk "BEGIN { print $t1 - $t0 }")" "$RUNS" "$(awk "BEGIN { print $t3 - $t2 }")"
}

experiment learn "$FILE" --runs "$RUNS" --evaluations "$EVALUATIONS"
# An evolution's runs each tune the given graph and its mutated structures.
experiment evolve "$FILE" --runs "$RUNS" --evaluations "$((2 * EVALUATIONS))" --structures 2
echo "slurm: 2 passed, 0 failed"
