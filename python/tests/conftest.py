"""Shared fixtures: the paper rig made cheap, the CLI binary of the same checkout, a
search (`optimize`, `calibrate`) run from Python and from the CLI side by side."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import gearsweep as gs

REPO = Path(__file__).resolve().parents[2]

# A case costs a fraction of a second: 4 mesh periods of 16 steps, 3 shaft elements
# per span (the settings of the Rust sweep tests).
TINY = {
    "simulation.mesh_periods": 4,
    "simulation.output_periods": 2,
    "simulation.steps_per_mesh_period": 16,
    "shafts.elements_per_span": 3,
}


def cli_binary() -> Path:
    """The `gearsweep` binary built by `cargo build --release` / `cargo test --release`."""
    if os.environ.get("GEARSWEEP_BIN"):
        return Path(os.environ["GEARSWEEP_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "gearsweep"


def cli(*args, check=True) -> subprocess.CompletedProcess:
    exe = cli_binary()
    assert exe.exists(), f"{exe} missing: build it with `cargo build --release` (scripts/test.sh does)"
    p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def cli_json(*args):
    return json.loads(cli(*args).stdout)


def write_spec(tmp_path: Path, spec: dict, name: str = "spec.json") -> Path:
    """`spec` written as JSON to `tmp_path/name`; its path."""
    path = tmp_path / name
    path.write_text(json.dumps(spec))
    return path


def search_python_and_cli(command: str, spec: dict, tmp_path: Path):
    """Runs the search `command` (`optimize` or `calibrate`) on `spec` from Python into
    `tmp_path/py` and from the CLI into `tmp_path/cli` (CPU, quiet, no figures), asserts
    that their `report.json` agree (the wall time aside) and returns the spec's path and
    the Python result."""
    spec_path = write_spec(tmp_path, spec)
    r = getattr(gs, command)(spec_path, out=tmp_path / "py", backend="cpu", progress=False, figures=False)
    cli(command, spec_path, "--out", tmp_path / "cli", "--backend", "cpu", "--quiet", "--no-plots")
    py_report, cli_report = (json.loads((tmp_path / d / "report.json").read_text()) for d in ("py", "cli"))
    for report in (py_report, cli_report):
        report.pop("wall_s", None)
    assert py_report == cli_report
    return spec_path, r


@pytest.fixture(scope="session")
def tiny():
    return gs.load_config().with_values(TINY)


@pytest.fixture(scope="session")
def tiny_file(tiny, tmp_path_factory):
    f = tmp_path_factory.mktemp("cfg") / "tiny.json"
    f.write_text(tiny.to_json())
    return f
