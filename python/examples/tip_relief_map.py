"""Tip relief × bearing spacing design map of the paper's spur rig.

A 2-D sweep of the pinion tip relief amplitude (µm) × the bearing spacing E_p (mm)
at a few pinion speeds (rad/s), run by gearsweep's sweep runner (resumable: run it
again after a Ctrl-C and it continues), then a pandas pivot of the worst dynamic
coefficient over the speeds, and a heat map when matplotlib is installed.

    python python/examples/tip_relief_map.py --out tip-relief-map
    python python/examples/tip_relief_map.py --amplitudes 0,20 --spacings 320,640 --speeds 300 --quick

Writes OUT/results.jsonl (the sweep), OUT/pivot.csv and OUT/tip_relief_map.png.
"""

import argparse
from pathlib import Path

import gearsweep as gs


def numbers(text):
    return [float(x) for x in text.split(",") if x.strip()]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="tip-relief-map", help="result directory")
    ap.add_argument("--amplitudes", default="0,10,20,30,40", help="pinion tip relief amplitudes (µm)")
    ap.add_argument("--spacings", default="320,400,480,560,640", help="bearing spacings E_p (mm)")
    ap.add_argument("--speeds", default="200,400,600", help="pinion speeds (rad/s)")
    ap.add_argument("--backend", default="auto", help="cpu, gpu or auto")
    ap.add_argument("--quick", action="store_true",
                    help="30 mesh periods of 16 steps (28 in the output window, so that every gauge's "
                         "tooth meshes), 3 elements per span: seconds, for a smoke test")
    a = ap.parse_args()

    rig = gs.load_config()  # the paper's spur rig (configs/paper-spur.json)
    spec = {
        "name": "tip-relief-map",
        "base": {"inline": rig.to_dict()},
        "axes": [
            {"path": "gears.pinion.tip_relief.amplitude_um", "values": numbers(a.amplitudes)},
            {"path": "shafts.bearing_spacing_mm", "values": numbers(a.spacings)},
            {"path": "operating.speed_rad_s", "values": numbers(a.speeds)},
        ],
        "design": {"type": "grid"},
    }
    if a.quick:
        spec["set"] = {"simulation.mesh_periods": 30, "simulation.output_periods": 28,
                       "simulation.steps_per_mesh_period": 16, "shafts.elements_per_span": 3}
    out = Path(a.out)
    df = gs.sweep(spec, out=out, backend=a.backend, progress=not a.quick)
    ok = df[df["status"] == "ok"]
    print(f"{len(df)} cases, {len(df) - len(ok)} failed, results in {out}")

    # Worst dynamic coefficient over the speeds, per relief amplitude and spacing.
    pivot = ok.pivot_table(index="gears.pinion.tip_relief.amplitude_um", columns="shafts.bearing_spacing_mm",
                           values="dynamic_coefficient_max", aggfunc="max")
    pivot = pivot.astype(float)
    pivot.to_csv(out / "pivot.csv")
    print(pivot.round(3).to_string())

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no heat map (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.imshow(pivot.to_numpy(), origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(pivot.columns)), [f"{x:g}" for x in pivot.columns])
    ax.set_yticks(range(len(pivot.index)), [f"{y:g}" for y in pivot.index])
    ax.set_xlabel("bearing spacing E_p (mm)")
    ax.set_ylabel("pinion tip relief amplitude (µm)")
    quick = " (--quick: short runs)" if a.quick else ""
    ax.set_title(f"max dynamic coefficient at speeds {a.speeds} rad/s{quick}")
    fig.colorbar(im, ax=ax, label="dynamic coefficient (max over gauges and speeds)")
    fig.tight_layout()
    fig.savefig(out / "tip_relief_map.png", dpi=120)
    print(f"heat map: {out / 'tip_relief_map.png'}")


if __name__ == "__main__":
    main()
