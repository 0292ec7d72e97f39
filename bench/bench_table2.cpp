// The paper's Table 2 from N runs per cell: Examples 1 and 2 x {IRRT-Connect, stock
// RRTConnect with range = Delta}, on the same space, checker and certified motion validator
// (plan() does this). Both planners run the same seeds, interleaved seed by seed, so machine
// noise falls on both alike and the IRRT / RRTConnect ratios are measured in the same run.
// Every returned path is re-checked densely, independently of the motion validator, and the
// failures are counted (must be 0; the exit status is 1 otherwise).
//
//   build-bench/bench/bench_table2                       # default scene, annulus, 100 runs
//   build-bench/bench/bench_table2 --runs 1000 --seed 7 --json table2.json
//   build-bench/bench/bench_table2 --scene scenes/gis550_insulators.json --checker fcl
//   build-bench/bench/bench_table2 --scene scenes/gis550_insulators.json --checker sdf
//
// smoke-args: --runs 3
// smoke-args: --runs 3 --checker fcl
// smoke-args: --runs 3 --checker fcl --scene scenes/gis550_insulators.json
// smoke-args: --runs 3 --checker sdf --scene scenes/gis550_insulators.json
#include <chrono>
#include <ctime>
#include <limits>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench_util.hpp"
#include "ccplan/version.hpp"

namespace {

using namespace ccplan;
using Json = nlohmann::ordered_json;

/** One row of the paper's Table 2 (docs/method.md); the paper gives no tree-node counts. */
struct PaperRow {
  double iterations, leafNodes, pathNodes, timeMs;
};

std::optional<PaperRow> paperRow(int example, const std::string& planner) {
  static const std::map<std::pair<int, std::string>, PaperRow> rows = {
      {{1, "rrtconnect"}, {150, 46, 19, 17}},
      {{1, "irrt"}, {48, 12, 8, 11}},
      {{2, "rrtconnect"}, {2, 8, 8, 2}},
      {{2, "irrt"}, {5, 5, 4, 2}},
  };
  const auto it = rows.find({example, planner});
  if (it == rows.end()) return std::nullopt;
  return it->second;
}

/** The paper's headline for Example 1: IRRT-Connect against RRT-Connect. */
constexpr double kPaperIterationsRatio = 0.32;  // -68 %
constexpr double kPaperTimeRatio = 0.65;        // -35 %

struct Cell {
  int example = 0;
  std::string planner;
  std::size_t runs = 0, solved = 0, denseFailures = 0;
  std::vector<double> iterations, treeNodes, leafNodes, rawNodes, pathNodes, solveMs, callMs, callCpuMs, pathLength;
  double eps = 0.0;
  std::string firstFailure;

