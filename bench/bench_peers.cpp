// Peer benchmark: ccplan against plain OMPL as a user writes it, on the fixed problem suite
// (problem_suite.hpp: the paper's Examples 1 and 2 and random pairs in the default scene,
// random pairs in the 3-D insulator scene, that part once with its default checker sdf and
// once with fcl). Every competitor runs the same problems and seeds in one run, each in
// processes of its own round by round (below; with --one-process all in this one, interleaved
// seed by seed, the order rotating), so machine noise falls on all alike and the ratios to
// ccplan's default planner are measured in the same run (on thread CPU time, which preemption
// by other processes does not inflate; wall time is printed beside it).
//
// Competitors:
//   ompl            RealVectorStateSpace with the joint bounds (phi an ordinary real in
//                   [0, 2 pi]), a StateValidityChecker calling the checker's isValid, OMPL's
//                   DiscreteMotionValidator at its default resolution (0.01 of the space's
//                   extent), stock RRTConnect: the code of OMPL's tutorials.
//   ompl_safe       the same at a resolution at which no backbone point moves more than
//                   --safe-point-step mm between two checked states (safeResolution below).
//   ccplan_rrtconnect  plan() with planner "rrtconnect" (certified motions).
//   ccplan_irrt     plan() with its defaults: the reference (ratio 1). plan() keeps the planner
//                   of each set-up (checker and options) per thread, so after a part's first
//                   call it solves on a kept planner, as plain OMPL reuses its SpaceInformation.
//   ccplan_planner  a Planner built once per part and solved on (what plan() keeps).
// The three RRTConnect families run at their default range and at every --ranges value; the
// table shows the default and the best (most solved, then lowest median) range per suite part.
//
// Every returned path is re-checked densely afterwards, independently of every planner (the
// 3-D scene with the exact fcl checker), along the motion the robot would execute (ccplan:
// shorter arc in phi; plain OMPL: linear in the four numbers). ccplan must have 0 unsafe
// paths (exit status 1 otherwise); OMPL's count is reported.
//
//   build/bench/bench_peers                                  # 20 runs / pairs per part
//   build/bench/bench_peers --runs 100 --pairs 60 --ompl-log peers_
//   build/bench/bench_peers --parts example1,random_default --ranges 0.5,1,3
//
// Each competitor (a family at one range) plans in processes of its own (fork, after the
// suite is built; the parent plans nothing): the problems in --rounds rounds of
// consecutive ones, each round every competitor in a process of its own (their order rotating
// by round), which first plans one problem untimed, as a program that plans only with it has
// planned before; what the processes send back fills the same tables. In one process ccplan's
// kept planners and plain OMPL's allocations share the caches and the heap, and one
// competitor's memory slowed another's plans by up to a third (docs/benchmarks.md); isolated,
// each plans as a program using only it would, and the rounds spread the machine's drift
// over all. --one-process plans every competitor in this process instead, seed by seed.
//
// --ompl-log PREFIX writes one OMPL benchmark log per suite part (PREFIX<part>.log), in the
// format of ompl::tools::Benchmark::saveResultsToFile (written by that very function), which
// ompl_benchmark_statistics.py and Planner Arena load; ccplan's planners are sections of it.
//
// smoke-args: --runs 2 --pairs 2 --ranges 1 --time-limit 0.2 --parts example1,example2,random_default
// smoke-args: --runs 1 --pairs 1 --ranges 1 --time-limit 0.2 --recheck-step 0.5 --parts example1_3d,random_3d --families ompl,ccplan_irrt
// smoke-args: --runs 3 --pairs 2 --ranges 1 --time-limit 0.2 --parts example1,random_default --one-process
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/tools/benchmark/MachineSpecs.h>
#include <ompl/tools/config/MagicConstants.h>

#include "bench_util.hpp"
#include "ccplan/planning/ompl/setup.hpp"
#include "ccplan/planning/planner.hpp"
#include "ccplan/version.hpp"
#include "problem_suite.hpp"

