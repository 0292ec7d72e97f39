// Whole plan() calls (set-up + solve + pruning + metrics), the paper's Examples 1 and 2 x
// {IRRT-Connect, stock RRTConnect (range = Delta), IRRT-Connect with one change switched
// off}, with the annulus checker of the default scene and, where this tree has it, the FCL
// checker (default scene, and the 3-D scene scenes/gis550_insulators.json when present).
// Benchmark iteration i plans with seed i, so the time is an average over seeds, not one
// lucky tree. The checker is built once per benchmark (it is the scene's state, not per-plan
// work). Counters are means per plan: iterations (the planner's own samples: those OMPL's
// set-up draws are subtracted while plan() counts them, see bench_util.hpp), tree/leaf/path
// nodes, solve_ms (the time plan() itself reports: solve + pruning), clearance_evals (clearance
// evaluations inside the certified motion checks), validity_checks (validity tests: samples,
// ends, lazy edges' probes where the checker's validity test is the cheaper one), solved
// (fraction).
// BM_PlannerReused: the same problems solved on one Planner built before the timing (seed i
// per iteration), back to back: the warm figure. BM_PlannerReusedCold: Example 1 the same way
// with the caches evicted before every solve (a 96 MB sweep, not timed). bench_peers' competitor ccplan_planner runs
// a reused Planner beside plan() and plain OMPL, seed by seed interleaved: the cold figure.
//
//   build-bench/bench/bench_planning --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   build-bench/bench/bench_planning --benchmark_filter='annulus/example1/(irrt|rrtconnect)$'
#include <benchmark/benchmark.h>

#include <functional>
#include <vector>

#include "bench_util.hpp"
#include "ccplan/planning/planner.hpp"

namespace {

using namespace ccplan;

struct Variant {
  std::string name;
  std::function<void(PlanOptions&)> apply;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"irrt", [](PlanOptions& o) { o.planner = "irrt"; }},
      {"rrtconnect", [](PlanOptions& o) { o.planner = "rrtconnect"; }},
      {"irrt_no_step_prior", [](PlanOptions& o) { o.planner = "irrt"; o.irrt.stepPrior = false; }},
      {"irrt_no_greedy_step", [](PlanOptions& o) { o.planner = "irrt"; o.irrt.greedyStep = false; }},
      {"irrt_no_balance", [](PlanOptions& o) { o.planner = "irrt"; o.irrt.balance = false; }},
      {"irrt_no_prune", [](PlanOptions& o) { o.planner = "irrt"; o.irrt.prune = false; }},
      {"irrt_eager", [](PlanOptions& o) { o.planner = "irrt"; o.irrt.lazy = false; }},
  };
  return v;
}

void runPlans(benchmark::State& state, const CheckerPtr& checker, const bench::Example& example,
              const Variant& variant) {
  PlanProblem problem;
  problem.robot = checker->robot();
  problem.checker = checker;
  problem.start = example.start;
  problem.goal = example.goal;
  PlanOptions options;
  variant.apply(options);
  double iterations = 0, treeNodes = 0, leafNodes = 0, rawNodes = 0, pathNodes = 0, solveS = 0, solved = 0,
         evaluations = 0, validity = 0;
  std::uint32_t seed = 0;
  for (auto _ : state) {
    options.seed = seed++;
    const PlanResult r = plan(problem, options);
    const PlanMetrics& m = r.metrics;
    iterations += static_cast<double>(m.iterations);
    treeNodes += static_cast<double>(m.treeNodes);
    leafNodes += static_cast<double>(m.leafNodes);
    rawNodes += static_cast<double>(m.pathNodesRaw);
    pathNodes += static_cast<double>(m.pathNodes);
    solveS += m.planTimeS;
    evaluations += static_cast<double>(m.clearanceEvaluations);
    validity += static_cast<double>(m.validityChecks);
    solved += r.solved() ? 1.0 : 0.0;
    if (r.status != PlanStatus::Solved && r.status != PlanStatus::Timeout) {
      state.SkipWithError(r.message.c_str());
      break;
    }
  }
  auto avg = [](double v) { return benchmark::Counter(v, benchmark::Counter::kAvgIterations); };
  state.counters["iterations"] = avg(iterations);
  state.counters["tree_nodes"] = avg(treeNodes);
  state.counters["leaf_nodes"] = avg(leafNodes);
  state.counters["path_nodes_raw"] = avg(rawNodes);
  state.counters["path_nodes"] = avg(pathNodes);
  state.counters["solve_ms"] = avg(solveS * 1e3);
  state.counters["clearance_evals"] = avg(evaluations);
  state.counters["validity_checks"] = avg(validity);
  state.counters["solved"] = avg(solved);
}

