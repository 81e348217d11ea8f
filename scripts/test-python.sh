#!/usr/bin/env bash
# The Python package's tests: a venv in target/pyenv, maturin/pytest/numpy/pandas/
# pyarrow from PyPI when missing, `pip install ./python` built into this checkout's
# target/ (reusing the release artefacts of `cargo test --release`), then pytest.
# Needs the CLI binary target/release/gearsweep (the tests compare against its JSON):
# built here when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
venv="$CARGO_TARGET_DIR/pyenv"
t0=$(date +%s)

if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "== installing python3 and python3-venv"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3 python3-venv >/dev/null
  else
    echo "== error: python3 with venv/ensurepip is needed (apt-get install python3-venv)" >&2
    exit 1
  fi
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "== python venv $venv"
  python3 -m venv "$venv"
fi
py="$venv/bin/python"
export PATH="$venv/bin:$PATH" # the maturin build backend runs `maturin` from PATH
if ! "$py" -c 'import maturin, pytest, numpy, pandas, pyarrow' >/dev/null 2>&1; then
  echo "== pip install maturin pytest numpy pandas pyarrow"
  "$py" -m pip install -q --disable-pip-version-check 'maturin>=1.9,<2' pytest numpy pandas pyarrow
fi
[ -x "$CARGO_TARGET_DIR/release/gearsweep" ] || cargo build --release --bin gearsweep
t1=$(date +%s)
echo "== pip install ./python (the extension, release, into $CARGO_TARGET_DIR)"
# No build isolation: the venv's maturin builds in place, with cargo's target dir.
"$py" -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall ./python
t2=$(date +%s)
echo "== pytest python/tests"
# Run from outside the checkout so that `import gearsweep` is the installed package.
(cd "$CARGO_TARGET_DIR" && "$py" -m pytest -q -p no:cacheprovider "$root/python/tests")
t3=$(date +%s)
echo "== python block: setup $((t1 - t0)) s, extension build $((t2 - t1)) s, pytest $((t3 - t2)) s"
