// The experiment that chooses IRRT-Connect's defaults (IRRTOptions): candidate settings
// against stock RRTConnect at its best range, on the fixed problem suite of
// bench/problem_suite.hpp (the paper's Examples 1 and 2, random colliding pairs in the default
// scene, random colliding pairs in the 3-D insulator scene). Every problem runs every seed under
// every configuration in turn (interleaved, in an order shuffled anew for every problem and
// seed), so the machine's load falls on all alike, and no configuration always follows the
// same one (in a fixed order the defaults' row, right after the RRTConnect rows, measured 0.10
// slower than the same setting's grid row among the other IRRT-Connect rows).
//
// RRTConnect runs at each range of --ranges; its best range for a part is the one with the
// least median time that solves every run. A candidate's score is the geometric mean, over the
// parts, of its median time over that best RRTConnect's (each part counts alike, however many
// problems it has); the rule: least score among the candidates that solve every run and whose
// mean path in every part is no longer than the best RRTConnect's. The worst part's ratio is
// printed too. Time is solve() alone (with IRRT-Connect's pruning) on plan()'s OMPL set-up, the
// same clock for both planners. The paths of the current defaults and of the paper preset (all candidates with
// --recheck-all) are re-checked densely (bench_util.hpp), independently of the certified
// motion validator.
//
//   tune_irrt                                   # the grid behind the defaults (docs/planning.md)
//   tune_irrt --pairs 20 --seeds 10 --prune 0 --deltas 1.4,2,3  # what pruning costs
//   tune_irrt --list-suite 3                    # print the suite and exit
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <vector>

#include <ompl/geometric/PathGeometric.h>

#include "ccplan/planning/ompl/setup.hpp"
#include "ccplan/planning/plan.hpp"
#include "problem_suite.hpp"

using namespace ccplan;

namespace {

struct Config {
  std::string label;
  PlanOptions options;
  bool recheck = false;  ///< dense re-check of every path
};

/** What one run gave: solve time alone (plan() also times reading the planner's graph, which
 *  costs per tree node and would favour the planner with the smaller trees).
 */
struct Run {
  bool solved = false;
  double ms = 0.0, length = 0.0;
  std::vector<Eigen::VectorXd> path;
};

/** One timed solve() of IRRT-Connect (with its pruning) or RRTConnect on the OMPL set-up
 *  plan() solves, so the experiment measures the planners as the library assembles them. */
Run solveOnce(const bench::SuiteProblem& sp, const PlanOptions& o) {
  namespace ob = ompl::base;
  namespace og = ompl::geometric;
  PlanProblem problem;
  problem.checker = sp.checker;
  problem.start = sp.start;
  problem.goal = sp.goal;
  const og::SimpleSetupPtr setup = ompl_setup::makeSimpleSetup(problem, o);
  // Set up before the clock starts: SimpleSetup::solve would set up inside it.
  setup->setup();
  Run run;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = setup->getPlanner()->solve(ob::timedPlannerTerminationCondition(o.timeLimit));
  run.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  run.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (run.solved) {
    const auto& path = static_cast<const og::PathGeometric&>(*setup->getProblemDefinition()->getSolutionPath());
    run.length = path.length();
    const std::size_t dof = sp.checker->robot().dof();
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
      run.path.emplace_back(ConfigSpace::view(path.getState(i), dof));
  }
  return run;
}

struct Cell {
  std::vector<double> ms, length;
  int runs = 0, solved = 0, recheckFailures = 0;
};

std::string multipliersText(const std::vector<double>& m) {
  std::ostringstream os;
  for (std::size_t i = 0; i < m.size(); ++i) os << (i ? "," : "") << m[i];
  return os.str();
}

std::string describe(const IRRTOptions& s) {
  std::ostringstream os;
  os << "D" << s.delta << " T" << s.t1 << "/" << s.t2 << " m" << multipliersText(s.multipliers)
     << (s.largestFirst ? " largest-first" : " increasing") << (s.greedyConnect ? " greedy-connect" : " plain-connect")
     << (s.tryDirect ? " direct" : "") << (s.balance ? "" : " no-balance") << (s.prune ? "" : " no-prune") << (s.stepPrior ? "" : " no-prior") << (s.lazy ? " lazy" : "");
  return os.str();
}

std::vector<double> parseList(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"IRRT-Connect candidate settings against RRTConnect at its best range, on the problem suite"};
  int pairs = 20, seeds = 10, listSuite = 0;
  bool no3d = false, recheckAll = false;
  double timeLimit = 1.0;
  std::vector<double> ranges{0.5, 1.0, 1.4, 1.87, 2.5, 3.5, 5.0, 7.0, 10.0};
  std::vector<double> deltas{1.4, 2.0, 3.0};
  std::vector<double> t1s{5.0}, t2s{1.0};
  std::vector<std::string> multiplierSets{"0.5,1,1.5,2", "1,2", "2"};
  std::vector<int> orders{0, 1}, connects{1, 0}, balances{1, 0}, prunes{1}, directs{1, 0}, lazies{1};
  app.add_option("--pairs", pairs, "random start/goal pairs per random part of the suite");
  app.add_option("--seeds", seeds, "planner seeds per problem");
  app.add_flag("--no-3d", no3d, "leave out the 3-D scene's part");
  app.add_option("--time-limit", timeLimit, "s per plan");
  app.add_option("--ranges", ranges, "RRTConnect ranges")->delimiter(',');
  app.add_option("--deltas", deltas, "Delta values")->delimiter(',');
  app.add_option("--t1", t1s, "T1 values")->delimiter(',');
  app.add_option("--t2", t2s, "T2 values")->delimiter(',');
  app.add_option("--multipliers", multiplierSets, "greedy multiplier sets, each \"a,b,...\" (repeat the option)");
  app.add_option("--orders", orders, "largestFirst values (0 = the paper's increasing order)")->delimiter(',');
  app.add_option("--connect", connects, "greedyConnect values (1 = the paper)")->delimiter(',');
  app.add_option("--balance", balances, "balance values")->delimiter(',');
  app.add_option("--prune", prunes, "prune values")->delimiter(',');
  app.add_option("--direct", directs, "tryDirect values")->delimiter(',');
  app.add_option("--lazy", lazies, "lazy values")->delimiter(',');
  app.add_flag("--recheck-all", recheckAll, "densely re-check every candidate's paths (slow), not only the named ones");
  app.add_option("--list-suite", listSuite, "print the problem suite with N random pairs per part and exit");
  CLI11_PARSE(app, argc, argv);

