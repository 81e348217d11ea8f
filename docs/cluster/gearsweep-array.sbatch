#!/bin/bash
# One shard of a sweep per array task. Submit from a directory with a logs/ folder:
#   mkdir -p logs && sbatch docs/cluster/gearsweep-array.sbatch
# Override the spec, the shard count or the result root with --export or the
# environment (sbatch passes it on):
#   SPEC=my.json SHARDS=8 MAP=$SCRATCH/my-map sbatch --array=0-7 docs/cluster/gearsweep-array.sbatch
# Rerun one task (after a cancel or a node failure); it resumes its shard:
#   sbatch --array=5 docs/cluster/gearsweep-array.sbatch
# Tested as written by scripts/slurm-e2e.sh on a real slurmctld/slurmd.
#SBATCH --job-name=gearsweep-map
#SBATCH --array=0-31                 # shards 0..31: keep SHARDS below equal to the count
#SBATCH --cpus-per-task=8
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --requeue                    # a pre-empted or requeued task restarts and resumes
#SBATCH --open-mode=append           # a restarted task appends to its log
#SBATCH --output=logs/%x-%A_%a.out
set -euo pipefail

SPEC=${SPEC:-configs/sweeps/spacing-x-tip-relief.json}
SHARDS=${SHARDS:-32}                 # the shard count is fixed here, not taken from the
                                     # array, so `--array=5` reruns shard 5 of 32
MAP=${MAP:-$SCRATCH/gearsweep/map}
BACKEND=${BACKEND:-auto}

export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "gearsweep-array: task $SLURM_ARRAY_TASK_ID (job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): shard $SLURM_ARRAY_TASK_ID/$SHARDS of $SPEC"
# --resume makes requeues and reruns safe (finished cases are skipped, a torn last
# line is dropped); plain progress lines every 60 s go to the log (no terminal here).
rc=0
gearsweep sweep "$SPEC" --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$MAP/shard-$SLURM_ARRAY_TASK_ID" \
  --resume --backend "$BACKEND" --progress-interval-s 60 || rc=$?
echo "gearsweep-array: gearsweep exited $rc"
# 0: every case ok; 1: the shard finished, some cases failed (their reasons are in
# results.jsonl; a retry would fail them again): both are a finished task (exit 0).
# Anything else (2: input error, a signal) fails the task with gearsweep's code.
[ "$rc" -le 1 ] || exit "$rc"
