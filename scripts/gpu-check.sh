#!/usr/bin/env bash
# GPU check of gearsweep (issue 14), for a machine with a real GPU.
#
#   OUT=/some/dir scripts/gpu-check.sh [path/to/gearsweep]
#
# Takes a gearsweep binary built elsewhere (default: target/release/gearsweep, or
# $GEARSWEEP_BIN) and writes to $OUT:
#   adapters.json      the adapters wgpu finds (`gearsweep bench --adapters`)
#   bench.json         `gearsweep bench --backend all --json`: adapter, driver, fields/s,
#                      slices/s, case-steps/s at batch 1 … 65 536, per-submission stage
#                      timings (upload, encode+submit+wait, read-back, host CPU share)
#                      and bytes and stage times per case-step on the gpu rows
#   paper-case.json    one paper case on this CPU: set-up, stepping, the integrator's
#                      CPU share per case-step (the host cost behind the GPU)
#   films.json         `gearsweep bench --films`: fields/s of both film models on the
#                      CPU backend and of the 2-D film's kernel (twin, gpu) at batch
#                      1, 16, 256 (issue 29: its `gpu` rows are the figure to measure)
#   sweep-gpu/, sweep-cpu/  the 1 024-case design map (configs/sweeps/design-map-1024.json)
#                      at full length on each backend, with their results.jsonl
#   gpu-check.json     summary: wall times, cases ok/failed, exit codes, speed-up
# and the stderr of each step as *.log. Each step has a time cap so the whole check
# ends within 9 minutes; a capped step is reported (exit code 124), never hidden.
# Fails loudly (exit 3) when only a software adapter (lavapipe, llvmpipe, WARP) is
# found: no GPU figure can come from it.
#
# Plumbing test on a machine without a GPU (its figures mean nothing, and the summary
# says so): GPU_CHECK_ALLOW_SOFTWARE=1 GPU_CHECK_SPEC=small.json GPU_CHECK_MESH_PERIODS=2
# GPU_CHECK_BENCH_ARGS="--sizes 1 --sweep-cases 0 --min-time-s 0"
# GPU_CHECK_FILMS_ARGS="--sizes 1 --min-time-s 0".
set -uo pipefail

BIN=${1:-${GEARSWEEP_BIN:-target/release/gearsweep}}
: "${OUT:?set OUT to the directory that receives the JSON}"
HERE=$(cd "$(dirname "$0")/.." && pwd)
SPEC=${GPU_CHECK_SPEC:-$HERE/configs/sweeps/design-map-1024.json}
mkdir -p "$OUT"
if [ ! -x "$BIN" ]; then
    echo "gpu-check: no gearsweep binary at $BIN (pass its path or set GEARSWEEP_BIN)" >&2
    exit 2
fi
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", b - a }'; }

echo "gpu-check: $("$BIN" --version) on $(uname -n), $(nproc) cores, $(date -u +%FT%TZ)" >&2
"$BIN" bench --adapters > "$OUT/adapters.json" 2> "$OUT/adapters.log"
cat "$OUT/adapters.json" >&2
SOFTWARE_ONLY=false
if ! grep -q '"software": false' "$OUT/adapters.json"; then
    SOFTWARE_ONLY=true
fi
if $SOFTWARE_ONLY && [ "${GPU_CHECK_ALLOW_SOFTWARE:-0}" = 1 ]; then
    echo "gpu-check: only a software adapter: plumbing test, NO GPU FIGURES" >&2
elif $SOFTWARE_ONLY; then
    echo "gpu-check: FAILED: no hardware GPU adapter (only software adapters, or none): see $OUT/adapters.json" >&2
    exit 3
fi
# The gpu backend must pick the hardware adapter: name it.
ADAPTER=$(awk -v sw="$SOFTWARE_ONLY" '/"name":/ { n = $0 } /"software": false/ || sw == "true" && /"software"/ { print n; exit }' "$OUT/adapters.json" |
    sed 's/.*"name": "\(.*\)",*/\1/')
export GEARSWEEP_ADAPTER=${GEARSWEEP_ADAPTER:-$ADAPTER}
echo "gpu-check: adapter '$GEARSWEEP_ADAPTER'" >&2

