#!/usr/bin/env bash
# The style checks .ci/run makes (pyproject.toml's [tool.ruff], .clang-format): lint and format of the Python,
# format of the C++ and CUDA. `bash scripts/check_style.sh --fix` applies them. Needs the lint extra:
# `python3 -m pip install ".[lint]"` (or the pinned versions from pyproject.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t cxx < <(git ls-files '*.hpp' '*.cpp' '*.cu' '*.cuh' 2>/dev/null || find cpp cuda tests benchmarks \
  -name '*.hpp' -o -name '*.cpp' -o -name '*.cu' -o -name '*.cuh')
if [ "${1:-}" = "--fix" ]; then
  ruff check --fix .
  ruff format .
  clang-format -i "${cxx[@]}"
  exit 0
fi
ruff check .
ruff format --check .
clang-format --dry-run -Werror "${cxx[@]}"
echo "style: ruff check, ruff format and clang-format clean (${#cxx[@]} C++ files)"