namespace {

using namespace ccplan;
namespace ob = ompl::base;
namespace og = ompl::geometric;

/** A competitor family; each runs at one or several ranges. */
enum class Family { Ompl, OmplSafe, CcplanRrtconnect, CcplanIrrt, CcplanPlanner };

const char* familyName(Family f) {
  switch (f) {
    case Family::Ompl: return "ompl";
    case Family::OmplSafe: return "ompl_safe";
    case Family::CcplanRrtconnect: return "ccplan_rrtconnect";
    case Family::CcplanIrrt: return "ccplan_irrt";
    case Family::CcplanPlanner: return "ccplan_planner";
  }
  return "?";
}

/** What the table calls a family. */
const char* familyLabel(Family f) {
  switch (f) {
    case Family::Ompl: return "plain OMPL, RRTConnect, DiscreteMotionValidator default resolution";
    case Family::OmplSafe: return "plain OMPL, RRTConnect, DiscreteMotionValidator safe resolution";
    case Family::CcplanRrtconnect: return "ccplan plan(), rrtconnect (certified)";
    case Family::CcplanIrrt: return "ccplan plan(), irrt defaults (certified)";
    case Family::CcplanPlanner: return "ccplan Planner reused, irrt defaults (certified)";
  }
  return "?";
}

struct Competitor {
  Family family;
  double range = 0.0;  ///< 0: the planner's own default
  std::string logName() const {
    std::string r = range > 0.0 ? std::to_string(range) : std::string("default");
    if (range > 0.0) {
      r.erase(r.find_last_not_of('0') + 1);
      if (r.back() == '.') r.pop_back();
      std::replace(r.begin(), r.end(), '.', 'p');  // table names of OMPL's script: no dots
    }
    return std::string(familyName(family)) + (family == Family::CcplanIrrt || family == Family::CcplanPlanner ? "" : "_range_" + r);
  }
};

/** One run's answer, whoever planned. */
struct Outcome {
  bool solved = false;
  ob::PlannerStatus::StatusType status = ob::PlannerStatus::UNKNOWN;
  double wallMs = 0.0;    ///< the whole call that turns (start, goal) into a path
  double cpuMs = 0.0;     ///< the same call's thread CPU time (what preemption on a shared machine does not add)
  double length = 0.0;    ///< C-space length of the motion the robot executes, rad
  double rangeUsed = 0.0; ///< the step the planner ran with (after its own defaulting)
  std::size_t graphStates = 0;
  std::vector<Eigen::VectorXd> path;
};

/** OMPL's state sampler with its generator seeded, so a seed gives the same run for every
 *  competitor family that samples this way. */
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/** Stock RRTConnect; only its own generator seeded (a protected member). */
class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

/** Plain OMPL for one checker, built once per suite part as a user would: the joint bounds as
 *  a RealVectorStateSpace, isValid as the validity checker, and OMPL's default motion
 *  validator (DiscreteMotionValidator) at the given resolution. */
class PlainOmpl {
 public:
  PlainOmpl(CheckerPtr checker, std::optional<double> resolution) : checker_(std::move(checker)) {
    const Robot& robot = checker_->robot();
    dof_ = robot.dof();
    space_ = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof_));
    ob::RealVectorBounds bounds(static_cast<unsigned>(dof_));
    for (std::size_t i = 0; i < robot.numSegments(); ++i) {
      bounds.setLow(static_cast<unsigned>(2 * i), robot.segment(i).thetaMin);
      bounds.setHigh(static_cast<unsigned>(2 * i), robot.segment(i).thetaMax);
      bounds.setLow(static_cast<unsigned>(2 * i + 1), 0.0);
      bounds.setHigh(static_cast<unsigned>(2 * i + 1), kTwoPi);
    }
    space_->setBounds(bounds);
    space_->setStateSamplerAllocator(
        [this](const ob::StateSpace* s) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(s, seed_); });
    si_ = std::make_shared<ob::SpaceInformation>(space_);
    const CheckerPtr c = checker_;
    const std::size_t dof = dof_;
    si_->setStateValidityChecker([c, dof](const ob::State* s) {
      return c->isValid(Eigen::Map<const Eigen::VectorXd>(s->as<ob::RealVectorStateSpace::StateType>()->values,
                                                          static_cast<Eigen::Index>(dof)));
    });
    if (resolution) si_->setStateValidityCheckingResolution(*resolution);
    si_->setup();
  }
  PlainOmpl(const PlainOmpl&) = delete;
  PlainOmpl& operator=(const PlainOmpl&) = delete;

  const ob::SpaceInformationPtr& si() const { return si_; }

  Outcome solve(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, double range, std::uint32_t seed,
                double timeLimit) {
    Outcome out;
    seed_ = seed;
    const double c0 = bench::threadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    ob::ScopedState<ob::RealVectorStateSpace> s(space_), g(space_);
    for (std::size_t i = 0; i < dof_; ++i) {
      s[static_cast<unsigned>(i)] = start[static_cast<Eigen::Index>(i)];
      g[static_cast<unsigned>(i)] = goal[static_cast<Eigen::Index>(i)];
    }
    auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
    pdef->setStartAndGoalStates(s, g);
    auto planner = std::make_shared<SeededRRTConnect>(si_, seed);
    if (range > 0.0) planner->setRange(range);
    planner->setProblemDefinition(pdef);
    planner->setup();
    // OMPL's solve(double) polls the clock from a second thread for limits of 1 s and more;
    // creating and joining that thread costs more than planning these problems, so the
    // deadline is checked in the planner's loop, as plan() does.
    const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(timeLimit));
    out.status = status;
    out.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
    if (out.solved) {
      const auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
      for (std::size_t k = 0; k < path.getStateCount(); ++k) {
        const double* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
        out.path.emplace_back(Eigen::Map<const Eigen::VectorXd>(v, static_cast<Eigen::Index>(dof_)));
      }
    }
    out.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.cpuMs = bench::threadCpuMs() - c0;
    // Outside the timed call: the length as the robot executes it (linear in all four numbers),
    // and the size of the trees.
    for (std::size_t k = 1; k < out.path.size(); ++k) out.length += (out.path[k] - out.path[k - 1]).norm();
    out.rangeUsed = planner->getRange();
    ob::PlannerData data(si_);
    planner->getPlannerData(data);
    out.graphStates = data.numVertices();
    return out;
  }

 private:
  CheckerPtr checker_;
  std::size_t dof_ = 0;
  std::uint32_t seed_ = 0;
  std::shared_ptr<ob::RealVectorStateSpace> space_;
  ob::SpaceInformationPtr si_;
};

