"""`gearsweep.optimize` is the CLI's `gearsweep optimize` (same library call, same
files): a tiny quasi-static optimisation run from Python and from the CLI gives the same
report and the same best design; a bad spec raises an error naming the key."""

import pytest

import gearsweep as gs
from conftest import search_python_and_cli, write_spec

# Tip relief amplitude of the pinion against the static TE peak-to-peak (no dynamic case).
SPEC = {
    "name": "py-tiny-opt",
    "base": {"builtin": "paper_spur"},
    "variables": [{"path": "gears.pinion.tip_relief.amplitude_um", "min": 0, "max": 40}],
    "objectives": [{"output": "static_te_peak_to_peak_um"}],
    "search": {"seed": 1, "population": 4, "generations": 2, "static_positions": 16},
}


def test_optimize_equals_the_cli(tmp_path):
    _, r = search_python_and_cli("optimize", SPEC, tmp_path)
    a = r.best["values"][0]
    assert 0 <= a <= 40
    assert r.best_rig.to_dict()["gears"]["pinion"]["tip_relief"]["amplitude_um"] == pytest.approx(a, rel=1e-9)
    assert r.evaluations == 8 and r.dir == str(tmp_path / "py")
    bad = dict(SPEC, variables=[{"path": "gears.pinion.tip_relief.amplitude_um", "min": 50, "max": 40}])
    spec = write_spec(tmp_path, bad)
    with pytest.raises(gs.GearsweepError, match=r"variables\[0\]\.min"):
        gs.optimize(spec, out=tmp_path / "bad", backend="cpu", progress=False)
