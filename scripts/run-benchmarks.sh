#!/usr/bin/env bash
# The full benchmark run behind the README's "Benchmarks" section (CI only smoke-runs them):
# every Google Benchmark binary under bench/ with repetitions, reported as medians in one
# Markdown table, then the paper's Table 2 (bench_table2, 100 runs per cell) in the default
# scene (annulus and FCL checkers) and in the 3-D scene (FCL). Assumes a Release build in
# $BUILD_DIR (scripts/test.sh or scripts/run-example.sh makes one; this adds the benchmarks).
#   bash scripts/run-benchmarks.sh            # REPS=10 RUNS=100 OUT=bench-results
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
REPS="${REPS:-10}"
RUNS="${RUNS:-100}"
OUT="${OUT:-bench-results}"
mkdir -p "$OUT"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCCPLAN_BUILD_BENCHMARKS=ON > /dev/null
cmake --build "$BUILD_DIR" -j "${JOBS:-2}" --target ccplan_benchmarks

for b in bench_kinematics bench_collision bench_motion bench_planning bench_trajectory; do
  "$BUILD_DIR/bench/$b" --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true \
    --benchmark_out="$OUT/$b.json" --benchmark_out_format=json > /dev/null
done
python3 - "$OUT" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
print("| benchmark | median | unit |\n|---|---|---|")
for f in sorted(out.glob("bench_*.json")):
    for b in json.loads(f.read_text())["benchmarks"]:
        if b.get("aggregate_name") == "median":
            print(f"| {f.stem} {b['run_name']} | {b['real_time']:.4g} | {b['time_unit']} |")
PY

"$BUILD_DIR/bench/bench_table2" --runs "$RUNS" --json "$OUT/table2_default_annulus.json"
"$BUILD_DIR/bench/bench_table2" --runs "$RUNS" --checker fcl --json "$OUT/table2_default_fcl.json"
"$BUILD_DIR/bench/bench_table2" --runs "$RUNS" --checker fcl --scene scenes/gis550_insulators.json \
  --json "$OUT/table2_3d_fcl.json"

# The peer benchmark (docs/benchmarks.md, "Against plain OMPL"), each competitor in processes of
# its own: the default scene's parts, then the 3-D scene with its default checker
# sdf and with fcl; OMPL benchmark logs in $OUT.
"$BUILD_DIR/bench/bench_peers" --runs "$RUNS" --pairs 60 --ranges 0.25,0.5,1,3,10 --parts example1,example2,random_default \
  --ompl-log "$OUT/peers_" | tee "$OUT/peers_default.md"
"$BUILD_DIR/bench/bench_peers" --runs "$RUNS" --pairs 20 --ranges 0.5,1,3,10 --recheck-step 0.5 --parts example1_3d,random_3d \
  --ompl-log "$OUT/peers_" | tee "$OUT/peers_3d_sdf.md"
"$BUILD_DIR/bench/bench_peers" --pairs 20 --ranges 0.5,1,3 --recheck-step 0.5 --parts random_3d_fcl \
  --families ompl,ccplan_rrtconnect,ccplan_irrt --ompl-log "$OUT/peers_" | tee "$OUT/peers_3d_fcl.md"
