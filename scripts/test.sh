#!/usr/bin/env bash
# Runs the whole test suite on a fresh machine: installs what the tests need
# when it is missing (Mesa's Vulkan software driver, lavapipe, for the GPU
# tests), then `cargo test --release`.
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

echo "== cargo test --release"
cargo test --release "$@"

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
