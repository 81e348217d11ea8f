#!/usr/bin/env bash
# Runs the whole test suite on a fresh machine: installs what the tests need
# when it is missing (Mesa's Vulkan software driver, lavapipe, for the GPU
# tests), then `cargo test --release`, then the Python package's tests
# (scripts/test-python.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

have_lavapipe() {
  ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1
}

if ! have_lavapipe; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "== installing mesa-vulkan-drivers (lavapipe software adapter)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
  else
    echo "== warning: lavapipe missing and cannot apt-get install mesa-vulkan-drivers; GPU tests need GEARSWEEP_ALLOW_NO_GPU=1" >&2
  fi
fi

# --- issue 17: headless Chromium for the report page's browser test (tests/report.rs)
have_chromium() {
  command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1
}
if ! have_chromium; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "== installing chromium (headless browser for tests/report.rs)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "== warning: chromium missing and cannot apt-get install it; tests/report.rs needs GEARSWEEP_ALLOW_NO_BROWSER=1" >&2
  fi
fi
# --- end issue 17

echo "== cargo test --release"
cargo test --release "$@"

# ---- python: the gearsweep Python package (python/) and its pytest suite -----------
# Runs when no cargo test arguments are given (GEARSWEEP_SKIP_PYTHON=1 skips it).
# A virtual environment in target/pyenv (kept with target/), the test tools from PyPI
# when missing (maturin, pytest, numpy, pandas, pyarrow), the extension built by
# `pip install ./python` into the same target/ (so it reuses the release build of the
# library above instead of compiling wgpu again), then pytest python/tests.
if [ $# -eq 0 ] && [ "${GEARSWEEP_SKIP_PYTHON:-0}" != 1 ]; then
  bash scripts/test-python.sh
fi
# ---- end python ------------------------------------------------------------------
# ---- cluster (issue 16): the documented Slurm array and merge job on a real
# single-node slurmctld/slurmd (requeue, cancel + resubmit, dependent merge), and
# the documented Kubernetes Indexed Job against the Kubernetes schema. ~1 min on
# 2 cores after the package install; they need target/release/gearsweep (built above).
# Only for the whole suite (not when test.sh is given a cargo test filter).
if [ $# -eq 0 ]; then
  echo "== scripts/slurm-e2e.sh"
  GEARSWEEP_REQUIRE_SLURM=$([ "${CI:-}" = true ] && echo 1 || echo 0) scripts/slurm-e2e.sh
  echo "== scripts/k8s-validate.sh"
  scripts/k8s-validate.sh
fi
# ---- end cluster
