#!/usr/bin/env bash
# Measures the CPU targets of issue 14 in about 3 minutes on the 2-core machine:
#   scripts/perf-targets.sh [path/to/gearsweep]   (default target/release/gearsweep)
# 1. one paper case on one core (taskset -c 1): set-up cold / warm, stepping per
#    case-step, the integrator's CPU share per case-step (bench --paper-case, CPU time);
# 2. the 66-speed spur sweep (50–700 rad/s step 10, full length, all cores, no plots):
#    wall time;
# 3. host memory per case in flight: the peak RSS (/usr/bin/time -v) of a short sweep
#    (66 cases, 2 mesh periods) at --batch-size 8 and 64, their slope per case, next to
#    the dry run's estimate for the same two batch sizes.
# Prints the machine load (uptime) first and last: a shared machine inflates wall times.
set -euo pipefail
BIN=${1:-target/release/gearsweep}
HERE=$(cd "$(dirname "$0")/.." && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
echo "load before: $(uptime)"
echo "== 1. paper case at 550 rad/s, one core"
taskset -c 1 "$BIN" bench --paper-case 550 --json
echo "== 2. 66-speed spur sweep, full length, $(nproc) cores"
s=$(date +%s.%N)
"$BIN" speed-sweep --out "$TMP/speed" --no-plots > /dev/null
e=$(date +%s.%N)
awk -v a="$s" -v b="$e" 'BEGIN { printf "speed_sweep_wall_s %.1f\n", b - a }'
echo "== 3. host memory per case in flight"
SPEC=$HERE/configs/sweeps/paper-fig4.json
declare -A peak
for b in 8 64; do
    /usr/bin/time -v "$BIN" sweep "$SPEC" --out "$TMP/mem-$b" --shard 0/2 --mesh-periods 2 --batch-size "$b" \
        --backend cpu --quiet 2> "$TMP/time-$b" > /dev/null || true
    peak[$b]=$(awk '/Maximum resident/ { print $NF }' "$TMP/time-$b")
    echo "batch $b: peak RSS ${peak[$b]} kB"
    "$BIN" sweep "$SPEC" --out "$TMP/dry-$b" --shard 0/2 --mesh-periods 2 --batch-size "$b" --backend cpu --dry-run |
        grep memory
done
awk -v a="${peak[8]}" -v b="${peak[64]}" 'BEGIN { printf "memory_per_case_mib %.3f (slope of the peaks, 8 → 64)\n", (b - a) / 56 / 1024 }'
echo "load after: $(uptime)"