  bench::SuiteOptions so;
  so.randomPairs = static_cast<std::size_t>(listSuite > 0 ? listSuite : pairs);
  so.include3d = !no3d;
  const std::vector<bench::SuiteProblem> suite = bench::problemSuite(so);
  if (listSuite > 0) {
    for (const bench::SuiteProblem& p : suite)
      std::cout << p.name << " " << p.sceneName << " " << p.checker->name() << " start " << p.start.transpose()
                << " goal " << p.goal.transpose() << "\n";
    return 0;
  }
  const std::vector<std::string> parts = bench::suiteParts(suite);

  // Baselines, then the named candidates, then the grid.
  std::vector<Config> configs;
  for (double r : ranges) {
    Config c;
    c.label = "rrtconnect range " + std::to_string(r).substr(0, 4);
    c.options.planner = "rrtconnect";
    c.options.range = r;
    configs.push_back(c);
  }
  const std::size_t firstCandidate = configs.size();
  {
    Config c;
    c.label = "defaults";
    c.recheck = true;
    configs.push_back(c);
    c.label = "paper";
    c.options.irrt = IRRTOptions::paper();
    configs.push_back(c);
  }
  for (double delta : deltas)
    for (double t1 : t1s)
      for (double t2 : t2s)
        for (const std::string& mt : multiplierSets)
          for (int order : orders)
            for (int connect : connects)
              for (int balance : balances)
                for (int prune : prunes)
                  for (int direct : directs)
                  for (int lazy : lazies) {
                  if (t2 > t1) continue;
                  Config c;
                  IRRTOptions& s = c.options.irrt;
                  s.delta = delta;
                  s.t1 = t1;
                  s.t2 = t2;
                  s.multipliers = parseList(mt);
                  s.largestFirst = order != 0;
                  s.greedyConnect = connect != 0;
                  s.balance = balance != 0;
                  s.prune = prune != 0;
                  s.tryDirect = direct != 0;
                  s.lazy = lazy != 0;
                  c.label = describe(s);
                  c.recheck = recheckAll;
                  configs.push_back(c);
                }
  for (Config& c : configs) c.options.timeLimit = timeLimit;

