#pragma once
/** \file planning/plan.hpp
 *  \brief The planning facade: one call from a problem (robot, scene or checker, start,
 *  goal as q or as a tool position) to a result (status + message, path, metrics), with
 *  IRRT-Connect, OMPL's stock RRTConnect, or any OMPL geometric planner by name. */

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/collision/checker.hpp"
#include "ccplan/planning/irrt_options.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan {

/** \brief Why a plan ended. */
enum class PlanStatus {
  Solved,             ///< a collision-free path was found
  InvalidStart,       ///< the start is in collision (message names the sphere and its clearance)
  InvalidGoal,        ///< the goal (or every IK branch of the goal position) is in collision
  OutOfBounds,        ///< start or goal outside the joint limits
  UnreachableTarget,  ///< IK2 found no configuration reaching the goal position
  Timeout,            ///< no path within the time limit
  InvalidInput,       ///< malformed input: NaN, wrong size, unknown planner or checker, bad option
  Interrupted,        ///< PlanOptions::interrupt asked to stop (Python: Ctrl-C)
};

/** \brief "solved", "invalid_start", ... (the CLI's and Python's status strings). */
std::string toString(PlanStatus status);

/** \brief What to plan: the robot, the chamber (a scene, or a ready checker that carries one),
 *  start and goal. How (planner, its parameters, the collision settings) is PlanOptions. The
 *  checker is built from scene with PlanOptions' collision settings unless a ready one is given
 *  in checker; then scene and those settings (checkerName, ignoreObstacles, sphereSpacing,
 *  bodyMargin) must stay unset: a checker already has its scene and body, and a second,
 *  different description of them would be silently ignored. */
struct PlanProblem {
  /** The robot; unset: the checker's robot when a checker is given, else the prototype. When
   *  both are given they must be equal (a checker's spheres follow its own robot). */
  std::optional<Robot> robot;
  /** The chamber; unset: Scene::defaultScene() (without a checker). */
  std::optional<Scene> scene;
  CheckerPtr checker;  ///< a ready checker instead of scene + PlanOptions::checkerName
  Eigen::VectorXd start;                      ///< q_init
  std::optional<Eigen::VectorXd> goal;        ///< q_goal, or:
  std::optional<Eigen::Vector3d> goalPosition;  ///< tool position (mm; solved by IK2, every branch tried)
};

/** \brief How to plan (plain struct, defaulted). plan() keys the planners it keeps on every
 *  field but seed, timeLimit and interrupt (samePlannerSetup in src/planning/plan.cpp): a new
 *  field must join that comparison (its structured binding of every member stops the build
 *  until it does). */
