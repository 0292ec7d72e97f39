// Collision-check cost per configuration (Release, median; clearance is what the certified
// motion check calls, several hundred times per plan of Example 1). Every benchmark's time is
// per configuration; docs/benchmarks.md has the numbers. Run:
//   bench_collision --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "ccplan/collision/make_checker.hpp"

using namespace ccplan;

namespace {

const BodyModel& body() {
  static const BodyModel b(Robot::prototype());
  return b;
}

const Scene& insulators() {
  static const Scene s = loadScene(std::string(CCPLAN_SOURCE_DIR) + "/scenes/gis550_insulators.json");
  return s;
}

const AnnulusChecker& annulus() {
  static const AnnulusChecker c(body(), *Scene::defaultScene().cavity);
  return c;
}

const FclChecker& fclDefault() {
  static const FclChecker c(body(), Scene::defaultScene());
  return c;
}

const FclChecker& fcl3d() {
  static const FclChecker c(body(), insulators());
  return c;
}

/** The distance-field checker in the insulator scene (grid from the cache after the first run). */
const SdfChecker& sdf3d() {
  static const SdfChecker c(body(), insulators());
  return c;
}

/** 1024 configurations, fixed seed: all collision-free in the default scene (the planner's
 *  common case, where no early exit helps), or uniform over the joint limits. */
const std::vector<Eigen::VectorXd>& configs(bool validOnly) {
  static const auto make = [](bool valid) {
    std::mt19937 rng(20250603);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::VectorXd> out;
    while (out.size() < 1024) {
      Eigen::VectorXd q(4);
      q << 2.0944 * u(rng), kTwoPi * u(rng), 2.0944 * u(rng), kTwoPi * u(rng);
      if (!valid || annulus().isValid(q)) out.push_back(q);
    }
    return out;
  };
  static const std::vector<Eigen::VectorXd> v = make(true), all = make(false);
  return validOnly ? v : all;
}

const Eigen::VectorXd& example1Start() {
  static const Eigen::VectorXd q = (Eigen::VectorXd(4) << 1.57, 2.36, 1.10, 3.93).finished();
  return q;
}

/** query over qs in turn, cycling. */
template <typename Query>
void overList(benchmark::State& state, const std::vector<Eigen::VectorXd>& qs, Query query) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(query(qs[i]));
    if (++i == qs.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

template <typename Query>
void overConfigs(benchmark::State& state, bool validOnly, Query query) {
  overList(state, configs(validOnly), query);
}

template <typename Query>
void atExample1(benchmark::State& state, Query query) {
  const Eigen::VectorXd& q = example1Start();
  for (auto _ : state) benchmark::DoNotOptimize(query(q));
  state.SetItemsProcessed(state.iterations());
}

auto isValidOf(const Checker& c) {
  return [&c](const Eigen::VectorXd& q) { return c.isValid(q); };
}
auto clearanceOf(const Checker& c) {
  return [&c](const Eigen::VectorXd& q) { return c.clearance(q); };
}

void BM_AnnulusIsValid_RandomValid(benchmark::State& s) { overConfigs(s, true, isValidOf(annulus())); }
void BM_AnnulusIsValid_RandomAny(benchmark::State& s) { overConfigs(s, false, isValidOf(annulus())); }
void BM_AnnulusIsValid_Example1Start(benchmark::State& s) { atExample1(s, isValidOf(annulus())); }
void BM_AnnulusClearance_RandomValid(benchmark::State& s) { overConfigs(s, true, clearanceOf(annulus())); }
void BM_AnnulusClearance_Example1Start(benchmark::State& s) { atExample1(s, clearanceOf(annulus())); }

void BM_FclIsValid_RandomValid(benchmark::State& s) { overConfigs(s, true, isValidOf(fclDefault())); }
void BM_FclIsValid_RandomAny(benchmark::State& s) { overConfigs(s, false, isValidOf(fclDefault())); }
void BM_FclIsValid_Example1Start(benchmark::State& s) { atExample1(s, isValidOf(fclDefault())); }
void BM_FclClearance_RandomValid(benchmark::State& s) { overConfigs(s, true, clearanceOf(fclDefault())); }
void BM_FclClearance_Example1Start(benchmark::State& s) { atExample1(s, clearanceOf(fclDefault())); }

// The 3-D insulator scene (two meshes, three primitives): for information. "RandomValid" are
// the same configurations (free in the default scene; some touch an obstacle here).
void BM_Fcl3dIsValid_RandomValid(benchmark::State& s) { overConfigs(s, true, isValidOf(fcl3d())); }
void BM_Fcl3dIsValid_Example1Start(benchmark::State& s) { atExample1(s, isValidOf(fcl3d())); }
void BM_Fcl3dClearance_RandomValid(benchmark::State& s) { overConfigs(s, true, clearanceOf(fcl3d())); }
void BM_Fcl3dClearance_Example1Start(benchmark::State& s) { atExample1(s, clearanceOf(fcl3d())); }

/** The RandomValid configurations split by FCL's exact test in the insulator scene: the free
 *  ones, and the colliding ones (whose clearance includes an exact signed distance). */
const std::vector<Eigen::VectorXd>& configs3d(bool free) {
  static const auto make = [](bool f) {
    std::vector<Eigen::VectorXd> out;
    for (const Eigen::VectorXd& q : configs(true))
      if (fcl3d().isValid(q) == f) out.push_back(q);
    return out;
  };
  static const std::vector<Eigen::VectorXd> freeOnes = make(true), colliding = make(false);
  return free ? freeOnes : colliding;
}

template <typename Query>
void overConfigs3d(benchmark::State& state, bool free, Query query) {
  const auto& qs = configs3d(free);
  overList(state, qs, query);
  state.counters["configs"] = static_cast<double>(qs.size());
}

void BM_Sdf3dIsValid_RandomValid(benchmark::State& s) { overConfigs(s, true, isValidOf(sdf3d())); }
void BM_Sdf3dIsValid_Example1Start(benchmark::State& s) { atExample1(s, isValidOf(sdf3d())); }
void BM_Sdf3dClearance_RandomValid(benchmark::State& s) { overConfigs(s, true, clearanceOf(sdf3d())); }
void BM_Sdf3dClearance_Example1Start(benchmark::State& s) { atExample1(s, clearanceOf(sdf3d())); }
void BM_Sdf3dClearance_RandomFree(benchmark::State& s) { overConfigs3d(s, true, clearanceOf(sdf3d())); }
void BM_Sdf3dClearance_RandomColliding(benchmark::State& s) { overConfigs3d(s, false, clearanceOf(sdf3d())); }

/** The annulus test's batch (four configurations per kernel pass) as the planner calls it:
 *  clearanceBatch of `cols` configurations at a time on the calling thread. The time is per
 *  call; per_config is the time per configuration, what compares with the single calls. */
void annulusBatch(benchmark::State& s, bool clearance) {
  const auto& qs = configs(true);
  const auto cols = static_cast<Eigen::Index>(s.range(0));
  Eigen::MatrixXd m(4, static_cast<Eigen::Index>(qs.size()));
  for (std::size_t i = 0; i < qs.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = qs[i];
  Eigen::VectorXd out(cols);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> valid(cols);
  Eigen::Index i = 0;
  for (auto _ : s) {
    if (clearance) {
      annulus().clearanceBatch(m.middleCols(i, cols), out, 1);
      benchmark::DoNotOptimize(out.data());
    } else {
      annulus().isValidBatch(m.middleCols(i, cols), valid, 1);
      benchmark::DoNotOptimize(valid.data());
    }
    i = i + 2 * cols <= m.cols() ? i + cols : 0;
  }
  s.SetItemsProcessed(s.iterations() * cols);
  s.counters["per_config"] =
      benchmark::Counter(static_cast<double>(s.iterations() * cols), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_AnnulusClearanceBatch_RandomValid(benchmark::State& s) { annulusBatch(s, true); }
void BM_AnnulusIsValidBatch_RandomValid(benchmark::State& s) { annulusBatch(s, false); }

/** 1024 configurations per call through clearanceBatch on 2 threads; wall time per
 *  configuration (UseRealTime: the main thread's CPU time would leave out the worker's). */
void BM_Sdf3dClearanceBatch_RandomValid(benchmark::State& s) {
  const auto& qs = configs(true);
  Eigen::MatrixXd m(4, static_cast<Eigen::Index>(qs.size()));
  for (std::size_t i = 0; i < qs.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = qs[i];
  Eigen::VectorXd out(m.cols());
  for (auto _ : s) {
    sdf3d().clearanceBatch(m, out, 2);
    benchmark::DoNotOptimize(out.data());
  }
  s.SetItemsProcessed(s.iterations() * m.cols());
}

/** Loading the insulator scene's grid from the disk cache (a fresh process's first checker). */
void BM_Sdf3dCachedLoad(benchmark::State& s) {
  (void)sdf3d();  // make sure the cache file exists
  for (auto _ : s) {
    std::string why;
    auto loaded = DistanceGrid::load(sdf3d().gridInfo().file, sdf3d().grid()->key(), &why);
    if (!loaded) s.SkipWithError(why.c_str());
    benchmark::DoNotOptimize(loaded.get());
  }
  // The rescaling's slope bounds: the largest, and the largest within 20 mm of contact.
  const DistanceGrid& g = *sdf3d().grid();
  const double contact = sdf3d().interpolationError() + body().sphereRadius() + insulators().cavity->dangerThreshold;
  double near = 1.0;
  for (std::size_t b = 0; b < g.levelSlope().size(); ++b) {
    const double level = g.levelLo() + static_cast<double>(b) * g.levelWidth();
    if (level >= contact - 5.0 && level <= contact + 20.0) near = std::max(near, g.levelSlope()[b]);
  }
  s.counters["L_max"] = sdf3d().lipschitz();
  s.counters["L_contact_20mm"] = near;
  s.counters["MB"] = static_cast<double>(g.bytes()) / 1e6;
}

}  // namespace

BENCHMARK(BM_AnnulusIsValid_RandomValid);
BENCHMARK(BM_AnnulusIsValid_RandomAny);
BENCHMARK(BM_AnnulusIsValid_Example1Start);
BENCHMARK(BM_AnnulusClearance_RandomValid);
BENCHMARK(BM_AnnulusClearance_Example1Start);
BENCHMARK(BM_AnnulusClearanceBatch_RandomValid)->Arg(4)->Arg(8)->Arg(1024);
BENCHMARK(BM_AnnulusIsValidBatch_RandomValid)->Arg(4)->Arg(1024);
BENCHMARK(BM_FclIsValid_RandomValid);
BENCHMARK(BM_FclIsValid_RandomAny);
BENCHMARK(BM_FclIsValid_Example1Start);
BENCHMARK(BM_FclClearance_RandomValid);
BENCHMARK(BM_FclClearance_Example1Start);
BENCHMARK(BM_Fcl3dIsValid_RandomValid);
BENCHMARK(BM_Fcl3dIsValid_Example1Start);
BENCHMARK(BM_Fcl3dClearance_RandomValid);
BENCHMARK(BM_Fcl3dClearance_Example1Start);
BENCHMARK(BM_Sdf3dIsValid_RandomValid);
BENCHMARK(BM_Sdf3dIsValid_Example1Start);
BENCHMARK(BM_Sdf3dClearance_RandomValid);
BENCHMARK(BM_Sdf3dClearance_Example1Start);
BENCHMARK(BM_Sdf3dClearance_RandomFree);
BENCHMARK(BM_Sdf3dClearance_RandomColliding);
BENCHMARK(BM_Sdf3dClearanceBatch_RandomValid)->UseRealTime();
BENCHMARK(BM_Sdf3dCachedLoad)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