ob::PlannerStatus::StatusType toOmplStatus(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved: return ob::PlannerStatus::EXACT_SOLUTION;
    case PlanStatus::Timeout: return ob::PlannerStatus::TIMEOUT;
    case PlanStatus::InvalidStart: return ob::PlannerStatus::INVALID_START;
    case PlanStatus::InvalidGoal: return ob::PlannerStatus::INVALID_GOAL;
    default: return ob::PlannerStatus::ABORT;
  }
}

/** The re-check checker as the tables name it: "fcl (8192-sided shell)" for the 3-D one. */
std::string recheckName(const Checker& c) {
  const auto* fcl = dynamic_cast<const FclChecker*>(&c);
  return fcl ? "fcl (" + std::to_string(fcl->options().shellSides) + "-sided shell)" : c.name();
}

/** One ccplan plan: plan() (everything built per call), or a solve on `reused`, the Planner a
 *  controller builds once for its robot and scene (Family::CcplanPlanner). */
Outcome runCcplan(const CheckerPtr& checker, const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                  const Competitor& c, std::uint32_t seed, double timeLimit, Planner* reused = nullptr) {
  PlanProblem problem;
  problem.checker = checker;
  problem.start = start;
  problem.goal = goal;
  PlanOptions options;
  options.seed = seed;
  options.timeLimit = timeLimit;
  if (c.family == Family::CcplanRrtconnect) {
    options.planner = "rrtconnect";
    if (c.range > 0.0) options.range = c.range;  // 0: the planner's own default
  }
  const double c0 = bench::threadCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r = reused ? reused->solve(start, goal, seed) : plan(problem, options);
  Outcome out;
  out.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.cpuMs = bench::threadCpuMs() - c0;
  out.status = toOmplStatus(r.status);
  out.solved = r.solved();
  out.length = r.metrics.pathLength;
  out.graphStates = r.metrics.treeNodes;
  if (c.family == Family::CcplanRrtconnect)  // unset: what OMPL's SelfConfig picks in setup()
    out.rangeUsed = c.range > 0.0 ? c.range
                                  : ompl_setup::makeSimpleSetup(problem, options)->getSpaceInformation()->getMaximumExtent() *
                                        ompl::magic::MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION;
  out.path = std::move(r.path);
  return out;
}

/** One competitor's numbers on one suite part. */
struct Cell {
  Competitor competitor;
  std::vector<double> wallMs, cpuMs, lengths;
  std::size_t runs = 0, solved = 0, unsafe = 0;
  double rangeUsed = 0.0;
  std::string firstUnsafe;
  ompl::tools::Benchmark::PlannerExperiment log;
};

/** The OMPL benchmark log, written by OMPL's own saveResultsToFile: a Benchmark whose
 *  experiment record is filled from runs made here (ccplan's included) instead of by
 *  Benchmark::benchmark(). */
class LogWriter : public ompl::tools::Benchmark {
 public:
  LogWriter(og::SimpleSetup& setup, const std::string& name) : ompl::tools::Benchmark(setup, name) {}
  CompleteExperiment& experiment() { return exp_; }
};