  Json toJson() const {
    Json j;
    j["example"] = example;
    j["planner"] = planner;
    j["runs"] = runs;
    j["solved"] = solved;
    j["iterations_mean"] = bench::mean(iterations);
    j["iterations_median"] = bench::median(iterations);
    j["tree_nodes_mean"] = bench::mean(treeNodes);
    j["leaf_nodes_mean"] = bench::mean(leafNodes);
    j["path_nodes_raw_mean"] = bench::mean(rawNodes);
    j["path_nodes_mean"] = bench::mean(pathNodes);
    j["path_length_mean"] = bench::mean(pathLength);
    j["time_ms_mean"] = bench::mean(solveMs);
    j["time_ms_median"] = bench::median(solveMs);
    j["plan_call_ms_mean"] = bench::mean(callMs);
    j["plan_call_ms_median"] = bench::median(callMs);
    j["plan_call_cpu_ms_median"] = bench::median(callCpuMs);
    j["step_eps"] = eps;
    j["dense_failures"] = denseFailures;
    if (const auto p = paperRow(example, planner))
      j["paper"] = {{"iterations", p->iterations}, {"leaf_nodes", p->leafNodes}, {"path_nodes", p->pathNodes},
                    {"time_ms", p->timeMs}};
    return j;
  }
};

std::string withPaper(double ours, const std::optional<PaperRow>& p, double PaperRow::*field, int precision) {
  char buf[64];
  if (p)
    std::snprintf(buf, sizeof buf, "%.*f (%.0f)", precision, ours, (*p).*field);
  else
    std::snprintf(buf, sizeof buf, "%.*f", precision, ours);
  return buf;
}

void printTable(const std::vector<Cell>& cells) {
  std::printf("%-2s %-11s %7s %5s | %-12s %6s %-11s | %5s %-9s | %7s %-12s | %s\n", "ex", "planner", "solved", "dense",
              "iterations", "tree", "leaf nodes", "path", "pruned", "time ms", "", "plan() call ms");
  std::printf("%-2s %-11s %7s %5s | %-12s %6s %-11s | %5s %-9s | %7s %-12s | %s\n", "", "", "", "fails",
              "(paper)", "nodes", "(paper)", "raw", "(paper)", "mean", "median (p.)", "median wall / cpu");
  std::printf("%s\n", std::string(118, '-').c_str());
  for (const Cell& c : cells) {
    const auto p = paperRow(c.example, c.planner);
    char solved[16];
    std::snprintf(solved, sizeof solved, "%zu/%zu", c.solved, c.runs);
    std::printf("%-2d %-11s %7s %5zu | %-12s %6.1f %-11s | %5.1f %-9s | %7.3f %-12s | %.3f / %.3f\n", c.example,
                c.planner.c_str(), solved, c.denseFailures,
                withPaper(bench::mean(c.iterations), p, &PaperRow::iterations, 1).c_str(), bench::mean(c.treeNodes),
                withPaper(bench::mean(c.leafNodes), p, &PaperRow::leafNodes, 1).c_str(), bench::mean(c.rawNodes),
                withPaper(bench::mean(c.pathNodes), p, &PaperRow::pathNodes, 1).c_str(), bench::mean(c.solveMs),
                withPaper(bench::median(c.solveMs), p, &PaperRow::timeMs, 3).c_str(), bench::median(c.callMs),
                bench::median(c.callCpuMs));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ccplan: the paper's Table 2 (IRRT-Connect vs RRT-Connect) from N seeded runs per cell"};
  std::size_t runs = 100;
  std::uint32_t seed = 0;
  std::string scenePath, checkerName, jsonPath, planners = "irrt,rrtconnect", examples = "1,2";
  double timeLimit = 1.0, recheckStep = 0.1;
  IRRTOptions irrt = IRRTOptions::paper();  // Table 2 is the paper's algorithm, not the tuned defaults
  app.add_option("--runs", runs, "runs per cell (seeds seed .. seed + runs - 1)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "first seed");
  app.add_option("--scene", scenePath, "scene JSON (default: docs/method.md's default scene)");
  app.add_option("--checker", checkerName, "annulus|fcl|sdf|sdf:CELL_MM (default: the one that sees the whole scene)");
  app.add_option("--json", jsonPath, "also write the numbers as one JSON object to this file");
  app.add_option("--planners", planners, "comma list of plan() planner names");
  app.add_option("--examples", examples, "comma list of example ids (1 = large change, 2 = small change)");
  app.add_option("--time-limit", timeLimit, "s per plan")->check(CLI::PositiveNumber);
  app.add_option("--recheck-step", recheckStep, "dense re-check: largest backbone point move between samples, mm")
      ->check(CLI::PositiveNumber);
  app.add_option("--delta", irrt.delta, "IRRT Delta, rad (also RRTConnect's range)");
  app.add_option("--t1", irrt.t1, "IRRT T1, rad");
  app.add_option("--t2", irrt.t2, "IRRT T2, rad");
  CLI11_PARSE(app, argc, argv);

  CheckerPtr checker;
  Scene scene;
  try {
    scene = bench::loadBenchScene(scenePath);
    checker = bench::makeBenchChecker(checkerName, scene);
  } catch (const std::exception& e) {
    std::cerr << "bench_table2: " << e.what() << "\n";
    return 2;
  }
  std::vector<bench::Example> chosen;
  for (const std::string& id : bench::splitList(examples)) {
    bool found = false;
    for (const bench::Example& e : bench::paperExamples())
      if (std::to_string(e.id) == id) {
        chosen.push_back(e);
        found = true;
      }
    if (!found) {
      std::cerr << "bench_table2: unknown example '" << id << "' (known: 1, 2)\n";
      return 2;
    }
  }
  const std::vector<std::string> plannerList = bench::splitList(planners);

  std::printf("ccplan %s, Table 2: %zu runs per cell, seeds %u..%zu, scene %s, checker %s, time limit %.3g s\n",
              CCPLAN_VERSION, runs, seed, static_cast<std::size_t>(seed) + runs - 1, scene.source.c_str(),
              checker->name().c_str(), timeLimit);
  std::printf("IRRT Delta %.3f, T1 %.3f, T2 %.3f rad; RRTConnect range = Delta. Dense re-check: <= %.3g mm per sample\n\n",
              irrt.delta, irrt.t1, irrt.t2, recheckStep);

  std::vector<Cell> cells;
  for (const bench::Example& e : chosen) {
    PlanProblem problem;
    problem.robot = checker->robot();
    problem.checker = checker;
    problem.start = e.start;
    problem.goal = e.goal;
    std::vector<Cell> row(plannerList.size());
    for (std::size_t p = 0; p < plannerList.size(); ++p) {
      row[p].example = e.id;
      row[p].planner = plannerList[p];
    }
    for (std::size_t k = 0; k < runs; ++k) {
      for (std::size_t p = 0; p < plannerList.size(); ++p) {
        PlanOptions options;
        options.planner = plannerList[p];
        options.seed = static_cast<std::uint32_t>(seed + k);
        options.timeLimit = timeLimit;
        options.irrt = irrt;
        if (options.planner != "irrt") options.range = irrt.delta;  // the paper's comparison: range = Delta
        const double c0 = bench::threadCpuMs();
        const auto t0 = std::chrono::steady_clock::now();
        const PlanResult r = plan(problem, options);
        const auto t1 = std::chrono::steady_clock::now();
        const double c1 = bench::threadCpuMs();
        if (r.status != PlanStatus::Solved && r.status != PlanStatus::Timeout) {
          std::cerr << "bench_table2: example " << e.id << ", " << options.planner << ": " << toString(r.status)
                    << ": " << r.message << "\n";
          return 2;
        }
        Cell& c = row[p];
        const PlanMetrics& m = r.metrics;
        ++c.runs;
        c.iterations.push_back(static_cast<double>(m.iterations));
        c.treeNodes.push_back(static_cast<double>(m.treeNodes));
        c.leafNodes.push_back(static_cast<double>(m.leafNodes));
        c.solveMs.push_back(m.planTimeS * 1e3);
        c.callMs.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        c.callCpuMs.push_back(c1 - c0);
        c.eps = m.stepEps;
        if (r.solved()) {
          ++c.solved;
          c.rawNodes.push_back(static_cast<double>(m.pathNodesRaw));
          c.pathNodes.push_back(static_cast<double>(m.pathNodes));
          c.pathLength.push_back(m.pathLength);
          // The re-check of both the returned path and the raw one the trees gave.
          const bool free = bench::densePathFree(*checker, r.path, recheckStep) &&
                            (r.rawPath.empty() || bench::densePathFree(*checker, r.rawPath, recheckStep));
          const bool ends = configDistance(r.path.front(), e.start) < 1e-9 && configDistance(r.path.back(), e.goal) < 1e-6;
          if (!free || !ends) {
            ++c.denseFailures;
            if (c.firstFailure.empty())
              c.firstFailure = "seed " + std::to_string(options.seed) + (free ? ": wrong end points" : ": collision");
          }
        }
      }
    }
    cells.insert(cells.end(), row.begin(), row.end());
  }

  printTable(cells);

  // Ratios IRRT / RRTConnect per example, and the paper's targets.
  Json ratios = Json::array();
  Json targets = Json::array();
  const Cell* irrtCell = nullptr;
  auto find = [&](int ex, const std::string& planner) -> const Cell* {
    for (const Cell& c : cells)
      if (c.example == ex && c.planner == planner) return &c;
    return nullptr;
  };
  std::printf("\nIRRT / RRTConnect (same seeds, same run)       iterations   time mean   time median\n");
  for (const bench::Example& e : chosen) {
    const Cell* a = find(e.id, "irrt");
    const Cell* b = find(e.id, "rrtconnect");
    if (!a || !b) continue;
    const double ri = bench::mean(a->iterations) / bench::mean(b->iterations);
    const double rt = bench::mean(a->solveMs) / bench::mean(b->solveMs);
    const double rm = bench::median(a->solveMs) / bench::median(b->solveMs);
    std::printf("  example %d                                     %6.3f      %6.3f      %6.3f\n", e.id, ri, rt, rm);
    ratios.push_back({{"example", e.id}, {"iterations_mean", ri}, {"time_mean", rt}, {"time_median", rm}});
    if (e.id == 1) {
      irrtCell = a;
      std::printf("  example 1: iterations %+.0f %%, time %+.0f %% (mean) / %+.0f %% (median); paper: -68 %%, -35 %%\n",
                  (ri - 1.0) * 100.0, (rt - 1.0) * 100.0, (rm - 1.0) * 100.0);
      targets.push_back({{"name", "iterations ratio <= 0.32"}, {"value", ri}, {"pass", ri <= kPaperIterationsRatio}});
      targets.push_back({{"name", "time ratio (median) <= 0.65"}, {"value", rm}, {"pass", rm <= kPaperTimeRatio}});
    }
  }
  if (!irrtCell) irrtCell = find(1, "irrt");
  if (irrtCell) {
    const double limitMs = checker->name() == "annulus" ? 1.0 : 10.0;
    const double med = bench::median(irrtCell->solveMs), call = bench::median(irrtCell->callMs);
    targets.push_back({{"name", "IRRT example 1 median time <= " + std::to_string(static_cast<int>(limitMs)) + " ms"},
                       {"value", med}, {"pass", med <= limitMs}});
    targets.push_back({{"name", "IRRT example 1 median plan() call <= " + std::to_string(static_cast<int>(limitMs)) +
                                    " ms"},
                       {"value", call}, {"pass", call <= limitMs}});
  }
  std::size_t failures = 0;
  for (const Cell& c : cells) failures += c.denseFailures;
  // The targets are set for docs/method.md's default scene; elsewhere they are not evaluated.
  const Scene defaults = Scene::defaultScene();
  const Cavity& d = *defaults.cavity;
  const bool defaultScene = scene.obstacles.empty() && scene.cavity && scene.cavity->center == d.center &&
                            scene.cavity->shellRadius == d.shellRadius &&
                            scene.cavity->conductorRadius == d.conductorRadius &&
                            scene.cavity->dangerThreshold == d.dangerThreshold;
  if (!defaultScene) targets = Json::array();
  std::printf(defaultScene ? "\nTargets (the paper's ratios):\n" : "\nTargets (the paper's ratios): set for the default scene, not evaluated here\n");
  for (const Json& t : targets)
    std::printf("  %-44s %8.3f  %s\n", t["name"].get<std::string>().c_str(), t["value"].get<double>(),
                t["pass"].get<bool>() ? "pass" : "MISS");
  std::printf("Dense re-check failures: %zu (must be 0)\n", failures);
  for (const Cell& c : cells)
    if (!c.firstFailure.empty())
      std::printf("  example %d %s: first failure at %s\n", c.example, c.planner.c_str(), c.firstFailure.c_str());

  if (!jsonPath.empty()) {
    Json j;
    j["version"] = CCPLAN_VERSION;
    j["config"] = {{"runs", runs},          {"seed", seed},
                   {"scene", scene.source}, {"checker", checker->name()},
                   {"time_limit_s", timeLimit}, {"recheck_step_mm", recheckStep},
                   {"delta", irrt.delta},   {"t1", irrt.t1},
                   {"t2", irrt.t2},
                   {"time", "solve + pruning as plan() reports (planTimeS); plan_call: the whole plan() call"}};
    Json jc = Json::array();
    for (const Cell& c : cells) jc.push_back(c.toJson());
    j["cells"] = jc;
    j["ratios"] = ratios;
    j["paper_headline"] = {{"iterations_ratio", kPaperIterationsRatio}, {"time_ratio", kPaperTimeRatio}};
    j["targets"] = targets;
    j["dense_failures"] = failures;
    std::ofstream out(jsonPath);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "bench_table2: cannot write " << jsonPath << "\n";
      return 2;
    }
  }
  return failures == 0 ? 0 : 1;
}
