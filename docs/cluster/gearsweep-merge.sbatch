#!/bin/bash
# Joins the shards once the array is done, then draws a map and writes the CSV:
#   sbatch --dependency=afterok:$ARRAY_JOB_ID docs/cluster/gearsweep-merge.sbatch
# (same MAP as the array; `afterany` instead when some tasks were cancelled and rerun
# as other jobs: merge itself refuses missing or duplicate cases and lists them).
# Tested as written by scripts/slurm-e2e.sh on a real slurmctld/slurmd.
#SBATCH --job-name=gearsweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G                     # merge, export and plot stream: memory does not grow with the cases
#SBATCH --time=01:00:00
#SBATCH --output=logs/%x-%j.out
set -euo pipefail

MAP=${MAP:-$SCRATCH/gearsweep/map}
echo "gearsweep-merge: $MAP/shard-* into $MAP/all"
rc=0
gearsweep merge "$MAP"/shard-* --out "$MAP/all" || rc=$?
# 1: merged, and some cases failed (listed in all/results.jsonl): still plot and export.
[ "$rc" -le 1 ] || exit "$rc"
gearsweep plot "$MAP/all" --x bearing_spacing_mm --y amplitude_um
gearsweep export "$MAP/all" --csv
echo "gearsweep-merge: done (merge exited $rc)"
exit "$rc"
