#!/usr/bin/env bash
# Command 1 of the README: install every dependency, build (Release), and run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR="${BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCCPLAN_PLOTLY_PYTHON="$PWD/${VENV_DIR:-.venv}/bin/python" \
  -DCCPLAN_BUILD_TESTS=OFF -DCCPLAN_BUILD_BENCHMARKS=OFF -DCCPLAN_BUILD_EXAMPLES=OFF
cmake --build "$BUILD_DIR" -j "${JOBS:-2}" --target ccplan_cli
# The main job: plan the paper's Example 1 in the default GIS scene with IRRT-Connect and
# print what it found (ccplan plan --help lists the options; --json for machines).
"$BUILD_DIR/ccplan" plan "$@"
