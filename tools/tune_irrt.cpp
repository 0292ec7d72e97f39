// The experiment that chose IRRT-Connect's default Delta, T1, T2 (IRRTSettings): a grid of
// settings against many random start/goal pairs of valid configurations (fixed seed), in
// the default scene and in the 3-D scene, so the defaults are not tuned to Example 1 alone.
// Only pairs whose straight motion collides are used: those are the ones that need a planner.
// For each setting: solved runs, mean collision work (validity checks + clearance evaluations
// inside motion checks: the planner's cost, and unlike time free of the machine's noise),
// mean and median plan time, mean iterations, path nodes and path length. Prints a Markdown
// table sorted by mean work (best first), solved runs first.
//
//   tune_irrt [--pairs 60] [--seeds 2] [--scene FILE --checker fcl] [--time-limit 1]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "ccplan/motion.hpp"
#include "ccplan/plan.hpp"
#include "problem_suite.hpp"

using namespace ccplan;

int main(int argc, char** argv) {
  CLI::App app{"Grid search of IRRT-Connect's Delta, T1, T2 over random start/goal pairs"};
  int pairs = 60, seeds = 2;
  std::string sceneFile, checkerName;  // "": the checker that sees the whole scene
  double timeLimit = 1.0, maxPathExcess = 0.10;
  std::vector<double> deltas{0.15, 0.25, 0.35, 0.5, 0.7};
  std::vector<double> t1s{2.5, 3.5, 5.0};
  std::vector<double> t2s{0.5, 1.0, 2.0};
  app.add_option("--pairs", pairs, "random start/goal pairs");
  app.add_option("--seeds", seeds, "planner seeds per pair");
  app.add_option("--scene", sceneFile, "scene file (default: the default GIS scene)");
  app.add_option("--checker", checkerName, "annulus or fcl (default: the one that sees the whole scene)");
  app.add_option("--time-limit", timeLimit, "s per plan");
  app.add_option("--deltas", deltas, "Delta values")->delimiter(',');
  app.add_option("--t1", t1s, "T1 values")->delimiter(',');
  app.add_option("--t2", t2s, "T2 values")->delimiter(',');
  app.add_option("--max-path-excess", maxPathExcess,
                 "the rule: least work among settings that solve every run and whose mean path is at most this "
                 "fraction longer than the shortest mean path (path length costs execution time at the motors' limits)");
  int listSuite = 0;
  app.add_option("--list-suite", listSuite, "print the shared problem suite with N random pairs per part and exit");
  CLI11_PARSE(app, argc, argv);
  if (listSuite > 0) {
    bench::SuiteOptions so;
    so.randomPairs = static_cast<std::size_t>(listSuite);
    for (const bench::SuiteProblem& p : bench::problemSuite(so))
      std::cout << p.name << " " << p.sceneName << " " << p.checker->name() << " start " << p.start.transpose()
                << " goal " << p.goal.transpose() << "\n";
    return 0;
  }

  PlanProblem base;
  base.scene = sceneFile.empty() ? Scene::defaultScene() : loadScene(sceneFile);
  base.checkerName = checkerName;
  base.checker = problemChecker(base);
  base.scene.reset();  // the checker carries it now
  base.checkerName.clear();
  const Robot robot = base.checker->robot();

  // Random valid pairs, fixed seed.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto sample = [&] {
    for (;;) {
      Eigen::VectorXd q(robot.dof());
      for (std::size_t i = 0; i < robot.numSegments(); ++i) {
        const Segment& seg = robot.segment(i);
        q[2 * i] = seg.thetaMin + (seg.thetaMax - seg.thetaMin) * u(rng);
        q[2 * i + 1] = kTwoPi * u(rng);
      }
      if (base.checker->isValid(q)) return q;
    }
  };
  // Only pairs that need planning: the straight motion between them collides (pairs that
  // connect directly say nothing about the step).
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> problems;
  while (static_cast<int>(problems.size()) < pairs) {
    Eigen::VectorXd a = sample(), b = sample();
    if (!certifiedMotionCheck(*base.checker, a, b).valid) problems.emplace_back(a, b);
  }

  struct Row {
    double delta, t1, t2;
    int solved = 0, runs = 0;
    double work = 0, meanMs = 0, medianMs = 0, iterations = 0, pathNodes = 0, pathLength = 0;
    double rrtcWork = 0, rrtcMeanMs = 0, rrtcIterations = 0;
  };
  std::vector<Row> rows;
  for (double delta : deltas) {
    // The baseline at the same Delta (range), for the ratio.
    double rrtcMs = 0, rrtcIt = 0, rrtcWork = 0;
    int rrtcRuns = 0;
    for (const auto& pr : problems)
      for (int s = 0; s < seeds; ++s) {
        PlanProblem p = base;
        p.start = pr.first;
        p.goal = pr.second;
        PlanOptions o;
        o.planner = "rrtconnect";
        o.seed = static_cast<std::uint32_t>(s);
        o.timeLimit = timeLimit;
        o.irrt.delta = delta;
        const PlanResult r = plan(p, o);
        rrtcMs += r.metrics.planTimeS * 1e3;
        rrtcIt += static_cast<double>(r.metrics.iterations);
        rrtcWork += static_cast<double>(r.metrics.validityChecks + r.metrics.clearanceEvaluations);
        ++rrtcRuns;
      }
    for (double t1 : t1s)
      for (double t2 : t2s) {
        if (t2 > t1) continue;
        Row row{delta, t1, t2};
        std::vector<double> times;
        for (const auto& pr : problems)
          for (int s = 0; s < seeds; ++s) {
            PlanProblem p = base;
            p.start = pr.first;
            p.goal = pr.second;
            PlanOptions o;
            o.seed = static_cast<std::uint32_t>(s);
            o.timeLimit = timeLimit;
            o.irrt.delta = delta;
            o.irrt.t1 = t1;
            o.irrt.t2 = t2;
            const PlanResult r = plan(p, o);
            ++row.runs;
            if (r.solved()) ++row.solved;
            times.push_back(r.metrics.planTimeS * 1e3);
            row.iterations += static_cast<double>(r.metrics.iterations);
            row.pathNodes += static_cast<double>(r.metrics.pathNodes);
            row.pathLength += r.metrics.pathLength;
            row.work += static_cast<double>(r.metrics.validityChecks + r.metrics.clearanceEvaluations);
          }
        std::sort(times.begin(), times.end());
        for (double t : times) row.meanMs += t;
        row.meanMs /= row.runs;
        row.medianMs = times[times.size() / 2];
        row.iterations /= row.runs;
        row.pathNodes /= row.runs;
        row.pathLength /= row.runs;
        row.work /= row.runs;
        row.rrtcWork = rrtcWork / rrtcRuns;
        row.rrtcMeanMs = rrtcMs / rrtcRuns;
        row.rrtcIterations = rrtcIt / rrtcRuns;
        rows.push_back(row);
      }
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    if (a.solved != b.solved) return a.solved > b.solved;
    return a.work < b.work;
  });
  std::printf("%d random pairs (straight motion in collision) x %d seeds, scene %s, checker %s, time limit %.2f s\n\n", pairs, seeds,
              sceneFile.empty() ? "default" : sceneFile.c_str(), base.checker->name().c_str(), timeLimit);
  std::printf("| Delta | T1 | T2 | solved | work | mean ms | median ms | iterations | path nodes | path length rad |"
              " RRTConnect work | RRTConnect mean ms | RRTConnect iterations |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %.2f | %.1f | %.1f | %d/%d | %.0f | %.3f | %.3f | %.1f | %.1f | %.2f | %.0f | %.3f | %.1f |\n", r.delta, r.t1,
                r.t2, r.solved, r.runs, r.work, r.meanMs, r.medianMs, r.iterations, r.pathNodes, r.pathLength, r.rrtcWork,
                r.rrtcMeanMs, r.rrtcIterations);

  // The rule that picks the default (README, "Choosing Delta, T1, T2").
  double shortest = std::numeric_limits<double>::infinity();
  for (const Row& r : rows)
    if (r.solved == r.runs) shortest = std::min(shortest, r.pathLength);
  for (const Row& r : rows)  // sorted by work
    if (r.solved == r.runs && r.pathLength <= (1.0 + maxPathExcess) * shortest) {
      std::printf("\nchosen (least work, every run solved, mean path <= %.0f %% over the shortest, %.2f rad): "
                  "Delta %.2f, T1 %.1f, T2 %.1f (work %.0f, path %.2f rad)\n",
                  100.0 * maxPathExcess, shortest, r.delta, r.t1, r.t2, r.work, r.pathLength);
      return 0;
    }
  std::printf("\nno setting solved every run\n");
  return 0;
}
