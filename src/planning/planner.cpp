#include "ccplan/planning/planner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>

#include <ompl/base/PlannerData.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/Console.h>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "ccplan/planning/ompl/setup.hpp"
#include "planning/ompl/problem.hpp"
#include "planning/plan_steps.hpp"
#include "io/format.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ccplan {

namespace {

/** OMPL's path simplifier with its generator seeded per solve (shortcuts pick random points). */
class SeededSimplifier : public og::PathSimplifier {
 public:
  explicit SeededSimplifier(const ob::SpaceInformationPtr& si) : og::PathSimplifier(si) {}
  void reseed(std::uint32_t seed) { rng_.setLocalSeed(seed); }
};

void setOmplLogLevel() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); });
}

/** Vertices and leaf vertices (degree <= 1) of an OMPL planner's graph, from its PlannerData. */
void countPlannerData(const ob::Planner& planner, const ob::SpaceInformationPtr& si, PlanMetrics& m) {
  ob::PlannerData data(si);
  planner.getPlannerData(data);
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

}  // namespace

/** The steps of a plan: the options and the checker at construction; per solve the endpoints,
 *  loading them into the one ProblemDefinition, the planner's reset, the search, the path and
 *  the metrics. */
struct Planner::Impl {
  PlanOptions options;
  std::string name;  ///< canonical planner name
  bool reproducible = true;
  CheckerPtr checker;
  Robot robot;
  bool obstaclesIgnored = false;
  ompl_setup::SpaceParts parts;
  ob::ProblemDefinitionPtr pdef;
  detail::ProblemLoader loader;
  ob::PlannerPtr planner;
  ompl_setup::PlannerHooks* hooks = nullptr;
  IRRTConnect* irrt = nullptr;
  bool plannerSetUp = false;
  std::unique_ptr<SeededSimplifier> simplifier;
  detail::Endpoints ends;

  Impl(const PlanOptions& o, std::string canonical, CheckerPtr c, bool ignored)
      : options(o),
        name(std::move(canonical)),
        reproducible(isReproducible(name, o.simplify)),
        checker(std::move(c)),
        robot(checker->robot()),
        obstaclesIgnored(ignored),
        parts(ompl_setup::makeSpaceInformation(checker, o.clearanceFloor, o.seed)),
        pdef(std::make_shared<ob::ProblemDefinition>(parts.si)),
        loader(parts.si) {
    makeOmplPlanner();
    // irrt and rrtconnect check in the planning thread alone (others, as PRM, may not).
    if (name == "irrt" || name == "rrtconnect") parts.useClearanceCache();
    if (options.simplify) simplifier = std::make_unique<SeededSimplifier>(parts.si);
  }

  void makeOmplPlanner() {
    planner = ompl_setup::makePlanner(name, parts.si, options, *parts.seed);
    hooks = ompl_setup::hooks(planner);
    irrt = dynamic_cast<IRRTConnect*>(planner.get());
    plannerSetUp = false;
  }

  /** The planner ready for a search with seed: set up once, on the first problem (some OMPL
   *  planners read the problem in setup()); afterwards cleared and re-seeded, or made anew
   *  where OMPL gives no way to return it to a new planner's state. */
  void preparePlanner(std::uint32_t seed) {
    *parts.seed = seed;  // samplers allocated from now on draw from this seed
    if (plannerSetUp) {
      if (hooks && hooks->reusable()) {
        planner->clear();  // frees the trees and the sampler (re-allocated, seeded, on solve)
        hooks->reseed(seed);
      } else {
        makeOmplPlanner();
      }
    }
    if (!plannerSetUp) {
      if (hooks) hooks->reseed(seed);
      planner->setProblemDefinition(pdef);
      planner->setup();
      plannerSetUp = true;
    }
  }

  PlanResult solve(const Eigen::VectorXd& start, const Eigen::VectorXd* goal, const Eigen::Vector3d* goalPosition,
                   std::uint32_t seed);

  /** \brief Frees the last search's trees and solution while the caches are warm (plan()'s
   *  kept planners: a kept planner then holds its set-up, not a search). preparePlanner at
   *  the next solve clears the empty planner again, or makes one anew where clear() does not
   *  return it to a new planner's state: here clear() only frees. */
  void releaseSearch() {
    if (plannerSetUp) planner->clear();
    pdef->clearSolutionPaths();
  }
};