std::string fmt(double v, int precision = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

/** DiscreteMotionValidator checks states at most longestValidSegment = resolution * extent
 *  apart in the space's (Euclidean) distance. Along a segment, every backbone point moves at
 *  most sum_j L_j |dq_j| <= ||L||_2 ||dq||_2 per unit (motion/certified_motion.hpp's bound; L at the joint
 *  limits, maxPointSpeedPerRadian), so between two checked states no point moves more than
 *  pointStep when longestValidSegment = pointStep / ||L||_2. A collision between samples
 *  then reaches at most pointStep / 2 mm into the danger zone: safe at the dense re-check's
 *  resolution, not certified. */
double safeResolution(const Robot& robot, const ob::SpaceInformation& si, double pointStep) {
  return pointStep / bench::maxPointSpeedPerRadian(robot) / si.getMaximumExtent();
}

/** One suite part: its problems (one per run) and the checker that plans / re-checks them. */
struct Part {
  std::string name, sceneName;
  CheckerPtr checker, recheck;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> problems;
  std::vector<std::uint32_t> seeds;
};

/** One run, as the tables and the log need it (plain data: an isolated competitor's process sends
 *  it to the parent through a pipe). */
struct Record {
  std::size_t cell = 0, problem = 0;
  bool solved = false, ends = false, unsafe = false;
  int status = 0;
  double wallMs = 0.0, cpuMs = 0.0, length = 0.0, rangeUsed = 0.0;
  std::size_t segments = 0, graphStates = 0;
};

/** What one part's runs are planned and re-checked with. */
struct PartRun {
  const Part& part;
  PlainOmpl& ompl;
  PlainOmpl& omplSafe;
  Planner& reused;
  double timeLimit, recheckStep;
};

/** Plans problem k with competitor `cell`'s planner (timed), then, unless `recheck` is false
 *  (an untimed warm-up plan), re-checks the path densely (not timed). */
Record runOne(const PartRun& p, std::size_t cell, const Competitor& c, std::size_t k, bool recheck = true) {
  const auto& [start, goal] = p.part.problems[k];
  const std::uint32_t seed = p.part.seeds[k];
  Outcome o;
  const bench::Interpolation interpolation =
      c.family == Family::Ompl || c.family == Family::OmplSafe ? bench::Interpolation::Linear
                                                               : bench::Interpolation::ShorterArc;
  if (c.family == Family::Ompl)
    o = p.ompl.solve(start, goal, c.range, seed, p.timeLimit);
  else if (c.family == Family::OmplSafe)
    o = p.omplSafe.solve(start, goal, c.range, seed, p.timeLimit);
  else if (c.family == Family::CcplanPlanner)
    o = runCcplan(p.part.checker, start, goal, c, seed, p.timeLimit, &p.reused);
  else
    o = runCcplan(p.part.checker, start, goal, c, seed, p.timeLimit);
  Record r;
  r.cell = cell;
  r.problem = k;
  r.solved = o.solved;
  r.status = static_cast<int>(o.status);
  r.wallMs = o.wallMs;
  r.cpuMs = o.cpuMs;
  r.length = o.length;
  r.rangeUsed = o.rangeUsed;
  r.graphStates = o.graphStates;
  if (o.solved) r.segments = o.path.size() - 1;
  if (o.solved && recheck) {
    r.ends = (o.path.front() - start).norm() < 1e-9 && configDistance(o.path.back(), goal) < 1e-6;
    r.unsafe = !r.ends || !bench::densePathFree(*p.part.recheck, o.path, p.recheckStep, interpolation);
  }
  return r;
}

/** Enters one run into its cell and the cell's OMPL log. */
void enter(Cell& cell, const Record& r, std::uint32_t seed) {
  ++cell.runs;
  cell.wallMs.push_back(r.wallMs);
  cell.cpuMs.push_back(r.cpuMs);
  cell.rangeUsed = r.rangeUsed;
  if (r.solved) {
    ++cell.solved;
    cell.lengths.push_back(r.length);
    if (r.unsafe) {
      ++cell.unsafe;
      if (cell.firstUnsafe.empty())
        cell.firstUnsafe = "seed " + std::to_string(seed) + (r.ends ? ": collision" : ": wrong end points");
    }
  }
  ompl::tools::Benchmark::RunProperties run;
  run["time REAL"] = std::to_string(r.wallMs * 1e-3);
  run["cpu time REAL"] = std::to_string(r.cpuMs * 1e-3);
  run["solved BOOLEAN"] = r.solved ? "1" : "0";
  run["status ENUM"] = std::to_string(r.status);
  run["unsafe BOOLEAN"] = r.unsafe ? "1" : "0";
  run["seed INTEGER"] = std::to_string(seed);
  run["problem INTEGER"] = std::to_string(r.problem);
  run["graph states INTEGER"] = std::to_string(r.graphStates);
  if (r.solved) {
    run["solution length REAL"] = std::to_string(r.length);
    run["solution segments INTEGER"] = std::to_string(r.segments);
  }
  cell.log.runs.push_back(std::move(run));
}

/** Plans problems [first, last) with one competitor in a child process (fork; the
 *  parent plans nothing, so the child holds no other competitor's kept planners or memory) and
 *  enters the records it sends back. The child first plans the problem after the last, not
 *  entered: a program that plans with only this competitor has planned before (its allocator
 *  warm, plan()'s planner kept), and a forked process pays a page fault for every page it
 *  first writes. Throws std::runtime_error when the child cannot be made or fails. */
void runIsolated(const PartRun& p, std::vector<Cell>& cells, std::size_t cell, std::size_t first, std::size_t last) {
  std::fflush(nullptr);  // the child must not write the parent's buffered output again
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fd[0]);
    int code = 0;
    try {
      (void)runOne(p, cell, cells[cell].competitor, last % p.part.problems.size(), /*recheck=*/false);
      for (std::size_t k = first; k < last; ++k) {
        const Record r = runOne(p, cell, cells[cell].competitor, k);
        const char* b = reinterpret_cast<const char*>(&r);
        for (std::size_t done = 0; done < sizeof r;) {
          const ssize_t n = write(fd[1], b + done, sizeof r - done);
          if (n < 0 && errno == EINTR) continue;  // a signal before any byte went: write again
          if (n <= 0) _exit(3);
          done += static_cast<std::size_t>(n);
        }
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_peers (isolated run): %s\n", e.what());
      code = 4;
    }
    close(fd[1]);
    _exit(code);
  }
  close(fd[1]);
  std::size_t received = 0;
  Record r;
  for (;;) {
    std::size_t got = 0;
    char* b = reinterpret_cast<char*>(&r);
    while (got < sizeof r) {
      const ssize_t n = read(fd[0], b + got, sizeof r - got);
      if (n < 0 && errno == EINTR) continue;  // a signal, not the end of the records
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (got != sizeof r) break;
    enter(cells[r.cell], r, p.part.seeds[r.problem]);
    ++received;
  }
  close(fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || received != last - first)
    throw std::runtime_error("the isolated runs of " + cells[cell].competitor.logName() + " failed (" +
                             std::to_string(received) + " of " + std::to_string(last - first) + " reported)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ccplan against plain OMPL (same problems, interleaved seeds, paths re-certified)"};
  std::size_t runs = 20, pairs = 20;
  std::uint32_t seed = 0;
  double timeLimit = 1.0, recheckStep = 0.1, safePointStep = 0.1;
  std::string partsArg = "example1,example2,random_default,example1_3d,random_3d,random_3d_fcl";
  std::string familiesArg = "ompl,ompl_safe,ccplan_rrtconnect,ccplan_irrt,ccplan_planner";
  std::string rangesArg = "0.25,0.5,1,3", logPrefix;
  app.add_option("--runs", runs, "seeds per paper example (seed .. seed + runs - 1)")->check(CLI::PositiveNumber);
  app.add_option("--pairs", pairs, "random start/goal pairs per random part (pair i: seed + i)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "first planner seed");
  app.add_option("--parts", partsArg, "comma list of example1, example2, random_default, example1_3d, random_3d, random_3d_fcl");
  app.add_option("--families", familiesArg, "comma list of ompl, ompl_safe, ccplan_rrtconnect, ccplan_irrt");
  app.add_option("--ranges", rangesArg, "RRTConnect ranges (rad) swept besides each planner's default");
  app.add_option("--time-limit", timeLimit, "s per plan")->check(CLI::PositiveNumber);
  app.add_option("--recheck-step", recheckStep, "dense re-check: largest backbone point move between samples, mm")
      ->check(CLI::PositiveNumber);
  app.add_option("--safe-point-step", safePointStep,
                 "ompl_safe: largest backbone point move between two states its motion validator checks, mm")
      ->check(CLI::PositiveNumber);
  app.add_option("--ompl-log", logPrefix, "write OMPL benchmark logs, one per part: PREFIX<part>.log");
  bool oneProcess = false;
  std::size_t rounds = 10;
  app.add_flag("--one-process", oneProcess,
               "plan every competitor in this process, seed by seed (default: each in processes of its own, so "
               "that no other competitor's kept planners or memory are in its caches)");
  app.add_option("--rounds", rounds, "rounds of consecutive problems per part (each competitor in one process per round)")
      ->check(CLI::PositiveNumber)
      ->excludes("--one-process");
  CLI11_PARSE(app, argc, argv);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  std::vector<Family> families;
  for (const std::string& f : bench::splitList(familiesArg)) {
    bool found = false;
    for (Family k : {Family::Ompl, Family::OmplSafe, Family::CcplanRrtconnect, Family::CcplanIrrt, Family::CcplanPlanner})
      if (f == familyName(k)) {
        families.push_back(k);
        found = true;
      }
    if (!found) {
      std::cerr << "bench_peers: unknown family '" << f << "' (ompl, ompl_safe, ccplan_rrtconnect, ccplan_irrt, ccplan_planner)\n";
      return 2;
    }
  }
  std::vector<double> ranges = {0.0};
  try {
    for (const std::string& r : bench::splitList(rangesArg)) {
      const double v = std::stod(r);
      if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(r);
      ranges.push_back(v);
    }
  } catch (const std::exception&) {
    std::cerr << "bench_peers: --ranges must be positive numbers, got '" << rangesArg << "'\n";
    return 2;
  }
  std::vector<Competitor> competitors;
  for (Family f : families) {
    if (f == Family::CcplanIrrt || f == Family::CcplanPlanner)
      competitors.push_back({f, 0.0});
    else
      for (double r : ranges) competitors.push_back({f, r});
  }
  const std::vector<std::string> partNames = bench::splitList(partsArg);
  const std::vector<std::string> known = {"example1", "example2", "random_default", "example1_3d", "random_3d",
                                          "random_3d_fcl"};
  for (const std::string& p : partNames)
    if (std::find(known.begin(), known.end(), p) == known.end()) {
      std::cerr << "bench_peers: unknown part '" << p << "'\n";
      return 2;
    }
  auto wanted = [&](const std::string& p) {
    return std::find(partNames.begin(), partNames.end(), p) != partNames.end();
  };

  // The suite: problem_suite.hpp's problems; random_3d_fcl is random_3d's problems planned
  // with the fcl checker. Re-checks: the default scene's exact annulus test, and the exact
  // fcl checker in the 3-D scene.
  std::vector<Part> parts;
  try {
    bench::SuiteOptions so;
    so.randomPairs = pairs;
    so.include3d = wanted("random_3d") || wanted("random_3d_fcl") || wanted("example1_3d");
    so.example1In3d = wanted("example1_3d");
    const std::vector<bench::SuiteProblem> suite = bench::problemSuite(so);
    // The 3-D re-check: FCL with a shell polygon of 8192 sides. The default 128 lie up to
    // 0.075 mm inside the shell circle (FclChecker::representationError), which made motions
    // that stay 0.0-0.075 mm clear of the real shell count as collisions: every "unsafe" path
    // of plain OMPL at the safe resolution was one (the planner's exact cavity said free).
    // 8192 sides: at most 2e-5 mm.
    CheckerPtr fcl3d, recheck3d;
    for (const std::string& name : partNames) {
      const std::string source = name == "random_3d_fcl" ? "random_3d" : name;
      Part part;
      part.name = name;
      for (const bench::SuiteProblem& p : suite) {
        if (p.part != source) continue;
        part.sceneName = p.sceneName;
        const bool threeD = !p.scene->obstacles.empty();
        if (threeD && !fcl3d) {
          fcl3d = bench::makeBenchChecker("fcl", *p.scene);
          FclOptions fine;
          fine.shellSides = 8192;
          recheck3d = std::make_shared<FclChecker>(BodyModel(Robot::prototype()), *p.scene, fine);
        }
        part.checker = name == "random_3d_fcl" ? fcl3d : p.checker;
        part.recheck = threeD ? recheck3d : p.checker;
        part.problems.emplace_back(p.start, p.goal);
      }
      if (part.problems.empty()) throw std::runtime_error("the suite has no part '" + source + "'");
      // A paper example is one problem planned with runs seeds; a random pair is planned once.
      if (source.rfind("example", 0) == 0) part.problems.resize(runs, part.problems.front());
      for (std::size_t k = 0; k < part.problems.size(); ++k) part.seeds.push_back(seed + static_cast<std::uint32_t>(k));
      parts.push_back(std::move(part));
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_peers: " << e.what() << "\n";
    return 2;
  }

  std::printf("ccplan %s peer benchmark: time limit %.3g s per plan, dense re-check <= %.3g mm per sample\n",
              CCPLAN_VERSION, timeLimit, recheckStep);
  std::printf("time = the call that turns (start, goal) into a path: plan() for ccplan (after its first call\n"
              "with a part's checker and options, on the planner it keeps for them); for plain OMPL a new\n"
              "ProblemDefinition + RRTConnect + setup + solve on a SpaceInformation built once per part. Thread CPU time ranks and compares (wall time beside it\n"
              "also counts preemption on a shared machine). Medians over all runs (failures at their time).\n");
  if (oneProcess)
    std::printf("every competitor in this process, seed by seed (--one-process)\n\n");
  else
    std::printf("each competitor in processes of its own: %zu rounds of consecutive problems per part (fewer when a part\n"
                "has fewer problems), one process per competitor and round, which first plans one problem untimed\n\n",
                rounds);

  std::size_t ccplanUnsafe = 0;
  struct SummaryCell {
    std::string part, column, text;
  };
  std::vector<SummaryCell> summary;
  for (const Part& part : parts) {
    const Robot& robot = part.checker->robot();
    PlainOmpl ompl(part.checker, std::nullopt);  // OMPL's default resolution
    const double safeRes = safeResolution(robot, *ompl.si(), safePointStep);
    PlainOmpl omplSafe(part.checker, safeRes);
    std::printf("## %s (scene %s, checker %s, re-check %s, %zu runs)\n", part.name.c_str(), part.sceneName.c_str(),
                part.checker->name().c_str(), recheckName(*part.recheck).c_str(), part.problems.size());
    std::printf("ompl resolution %.4g (longest valid segment %.4g rad); ompl_safe %.3g (%.3g rad: %.3g mm / %.1f "
                "mm/rad, the point-speed bound at the joint limits)\n",
                ompl.si()->getStateValidityCheckingResolution(),
                ompl.si()->getStateValidityCheckingResolution() * ompl.si()->getMaximumExtent(), safeRes,
                safeRes * ompl.si()->getMaximumExtent(), safePointStep, bench::maxPointSpeedPerRadian(robot));

    PlanOptions reusedOptions;
    reusedOptions.timeLimit = timeLimit;
    Planner reused(part.checker, reusedOptions);  // built once per part, outside the timing
    std::vector<Cell> cells(competitors.size());
    for (std::size_t c = 0; c < competitors.size(); ++c) cells[c].competitor = competitors[c];
    const auto partStart = ompl::time::now();
    const auto wallStart = std::chrono::steady_clock::now();
    const PartRun run{part, ompl, omplSafe, reused, timeLimit, recheckStep};
    try {
      if (!oneProcess) {
        // Rounds of consecutive problems; in each, every competitor in a process of its own,
        // their order rotating by round.
        const std::size_t n = part.problems.size(), numRounds = std::min(rounds, n);
        for (std::size_t r = 0; r < numRounds; ++r)
          for (std::size_t i = 0; i < cells.size(); ++i)
            runIsolated(run, cells, (i + r) % cells.size(), n * r / numRounds, n * (r + 1) / numRounds);
      } else {
        for (std::size_t k = 0; k < part.problems.size(); ++k)
          for (std::size_t i = 0; i < competitors.size(); ++i) {
            // Rotating the order per seed: no competitor always runs first (cold caches) or last.
            const std::size_t c = (i + k) % competitors.size();
            enter(cells[c], runOne(run, c, cells[c].competitor, k), part.seeds[k]);
          }
      }
    } catch (const std::exception& e) {
      std::cerr << "bench_peers: " << e.what() << "\n";
      return 2;
    }
    const double totalS = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();

    // The reference and, per family, the best range.
    const Cell* ref = nullptr;
    for (const Cell& c : cells)
      if (c.competitor.family == Family::CcplanIrrt) ref = &c;
    const double refMs = ref ? bench::median(ref->cpuMs) : std::nan("");
    auto better = [](const Cell& a, const Cell& b) {  // more solved first, then the lower median
      if (a.solved != b.solved) return a.solved > b.solved;
      return bench::median(a.cpuMs) < bench::median(b.cpuMs);
    };
    std::printf("\n| competitor | range | median CPU ms | vs ccplan irrt | median wall ms | solved | unsafe | median length |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    auto row = [&](const Cell& c, const char* tag) {
      const double med = bench::median(c.cpuMs);
      std::printf("| %s%s | %s | %s | %s | %s | %zu/%zu | %zu | %s |\n", familyLabel(c.competitor.family), tag,
                  c.competitor.family == Family::CcplanIrrt || c.competitor.family == Family::CcplanPlanner ? "-" : fmt(c.rangeUsed, 2).c_str(), fmt(med, 3).c_str(),
                  ref ? (fmt(med / refMs, 2) + "x").c_str() : "-", fmt(bench::median(c.wallMs), 3).c_str(), c.solved,
                  c.runs, c.unsafe,
                  c.lengths.empty() ? "-" : fmt(bench::median(c.lengths), 2).c_str());
    };
    for (Family f : families) {
      const Cell* def = nullptr;
      const Cell* best = nullptr;
      for (const Cell& c : cells) {
        if (c.competitor.family != f) continue;
        if (c.competitor.range == 0.0) def = &c;
        if (!best || better(c, *best)) best = &c;
      }
      if (def) row(*def, f == Family::CcplanIrrt || f == Family::CcplanPlanner ? "" : best == def ? ", default range (= best)" : ", default range");
      if (best && best != def) row(*best, ", best range");
      auto cell = [&](const Cell& c) {
        const double med = bench::median(c.cpuMs);
        std::string t = fmt(med, med < 10.0 ? 3 : 1) + " ms (" + fmt(med / refMs, 2) + "x), " +
                        std::to_string(c.unsafe) + " unsafe";
        if (c.solved != c.runs) t += ", " + std::to_string(c.solved) + "/" + std::to_string(c.runs) + " solved";
        return t;
      };
      if (f == Family::Ompl && def) summary.push_back({part.name, "OMPL default", cell(*def)});
      if (f == Family::Ompl && best) summary.push_back({part.name, "OMPL best range", cell(*best)});
      if (f == Family::OmplSafe && best) summary.push_back({part.name, "OMPL safe res., best range", cell(*best)});
      if (f == Family::CcplanRrtconnect && best) summary.push_back({part.name, "ccplan rrtconnect, best range", cell(*best)});
      if (f == Family::CcplanIrrt && def) summary.push_back({part.name, "ccplan irrt defaults", cell(*def)});
      if (f == Family::CcplanPlanner && def) summary.push_back({part.name, "ccplan Planner reused", cell(*def)});
    }
    std::printf("\nsweep (median CPU ms, solved):");
    for (const Cell& c : cells)
      if (c.competitor.family != Family::CcplanIrrt && c.competitor.family != Family::CcplanPlanner)
        std::printf(" %s %s %zu;", c.competitor.logName().c_str(), fmt(bench::median(c.cpuMs), 3).c_str(), c.solved);
    std::printf("\n");
    for (const Cell& c : cells) {
      if (!c.firstUnsafe.empty())
        std::printf("  %s: %zu unsafe, first at %s\n", c.competitor.logName().c_str(), c.unsafe, c.firstUnsafe.c_str());
      if (c.competitor.family != Family::Ompl && c.competitor.family != Family::OmplSafe) ccplanUnsafe += c.unsafe;
    }
    std::printf("part wall time %.1f s\n\n", totalS);

    if (!logPrefix.empty()) {
      og::SimpleSetup setup(ompl.si());
      LogWriter writer(setup, "ccplan_peers_" + part.name);
      auto& exp = writer.experiment();
      exp.host = ompl::machine::getHostname();
      exp.cpuInfo = ompl::machine::getCPUInfo();
      exp.startTime = partStart;
      exp.totalDuration = totalS;
      exp.maxTime = timeLimit;
      exp.maxMem = 0.0;
      exp.runCount = static_cast<unsigned>(part.problems.size());
      exp.seed = seed;
      std::ostringstream info;
      info << "ccplan " << CCPLAN_VERSION << " peer benchmark, part " << part.name << ": scene " << part.sceneName
           << ", checker " << part.checker->name() << ", dense re-check with " << recheckName(*part.recheck) << " at "
           << recheckStep << " mm; run k plans problem k with seed " << seed << " + k; time = the whole call\n";
      exp.setupInfo = info.str();
      exp.parameters["scene STRING"] = part.sceneName;
      exp.parameters["checker STRING"] = part.checker->name();
      for (Cell& c : cells) {
        c.log.name = c.competitor.logName();
        c.log.common["range REAL"] = std::to_string(c.rangeUsed);
        if (c.competitor.family == Family::Ompl || c.competitor.family == Family::OmplSafe)
          c.log.common["longest_valid_segment_fraction REAL"] =
              std::to_string((c.competitor.family == Family::Ompl ? ompl : omplSafe)
                                 .si()
                                 ->getStateValidityCheckingResolution());
        c.log.common["certified BOOLEAN"] =
            c.competitor.family != Family::Ompl && c.competitor.family != Family::OmplSafe ? "1" : "0";
        exp.planners.push_back(c.log);
      }
      const std::string path = logPrefix + part.name + ".log";
      if (!writer.saveResultsToFile(path.c_str())) {
        std::cerr << "bench_peers: cannot write " << path << "\n";
        return 2;
      }
      std::printf("OMPL benchmark log: %s\n\n", path.c_str());
    }
  }
  // One line per part: median time per plan (ratio to ccplan irrt defaults), unsafe paths.
  std::vector<std::string> columns;
  for (const SummaryCell& c : summary)
    if (std::find(columns.begin(), columns.end(), c.column) == columns.end()) columns.push_back(c.column);
  std::printf("## summary: median CPU time per plan (vs ccplan irrt defaults), unsafe paths\n\n| part |");
  for (const std::string& c : columns) std::printf(" %s |", c.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < columns.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const Part& part : parts) {
    std::printf("| %s |", part.name.c_str());
    for (const std::string& col : columns) {
      std::string text = "-";
      for (const SummaryCell& c : summary)
        if (c.part == part.name && c.column == col) text = c.text;
      std::printf(" %s |", text.c_str());
    }
    std::printf("\n");
  }
  std::printf("\nccplan unsafe paths: %zu (must be 0)\n", ccplanUnsafe);
  return ccplanUnsafe == 0 ? 0 : 1;
}
