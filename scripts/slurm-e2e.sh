#!/usr/bin/env bash
# End-to-end test of the documented Slurm job scripts on a real scheduler:
# docs/cluster/gearsweep-array.sbatch and docs/cluster/gearsweep-merge.sbatch, as
# written, on a single-node cluster (this machine) that the script sets up and tears
# down itself (munged, slurmctld, slurmd; stopped by a trap on success or failure).
#
# 1. installs slurm-wlm and munge when missing (apt-get, as root);
# 2. runs configs/sweeps/cluster-e2e.json (36 cases) unsharded: the reference;
# 3. submits the array (4 shards), requeues task 1 while it runs (`scontrol requeue`,
#    the pre-emption path), cancels task 2 mid-run and resubmits it alone
#    (`sbatch --array=2`, which resumes its shard), then the merge job depending on both;
# 4. checks: every case exactly once, values identical to the reference, the exit
#    codes and states Slurm recorded, the logs where the scripts put them.
#
# Skips (exit 0, with the reason) where Slurm cannot be installed or started (not
# root, no apt-get); GEARSWEEP_REQUIRE_SLURM=1 makes that a failure.
# Usage: scripts/slurm-e2e.sh   (builds target/release/gearsweep when missing)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SPEC=$ROOT/configs/sweeps/cluster-e2e.json
SHARDS=4
T0=$(date +%s)

say() { echo "== slurm-e2e [$(($(date +%s) - T0)) s]: $*"; }
skip() {
  if [ "${GEARSWEEP_REQUIRE_SLURM:-0}" = 1 ]; then
    echo "== slurm-e2e: FAILED: $*" >&2
    exit 1
  fi
  echo "== slurm-e2e: skipped: $*"
  exit 0
}
fail() {
  echo "== slurm-e2e: FAILED: $*" >&2
  exit 1
}

# ---------------------------------------------------------------- packages
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
    skip "slurm-wlm/munge are not installed and cannot be (needs root and apt-get)"
  fi
  say "installing slurm-wlm and munge (apt-get)"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
[ "$(id -u)" = 0 ] || skip "slurmd must run as root to start jobs"

BIN=$ROOT/target/release
if [ ! -x "$BIN/gearsweep" ]; then
  say "building target/release/gearsweep"
  (cd "$ROOT" && cargo build --release --bin gearsweep)
fi
export PATH=$BIN:$PATH

