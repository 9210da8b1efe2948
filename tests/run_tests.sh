#!/usr/bin/env bash
# Runs the C++ tests (ctest, in the build tree that `pip install -e` made) and the Python tests (pytest).
# Usage, after `python3 -m pip install -e ".[test]"`:  bash tests/run_tests.sh [pytest arguments]
# pytest runs one test file per worker process, as many workers as cores (SPHCORE_TEST_WORKERS to change it),
# each worker with one OpenMP thread: most CI-sized runs are small, and processes side by side use a few cores
# better than threads that wait for each other (about 1.5x faster on 2 cores). The long physics runs are not
# here: `bash scripts/validate.sh` (tests/README.md).
set -uo pipefail
cd "$(dirname "$0")/.."
# scikit-build-core's build-dir is build/{wheel_tag} (build/cp311-cp311-linux_x86_64, ...): take the most recent
# such tree that has C++ tests, not a CUDA or developer tree beside it (its GPU tests need a GPU).
tree=$(ls -td build/cp*/ 2>/dev/null | while read -r d; do [ -f "$d/CTestTestfile.cmake" ] && echo "$d"; done | head -n 1)
if [ -z "$tree" ]; then
  echo "no C++ test tree under build/: install first with  python3 -m pip install -e \".[test]\"" >&2
  exit 1
fi
OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} ctest --test-dir "$tree" --output-on-failure -j 2
ctest_rc=$?
workers=${SPHCORE_TEST_WORKERS:-$(nproc)}
parallel=()
if [ "$workers" -gt 1 ] && python3 -c "import xdist" 2>/dev/null; then
  parallel=(-n "$workers" --dist loadfile -p no:benchmark)
  export OMP_NUM_THREADS=1
else
  export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
fi
python3 -m pytest tests/python "${parallel[@]}" "$@"
pytest_rc=$?
[ "$pytest_rc" -eq 5 ] && pytest_rc=0   # no tests collected is not a failure of the code
echo "ctest exit $ctest_rc, pytest exit $pytest_rc"
[ "$ctest_rc" -eq 0 ] && [ "$pytest_rc" -eq 0 ]