PlanResult Planner::Impl::solve(const Eigen::VectorXd& start, const Eigen::VectorXd* goal,
                                const Eigen::Vector3d* goalPosition, std::uint32_t seed) {
  PlanResult r;
  r.seed = seed;
  r.planner = name;
  r.reproducible = reproducible;
  r.checker = checker->name();
  r.collisionChecker = checker;
  r.robot = robot;
  r.obstaclesIgnored = obstaclesIgnored;

  if (!detail::resolveEndpoints(*checker, options.clearanceFloor, start, goal, goalPosition, ends, r)) return r;
  loader.load(*parts.space, ends.start, ends.goals, *pdef);
  try {
    preparePlanner(seed);
  } catch (const std::exception& e) {
    plannerSetUp = false;
    r.status = PlanStatus::InvalidInput;
    r.message = std::string("planner set-up failed: ") + e.what();
    return r;
  }

  // Solve (+ pruning inside IRRT-Connect, + optional simplification), timed together.
  // Only what solve() draws and checks counts: set-up may sample and check too (an OMPL
  // projection without cell sizes estimates them from 100 samples).
  RunCounters& counters = *parts.counters;
  counters.reset();
  if (parts.cache) parts.cache->clear();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  // Our own deadline: OMPL's timedPlannerTerminationCondition converts the limit to a
  // duration that overflows for large values (1e10 s ended at once). Limits beyond 10^9 s
  // (30 years) mean "no deadline". Once it holds, simplification (a fixed number of passes)
  // is skipped.
  const bool hasDeadline = options.timeLimit <= 1e9;
  const Clock::time_point deadline =
      hasDeadline ? t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.timeLimit))
                  : Clock::time_point::max();
  std::atomic<bool> interrupted{false};
  const std::function<bool()>& interrupt = options.interrupt;
  // The clock is read at the first call and then every stride-th call, the stride chosen so
  // that the calls skipped take at most a quarter of the time left (from the mean time per
  // call since the last read; at most 16): a reused annulus solve asks about once a
  // microsecond, and a clock read was 2.5 % of it. Some planners (PRM) ask from several threads
  // at once, so the state is atomic and every division is by a value this call computed; a
  // race can only make a stride less apt. Once the deadline has passed, every call says so.
  std::atomic<unsigned> sinceRead{0}, stride{1};
  std::atomic<Clock::rep> lastRead{t0.time_since_epoch().count()};
  std::atomic<bool> expired{false};
  const ob::PlannerTerminationCondition ptc([&] {
    if (hasDeadline) {
      if (expired.load(std::memory_order_relaxed)) return true;
      // Plain loads and stores, not read-modify-writes: a lost count between threads only
      // shifts a read, and a single thread pays no lock.
      const unsigned since = sinceRead.load(std::memory_order_relaxed) + 1;
      sinceRead.store(since, std::memory_order_relaxed);
      if (since >= stride.load(std::memory_order_relaxed)) {
        const Clock::time_point now = Clock::now();
        if (now >= deadline) {
          expired = true;
          return true;
        }
        const Clock::rep nowCount = now.time_since_epoch().count();
        const Clock::rep perCall = (nowCount - lastRead.load(std::memory_order_relaxed)) / static_cast<Clock::rep>(since);
        lastRead.store(nowCount, std::memory_order_relaxed);
        sinceRead.store(0, std::memory_order_relaxed);
        const Clock::rep skip = perCall > 0 ? (deadline - now).count() / (4 * perCall) : 16;
        stride.store(static_cast<unsigned>(std::clamp<Clock::rep>(skip, 1, 16)), std::memory_order_relaxed);
      }
    }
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
  if (status == ob::PlannerStatus::EXACT_SOLUTION)
    path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  auto toEigen = [&](const og::PathGeometric& p) {
    std::vector<Eigen::VectorXd> out;
    out.reserve(p.getStateCount());
    for (std::size_t i = 0; i < p.getStateCount(); ++i) out.emplace_back(parts.space->view(p.getState(i)));
    return out;
  };
  if (path) {
    r.rawPath = irrt ? irrt->rawPath() : toEigen(*path);
    if (simplifier && !ptc()) {
      simplifier->reseed(seed);
      simplifier->simplifyMax(*path);
    }
  }

  // Metrics, for every planner.
  PlanMetrics& m = r.metrics;
  m.iterations = counters.samples;
  m.validityChecks = counters.validityChecks;
  m.motionChecks = counters.motionChecks;
  m.clearanceEvaluations = counters.clearanceEvaluations;
  if (!hooks || !hooks->countTrees(m.treeNodes, m.leafNodes)) {
    // Reading an OMPL planner's graph costs microseconds per vertex. It is read only if that fits
    // in the 10 % the time limit allows beyond itself; otherwise the two graph counts are
    // reported as not counted.
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const double readCost = 1e-5 * static_cast<double>(counters.samples);
    m.graphCounted = !hasDeadline || elapsed + readCost <= 1.1 * options.timeLimit;
    if (m.graphCounted) countPlannerData(*planner, parts.si, m);
  }
  if (irrt) m.stepEps = irrt->stats().eps;
  m.planTimeS = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!path && interrupted) {
    r.status = PlanStatus::Interrupted;
    r.message = "interrupted after " + detail::formatFixed(m.planTimeS, 3) + " s (" + std::to_string(m.iterations) +
                " iterations)";
    return r;
  }
  if (!path) {
    r.status = PlanStatus::Timeout;
    r.message = "no path within " + detail::formatFixed(options.timeLimit, 3) + " s (" + std::to_string(m.iterations) +
                " iterations, " + (m.graphCounted ? std::to_string(m.treeNodes) : std::string("uncounted")) +
                " tree nodes)";
    return r;
  }
  r.path = toEigen(*path);
  m.pathNodesRaw = r.rawPath.size();
  m.pathNodes = r.path.size();
  for (std::size_t i = 1; i < r.path.size(); ++i) m.pathLength += configDistance(r.path[i - 1], r.path[i]);
  r.goal = r.path.back();
  r.status = PlanStatus::Solved;
  r.message.reserve(128);
  r.message.append("solved in ").append(detail::formatFixed(m.planTimeS * 1e3, 3)).append(" ms: ");
  r.message.append(std::to_string(m.pathNodes)).append(" waypoints");
  if (r.obstaclesIgnored) r.message += " (3-D obstacles ignored as asked: the path is not checked against them)";
  return r;
}

