#include "ccplan/planning/plan.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/planning/planner.hpp"
#include "planning/plan_steps.hpp"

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
    else if (!options.checkerName.empty()) conflict = "checker name '" + options.checkerName + "'";
    else if (options.ignoreObstacles) conflict = "ignoreObstacles";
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
  return makeChecker(options.checkerName, problem.scene ? *problem.scene : Scene::defaultScene(), body,
                     options.ignoreObstacles);
}

namespace {

/** \brief Whether Planners built with these options plan alike: every field but the seed, the
 *  time limit and the interrupt, which plan() hands to each solve. A new PlanOptions field
 *  that shapes the planner or its checker must join this comparison. */
bool samePlannerSetup(const PlanOptions& a, const PlanOptions& b) {
  // The bindings must name every member of PlanOptions, in order: a new field stops the build
  // here until it is compared below (or named per solve, as seed, timeLimit and interrupt are).
  [[maybe_unused]] const auto& [planner, seed, timeLimit, simplify, irrt, range, plannerParams, checkerName,
                                ignoreObstacles, sphereSpacing, bodyMargin, clearanceFloor, interrupt] = a;
  return planner == b.planner && simplify == b.simplify && irrt == b.irrt && range == b.range &&
         plannerParams == b.plannerParams && checkerName == b.checkerName && ignoreObstacles == b.ignoreObstacles &&
         sphereSpacing == b.sphereSpacing && bodyMargin == b.bodyMargin && clearanceFloor == b.clearanceFloor;
}

/** \brief A planner plan() keeps, with what it was built from: the problem's ready checker
 *  (the same object), robot and scene (equal values; a scene's meshes compare by their
 *  triangles; a scene beside a checker is refused when the planner is built, so it is part
 *  of the key too) and the options the planner holds (samePlannerSetup). */
struct KeptPlanner {
  CheckerPtr checker;
  std::optional<Robot> robot;
  std::optional<Scene> scene;
  Planner planner;  // its options() are the rest of the key

  bool fits(const PlanProblem& p, const PlanOptions& o) const {
    return checker == p.checker && robot == p.robot && scene == p.scene && samePlannerSetup(planner.options(), o);
  }
};

/** \brief A scene whose meshes are all loaded: one named only by its file is read when its
 *  checker is built, and the file may have changed since. */
bool keyable(const PlanProblem& p) {
  if (p.checker || !p.scene) return true;
  return std::none_of(p.scene->obstacles.begin(), p.scene->obstacles.end(),
                      [](const Obstacle& o) { return o.type == Obstacle::Type::Mesh && !o.mesh; });
}

/** \brief The calling thread's kept planners, the most recently used first. */
std::vector<KeptPlanner>& keptPlanners() {
  thread_local std::vector<KeptPlanner> kept;
  return kept;
}

/** \brief Set while the calling thread solves on a kept planner: a plan() called from inside
 *  that solve (an interrupt callback that plans) builds its own, so that the list the outer
 *  call solves from does not change under it. */
thread_local bool tSolvingKept = false;

}  // namespace

PlanResult plan(const PlanProblem& problem, const PlanOptions& options) {
  const auto refused = [&](std::string message) {
    PlanResult r;
    r.seed = options.seed;
    r.planner = options.planner;
    r.reproducible = isReproducible(options.planner, options.simplify);
    r.message = std::move(message);
    return r;
  };
  // The time limit is no part of the key, so a kept planner has not checked this one.
  if (std::string limit = detail::timeLimitError(options.timeLimit); !limit.empty()) return refused(std::move(limit));
  std::vector<KeptPlanner>& kept = keptPlanners();
  auto it = tSolvingKept ? kept.end()
                         : std::find_if(kept.begin(), kept.end(), [&](const KeptPlanner& k) { return k.fits(problem, options); });
  if (it == kept.end()) {
    std::optional<Planner> planner;
    try {
      planner.emplace(problem, options);
    } catch (const std::exception& e) {
      return refused(e.what());
    }
    if (tSolvingKept || !keyable(problem)) return planner->solveFor(problem, options);
    if (kept.size() == kPlanCacheSize) kept.pop_back();
    kept.insert(kept.begin(), KeptPlanner{problem.checker, problem.robot, problem.scene, std::move(*planner)});
    it = kept.begin();
  } else if (it != kept.begin()) {
    std::rotate(kept.begin(), it, it + 1);  // most recently used first
    it = kept.begin();
  }
  struct Solving {
    Solving() { tSolvingKept = true; }
    ~Solving() { tSolvingKept = false; }
  } solving;
  return it->planner.solveFor(problem, options);
}

void clearPlanCache() {
  if (!tSolvingKept) keptPlanners().clear();  // from inside a kept solve: nothing to free safely
}

Trajectory makeTrajectory(const PlanResult& result, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  if (!result.solved() || !result.robot || !result.collisionChecker)
    throw std::invalid_argument("no trajectory: the plan ended with '" + toString(result.status) + "'");
  return Trajectory(*result.robot, result.path, limits, options, result.collisionChecker.get());
}

}  // namespace ccplan