/** Writes one byte per cache line of a buffer larger than the last-level cache: what a
 *  controller's other work between two plans does to the caches. */
void evictCaches() {
  static std::vector<unsigned char> buffer(std::size_t{96} << 20);
  for (std::size_t i = 0; i < buffer.size(); i += 64) ++buffer[i];
  benchmark::DoNotOptimize(buffer.data());
}

void runReused(benchmark::State& state, const CheckerPtr& checker, const bench::Example& example, bool cold) {
  Planner planner(checker);
  double evaluations = 0, validity = 0, solved = 0;
  std::uint32_t seed = 0;
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      evictCaches();
      state.ResumeTiming();
    }
    const PlanResult r = planner.solve(example.start, example.goal, seed++);
    evaluations += static_cast<double>(r.metrics.clearanceEvaluations);
    validity += static_cast<double>(r.metrics.validityChecks);
    solved += r.solved() ? 1.0 : 0.0;
    if (r.status != PlanStatus::Solved && r.status != PlanStatus::Timeout) {
      state.SkipWithError(r.message.c_str());
      break;
    }
  }
  state.counters["clearance_evals"] = benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
  state.counters["validity_checks"] = benchmark::Counter(validity, benchmark::Counter::kAvgIterations);
  state.counters["solved"] = benchmark::Counter(solved, benchmark::Counter::kAvgIterations);
}

const bool kRegistered = [] {
  struct CheckerCase {
    std::string name;
    std::function<CheckerPtr()> make;
  };
  std::vector<CheckerCase> checkers = {
      {"annulus", [] { return bench::makeBenchChecker("annulus", Scene::defaultScene()); }}};
  checkers.push_back({"fcl", [] { return bench::makeBenchChecker("fcl", Scene::defaultScene()); }});
  const std::string scene3d = std::string(CCPLAN_SOURCE_DIR) + "/scenes/gis550_insulators.json";
  checkers.push_back({"fcl_insulators", [scene3d] { return bench::makeBenchChecker("fcl", loadScene(scene3d)); }});
  checkers.push_back({"sdf_insulators", [scene3d] { return bench::makeBenchChecker("sdf", loadScene(scene3d)); }});
  for (const CheckerCase& c : checkers) {
    // One checker per checker case, built lazily on first use and shared by its benchmarks.
    auto shared = std::make_shared<CheckerPtr>();
    auto get = [shared, make = c.make]() -> const CheckerPtr& {
      if (!*shared) *shared = make();
      return *shared;
    };
    for (const bench::Example& e : bench::paperExamples()) {
      for (bool cold : {false, true}) {
        // Cold: the caches evicted before every solve (outside the timing), Example 1 only
        // and a fixed count (each eviction sweeps 96 MB).
        if (cold && (e.name != "example1" || c.name == "fcl")) continue;
        const std::string reused = std::string(cold ? "BM_PlannerReusedCold/" : "BM_PlannerReused/") + c.name + "/" +
                                   e.name + "/irrt";
        auto* b = benchmark::RegisterBenchmark(reused.c_str(), [get, e, cold](benchmark::State& s) {
          try {
            runReused(s, get(), e, cold);
          } catch (const std::exception& ex) {
            s.SkipWithError(ex.what());
          }
        });
        b->Unit(benchmark::kMillisecond);
        if (cold) b->Iterations(100);
      }
      for (const Variant& v : variants()) {
        const std::string name = "BM_Plan/" + c.name + "/" + e.name + "/" + v.name;
        benchmark::RegisterBenchmark(name.c_str(), [get, e, v](benchmark::State& s) {
          try {
            runPlans(s, get(), e, v);
          } catch (const std::exception& ex) {
            s.SkipWithError(ex.what());
          }
        })->Unit(benchmark::kMillisecond);
      }
    }
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
