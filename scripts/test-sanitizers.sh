#!/usr/bin/env bash
# The sanitizer part of the test command (scripts/test.sh calls it):
#  1. one AddressSanitizer + UndefinedBehaviorSanitizer build (-O1 -g, float-cast-overflow,
#     every report fatal) of the unit-test binaries and the CLI, in build-asan/, running the
#     C++ and CLI CTest cases at a reduced randomised scale;
#  2. one ThreadSanitizer build of the multi-threaded tests (tests/test_concurrency.cpp and
#     tests/test_plan_many.cpp), in build-tsan/.
# No benchmarks, examples, Python module or package test. Prints the wall time of each part.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-2}"
SCALE="${CCPLAN_SANITIZER_TEST_SCALE:-0.2}"
ASAN_DIR="${ASAN_BUILD_DIR:-build-asan}"
TSAN_DIR="${TSAN_BUILD_DIR:-build-tsan}"
SUPP="$PWD/tests/sanitizers/lsan.supp"
common=(-G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g"
        -DCCPLAN_BUILD_TESTS=ON -DCCPLAN_BUILD_BENCHMARKS=OFF -DCCPLAN_BUILD_EXAMPLES=OFF
        -DCCPLAN_BUILD_PYTHON=OFF -DCCPLAN_BUILD_FUZZERS=OFF -DCCPLAN_INSTALL=OFF)
start=$(date +%s)

cmake -S . -B "$ASAN_DIR" "${common[@]}" -DCCPLAN_BUILD_CLI=ON "-DCCPLAN_SANITIZE=address;undefined"
cmake --build "$ASAN_DIR" -j "$JOBS"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# One test asserts on what its sample contains (a count of compared cases), so it keeps its
# full sample; everything else runs at the reduced scale.
FULL="FastQueriesMatchTheExhaustiveOracle"
CCPLAN_TEST_SCALE="$SCALE" ctest --test-dir "$ASAN_DIR" --output-on-failure -j "$JOBS" -L "cpp|cli" -E "$FULL"
ctest --test-dir "$ASAN_DIR" --output-on-failure -j "$JOBS" -R "$FULL"
asan_end=$(date +%s)

cmake -S . -B "$TSAN_DIR" "${common[@]}" -DCCPLAN_BUILD_CLI=OFF -DCCPLAN_SANITIZE=thread
cmake --build "$TSAN_DIR" -j "$JOBS" --target test_concurrency test_plan_many
for t in test_concurrency test_plan_many; do
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp" \
    CCPLAN_TEST_SCALE="$SCALE" "$TSAN_DIR/tests/$t"
done
end=$(date +%s)
echo "test-sanitizers: ASan+UBSan $((asan_end - start)) s, TSan $((end - asan_end)) s, total $((end - start)) s"
