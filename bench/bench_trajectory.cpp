// Trajectory evaluation (the controller's per-period call) and construction from a planned
// path: rest-to-rest, and blended with certification against the annulus checker.
#include <benchmark/benchmark.h>

#include <vector>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/trajectory/trajectory.hpp"

using namespace ccplan;

namespace {

Eigen::VectorXd vec(double a, double b, double c, double d) {
  Eigen::VectorXd q(4);
  q << a, b, c, d;
  return q;
}

/** Ten collision-free waypoints near the paper's Example 1 start (default scene). */
std::vector<Eigen::VectorXd> tenWaypoints() {
  return {vec(1.5708, 2.3562, 1.10, 3.9270), vec(1.64, 2.00, 0.98, 3.91), vec(1.73, 1.80, 0.93, 3.51),
          vec(1.59, 2.24, 0.29, 2.95),       vec(1.83, 2.56, 0.84, 3.09), vec(1.43, 2.59, 1.17, 2.88),
          vec(1.27, 2.58, 1.47, 2.88),       vec(0.98, 2.39, 1.30, 3.00), vec(0.90, 2.20, 1.10, 3.20),
          vec(0.80, 2.00, 1.00, 3.40)};
}

void BM_Evaluate(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const Trajectory tr(robot, tenWaypoints());
  Eigen::VectorXd q(4), qd(4), qdd(4), dl(6), dld(6);
  double t = 0.0;
  const double dt = tr.duration() / 997.0;
  for (auto _ : state) {
    tr.evaluate(t, q, qd, qdd, dl, dld);
    benchmark::DoNotOptimize(dl.data());
    t += dt;
    if (t > tr.duration()) t = 0.0;
  }
}
BENCHMARK(BM_Evaluate);

void BM_EvaluateJoints(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const Trajectory tr(robot, tenWaypoints());
  Eigen::VectorXd q(4), qd(4), qdd(4);
  double t = 0.0;
  const double dt = tr.duration() / 997.0;
  for (auto _ : state) {
    tr.evaluateJoints(t, q, qd, qdd);
    benchmark::DoNotOptimize(q.data());
    t += dt;
    if (t > tr.duration()) t = 0.0;
  }
}
BENCHMARK(BM_EvaluateJoints);

void BM_BuildRestToRest10(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const auto path = tenWaypoints();
  for (auto _ : state) {
    Trajectory tr(robot, path);
    benchmark::DoNotOptimize(tr.duration());
  }
}
BENCHMARK(BM_BuildRestToRest10)->Unit(benchmark::kMicrosecond);

void BM_BuildBlended10(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const AnnulusChecker checker(BodyModel(robot), *Scene::defaultScene().cavity);
  const auto path = tenWaypoints();
  TrajectoryOptions opt;
  opt.blend = true;
  for (auto _ : state) {
    Trajectory tr(robot, path, {}, opt, &checker);
    benchmark::DoNotOptimize(tr.duration());
  }
}
BENCHMARK(BM_BuildBlended10)->Unit(benchmark::kMicrosecond);

void BM_Sample50ms(benchmark::State& state) {
  const Robot robot = Robot::prototype();
  const Trajectory tr(robot, tenWaypoints());
  for (auto _ : state) benchmark::DoNotOptimize(tr.sample(0.05).data());
  state.counters["rows"] = static_cast<double>(tr.sample(0.05).rows());
}
BENCHMARK(BM_Sample50ms)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
