// Throughput of a batch of whole plan() calls: planMany on 1, 2 and all hardware threads
// against a serial loop over the same problems and options. The batch is a user's sweep as
// it would describe it: the default scene (each plan builds its checker from it), the paper's
// Example 1 under eight seeds and 24 seeded random free start/goal pairs, every problem its
// own seed. Counter problems_per_s; compare medians of one run, interleaved:
//
//   build/bench/bench_batch --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
//       --benchmark_report_aggregates_only=true   (one line)
#include <benchmark/benchmark.h>

#include <thread>

#include "bench_util.hpp"
#include "ccplan/planning/plan_many.hpp"

namespace {

using namespace ccplan;

struct Batch {
  std::vector<PlanProblem> problems;
  std::vector<PlanOptions> options;
};

const Batch& batch() {
  static const Batch b = [] {
    Batch out;
    const Scene scene = Scene::defaultScene();
    auto add = [&](const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
      PlanProblem p;
      p.scene = scene;
      p.start = start;
      p.goal = goal;
      out.problems.push_back(p);
      PlanOptions o;
      o.seed = static_cast<std::uint32_t>(out.options.size());
      out.options.push_back(o);
    };
    const bench::Example e1 = bench::paperExamples().front();
    for (int i = 0; i < 8; ++i) add(e1.start, e1.goal);
    const auto checker = bench::makeBenchChecker("annulus", scene);
    const std::vector<Eigen::VectorXd> q = bench::randomFreeConfigs(*checker, 48, 17);
    for (std::size_t i = 0; i + 1 < q.size(); i += 2) add(q[i], q[i + 1]);
    return out;
  }();
  return b;
}

void count(benchmark::State& state, std::size_t solved) {
  const double n = static_cast<double>(batch().problems.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * batch().problems.size()));
  state.counters["problems_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["solved"] = static_cast<double>(solved) / n;
}

void BM_SerialLoop(benchmark::State& state) {
  const Batch& b = batch();
  std::size_t solved = 0;
  for (auto _ : state) {
    solved = 0;
    for (std::size_t i = 0; i < b.problems.size(); ++i) solved += plan(b.problems[i], b.options[i]).solved();
  }
  count(state, solved);
}

void BM_PlanMany(benchmark::State& state) {
  const Batch& b = batch();
  const auto threads = static_cast<unsigned>(state.range(0));
  std::size_t solved = 0;
  for (auto _ : state) {
    const std::vector<PlanResult> results = planMany(b.problems, b.options, threads);
    solved = 0;
    for (const PlanResult& r : results) solved += r.solved();
  }
  state.counters["threads"] = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  count(state, solved);
}

}  // namespace

BENCHMARK(BM_SerialLoop)->Name("batch/serial_loop")->Unit(benchmark::kMillisecond)->UseRealTime();
// 0: one thread per hardware thread (planMany's default).
BENCHMARK(BM_PlanMany)->Name("batch/plan_many")->ArgName("threads")->Arg(1)->Arg(2)->Arg(0)
    ->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
