#include "ccplan/planning/plan.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/planning/planner.hpp"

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

PlanResult plan(const PlanProblem& problem, const PlanOptions& options) {
  std::optional<Planner> planner;
  try {
    planner.emplace(problem, options);
  } catch (const std::exception& e) {
    PlanResult r;
    r.seed = options.seed;
    r.planner = options.planner;
    r.reproducible = isReproducible(options.planner, options.simplify);
    r.message = e.what();
    return r;
  }
  return planner->solve(problem.start, problem.goal, problem.goalPosition, options.seed);
}

Trajectory makeTrajectory(const PlanResult& result, const TrajectoryLimits& limits, const TrajectoryOptions& options) {
  if (!result.solved() || !result.robot || !result.collisionChecker)
    throw std::invalid_argument("no trajectory: the plan ended with '" + toString(result.status) + "'");
  return Trajectory(*result.robot, result.path, limits, options, result.collisionChecker.get());
}

}  // namespace ccplan
