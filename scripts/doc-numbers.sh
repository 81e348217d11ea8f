#!/usr/bin/env bash
# Regenerates the doc numbers that come from the binary, between
# `<!-- BEGIN generated: NAME … -->` and `<!-- END generated: NAME -->` markers, each
# stamped with the date, the machine and its load:
#   - docs/shaft-modes.md `modes` (the mode table and the mesh-mode table: seconds;
#     tests/docs.rs also checks them against the binary on every test run);
#   - docs/sweeps.md `map-550` (the spacing × tip relief map at 550 rad/s: 25 full cases,
#     1.5–3 min on 2 cores; too long for the test suite, which checks only the stamp).
# Usage: scripts/doc-numbers.sh [modes|map-550|all]   (default all). Needs python3.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
cargo build --release -q
B=target/release/gearsweep
stamp="$(date -u +%Y-%m-%d), $(uname -m) $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# replace FILE NAME CONTENT_FILE: puts CONTENT_FILE between the markers of NAME.
replace() {
  python3 - "$1" "$2" "$3" "$stamp" <<'EOF'
import re, sys
path, name, content, stamp = sys.argv[1:5]
text = open(path).read()
body = open(content).read().rstrip("\n")
pat = re.compile(r"(<!-- BEGIN generated: %s[^>]*-->\n).*?(<!-- END generated: %s -->)" % (name, name), re.S)
if not pat.search(text):
    sys.exit(f"{path}: no markers for {name}")
head = f"<!-- BEGIN generated: {name} by scripts/doc-numbers.sh on {stamp} -->\n"
text = pat.sub(lambda m: head + body + "\n" + m.group(2), text)
open(path, "w").write(text)
EOF
}

if [ "$what" = modes ] || [ "$what" = all ]; then
  for s in 640 320; do
    $B modes configs/paper-spur.json --spacing-mm $s --count 120 --json >"$tmp/modes-$s.json"
  done
  python3 - "$tmp" >"$tmp/modes.md" <<'EOF'
import json, sys
d = sys.argv[1]
m = {s: json.load(open(f"{d}/modes-{s}.json")) for s in (640, 320)}
print("| # | 640 mm: f (Hz) | kind | mesh | pinion | 320 mm: f (Hz) | kind | mesh | pinion |")
print("|---|---|---|---|---|---|---|---|---|")
for i in range(15):
    row = [str(i + 1)]
    for s in (640, 320):
        x = m[s]["modes"][i]
        row += [f"{x['frequency_hz']:.2f}", x["kind"], f"{abs(x['mesh_energy_share']):.3f}", f"{x['shaft_energy_share']['pinion']:.2f}"]
    print("| " + " | ".join(row) + " |")
print()
print("Mesh-energy modes (share ≥ 0.1) and their tooth critical speeds ω₁ = 2πf/z₁:")
print()
print("| spacing | mode 1 | mode 2 | mode 3 |")
print("|---|---|---|---|")
for s in (640, 320):
    mesh = [x for x in m[s]["modes"] if x["mesh_energy_share"] >= 0.1]
    cells = [f"{x['frequency_hz']:.0f} Hz, share {x['mesh_energy_share']:.2f} → {c:.0f} rad/s"
             for x, c in zip(mesh, m[s]["tooth_critical_speeds_rad_s"])]
    print(f"| {s} mm | " + " | ".join(cells[:3]) + " |")
EOF
  replace docs/shaft-modes.md modes "$tmp/modes.md"
  echo "docs/shaft-modes.md: modes regenerated"
fi

if [ "$what" = map-550 ] || [ "$what" = all ]; then
  t0=$(date +%s)
  $B sweep configs/sweeps/spacing-x-relief-550.json --out "$tmp/map" --quiet || true
  wall=$(( $(date +%s) - t0 ))
  $B export "$tmp/map" --csv >/dev/null
  python3 - "$tmp/map/results.csv" "$wall" >"$tmp/map.md" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
sp = sorted({float(r["shafts.bearing_spacing_mm"]) for r in rows})
tr = sorted({float(r["gears.pinion.tip_relief.amplitude_um"]) for r in rows})
val = {(float(r["shafts.bearing_spacing_mm"]), float(r["gears.pinion.tip_relief.amplitude_um"])): r["dynamic_coefficient_max"] for r in rows}
best = max((float(v), k) for k, v in val.items() if v)[1]
print("| E_p (mm) \\ pinion tip relief (µm) | " + " | ".join(f"{t:g}" for t in tr) + " |")
print("|---" * (len(tr) + 1) + "|")
for s in sp:
    cells = []
    for t in tr:
        v = val.get((s, t), "")
        c = f"{float(v):.3f}" if v else "null"
        cells.append(f"**{c}**" if (s, t) == best else c)
    print(f"| {s:g} | " + " | ".join(cells) + " |")
print()
print(f"(25 full cases in {sys.argv[2]} s of wall time on the machine of the stamp.)")
# The numbers the prose below the table quotes, from the same run.
num = lambda k: {kk: float(v) for kk, v in k.items() if v}
dc = num(val)
dte = num({(float(r["shafts.bearing_spacing_mm"]), float(r["gears.pinion.tip_relief.amplitude_um"])): r["dte_rms_um"] for r in rows})
lo, hi = tr[0], tr[-1]
drop = [100 * (dc[(s, hi)] / dc[(s, lo)] - 1) for s in sp if (s, lo) in dc and (s, hi) in dc]
worst = max(sp, key=lambda s: sum(dc.get((s, t), 0) for t in tr))
others = [s for s in sp if s != worst]
excess = [100 * (dc[(worst, t)] / dc[(s, t)] - 1) for s in others for t in tr if (worst, t) in dc and (s, t) in dc]
dmin = min(dte, key=dte.get)
print()
print(f"From {lo:g} to {hi:g} µm of pinion tip relief the maximum dynamic coefficient changes by "
      f"{min(drop):+.1f} to {max(drop):+.1f} % per spacing; the worst spacing is {worst:g} mm, "
      f"{min(excess):+.1f} to {max(excess):+.1f} % against the other spacings at equal relief. "
      f"The DTE rms spans {100 * (max(dte.values()) / min(dte.values()) - 1):.1f} % over the map, "
      f"lowest at {dmin[1]:g} µm relief and {dmin[0]:g} mm.")
EOF
  replace docs/sweeps.md map-550 "$tmp/map.md"
  echo "docs/sweeps.md: map-550 regenerated"
fi
