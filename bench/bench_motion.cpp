// Motion checks: the certified check (motion/certified_motion.hpp; accepted motions are free for the
// continuous body) against OMPL's DiscreteMotionValidator at the resolution that moves no
// backbone point more than 1 mm between samples (free only at the samples). Both go
// through SpaceInformation::checkMotion, as in the planners; the annulus checker of the
// default scene.
//
// The discrete resolution. Along a straight motion with joint velocity dq (per unit
// fraction) every backbone point moves at most sum_j L_j |dq_j| (pointSpeedBound), and
// sum_j L_j |dq_j| <= ||L||_2 ||dq||_2 with L_j the per-joint bounds taken at the joint
// limits (theta = thetaMax, where they are largest). ||dq||_2 is the C-space distance, so a
// C-space step of h = 1 mm / ||L||_2 moves no point more than 1 mm; OMPL's resolution is a
// fraction of the space's maximum extent: h / getMaximumExtent().
//
//   build-bench/bench/bench_motion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <functional>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "bench_util.hpp"
#include "ccplan/planning/ompl/adapters.hpp"

namespace {

using namespace ccplan;
namespace ob = ompl::base;

enum class Validator { Certified, Discrete };

/** One SpaceInformation with either validator; counters for checks per motion. */
struct MotionSetup {
  std::shared_ptr<RunCounters> counters = std::make_shared<RunCounters>();
  std::shared_ptr<ConfigSpace> space;
  ob::SpaceInformationPtr si;
  double resolution = 0.0;  ///< OMPL's state validity checking resolution (discrete)

  MotionSetup(const CheckerPtr& checker, Validator kind, double maxPointStepMm = 1.0) {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    space = std::make_shared<ConfigSpace>(checker->robot());
    si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<CheckerValidity>(si, checker, counters));
    if (kind == Validator::Certified) {
      si->setMotionValidator(std::make_shared<CertifiedMotionValidator>(si, checker, 0.1, counters));
    } else {
      const double step = maxPointStepMm / bench::maxPointSpeedPerRadian(checker->robot());  // rad
      resolution = step / space->getMaximumExtent();
      si->setStateValidityCheckingResolution(resolution);
      si->setMotionValidator(std::make_shared<ob::DiscreteMotionValidator>(si));
    }
    si->setup();
  }
};

/** OMPL states of the motions, allocated once. */
struct Motions {
  std::vector<ob::ScopedState<>> from, to;
  Motions(const MotionSetup& setup, const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& motions) {
    for (const auto& m : motions) {
      from.emplace_back(setup.space);
      to.emplace_back(setup.space);
      setup.space->fromEigen(m.first, from.back().get());
      setup.space->fromEigen(m.second, to.back().get());
    }
  }
  std::size_t size() const { return from.size(); }
};

const CheckerPtr& checker() {
  static const CheckerPtr c = bench::makeBenchChecker("annulus", Scene::defaultScene());
  return c;
}

std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> exampleMotion(int id) {
  const bench::Example e = bench::paperExamples()[static_cast<std::size_t>(id - 1)];
  return {{e.start, e.goal}};
}

// Planner-sized edges: up to 1.6 rad (IRRT's greedy step 2 eps at Delta = 0.4, eps = 2 Delta).
const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& randomValidMotions() {
  static const auto m = bench::randomMotions(*checker(), 256, 1.6, true, 7);
  return m;
}
const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& randomEdges() {
  static const auto m = bench::randomMotions(*checker(), 256, 1.6, false, 8);
  return m;
}

void runMotions(benchmark::State& state, Validator kind,
                const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& motions, double maxPointStepMm) {
  const MotionSetup setup(checker(), kind, maxPointStepMm);
  const Motions m(setup, motions);
  std::size_t k = 0, valid = 0;
  setup.counters->reset();
  for (auto _ : state) {
    const std::size_t i = k++ % m.size();
    const bool ok = setup.si->checkMotion(m.from[i].get(), m.to[i].get());
    valid += ok ? 1 : 0;
    benchmark::DoNotOptimize(ok);
  }
  const double n = static_cast<double>(state.iterations());
  // Work per motion: clearance evaluations (certified) or isValid calls (discrete).
  const double evals = kind == Validator::Certified ? static_cast<double>(setup.counters->clearanceEvaluations)
                                                    : static_cast<double>(setup.counters->validityChecks);
  state.counters["evals_per_motion"] = evals / n;
  state.counters["valid_fraction"] = static_cast<double>(valid) / n;
  if (kind == Validator::Discrete) state.counters["resolution"] = setup.resolution;
}

// The direct call, without OMPL's state and virtual-call plumbing.
void BM_CertifiedDirect_Example2(benchmark::State& state) {
  const auto m = exampleMotion(2);
  const Checker& c = *checker();
  std::size_t evals = 0;
  for (auto _ : state) {
    const MotionCheck r = certifiedMotionCheck(c, m[0].first, m[0].second);
    evals += r.evaluations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["evals_per_motion"] = static_cast<double>(evals) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CertifiedDirect_Example2);

const bool kRegistered = [] {
  struct Case {
    const char* name;
    std::function<std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>()> motions;
  };
  const std::vector<Case> cases = {
      {"Example2_valid", [] { return exampleMotion(2); }},
      {"Example1_invalid", [] { return exampleMotion(1); }},
      {"RandomValid", [] { return randomValidMotions(); }},
      {"RandomEdges", [] { return randomEdges(); }},
  };
  for (const Case& c : cases) {
    auto motions = c.motions;
    benchmark::RegisterBenchmark((std::string("BM_Motion/Certified/") + c.name).c_str(),
                                 [motions](benchmark::State& s) { runMotions(s, Validator::Certified, motions(), 1.0); });
    benchmark::RegisterBenchmark((std::string("BM_Motion/Discrete1mm/") + c.name).c_str(),
                                 [motions](benchmark::State& s) { runMotions(s, Validator::Discrete, motions(), 1.0); });
  }
  // The discrete check at the dense re-check's 0.1 mm, for scale (still only samples).
  benchmark::RegisterBenchmark("BM_Motion/Discrete0.1mm/Example2_valid",
                               [](benchmark::State& s) { runMotions(s, Validator::Discrete, exampleMotion(2), 0.1); });
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
