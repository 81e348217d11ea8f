"""Shared fixtures: the paper rig made cheap, the CLI binary of the same checkout."""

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


@pytest.fixture(scope="session")
def tiny():
    return gs.load_config().with_values(TINY)


@pytest.fixture(scope="session")
def tiny_file(tiny, tmp_path_factory):
    f = tmp_path_factory.mktemp("cfg") / "tiny.json"
    f.write_text(tiny.to_json())
    return f