t0=$(now)
# shellcheck disable=SC2086 # GPU_CHECK_BENCH_ARGS is a list of flags
timeout 100 "$BIN" bench --backend all --json ${GPU_CHECK_BENCH_ARGS:-} > "$OUT/bench.json" 2> "$OUT/bench.log"
bench_rc=$?
t1=$(now)
timeout 40 "$BIN" bench --paper-case 550 --json > "$OUT/paper-case.json" 2> "$OUT/paper-case.log"
case_rc=$?
# shellcheck disable=SC2086 # GPU_CHECK_FILMS_ARGS is a list of flags
timeout 45 "$BIN" bench --films --json ${GPU_CHECK_FILMS_ARGS:---sizes 1,16,256 --min-time-s 0.5} \
    > "$OUT/films.json" 2> "$OUT/films.log"
films_rc=$?

sweep() { # backend cap
    rm -rf "$OUT/sweep-$1"
    local s e rc
    s=$(now)
    # shellcheck disable=SC2046 # an optional flag pair
    timeout "$2" "$BIN" sweep "$SPEC" --out "$OUT/sweep-$1" --backend "$1" --batch-size 1024 --yes --quiet \
        $([ -n "${GPU_CHECK_MESH_PERIODS:-}" ] && echo --mesh-periods "$GPU_CHECK_MESH_PERIODS") \
        > "$OUT/sweep-$1.log" 2>&1
    rc=$?
    e=$(now)
    local ok failed
    ok=$(grep -c '"status":"ok"' "$OUT/sweep-$1/results.jsonl" 2> /dev/null || true)
    failed=$(grep -c '"status":"failed' "$OUT/sweep-$1/results.jsonl" 2> /dev/null || true)
    printf '{"backend": "%s", "exit_code": %d, "wall_s": %s, "cases_ok": %d, "cases_failed": %d, "time_cap_s": %d}' \
        "$1" "$rc" "$(elapsed "$s" "$e")" "${ok:-0}" "${failed:-0}" "$2"
}
gpu=$(sweep gpu 170)
cpu=$(sweep cpu 170)
# Per-stage timings of the gpu rows of bench.json (one object per batch size).
stages=$(awk '
    /^ *\{/ { row = ""; gpu = 0 }
    /"backend": "gpu"/ { gpu = 1 }
    /"(batch_size|upload_ms|dispatch_wait_ms|readback_ms|cpu_share_ms|upload_bytes_per_case_step|slice_upload_bytes_per_case_step|readback_bytes_per_case_step|case_step_upload_us|case_step_dispatch_wait_us|case_step_readback_us|case_step_cpu_share_us)":/ {
        line = $0; sub(/^ */, "", line); sub(/,$/, "", line); row = row (row == "" ? "" : ", ") line
    }
    /^ *\}/ { if (gpu && row != "") { out = out (out == "" ? "" : ",\n    ") "{" row "}" } gpu = 0 }
    END { print out }' "$OUT/bench.json" 2> /dev/null)
gpu_wall=$(echo "$gpu" | sed 's/.*"wall_s": \([0-9.]*\).*/\1/')
cpu_wall=$(echo "$cpu" | sed 's/.*"wall_s": \([0-9.]*\).*/\1/')
{
    echo "{"
    echo "  \"date\": \"$(date -u +%FT%TZ)\", \"host\": \"$(uname -n)\", \"cores\": $(nproc),"
    echo "  \"gearsweep\": \"$("$BIN" --version)\", \"adapter\": \"$GEARSWEEP_ADAPTER\", \"software_adapter_only\": $SOFTWARE_ONLY,"
    echo "  \"bench_exit_code\": $bench_rc, \"bench_wall_s\": $(elapsed "$t0" "$t1"), \"paper_case_exit_code\": $case_rc, \"films_exit_code\": $films_rc,"
    echo "  \"sweep_spec\": \"$(basename "$SPEC")\","
    echo "  \"gpu_stage_timings\": ["
    [ -n "$stages" ] && echo "    $stages"
    echo "  ],"
    echo "  \"sweep_gpu\": $gpu,"
    echo "  \"sweep_cpu\": $cpu,"
    echo "  \"gpu_speedup_over_all_core_cpu\": $(awk -v g="$gpu_wall" -v c="$cpu_wall" 'BEGIN { printf "%.2f", c / g }')"
    echo "}"
} > "$OUT/gpu-check.json"
cat "$OUT/gpu-check.json"
if [ "$bench_rc" -ne 0 ] || ! echo "$gpu$cpu" | grep -q '"exit_code": 0.*"exit_code": 0'; then
    echo "gpu-check: a step failed or hit its time cap (see $OUT/*.log)" >&2
    exit 1
fi