# ---------------------------------------------------------------- cluster
WORK=$(mktemp -d /tmp/gearsweep-slurm-e2e.XXXXXX)
chmod 711 "$WORK"
PIDS=()
cleanup() {
  local rc=$?
  # Stop what this script started, by pid, newest first (slurmd kills its jobs' steps).
  for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do
    local f=${PIDS[k]}
    if [ -s "$f" ]; then
      local pid
      pid=$(cat "$f")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  if [ "$rc" != 0 ]; then
    echo "== slurm-e2e: failed (rc $rc); daemon logs:" >&2
    tail -n 30 "$WORK"/*.log >&2 2>/dev/null || true
    tail -n 30 "$WORK"/submit/logs/* >&2 2>/dev/null || true
    echo "== slurm-e2e: everything is kept in $WORK" >&2
  else
    rm -rf "$WORK"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

say "munged with a private key and socket in $WORK"
mkdir -p "$WORK/munge"
chmod 711 "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
PIDS+=("$WORK/munge/munged.pid")
munged --force --socket="$WORK/munge/munge.socket" --key-file="$WORK/munge/munge.key" \
  --log-file="$WORK/munged.log" --pid-file="$WORK/munge/munged.pid" --seed-file="$WORK/munge/munged.seed"

CPUS=$(nproc)
MEM_MB=$(awk '/MemTotal/ { print int($2 / 1024) - 512 }' /proc/meminfo)
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/submit/logs"
export SLURM_CONF=$WORK/slurm.conf
# Plugins that need neither systemd nor a writable cgroup hierarchy (a container-like
# CI sandbox has neither): proctrack/linuxproc finds a job's processes through
# /proc parentage (proctrack/cgroup would need cgroupfs), task/none binds nothing
# (task/affinity and task/cgroup need cpusets), jobacct_gather/none and no
# accounting database (states and exit codes are read from slurmctld, kept in
# memory for MinJobAge). select/cons_tres with CR_Core_Memory lets several 1-CPU
# tasks share the node, as array tasks share a real node. The partition pre-empts by
# requeue, which `scontrol requeue` exercises.
cat >"$SLURM_CONF" <<EOF
ClusterName=gearsweep-e2e
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$WORK/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool/%n
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldPort=${GEARSWEEP_SLURMCTLD_PORT:-6817}
SlurmdPort=${GEARSWEEP_SLURMD_PORT:-6818}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
PreemptType=preempt/partition_prio
PreemptMode=REQUEUE
ReturnToService=2
MinJobAge=600
KillWait=5
InactiveLimit=0
SchedulerParameters=sched_interval=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=batch Nodes=localhost Default=YES MaxTime=INFINITE State=UP PreemptMode=REQUEUE OverSubscribe=NO
EOF

say "slurmctld and slurmd ($CPUS CPUs, $MEM_MB MB, proctrack/linuxproc, task/none)"
PIDS+=("$WORK/slurmctld.pid")
slurmctld -i
PIDS+=("$WORK/slurmd.pid")
slurmd -N localhost
for _ in $(seq 60); do
  state=$(sinfo -h -n localhost -o %t 2>/dev/null || true)
  case $state in idle*|mix*|alloc*) break ;; esac
  sleep 1
done
case $state in idle*|mix*|alloc*) ;; *) fail "the node did not come up (state '$state')" ;; esac
say "node localhost is $state"

# ---------------------------------------------------------------- reference
say "reference: $(basename "$SPEC") unsharded on this machine"
gearsweep sweep "$SPEC" --out "$WORK/reference" --backend cpu --quiet

# ---------------------------------------------------------------- the array
cd "$WORK/submit"
export SPEC SHARDS MAP=$WORK/map BACKEND=cpu
ARRAY_SCRIPT=$ROOT/docs/cluster/gearsweep-array.sbatch
MERGE_SCRIPT=$ROOT/docs/cluster/gearsweep-merge.sbatch
# The documented script as written; only the sizes are this machine's.
SIZE=(--cpus-per-task=1 --mem=512M)
A=$(sbatch --parsable --array=0-$((SHARDS - 1)) "${SIZE[@]}" "$ARRAY_SCRIPT")
say "submitted array job $A (tasks 0-$((SHARDS - 1)))"

lines() { [ -f "$MAP/shard-$1/results.jsonl" ] && wc -l <"$MAP/shard-$1/results.jsonl" || echo 0; }
task_state() { scontrol -o show job "${A}_$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }
wait_running_with_lines() {
  for _ in $(seq 600); do
    if [ "$(task_state "$1")" = RUNNING ] && [ "$(lines "$1")" -ge 1 ]; then return 0; fi
    sleep 0.2
  done
  fail "task $1 never ran (state $(task_state "$1"))"
}

wait_running_with_lines 1
n1=$(lines 1)
scontrol requeue "${A}_1"
# Slurm holds a requeued batch job back for about two minutes (its begin time);
# an administrator may release it at once, which keeps this test short.
for _ in $(seq 50); do [ "$(task_state 1)" = PENDING ] && break; sleep 0.2; done
scontrol update JobId="${A}_1" StartTime=now
say "requeued task 1 while running ($n1 cases on disk): the pre-emption path"

wait_running_with_lines 2
n2=$(lines 2)
scancel "${A}_2"
say "cancelled task 2 mid-run ($n2 cases on disk)"
for _ in $(seq 100); do [ "$(task_state 2)" = CANCELLED ] && break; sleep 0.2; done
B=$(sbatch --parsable --array=2 "${SIZE[@]}" "$ARRAY_SCRIPT")
say "resubmitted task 2 alone as job $B (it resumes shard 2/$SHARDS)"

M=$(sbatch --parsable --dependency="afterany:$A,afterok:$B" --cpus-per-task=1 --mem=512M "$MERGE_SCRIPT")
say "submitted merge job $M (after $A and $B)"

for _ in $(seq 900); do
  st=$(scontrol -o show job "$M" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
  case $st in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY) break ;; esac
  sleep 0.2
done
say "merge job $M ended: $st"

# ---------------------------------------------------------------- checks
job_field() { scontrol -o show job "$1" | grep -o "$2=[^ ]*" | head -1 | cut -d= -f2; }
for t in 0 1 3; do
  [ "$(job_field "${A}_$t" JobState)" = COMPLETED ] || fail "task $t: $(job_field "${A}_$t" JobState)"
  [ "$(job_field "${A}_$t" ExitCode)" = 0:0 ] || fail "task $t exit code $(job_field "${A}_$t" ExitCode)"
done
[ "$(job_field "${A}_1" Restarts)" -ge 1 ] || fail "task 1 was not restarted by the requeue"
[ "$(job_field "${A}_2" JobState)" = CANCELLED ] || fail "task 2: $(job_field "${A}_2" JobState), not CANCELLED"
[ "$(job_field "${B}_2" JobState)" = COMPLETED ] || fail "rerun of task 2: $(job_field "${B}_2" JobState)"
[ "$(job_field "$M" JobState)" = COMPLETED ] || fail "merge job: $(job_field "$M" JobState)"
[ "$(job_field "$M" ExitCode)" = 0:0 ] || fail "merge job exit code $(job_field "$M" ExitCode)"
say "states and exit codes: tasks 0,1,3 COMPLETED 0:0 (task 1 restarted), task 2 CANCELLED, its rerun and the merge COMPLETED 0:0"

for f in "logs/gearsweep-map-${A}_0.out" "logs/gearsweep-map-${A}_1.out" "logs/gearsweep-map-${A}_3.out" \
  "logs/gearsweep-map-${B}_2.out" "logs/gearsweep-merge-$M.out"; do
  [ -s "$f" ] || fail "no log $f"
done
grep -q "restart 1" "logs/gearsweep-map-${A}_1.out" || fail "task 1's log does not show its restart"
grep -q "already done" "logs/gearsweep-map-${A}_1.out" || fail "task 1's log does not show a resume"
grep -q "already done" "logs/gearsweep-map-${B}_2.out" || fail "rerun of task 2 did not resume"
grep -q "gearsweep-merge: done (merge exited 0)" "logs/gearsweep-merge-$M.out" || fail "merge log incomplete"
[ -s "$MAP/all/results.csv" ] || fail "no CSV export"
ls "$MAP"/all/maps/*.png >/dev/null || fail "no map drawn"
say "logs in submit/logs/ as the scripts say; CSV and map written"

# Every case exactly once, and the same values as the reference (wall times and the
# thread count in the backend name aside).
python3 - "$WORK/reference/results.jsonl" "$MAP/all/results.jsonl" <<'PY'
import json, sys
def cases(path):
    out = {}
    for n, line in enumerate(open(path), 1):
        v = json.loads(line)
        v.pop("wall_time_s"); v.pop("backend")
        if isinstance(v.get("outputs"), dict):
            v["outputs"].pop("wall_time_s", None)
        assert v["index"] not in out, f"{path}:{n}: case {v['case_id']} twice"
        out[v["index"]] = v
    return out
ref, got = cases(sys.argv[1]), cases(sys.argv[2])
assert sorted(got) == list(range(36)), f"merged cases {sorted(got)}"
diff = [i for i in ref if ref[i] != got[i]]
assert not diff, f"cases differ from the unsharded run: {diff}"
print(f"== slurm-e2e: {len(got)} cases, each once, identical to the unsharded run")
PY
say "passed (requeued 1 task, cancelled and resubmitted 1, 0 cases lost)"
