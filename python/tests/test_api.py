"""Every function of the package on the paper rig (short runs), checked against the
CLI's JSON for the same case: the same library, so the values are equal exactly
(wall times aside)."""

import threading
import time

import numpy as np
import pandas as pd
import pytest

import gearsweep as gs
from conftest import REPO, TINY, cli, cli_json


def test_load_config_forms_agree():
    rig = gs.load_config()
    assert rig.name == rig.to_dict()["name"]
    assert gs.load_config(REPO / "configs" / "paper-spur.json") == rig
    assert gs.load_config(rig.to_dict()) == rig
    assert gs.load_config(builtin="paper_helical").to_dict()["gears"]["helix_angle_deg"] > 0


def test_with_values_returns_a_new_validated_rig():
    rig = gs.load_config()
    r15 = rig.with_values({"gears.pinion.tip_relief.amplitude_um": 15})
    assert r15.to_dict()["gears"]["pinion"]["tip_relief"]["amplitude_um"] == 15
    assert rig.to_dict()["gears"]["pinion"]["tip_relief"]["amplitude_um"] == 20
    assert r15 != rig


def test_config_error_names_key_value_and_rule():
    rig = gs.load_config()
    with pytest.raises(gs.ConfigError) as e:
        rig.with_values({"bearings.pinion.radial_clearance_um": -5})
    assert "radial_clearance_um" in e.value.key
    assert e.value.value == "-5"
    assert "> 0" in e.value.rule or ">" in e.value.rule
    assert isinstance(e.value, ValueError)
    with pytest.raises(gs.ConfigError) as e:
        rig.with_values({"gears.pinion.no_such_key_mm": 1})
    assert e.value.key == "gears.pinion.no_such_key_mm"
    d = rig.to_dict()
    d["gears"]["pinion"]["teeth_count"] = 3
    with pytest.raises(gs.ConfigError) as e:
        gs.load_config(d)
    assert e.value.key == "gears.pinion.teeth_count" and "unknown field" in e.value.rule
    with pytest.raises(gs.ConfigError) as e:
        gs.mesh(rig, torque_n_m=-5)
    assert e.value.key == "torque_n_m" and e.value.value == "-5"


def test_geometry_equals_cli():
    assert gs.geometry(gs.load_config()) == cli_json("geometry", "--json")


def test_mesh_equals_cli():
    m = gs.mesh(gs.load_config(), torque_n_m=1000, positions=32)
    assert m == cli_json("mesh", "--torque-n-m", "1000", "--positions", "32", "--json")
    assert len(m.transmission_error_um) == 32


def test_modes_equals_cli():
    m = gs.modes(gs.load_config(), count=5, spacing_mm=320)
    assert m == cli_json("modes", "--count", "5", "--spacing-mm", "320", "--json")
    assert len(m.frequencies_hz) == 5 and m.modes[0].frequency_hz > 0


def test_bearing_equals_cli():
    b = gs.bearing(60, 30, 60, 300, load_n=2600)
    assert b == cli_json("bearing", "--diameter-mm", "60", "--length-mm", "30", "--clearance-um", "60",
                         "--speed-rad-s", "300", "--load-n", "2600", "--json")
    assert 0 < b.eccentricity_ratio < 1 and b.temperature_c > 44.85
    with pytest.raises(gs.ConfigError) as e:
        gs.bearing(60, 30, 60, 300, load_n=2600, heat_to_oil=2)
    assert e.value.key == "heat_to_oil"


def without_wall(d):
    return {k: v for k, v in d.items() if k != "wall_time_s"}


def test_run_equals_cli_with_history(tiny, tiny_file, tmp_path):
    r = gs.run(tiny, speed_rad_s=300, backend="cpu", history=True)
    hist_csv = tmp_path / "h.csv"
    c = cli_json("run", tiny_file, "--speed-rad-s", "300", "--backend", "cpu", "--json", "--history", hist_csv)
    assert without_wall(r.to_dict()) == without_wall(c)
    assert r.ok and r.backend.startswith("cpu") and r.dynamic_coefficient == r["dynamic_coefficient"]
    assert r.bearings[0].name == "B1"
    h = r.history
    n = len(h["time_s"])
    assert n > 0 and h["root_stress_ratio"].shape == (n, len(r.gauges)) and h["journals_um"].shape == (n, 8)
    ref = pd.read_csv(hist_csv)
    np.testing.assert_array_equal(h["dte_um"], ref["dte_um"].to_numpy())
    np.testing.assert_array_equal(h["journals_um"][:, 7], ref["b4_y_um"].to_numpy())
    np.testing.assert_array_equal(h["root_stress_ratio"][:, 0], ref[f"r_{r.gauges[0]}"].to_numpy())


def test_case_failed_carries_the_reason(tiny):
    # A 4 µm pinion-bearing clearance drives the thermal model out of range (as in tests/sweep.rs).
    bad = tiny.with_values({"bearings.pinion.radial_clearance_um": 4})
    with pytest.raises(gs.CaseFailed) as e:
        gs.run(bad, speed_rad_s=300, backend="cpu")
    assert e.value.reason and not e.value.reason.startswith("failed")
    assert e.value.result.status.startswith("failed")
    r = gs.run(bad, speed_rad_s=300, backend="cpu", check=False)
    assert not r.ok


def test_run_releases_the_gil(tiny):
    def ticks_during(mesh_periods):
        ticks = []
        stop = threading.Event()

        def tick():
            while not stop.is_set():
                ticks.append(1)
                stop.wait(0.005)

        t = threading.Thread(target=tick)
        t.start()
        start = time.perf_counter()
        try:
            gs.run(tiny, speed_rad_s=300, backend="cpu", mesh_periods=mesh_periods)
        finally:
            elapsed = time.perf_counter() - start
            stop.set()
            t.join()
        return len(ticks), elapsed

    # The test discriminates only when the case outlasts many 5 ms tick periods: the
    # case is lengthened until it takes 0.1 s (a free ticker then ticks ≈ 20 times).
    periods = 64
    n, elapsed = ticks_during(periods)
    while elapsed < 0.1 and periods < 8192:
        periods *= 4
        n, elapsed = ticks_during(periods)
    assert elapsed >= 0.1, f"{periods} mesh periods took {elapsed:.3f} s: too short to tell"
    # A held GIL would leave the ticker at one or two ticks for the whole case.
    assert n > 5, f"{n} ticks in {elapsed:.3f} s"


def test_speed_sweep_equals_cli(tiny, tiny_file, tmp_path):
    df = gs.speed_sweep(tiny, from_=200, to=300, step=100, backend="cpu")
    cli("speed-sweep", tiny_file, "--from", "200", "--to", "300", "--step", "100", "--backend", "cpu",
        "--no-plots", "--out", tmp_path)
    ref = pd.read_csv(tmp_path / "results.csv")
    assert list(df.columns) == list(ref.columns)
    assert list(df["speed_rad_s"]) == [200.0, 300.0]
    for col in ref.columns:
        if col in ("wall_time_s", "status"):
            continue
        np.testing.assert_array_equal(df[col].astype(float).to_numpy(), ref[col].to_numpy(), err_msg=col)
    assert list(df["status"]) == list(ref["status"])
    assert df.attrs["results"][1].speed_rad_s == 300


def test_help_is_useful():
    assert "rad/s" in gs.run.__doc__ and "history" in gs.run.__doc__
    assert "N·m" in gs.mesh.__doc__
    for f in (gs.load_config, gs.geometry, gs.modes, gs.bearing, gs.speed_sweep, gs.sweep, gs.load_results):
        assert f.__doc__ and len(f.__doc__) > 80, f.__name__
