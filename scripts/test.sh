#!/usr/bin/env bash
# Command 2 of the README: the whole test suite, C++ (CTest: unit tests, CLI, package
# consumer, examples, benchmark smoke runs), the scene-parser fuzzer (scripts/test-fuzz.sh:
# clang, bounded time) and Python (pip install . in a fresh venv, pytest).
# .ci/run calls exactly this. CCPLAN_TEST_SCALE scales the randomised tests' counts (default 1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR="${BUILD_DIR:-build}"
JOBS="${JOBS:-2}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
JOBS="$JOBS" bash scripts/test-sanitizers.sh  # ASan+UBSan unit tests + CLI, TSan concurrency
JOBS="$JOBS" bash scripts/test-fuzz.sh   # clang + libFuzzer on the scene parser, ~1 min
JOBS="$JOBS" bash scripts/test-python.sh