struct PlanOptions {
  std::string planner = "irrt";   ///< "irrt", "rrtconnect", or an OMPL geometric planner name (e.g. "RRT", "PRM", "BITstar")
  std::uint32_t seed = 0;         ///< same seed, same path (also across threads), except reproducible() == false
  double timeLimit = 1.0;         ///< s, > 0; infinity: until solved or interrupted
  bool simplify = false;          ///< OMPL's PathSimplifier afterwards (any planner)
  IRRTOptions irrt;              ///< IRRT-Connect's settings (irrt.prune: change 4), for planner "irrt"
  /** rad, > 0: the "range" (step) of the planners other than "irrt" that have one; unset:
   *  the planner's own default, as in OMPL (RRTConnect: 0.2 of the space's extent, 1.07 rad
   *  for the prototype, whose phi wraps round). IRRT-Connect's step is irrt.delta, so range must stay unset for
   *  "irrt". The paper's comparison (stock RRT-Connect stepping as far as IRRT-Connect's base
   *  step) sets range = irrt.delta. */
  std::optional<double> range;
  /** Any other parameter of the planner, by its OMPL name and in OMPL's text form, as
   *  ompl::base::Planner::params().setParam(name, value) takes it: {"goal_bias", "0.1"} for
   *  "RRT", {"rewire_factor", "1.2"} for "RRTstar". Set after the planner is built (before its
   *  setup()). A name the planner does not declare, a value it refuses, "range" (the field
   *  above) and any parameter of "irrt" (its fields are irrt's) are InvalidInput naming the
   *  parameter. */
  std::map<std::string, std::string> plannerParams;
  // Collision settings: of a checker built from the scene; they must stay unset when
  // PlanProblem::checker is given.
  /** "": the checker that sees the whole scene (defaultCheckerName: "annulus" for a cavity
   *  alone, "sdf" with 3-D obstacles); "annulus", "fcl", "sdf" or "sdf:CELL_MM" to choose. */
  std::string checkerName;
  /** Lets checkerName "annulus" plan in a scene with 3-D obstacles, which it cannot see; the
   *  result then says so (PlanResult::obstaclesIgnored). Off: such a request is InvalidInput. */
  bool ignoreObstacles = false;
  /** mm, body model of a checker built from the scene (unset: BodyModel's default, 10 mm).
   *  Must stay unset when PlanProblem::checker is given. */
  std::optional<double> sphereSpacing;
  /** mm, added to the sphere radius of a checker built from the scene (unset: 0). Must stay
   *  unset when PlanProblem::checker is given. */
  std::optional<double> bodyMargin;
  double clearanceFloor = 0.1;    ///< mm, certified motion check: less counts as collision (>= kMinClearanceFloor)
  std::function<bool()> interrupt;  ///< polled while planning (from the planning thread(s)); true ends the run
};

/** \brief Counted for every run, whatever the planner (without editing OMPL). */
struct PlanMetrics {
  std::uint64_t iterations = 0;       ///< uniform samples drawn
  std::uint64_t treeNodes = 0;        ///< vertices of the planner's graph (both trees)
  std::uint64_t leafNodes = 0;        ///< of those, vertices without children (the paper's "leaf nodes")
  std::uint64_t pathNodesRaw = 0;     ///< waypoints before pruning / simplification
  std::uint64_t pathNodes = 0;        ///< waypoints returned
  std::uint64_t validityChecks = 0;   ///< state validity checks
  std::uint64_t motionChecks = 0;     ///< certified motion checks
  std::uint64_t clearanceEvaluations = 0;  ///< clearance() calls inside motion checks
  double planTimeS = 0.0;             ///< wall time of solve + pruning/simplification + reading the planner's graph
  double pathLength = 0.0;            ///< C-space length of the returned path, rad
  double stepEps = 0.0;               ///< IRRT: the step the prior chose
  bool graphCounted = true;           ///< false: treeNodes and leafNodes not counted (reading the graph would overrun the limit)
};

/** \brief The outcome. path is empty unless solved. */
struct PlanResult {
  PlanStatus status = PlanStatus::InvalidInput;
  std::string message;
  std::string planner;
  std::string checker;                   ///< the collision checker's name ("annulus", "fcl", ...)
  bool obstaclesIgnored = false;         ///< the checker could not see the scene's 3-D obstacles (asked for)
  /** The robot planned for, and the checker that certified the path: whatever is derived from
   *  the result (trajectories, cable commands, re-checks) must use these (makeTrajectory). The
   *  checker is null only when the input was rejected before one was built. */
  std::optional<Robot> robot;
  CheckerPtr collisionChecker;
  std::uint32_t seed = 0;
  std::vector<Eigen::VectorXd> path;     ///< returned waypoints (first = start, last = a goal)
  /** Before pruning / simplification: the trees' path, for inspection, not for execution. With
   *  IRRT-Connect's lazy edges and pruning (its defaults) an edge of it that a shortcut passed
   *  by was only probed, not certified; every edge of path is. */
  std::vector<Eigen::VectorXd> rawPath;
  Eigen::VectorXd goal;                  ///< the goal configuration used (the IK branch reached)
  PlanMetrics metrics;
  bool reproducible = true;              ///< false: the planner or the simplifier uses a random source the seed does not fix
  bool solved() const { return status == PlanStatus::Solved; }
};

