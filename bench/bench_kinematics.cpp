// Kinematics hot paths, ns per call: FK2 tool pose, the sphere centres of the prototype's
// body model (BackboneGrid::compute, what every collision check starts with), IK1 cable
// changes and the tool Jacobian (IK2's inner step). Configurations: uniform within the joint
// limits from a fixed seed, cycled, so branch prediction cannot learn one q.
//
//   build-bench/bench/bench_kinematics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "bench_util.hpp"
#include "ccplan/collision/body_model.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/pcc.hpp"

namespace {

using namespace ccplan;

// 1024 configurations: more than the branch predictor can memorise, few enough to stay in L1/L2.
constexpr std::size_t kConfigs = 1024;

const std::vector<Eigen::VectorXd>& configs() {
  static const std::vector<Eigen::VectorXd> q = bench::randomConfigs(Robot::prototype(), kConfigs, 42);
  return q;
}

void BM_ToolPose(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const auto& q = configs();
  std::size_t k = 0;
  for (auto _ : state) {
    Eigen::Isometry3d T = toolPose(robot, q[k++ % kConfigs]);
    benchmark::DoNotOptimize(T);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_ToolPose);

void BM_SphereCentres(benchmark::State& state) {
  const BodyModel body(Robot::prototype());  // default spacing 10 mm
  const auto& q = configs();
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(body.numSpheres()));
  std::size_t k = 0;
  for (auto _ : state) {
    body.centres(q[k++ % kConfigs], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["spheres"] = static_cast<double>(body.numSpheres());
  // Per-sphere throughput: the unit the collision test pays per configuration.
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * body.numSpheres()));
}
BENCHMARK(BM_SphereCentres);

// The visitor form the checkers use (no buffer writes): the floor of any checker's cost.
void BM_SphereCentresVisit(benchmark::State& state) {
  const BodyModel body(Robot::prototype());
  const auto& q = configs();
  std::size_t k = 0;
  for (auto _ : state) {
    double acc = 0.0;
    body.grid().forEachPoint(q[k++ % kConfigs], [&](std::size_t, const Eigen::Vector3d& p) {
      acc += p.x() + p.y();
      return true;
    });
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * body.numSpheres()));
}
BENCHMARK(BM_SphereCentresVisit);

void BM_CableChanges(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const auto& q = configs();
  Eigen::VectorXd dl(static_cast<Eigen::Index>(robot.numCables()));
  std::size_t k = 0;
  for (auto _ : state) {
    cableChanges(robot, q[k++ % kConfigs], dl);  // the allocation-free overload
    benchmark::DoNotOptimize(dl.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_CableChanges);

void BM_ToolJacobian(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const auto& q = configs();
  std::size_t k = 0;
  for (auto _ : state) {
    auto J = toolJacobian(robot, q[k++ % kConfigs]);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_ToolJacobian);

}  // namespace

BENCHMARK_MAIN();
