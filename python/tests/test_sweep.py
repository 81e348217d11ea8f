"""Sweeps from Python on the CLI's runner and files: results equal to the CLI's CSV
export, Parquet read back with pyarrow equal to the CSV, failures recorded, a sweep
interrupted (Ctrl-C, SIGINT) or killed (SIGKILL) and resumed from Python."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pyarrow.parquet as pq
import pytest

import gearsweep as gs
from conftest import REPO, TINY, cli


def spec(name, axes, **extra):
    swept = {a["path"] for a in axes}
    return {"name": name, "base": {"builtin": "paper_spur"},
            "set": {k: v for k, v in TINY.items() if k not in swept}, "axes": axes,
            "design": {"type": "grid"}, **extra}


# Case 1 is invalid (output_periods 3 > mesh_periods 2): a failed row with its reason.
MIXED = spec("py-mixed", [{"path": "simulation.mesh_periods", "values": [2, 4]},
                          {"path": "simulation.output_periods", "values": [1, 3]}])


@pytest.fixture(scope="module")
def mixed_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed") / "out"
    df = gs.sweep(MIXED, out=out, backend="cpu", progress=False)
    return out, df


def same(a, b):
    if a is None or (isinstance(a, float) and math.isnan(a)) or a is pd.NA:
        return b is None or b is pd.NA or (isinstance(b, float) and math.isnan(b))
    return a == b


def test_sweep_results_equal_the_cli_csv(mixed_dir):
    out, df = mixed_dir
    assert df.attrs["summary"]["ran"] == 4 and df.attrs["summary"]["failed_total"] == 1
    assert list(df["status"]) == ["ok", "failed", "ok", "ok"]
    assert "simulation.output_periods" in df["failure_reason"][1]
    cli("export", out, "--csv", "--out", out / "cli.csv")
    ref = pd.read_csv(out / "cli.csv", keep_default_na=False, na_values=[""])
    assert list(df.columns) == list(ref.columns)
    for col in ref.columns:
        for a, b in zip(df[col].tolist(), ref[col].tolist()):
            b = None if isinstance(b, float) and math.isnan(b) else b
            if col in ("failure_reason",) and b is None:
                b = ""
            assert same(a, b) or str(a) == str(b), (col, a, b)
    # NumPy dtypes on request.
    assert gs.load_results(out, arrow=False)["dynamic_coefficient_max"].dtype == "float64"


def csv_to_parquet_column(col, row):
    """The Parquet column (and list position) holding a CSV export column."""
    parts = col.split(".")
    if parts[0] in ("dynamic_coefficient", "static_root_stress_ratio") and parts[-1].isdigit():
        return f"{parts[0]}.{row['gauges'][int(parts[1])]}", None
    if parts[0] == "bearings" and len(parts) >= 3 and parts[1].isdigit():
        name = f"B{int(parts[1]) + 1}"
        if parts[2] == "journal_position_um":
            return f"bearings.{name}.journal_position_um", int(parts[3])
        return f"bearings.{name}.{parts[2]}", None
    if parts[0] == "dte_mesh_harmonics_um":
        return "dte_mesh_harmonics_um", int(parts[1])
    return col, None


def test_parquet_reads_back_equal_to_the_csv(mixed_dir):
    out, _ = mixed_dir
    cli("export", out, "--parquet")
    cli("export", out, "--csv")
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 4
    assert table.schema.field("index").type == "uint64"
    assert str(table.schema.field("bearings.B1.journal_position_um").type) == "list<item: double>"
    rows = table.to_pylist()
    csv = pd.read_csv(out / "results.csv", keep_default_na=False, na_values=[""])
    gauges = [g["name"] for g in gs.load_config().to_dict()["gears"]["gauges"]]
    checked = 0
    for i, rec in enumerate(csv.to_dict("records")):
        for col, v in rec.items():
            pcol, k = csv_to_parquet_column(col, {"gauges": gauges})
            got = rows[i][pcol]
            if k is not None:
                got = None if got is None else got[k]
            assert same(got, None if isinstance(v, float) and math.isnan(v) else v), (col, pcol, got, v)
            checked += 1
    assert checked > 100
    # The Python export writes the same file.
    p = gs.export_parquet(out, out / "py.parquet")
    assert pq.read_table(p).equals(table)


def test_spec_errors_and_a_foreign_directory(mixed_dir, tmp_path):
    out, _ = mixed_dir
    with pytest.raises(gs.ConfigError) as e:
        gs.sweep(spec("bad", [{"path": "gears.pinion.nope_mm", "values": [1]}]), out=tmp_path / "x", progress=False)
    assert "nope_mm" in str(e.value)
    other = spec("other", [{"path": "operating.speed_rad_s", "values": [100]}])
    with pytest.raises(gs.GearsweepError) as e:
        gs.sweep(other, out=out, backend="cpu", progress=False)
    assert "another spec" in str(e.value)
    with pytest.raises(gs.GearsweepError):
        gs.sweep(MIXED, out=out, resume=False, backend="cpu", progress=False)


CHILD = textwrap.dedent("""
    import json, sys
    import gearsweep as gs
    spec = json.loads(sys.argv[1])
    try:
        gs.sweep(spec, out=sys.argv[2], backend="cpu", progress=False, batch_size=1)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(3)
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_a_stopped_sweep_resumes_from_python(tmp_path, sig):
    sw = spec(f"py-kill-{int(sig)}", [{"path": "operating.speed_rad_s",
                                       "range": {"from": 100, "to": 650, "step": 50}}])
    sw["set"]["simulation.mesh_periods"] = 12
    out = tmp_path / "out"
    results = out / "results.jsonl"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    p = subprocess.Popen([sys.executable, "-c", CHILD, json.dumps(sw), str(out)], env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not (results.exists() and results.read_text().count("\n") >= 2):
        assert p.poll() is None, p.communicate()
        assert time.time() - t0 < 120, "no case finished in 120 s"
        time.sleep(0.02)
    p.send_signal(sig)
    stdout, stderr = p.communicate(timeout=120)
    lines = [json.loads(l) for l in results.read_text().splitlines() if l.strip()]
    n = len(lines)
    assert 2 <= n < 12, n
    if sig == signal.SIGINT:
        assert p.returncode == 3 and "interrupted" in stdout, stderr
    else:
        assert p.returncode == -signal.SIGKILL
    df = gs.sweep(sw, out=out, backend="cpu", progress=False)
    s = df.attrs["summary"]
    assert s["skipped"] == n and s["ran"] == 12 - n and s["cases"] == 12
    assert list(df["index"]) == list(range(12)) and (df["status"] == "ok").all()
    assert df["operating.speed_rad_s"].tolist() == [100.0 + 50 * i for i in range(12)]


def test_example_tip_relief_map(tmp_path):
    script = REPO / "python" / "examples" / "tip_relief_map.py"
    p = subprocess.run([sys.executable, str(script), "--out", str(tmp_path / "map"), "--amplitudes", "0,20",
                        "--spacings", "320,640", "--speeds", "300", "--quick", "--backend", "cpu"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    pivot = pd.read_csv(tmp_path / "map" / "pivot.csv", index_col=0)
    assert pivot.shape == (2, 2) and (pivot.to_numpy() > 0.5).all()
    try:
        import matplotlib  # noqa: F401
        assert (tmp_path / "map" / "tip_relief_map.png").exists()
    except ImportError:
        assert "matplotlib" in p.stdout