/** \brief The result's summary in its one schema, the CLI's `--json` keys and Python's
 *  PlanResult.metrics: calls visit(key, value) for each field in this order, value a
 *  std::string, bool, std::uint32_t, std::uint64_t or double. The paths (and, in the CLI, the
 *  scene) are written beside these fields by their writers. */
template <class Visit>
void forEachResultField(const PlanResult& r, Visit&& visit) {
  const PlanMetrics& m = r.metrics;
  visit("status", toString(r.status));
  visit("message", r.message);
  visit("planner", r.planner);
  visit("seed", r.seed);
  visit("reproducible", r.reproducible);
  visit("checker", r.checker);
  visit("obstacles_ignored", r.obstaclesIgnored);
  visit("iterations", m.iterations);
  visit("tree_nodes", m.treeNodes);
  visit("leaf_nodes", m.leafNodes);
  visit("path_nodes_raw", m.pathNodesRaw);
  visit("path_nodes", m.pathNodes);
  visit("validity_checks", m.validityChecks);
  visit("motion_checks", m.motionChecks);
  visit("clearance_evaluations", m.clearanceEvaluations);
  visit("plan_time_s", m.planTimeS);
  visit("path_length", m.pathLength);
  visit("step_eps", m.stepEps);
  visit("graph_counted", m.graphCounted);
}

/** \brief Whether the same seed gives the same path for this planner (and simplify flag). OMPL's
 *  PRM and PRMstar grow their roadmap in a second thread, KPIECE1, BKPIECE1, LBKPIECE1 and
 *  STRIDE draw from random generators OMPL gives no access to, and RRTstar and BITstar refine
 *  until the time limit (the path depends on the machine's speed); every other planner and the
 *  simplifier are seeded. */
bool isReproducible(const std::string& planner, bool simplify = false);

/** \brief Builds the checker a problem describes (its own, or from its scene with the options'
 *  collision settings, see PlanProblem). Throws std::invalid_argument naming the conflict for an
 *  unknown checker name, "annulus" on 3-D obstacles without ignoreObstacles, a checker given
 *  together with a scene or collision settings, or a checker of another robot than
 *  problem.robot. */
CheckerPtr problemChecker(const PlanProblem& problem, const PlanOptions& options = {});

/** \brief The timed path of a solved plan, built with the plan's own robot and checker (the
 *  checker certifies blends): cable commands for the robot that was planned for. Throws
 *  std::invalid_argument for an unsolved result or bad limits/options. */
Trajectory makeTrajectory(const PlanResult& result, const TrajectoryLimits& limits = TrajectoryLimits{},
                          const TrajectoryOptions& options = TrajectoryOptions{});

/** \brief How many planners plan() keeps per thread (plan()). */
inline constexpr std::size_t kPlanCacheSize = 8;

/** \brief Plans. Never throws for bad input: that is a status with a message. Thread-safe:
 *  concurrent calls share nothing mutable (OMPL's log level is set once, to warnings).
 *  plan() solves on a Planner (planning/planner.hpp) that it keeps on the calling thread for
 *  the next call with the same set-up: the same ready checker (the same object), or the same
 *  robot and scene, and the same options but for the seed, the time limit and the interrupt.
 *  It keeps the kPlanCacheSize set-ups used last on each thread. A kept planner returns the
 *  path and metrics a new one would (Planner's guarantee, tested), so what is kept changes
 *  only the time: a plan of Example 1 without the build of its space, planner and checker.
 *  Each call frees its search's trees before it returns, so a kept planner holds its set-up
 *  and its checker (an sdf checker holds its grid) until the thread ends or clearPlanCache();
 *  a scene with a mesh named only by its file (not loaded) is not kept, since the file may
 *  change. */
PlanResult plan(const PlanProblem& problem, const PlanOptions& options = {});

/** \brief Frees the planners plan() keeps on the calling thread, and the checkers they hold.
 *  Called from inside a plan() on that thread (an interrupt callback), it does nothing, and a
 *  plan() called there builds a planner of its own for that call. */
void clearPlanCache();

}  // namespace ccplan
