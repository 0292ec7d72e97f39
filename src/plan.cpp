#include "ccplan/plan.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>

#include "ccplan/annulus.hpp"
#include "ccplan/checkers.hpp"
#include "ccplan/ik.hpp"
#include "ccplan/ompl_adapters.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ccplan {

std::string toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved: return "solved";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::OutOfBounds: return "out_of_bounds";
    case PlanStatus::UnreachableTarget: return "unreachable_target";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::InvalidInput: return "invalid_input";
    case PlanStatus::Interrupted: return "interrupted";
  }
  return "invalid_input";
}

namespace {

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&, std::uint32_t)>;

/** An OMPL planner whose own random generator (a protected member) is seeded too: OMPL seeds
 *  every generator from one process-wide sequence, so without this the path depends on how
 *  many generators the process made before. */
template <class P>
class Seeded : public P {
 public:
  Seeded(const ob::SpaceInformationPtr& si, std::uint32_t seed) : P(si) { this->rng_.setLocalSeed(seed); }
};

/** OMPL's path simplifier with its generator seeded (shortcuts pick random points). */
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/** OMPL geometric planners by name (OMPL itself has no such registry outside OMPL.app). */
const std::map<std::string, PlannerFactory>& plannerRegistry() {
  static const std::map<std::string, PlannerFactory> r = {
      {"RRT", [](auto si, auto seed) { return std::make_shared<Seeded<og::RRT>>(si, seed); }},
      {"RRTConnect", [](auto si, auto seed) { return std::make_shared<Seeded<og::RRTConnect>>(si, seed); }},
      {"RRTstar", [](auto si, auto seed) { return std::make_shared<Seeded<og::RRTstar>>(si, seed); }},
      {"BiTRRT", [](auto si, auto) { return std::make_shared<og::BiTRRT>(si); }},
      {"TRRT", [](auto si, auto seed) { return std::make_shared<Seeded<og::TRRT>>(si, seed); }},
      {"LazyRRT", [](auto si, auto seed) { return std::make_shared<Seeded<og::LazyRRT>>(si, seed); }},
      {"PRM", [](auto si, auto) { return std::make_shared<og::PRM>(si); }},
      {"PRMstar", [](auto si, auto) { return std::make_shared<og::PRMstar>(si); }},
      {"LazyPRM", [](auto si, auto) { return std::make_shared<og::LazyPRM>(si); }},
      {"EST", [](auto si, auto seed) { return std::make_shared<Seeded<og::EST>>(si, seed); }},
      {"BiEST", [](auto si, auto seed) { return std::make_shared<Seeded<og::BiEST>>(si, seed); }},
      {"SBL", [](auto si, auto seed) { return std::make_shared<Seeded<og::SBL>>(si, seed); }},
      {"KPIECE1", [](auto si, auto) { return std::make_shared<og::KPIECE1>(si); }},
      {"BKPIECE1", [](auto si, auto) { return std::make_shared<og::BKPIECE1>(si); }},
      {"LBKPIECE1", [](auto si, auto) { return std::make_shared<og::LBKPIECE1>(si); }},
      {"STRIDE", [](auto si, auto) { return std::make_shared<og::STRIDE>(si); }},
      {"FMT", [](auto si, auto) { return std::make_shared<og::FMT>(si); }},
      {"BFMT", [](auto si, auto) { return std::make_shared<og::BFMT>(si); }},
      {"BITstar", [](auto si, auto) { return std::make_shared<og::BITstar>(si); }},
  };
  return r;
}

std::string plannerNames() {
  std::string s = "irrt, rrtconnect";
  for (const auto& kv : plannerRegistry()) s += ", " + kv.first;
  return s;
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

/** "sphere 17 (arc 170.0 mm) is 3.2 mm inside the danger zone of the conductor". */
std::string describeContact(const Contact& c) {
  if (c.sphere < 0) return "no contact";
  std::string s = "sphere " + std::to_string(c.sphere) + " (arc " + fmt(c.arcLength, 1) + " mm) ";
  if (c.clearance < 0.0)
    s += "is " + fmt(-c.clearance, 2) + " mm inside the danger zone of the " + c.obstacle;
  else
    s += "is closest to the " + c.obstacle;
  return s + " (clearance " + fmt(c.clearance, 2) + " mm)";
}

/** Checks a configuration given by the user: size and finiteness (InvalidInput), limits
 *  (OutOfBounds). Returns false with the status set when it fails. */
bool checkInput(const Robot& robot, const Eigen::VectorXd& q, const std::string& what, PlanResult& r) {
  if (static_cast<std::size_t>(q.size()) != robot.dof()) {
    r.status = PlanStatus::InvalidInput;
    r.message = what + " has " + std::to_string(q.size()) + " values, expected " + std::to_string(robot.dof());
    return false;
  }
  if (!q.allFinite()) {
    r.status = PlanStatus::InvalidInput;
    r.message = what + " is not finite";
    return false;
  }
  try {
    robot.checkConfig(q);
  } catch (const std::invalid_argument& e) {
    r.status = PlanStatus::OutOfBounds;
    r.message = what + ": " + e.what();
    return false;
  }
  return true;
}

/** The input boundary of phi: every angle wrapped once (accurately at any magnitude), so the
 *  path, FK and the checkers all see the same configuration. */
Eigen::VectorXd wrapPhi(Eigen::VectorXd q) {
  for (Eigen::Index i = 1; i < q.size(); i += 2) q[i] = wrapAngle(q[i]);
  return q;
}

/** "start" below the motion floor: free by the checker's test but no motion can leave it. */
std::string belowFloor(const std::string& what, double clearance, double floor) {
  return what + " has clearance " + fmt(clearance, 3) + " mm, below the certified motion check's floor of " +
         fmt(floor, 3) + " mm: no certified motion can leave it";
}

void setOmplLogLevel() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); });
}

}  // namespace

