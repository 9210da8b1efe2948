#!/usr/bin/env bash
# The validate suite: the long physics runs that CI does not run (pytest -m validate; tests/README.md), with what
# each measured, on the CPU backend of this machine (on the GPU machine: scripts/device_run.sh validate). Writes
# machine.txt, validate.log (every test's printed figures) and validate.xml to $OUT (default ./validate-out).
# The results are published in docs/validation.md. Usage: bash scripts/validate.sh [pytest arguments]
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-$PWD/validate-out}
mkdir -p "$OUT"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-$(nproc)} PYTHONUNBUFFERED=1
{
  echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"; date -u
  echo "cores $(nproc), OMP_NUM_THREADS=$OMP_NUM_THREADS"
  python3 -c "import json, sphcore; print(json.dumps(sphcore.build_info()))"
} | tee "$OUT/machine.txt"
python3 -m pytest tests/python -m validate -p no:cacheprovider -s -v --durations=0 \
  --junitxml="$OUT/validate.xml" "$@" 2>&1 | tee "$OUT/validate.log"
exit "${PIPESTATUS[0]}"
