#!/usr/bin/env bash
# Validates the documented Kubernetes Indexed Job (docs/cluster/gearsweep-indexed-job.yaml)
# against the Kubernetes OpenAPI schema, strictly (unknown keys are errors), with
# kubernetes-validate from PyPI, which carries the schemas of every Kubernetes
# release inside the package (no cluster, no network at validation time). Installs it
# into target/k8s-validate-venv when missing; skips with the reason where it cannot.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV=$ROOT/target/k8s-validate-venv
MANIFEST=$ROOT/docs/cluster/gearsweep-indexed-job.yaml
if [ ! -x "$VENV/bin/kubernetes-validate" ]; then
  echo "== k8s-validate: installing kubernetes-validate (PyPI) into target/k8s-validate-venv"
  if ! { python3 -m venv "$VENV" && "$VENV/bin/pip" install -q 'kubernetes-validate>=1.30'; }; then
    [ "${CI:-}" = true ] && { echo "== k8s-validate: FAILED: cannot install kubernetes-validate" >&2; exit 1; }
    echo "== k8s-validate: skipped: cannot install kubernetes-validate (python3 -m venv + pip)"
    exit 0
  fi
fi
echo "== k8s-validate: $("$VENV/bin/kubernetes-validate" --version) --strict $(basename "$MANIFEST")"
"$VENV/bin/kubernetes-validate" --strict "$MANIFEST"