bool isReproducible(const std::string& planner, bool /*simplify*/) {
  // The simplifier is seeded (SeededSimplifier), so only the planner decides: threaded or
  // unseedable ones, and the anytime ones (they refine until the limit, so the path depends
  // on how many iterations the machine manages).
  static const char* const kUnseeded[] = {"PRM", "PRMstar", "KPIECE1", "BKPIECE1", "LBKPIECE1", "STRIDE",
                                          "RRTstar", "BITstar"};
  return std::none_of(std::begin(kUnseeded), std::end(kUnseeded), [&](const char* p) { return planner == p; });
}

CheckerPtr problemChecker(const PlanProblem& problem, const PlanOptions& options) {
  if (problem.checker) {
    std::string conflict;
    if (problem.scene) conflict = "scene";
    else if (!problem.checkerName.empty()) conflict = "checker name '" + problem.checkerName + "'";
    else if (problem.ignoreObstacles) conflict = "ignoreObstacles";
    else if (options.sphereSpacing) conflict = "sphereSpacing";
    else if (options.bodyMargin) conflict = "bodyMargin";
    if (!conflict.empty())
      throw std::invalid_argument("a ready checker was given together with a " + conflict +
                                  " it would ignore: give either a checker, or a scene with the checker's name and "
                                  "body options");
    if (problem.robot && *problem.robot != problem.checker->robot())
      throw std::invalid_argument(
          "the checker was built for another robot than the problem's: its spheres would not follow the planned "
          "robot (build the checker with the problem's robot, or leave the problem's robot unset)");
    return problem.checker;
  }
  const Robot robot = problem.robot.value_or(Robot::prototype());
  const BodyModel body(robot, options.sphereSpacing.value_or(BodyModel::kDefaultSpacing),
                       options.bodyMargin.value_or(0.0));
  return makeChecker(problem.checkerName, problem.scene ? *problem.scene : Scene::defaultScene(), body,
                     problem.ignoreObstacles);
}