  // cells[config][part]
  std::vector<std::map<std::string, Cell>> cells(configs.size());
  std::vector<std::size_t> order(configs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937 shuffler(1);
  for (const bench::SuiteProblem& sp : suite)
    for (int s = 0; s < seeds; ++s) {
      std::shuffle(order.begin(), order.end(), shuffler);
      for (const std::size_t k : order) {
        PlanOptions o = configs[k].options;
        o.seed = static_cast<std::uint32_t>(s);
        const Run r = solveOnce(sp, o);
        Cell& cell = cells[k][sp.part];
        ++cell.runs;
        cell.ms.push_back(r.ms);
        if (!r.solved) continue;
        ++cell.solved;
        cell.length.push_back(r.length);
        if (configs[k].recheck && !bench::densePathFree(*sp.checker, r.path)) ++cell.recheckFailures;
      }
    }

  // RRTConnect's best range per part.
  std::map<std::string, std::size_t> best;
  for (const std::string& part : parts) {
    double bestMs = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < firstCandidate; ++k) {
      const Cell& c = cells[k][part];
      const double m = bench::median(c.ms);
      if (c.solved == c.runs && m < bestMs) {
        bestMs = m;
        best[part] = k;
      }
    }
  }

  std::printf("problem suite: %zu problems (%d random pairs per random part), %d seeds each, time limit %.2f s\n\n",
              suite.size(), pairs, seeds, timeLimit);
  std::printf("RRTConnect, median plan ms (solved/runs) per part; * = best range of the part\n\n| range |");
  for (const std::string& part : parts) std::printf(" %s |", part.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < parts.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (std::size_t k = 0; k < firstCandidate; ++k) {
    std::printf("| %.2f |", configs[k].options.range.value_or(configs[k].options.irrt.delta));
    for (const std::string& part : parts) {
      const Cell& c = cells[k][part];
      std::printf(" %.3f%s (%d/%d), path %.2f |", bench::median(c.ms), best.count(part) && best[part] == k ? "*" : "",
                  c.solved, c.runs, bench::mean(c.length));
    }
    std::printf("\n");
  }

  struct Score {
    std::size_t k;
    double geomean, worst;
    bool eligible;
  };
  std::vector<Score> scores;
  for (std::size_t k = firstCandidate; k < configs.size(); ++k) {
    Score sc{k, 0.0, 0.0, true};
    for (const std::string& part : parts) {
      const Cell& c = cells[k][part];
      if (!best.count(part)) {
        sc.eligible = false;
        continue;
      }
      const Cell& b = cells[best[part]][part];
      const double ratio = bench::median(c.ms) / bench::median(b.ms);
      sc.worst = std::max(sc.worst, ratio);
      sc.geomean += std::log(ratio) / static_cast<double>(parts.size());
      if (c.solved != c.runs || c.recheckFailures > 0 || bench::mean(c.length) > bench::mean(b.length))
        sc.eligible = false;
    }
    sc.geomean = std::exp(sc.geomean);
    scores.push_back(sc);
  }
  std::sort(scores.begin(), scores.end(), [](const Score& a, const Score& b) {
    if (a.eligible != b.eligible) return a.eligible;
    return a.geomean < b.geomean;
  });

  std::printf("\nIRRT-Connect candidates, per part: median plan ms, ratio to the best RRTConnect (time; mean path "
              "length), solved/runs; sorted by the geometric mean time ratio, eligible first\n\n| setting | geomean ratio | worst ratio |");
  for (const std::string& part : parts) std::printf(" %s |", part.c_str());
  std::printf("\n|---|---|---|");
  for (std::size_t i = 0; i < parts.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const Score& sc : scores) {
    std::printf("| %s%s | %.2f | %.2f |", configs[sc.k].label.c_str(), sc.eligible ? "" : " (not eligible)", sc.geomean,
                sc.worst);
    for (const std::string& part : parts) {
      const Cell& c = cells[sc.k][part];
      const Cell& b = cells[best.count(part) ? best[part] : 0][part];
      std::printf(" %.3f: %.2fx; %.2fx, %d/%d%s |", bench::median(c.ms), bench::median(c.ms) / bench::median(b.ms),
                  bench::mean(c.length) / bench::mean(b.length), c.solved, c.runs,
                  configs[sc.k].recheck ? (c.recheckFailures ? " UNSAFE" : " certified") : "");
    }
    std::printf("\n");
  }
  for (const Score& sc : scores)
    if (sc.eligible) {
      std::printf("\nchosen (least geometric mean ratio; every run solved, paths no longer than the best RRTConnect's): "
                  "%s\n",
                  configs[sc.k].label.c_str());
      return 0;
    }
  std::printf("\nno candidate is eligible\n");
  return 0;
}