Planner::Planner(const PlanProblem& problem, const PlanOptions& options) {
  setOmplLogLevel();
  std::string name = ompl_setup::checkedPlannerName(options);
  CheckerPtr checker = problemChecker(problem, options);
  const bool ignored =
      !problem.checker &&
      checkerIgnoresObstacles(checker->name(), problem.scene ? *problem.scene : Scene::defaultScene());
  impl_ = std::make_unique<Impl>(options, std::move(name), std::move(checker), ignored);
}

Planner::Planner(CheckerPtr checker, const PlanOptions& options) {
  setOmplLogLevel();
  if (!checker) throw std::invalid_argument("no checker given");
  PlanProblem problem;
  problem.checker = std::move(checker);
  *this = Planner(problem, options);
}

Planner::~Planner() = default;
Planner::Planner(Planner&&) noexcept = default;
Planner& Planner::operator=(Planner&&) noexcept = default;

PlanResult Planner::solve(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, std::optional<std::uint32_t> seed) {
  return impl_->solve(start, &goal, nullptr, seed.value_or(impl_->options.seed));
}

PlanResult Planner::solveToPosition(const Eigen::VectorXd& start, const Eigen::Vector3d& goalPosition,
                                    std::optional<std::uint32_t> seed) {
  return impl_->solve(start, nullptr, &goalPosition, seed.value_or(impl_->options.seed));
}

PlanResult Planner::solve(const Eigen::VectorXd& start, const std::optional<Eigen::VectorXd>& goal,
                          const std::optional<Eigen::Vector3d>& goalPosition, std::optional<std::uint32_t> seed) {
  return impl_->solve(start, goal ? &*goal : nullptr, goalPosition ? &*goalPosition : nullptr,
                      seed.value_or(impl_->options.seed));
}

PlanResult Planner::solveFor(const PlanProblem& problem, const PlanOptions& options) {
  // The rest of the options built this planner (plan()'s cache key, plan.cpp).
  impl_->options.timeLimit = options.timeLimit;
  impl_->options.interrupt = options.interrupt;
  struct Forget {
    std::function<bool()>& interrupt;
    ~Forget() { interrupt = nullptr; }
  } forget{impl_->options.interrupt};
  PlanResult r = solve(problem.start, problem.goal, problem.goalPosition, options.seed);
  impl_->releaseSearch();
  return r;
}

const Robot& Planner::robot() const { return impl_->robot; }
const CheckerPtr& Planner::checker() const { return impl_->checker; }
const PlanOptions& Planner::options() const { return impl_->options; }
const std::string& Planner::plannerName() const { return impl_->name; }

}  // namespace ccplan