PlanResult plan(const PlanProblem& problem, const PlanOptions& options) {
  setOmplLogLevel();
  PlanResult r;
  r.seed = options.seed;
  r.planner = options.planner;

  // Options.
  const bool isIrrt = options.planner == "irrt" || options.planner == "IRRTConnect";
  const bool isRrtc = options.planner == "rrtconnect";
  if (!isIrrt && !isRrtc && !plannerRegistry().count(options.planner)) {
    r.message = "unknown planner '" + options.planner + "' (known: " + plannerNames() + ")";
    return r;
  }
  r.reproducible = isReproducible(options.planner, options.simplify);
  if (!(options.timeLimit > 0.0)) {  // also NaN; infinity is allowed: until solved or interrupted
    r.message = "time limit must be > 0 s (or infinity), got " + fmt(options.timeLimit, 6);
    return r;
  }
  try {
    validateClearanceFloor(options.clearanceFloor);
  } catch (const std::invalid_argument& e) {
    r.message = e.what();
    return r;
  }
  if (!(options.range >= 0.0) || !std::isfinite(options.range)) {
    r.message = "range must be >= 0";
    return r;
  }

  CheckerPtr checker;
  try {
    checker = problemChecker(problem, options);
  } catch (const std::exception& e) {
    r.message = e.what();
    return r;
  }
  r.checker = checker->name();
  r.collisionChecker = checker;
  r.robot = checker->robot();
  r.obstaclesIgnored =
      !problem.checker && checkerIgnoresObstacles(r.checker, problem.scene ? *problem.scene : Scene::defaultScene());
  const Robot& robot = *r.robot;

  // Start.
  if (!checkInput(robot, problem.start, "start", r)) return r;
  const Eigen::VectorXd start = wrapPhi(problem.start);
  if (!checker->isValid(start)) {
    r.status = PlanStatus::InvalidStart;
    r.message = "start is in collision: " + describeContact(checker->closest(start));
    return r;
  }
  if (!isFree(*checker, start, options.clearanceFloor)) {
    r.status = PlanStatus::InvalidStart;
    r.message = belowFloor("start", checker->clearance(start), options.clearanceFloor);
    return r;
  }

  // Goal: a configuration, or every valid IK branch of a tool position.
  std::vector<Eigen::VectorXd> goals;
  if (problem.goal && problem.goalPosition) {
    r.message = "give the goal as a configuration or as a tool position, not both";
    return r;
  }
  if (problem.goal) {
    if (!checkInput(robot, *problem.goal, "goal", r)) return r;
    const Eigen::VectorXd goal = wrapPhi(*problem.goal);
    if (!checker->isValid(goal)) {
      r.status = PlanStatus::InvalidGoal;
      r.message = "goal is in collision: " + describeContact(checker->closest(goal));
      return r;
    }
    if (!isFree(*checker, goal, options.clearanceFloor)) {
      r.status = PlanStatus::InvalidGoal;
      r.message = belowFloor("goal", checker->clearance(goal), options.clearanceFloor);
      return r;
    }
    goals.push_back(goal);
  } else if (problem.goalPosition) {
    if (!problem.goalPosition->allFinite()) {
      r.message = "goal position is not finite";
      return r;
    }
    IkTarget target;
    target.position = *problem.goalPosition;
    const IkResult ik = solveIk(robot, target);
    if (!ik.found) {
      r.status = PlanStatus::UnreachableTarget;
      r.message = "goal position is unreachable: " + ik.message;
      return r;
    }
    std::string why;
    for (const IkSolution& s : ik.solutions) {
      if (isFree(*checker, s.q, options.clearanceFloor))
        goals.push_back(s.q);
      else if (why.empty())
        why = checker->isValid(s.q) ? belowFloor("it", checker->clearance(s.q), options.clearanceFloor)
                                    : describeContact(checker->closest(s.q));
    }
    if (goals.empty()) {
      r.status = PlanStatus::InvalidGoal;
      r.message = "every IK branch of the goal position (" + std::to_string(ik.solutions.size()) +
                  ") is in collision; the best: " + why;
      return r;
    }
  } else {
    r.message = "no goal given";
    return r;
  }

  // OMPL set-up: our space, validity, certified motions, a counting seeded sampler.
  auto counters = std::make_shared<RunCounters>();
  auto space = std::make_shared<ConfigSpace>(robot);
  const std::uint32_t seed = options.seed;
  space->setStateSamplerAllocator([counters, seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<CountingSampler>(s, counters, seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<CheckerValidity>(si, checker, counters));
  si->setMotionValidator(std::make_shared<CertifiedMotionValidator>(si, checker, options.clearanceFloor, counters));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> s(space);
    space->fromEigen(start, s.get());
    pdef->addStartState(s);
  }
  if (goals.size() == 1) {
    ob::ScopedState<> g(space);
    space->fromEigen(goals.front(), g.get());
    pdef->setGoalState(g, 1e-9);
  } else {
    auto gs = std::make_shared<ob::GoalStates>(si);
    for (const Eigen::VectorXd& q : goals) {
      ob::ScopedState<> g(space);
      space->fromEigen(q, g.get());
      gs->addState(g);
    }
    gs->setThreshold(1e-9);
    pdef->setGoal(gs);
  }

  const double range = options.range > 0.0 ? options.range : options.irrt.delta;
  ob::PlannerPtr planner;
  std::shared_ptr<IRRTConnect> irrt;
  try {
    if (isIrrt) {
      IRRTSettings settings = options.irrt;
      settings.prune = options.prune;
      irrt = std::make_shared<IRRTConnect>(si, settings);
      irrt->setSeed(seed);
      planner = irrt;
      r.planner = "irrt";
    } else if (isRrtc) {
      planner = std::make_shared<Seeded<og::RRTConnect>>(si, seed);
      r.planner = "rrtconnect";
    } else {
      planner = plannerRegistry().at(options.planner)(si, seed);
    }
    if (planner->params().hasParam("range")) planner->params().setParam("range", std::to_string(range));
    planner->setProblemDefinition(pdef);
    planner->setup();
  } catch (const std::exception& e) {
    r.message = std::string("planner set-up failed: ") + e.what();
    return r;
  }

  // Solve (+ pruning inside IRRT-Connect, + optional simplification), timed together.
  // Only what solve() draws and checks counts: set-up may sample and check too (an OMPL
  // projection without cell sizes estimates them from 100 samples).
  counters->reset();
  const auto t0 = std::chrono::steady_clock::now();
  // Our own deadline: OMPL's timedPlannerTerminationCondition converts the limit to a
  // duration that overflows for large values (1e10 s ended at once). Limits beyond 10^9 s
  // (30 years) mean "no deadline". Once it holds, simplification (a fixed number of passes)
  // is skipped.
  using Clock = std::chrono::steady_clock;
  const bool hasDeadline = options.timeLimit <= 1e9;
  const Clock::time_point deadline =
      hasDeadline ? t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.timeLimit))
                  : Clock::time_point::max();
  std::atomic<bool> interrupted{false};
  const std::function<bool()>& interrupt = options.interrupt;
  const ob::PlannerTerminationCondition ptc([&] {
    if (hasDeadline && Clock::now() >= deadline) return true;
    if (interrupt && (interrupted.load(std::memory_order_relaxed) || interrupt())) {
      interrupted = true;
      return true;
    }
    return false;
  });
  ob::PlannerStatus status;
  try {
    status = planner->solve(ptc);
  } catch (const std::exception& e) {
    r.message = std::string("planner failed: ") + e.what();
    return r;
  }
  std::shared_ptr<og::PathGeometric> path;
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  }
  auto toEigen = [&](const og::PathGeometric& p) {
    std::vector<Eigen::VectorXd> out;
    for (std::size_t i = 0; i < p.getStateCount(); ++i) out.emplace_back(space->view(p.getState(i)));
    return out;
  };
  std::vector<Eigen::VectorXd> rawPath;
  if (path) {
    if (irrt) {
      rawPath = irrt->rawPath();
    } else {
      rawPath = toEigen(*path);
    }
    if (options.simplify && !ptc()) {
      SeededSimplifier simplifier(si, seed);
      simplifier.simplifyMax(*path);
    }
  }

  // Metrics, for every planner.
  PlanMetrics& m = r.metrics;
  m.iterations = counters->samples;
  m.validityChecks = counters->validityChecks;
  m.motionChecks = counters->motionChecks;
  m.clearanceEvaluations = counters->clearanceEvaluations;
  // Reading an OMPL planner's graph costs about 5 us per vertex (72k vertices after 0.5 s of
  // KPIECE1: 0.36 s). It is read only if that fits in the 10 % the time limit allows beyond
  // itself; otherwise the two graph counts are reported as not counted.
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  const double readCost = (isIrrt || isRrtc ? 1e-6 : 1e-5) * static_cast<double>(counters->samples);
  m.graphCounted = !hasDeadline || elapsed + readCost <= 1.1 * options.timeLimit;
  if (m.graphCounted) {
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    m.treeNodes = data.numVertices();
    std::vector<unsigned> degree(data.numVertices(), 0);
    std::vector<unsigned> edges;
    for (unsigned v = 0; v < data.numVertices(); ++v) {
      data.getEdges(v, edges);
      for (unsigned e : edges) {
        ++degree[v];
        if (e < degree.size()) ++degree[e];
      }
    }
    m.leafNodes = static_cast<std::uint64_t>(std::count_if(degree.begin(), degree.end(), [](unsigned d) { return d <= 1; }));
  }
  if (irrt) m.stepEps = irrt->stats().eps;
  m.planTimeS = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!path && interrupted) {
    r.status = PlanStatus::Interrupted;
    r.message = "interrupted after " + fmt(m.planTimeS, 3) + " s (" + std::to_string(m.iterations) + " iterations)";
    return r;
  }

  if (!path) {
    r.status = PlanStatus::Timeout;
    r.message = "no path within " + fmt(options.timeLimit, 3) + " s (" + std::to_string(m.iterations) +
                " iterations, " + (m.graphCounted ? std::to_string(m.treeNodes) : std::string("uncounted")) +
                " tree nodes)";
    return r;
  }
  r.path = toEigen(*path);
  r.rawPath = rawPath;
  m.pathNodesRaw = rawPath.size();
  m.pathNodes = r.path.size();
  for (std::size_t i = 1; i < r.path.size(); ++i) m.pathLength += configDistance(r.path[i - 1], r.path[i]);
  r.goal = r.path.back();
  r.status = PlanStatus::Solved;
  r.message = "solved in " + fmt(m.planTimeS * 1e3, 3) + " ms: " + std::to_string(m.pathNodes) + " waypoints";
  if (r.obstaclesIgnored) r.message += " (3-D obstacles ignored as asked: the path is not checked against them)";
  return r;
}

Trajectory makeTrajectory(const PlanResult& result, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  if (!result.solved() || !result.robot || !result.collisionChecker)
    throw std::invalid_argument("no trajectory: the plan ended with '" + toString(result.status) + "'");
  return Trajectory(*result.robot, result.path, limits, options, result.collisionChecker.get());
}

}  // namespace ccplan
