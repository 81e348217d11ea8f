"""`gearsweep.calibrate` is the CLI's `gearsweep calibrate` (same library call, same
files): a tiny modal calibration run from Python and from the CLI gives the same
identified value and the same report; a bad spec raises an error naming the key."""

import json

import pytest

import gearsweep as gs
from conftest import search_python_and_cli, write_spec

# One modal target (the first torsional mode, cheap: no dynamic case runs), one unknown.
SPEC = {
    "name": "py-tiny",
    "description": "one modal target, for the Python thin call",
    "base": {"builtin": "paper_spur"},
    "parameters": [
        {"path": "shafts.pinion.coupling.torsional_stiffness_n_m_per_rad", "min": 1e5, "max": 1e8, "scale": "log"}
    ],
    "targets": [
        {"target": "modal_frequency_hz", "at": {"spacing_mm": 640}, "mode_kind": "torsional", "rank": 0,
         "value": 30.0, "tolerance": 1.0}
    ],
    "search": {"seed": 1, "modal": {"population": 4, "generations": 2}, "dynamic": {"population": 1, "generations": 0}},
}


def test_calibrate_equals_the_cli(tmp_path):
    spec, r = search_python_and_cli("calibrate", SPEC, tmp_path)
    # Seeded and deterministic: the same best candidate as the CLI's, and the calibrated
    # config carries it (the value, its provenance).
    k = r.best["values"][0]
    assert 1e5 <= k <= 1e8
    assert r.calibrated.to_dict()["shafts"]["pinion"]["coupling"]["torsional_stiffness_n_m_per_rad"] == pytest.approx(
        k, rel=1e-9)
    assert r.dir == str(tmp_path / "py")
    assert len(r.identifiability) == 1
    # Resuming reruns nothing and gives the same answer.
    again = gs.calibrate(spec, out=tmp_path / "py", resume=True, backend="cpu", progress=False, figures=False)
    assert again.best["values"] == r.best["values"]


def test_bad_calibration_spec_names_the_key(tmp_path):
    bad = json.loads(json.dumps(SPEC))
    bad["parameters"][0]["min"], bad["parameters"][0]["max"] = 1e8, 1e5
    spec = write_spec(tmp_path, bad, "bad.json")
    with pytest.raises(gs.GearsweepError) as e:
        gs.calibrate(spec, out=tmp_path / "out", progress=False)
    assert "parameters[0]" in str(e.value)
