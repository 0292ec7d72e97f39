#!/usr/bin/env bash
# Command 2 of the README: the whole test suite, C++ (CTest: unit tests, CLI, package
# consumer, examples, benchmark smoke runs), the scene-parser fuzzer (scripts/test-fuzz.sh:
# clang, bounded time) and Python (pip install . into .venv, pytest).
# .ci/run calls exactly this. CCPLAN_TEST_SCALE scales the randomised tests' counts (default 1).
# It fails when a part runs no test or fewer than the sources define.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR="${BUILD_DIR:-build}"
JOBS="${JOBS:-2}"
# Every part on, whatever an earlier configure of the same build dir chose (the README's first
# command configures build/ without tests).
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCCPLAN_PLOTLY_PYTHON="$PWD/${VENV_DIR:-.venv}/bin/python" -DCCPLAN_BUILD_TESTS=ON \
  -DCCPLAN_BUILD_BENCHMARKS=ON -DCCPLAN_BUILD_CLI=ON -DCCPLAN_BUILD_EXAMPLES=ON -DCCPLAN_INSTALL=ON
cmake --build "$BUILD_DIR" -j "$JOBS"
# Every GoogleTest TEST of tests/*.cpp must be a CTest case (plus the CLI, package, example
# and benchmark cases).
defined="$(cat tests/test_*.cpp | grep -cE '^(TEST|TEST_F|TEST_P)\(')"
registered="$(ctest --test-dir "$BUILD_DIR" -N -L cpp | sed -n 's/^Total Tests: //p')"
echo "test: $defined GoogleTest cases defined, $registered registered with CTest (label cpp)"
if [ "${registered:-0}" -lt "$defined" ]; then
  echo "test: CTest registers fewer GoogleTest cases than tests/*.cpp defines" >&2
  exit 1
fi
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$JOBS"
JOBS="$JOBS" bash scripts/test-sanitizers.sh  # ASan+UBSan unit tests + CLI, TSan concurrency
JOBS="$JOBS" bash scripts/test-fuzz.sh   # clang + libFuzzer on the scene parser, ~1 min
JOBS="$JOBS" bash scripts/test-python.sh
