#!/usr/bin/env bash
# The scene-parser fuzzer (tests/fuzz): when clang++ is there (scripts/install-deps.sh installs
# clang and libclang-rt-14-dev), configure a second build dir with clang, build only fuzz_scene
# (the parser compiled with -fsanitize=fuzzer,address,undefined) and fuzz the seed corpus for
# CCPLAN_FUZZ_SECONDS (default 30). Fails on any crash, sanitizer report, hang (> 5 s per input)
# or exception other than SceneError; the reproducer is left in
# $FUZZ_BUILD_DIR/tests/fuzz/artifacts/. scripts/test.sh calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_BUILD_DIR="${FUZZ_BUILD_DIR:-build-fuzz}"
JOBS="${JOBS:-2}"
CCPLAN_FUZZ_SECONDS="${CCPLAN_FUZZ_SECONDS:-30}"
if ! command -v clang++ >/dev/null 2>&1 || ! command -v clang >/dev/null 2>&1; then
  echo "test-fuzz: clang++ not found, skipping the scene-parser fuzzer"
  exit 0
fi
CC=clang CXX=clang++ cmake -S . -B "$FUZZ_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCCPLAN_BUILD_FUZZERS=ON -DCCPLAN_BUILD_TESTS=OFF -DCCPLAN_BUILD_BENCHMARKS=OFF \
  -DCCPLAN_BUILD_CLI=OFF -DCCPLAN_BUILD_EXAMPLES=OFF -DCCPLAN_BUILD_PYTHON=OFF -DCCPLAN_INSTALL=OFF \
  -DCCPLAN_FUZZ_SECONDS="$CCPLAN_FUZZ_SECONDS"
cmake --build "$FUZZ_BUILD_DIR" --target fuzz_scene -j "$JOBS"
ctest --test-dir "$FUZZ_BUILD_DIR" -L fuzz --no-tests=error --output-on-failure
