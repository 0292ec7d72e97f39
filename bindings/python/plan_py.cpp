/** \file plan_py.cpp
 *  \brief Python bindings of one-shot planning (planning/plan.hpp, planning/ompl/irrt_connect.hpp):
 *  IRRTOptions, PlanOptions, PlanProblem, PlanResult, ccplan.plan, ccplan.plan_problem and
 *  ccplan.clear_plan_cache, and
 *  the translation of their arguments that ccplan.Planner shares (ccplan_py.hpp). */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ccplan {

std::pair<PlanProblem, PlanOptions> planModelFor(const PlanArgs& a) {
  PlanProblem problem;
  PlanOptions o = a.options ? *a.options : PlanOptions{};
  if (a.robot) problem.robot = *a.robot;
  // A ready checker carries its scene: a scene given beside it is a conflict plan() reports.
  if (!a.scene.is_none() || !py::isinstance<Checker>(a.checker)) problem.scene = toScene(a.scene);
  if (a.checker.is_none()) {
    // options' checker name; by default the checker that sees the whole scene
  } else if (py::isinstance<py::str>(a.checker)) {
    o.checkerName = a.checker.cast<std::string>();
  } else if (py::isinstance<Checker>(a.checker)) {
    problem.checker = a.checker.cast<std::shared_ptr<Checker>>();
  } else {
    throw py::type_error("checker must be None (the one that sees the whole scene), a name ('annulus', 'fcl', "
                         "'sdf', 'sdf:CELL_MM') or a ccplan.Checker");
  }
  if (a.ignoreObstacles) o.ignoreObstacles = *a.ignoreObstacles;
  if (a.planner) o.planner = *a.planner;
  if (a.seed) o.seed = *a.seed;
  if (a.timeLimit) o.timeLimit = *a.timeLimit;
  if (a.prune) o.irrt.prune = *a.prune;
  return {std::move(problem), std::move(o)};
}

void setGoal(PlanProblem& problem, const Eigen::VectorXd& goal) {
  // The dof is even (2 per segment), so 3 values are never a configuration.
  if (goal.size() == 3)
    problem.goalPosition = Eigen::Vector3d(goal);
  else
    problem.goal = goal;
}

namespace {

py::dict metricsDict(const PlanResult& r) {
  py::dict d;
  forEachResultField(r, [&d](const char* key, const auto& value) { d[key] = value; });
  return d;
}

/** ccplan.plan's arguments as a problem and options: the goal as q (dof values) or as a tool
 *  position (3 values). */
std::pair<PlanProblem, PlanOptions> planArgs(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                             const py::object& scene, const std::optional<std::string>& planner,
                                             const py::object& checker, std::optional<std::uint32_t> seed,
                                             std::optional<double> timeLimit, std::optional<bool> prune,
                                             const Robot* robot, const PlanOptions* options,
                                             std::optional<bool> ignoreObstacles) {
  auto model = planModelFor({scene, checker, robot, options, planner, seed, timeLimit, prune, ignoreObstacles});
  model.first.start = start;
  setGoal(model.first, goal);
  return model;
}

/** ccplan.plan's core. */
PlanResult planFor(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const py::object& scene,
                   const std::optional<std::string>& planner, const py::object& checker,
                   std::optional<std::uint32_t> seed, std::optional<double> timeLimit, std::optional<bool> prune,
                   const Robot* robot, const PlanOptions* options, std::optional<bool> ignoreObstacles) {
  auto [problem, o] = planArgs(start, goal, scene, planner, checker, seed, timeLimit, prune, robot, options,
                               ignoreObstacles);
  if (!o.interrupt) o.interrupt = pythonInterrupt();
  py::gil_scoped_release release;
  return plan(problem, o);
}

}  // namespace
}  // namespace ccplan

void bindPlan(py::module_& m) {
  using namespace ccplan;
  // ---------------------------------------------------------------- planning/ompl/irrt_connect.hpp, planning/plan.hpp
  py::class_<IRRTOptions>(m, "IRRTOptions", "IRRT-Connect's options, field by field (C++ IRRTOptions).")
      .def(py::init<>())
      .def_readwrite("delta", &IRRTOptions::delta, "Delta, rad: base step")
      .def_readwrite("t1", &IRRTOptions::t1, "T1, rad: D_q >= T1 gives eps = 2 Delta")
      .def_readwrite("t2", &IRRTOptions::t2, "T2, rad: D_q < T2 gives eps = Delta")
      .def_readwrite("multipliers", &IRRTOptions::multipliers, "greedy step multiples of eps, increasing")
      .def_readwrite("step_prior", &IRRTOptions::stepPrior)
      .def_readwrite("greedy_step", &IRRTOptions::greedyStep)
      .def_readwrite("greedy_connect", &IRRTOptions::greedyConnect,
                     "greedy step in the connect step too (the paper); False: steps of the largest multiple")
      .def_readwrite("largest_first", &IRRTOptions::largestFirst,
                     "greedy candidates largest first, keep the first free (False: the paper's increasing order)")
      .def_readwrite("try_direct", &IRRTOptions::tryDirect,
                     "test the straight motion start -> goal first and return it when free (not in the paper)")
      .def_readwrite("lazy", &IRRTOptions::lazy,
                     "defer each long tree edge's certified check (after probes at its end and eighths) until it "
                     "lies on a path joining the trees (not in the paper); the returned path is certified as always")
      .def_readwrite("balance", &IRRTOptions::balance)
      .def_readwrite("prune", &IRRTOptions::prune, "change 4: pruning (plan's and Planner's prune= write it)")
      .def_static("paper", &IRRTOptions::paper,
                  "The paper's IRRT-Connect, all four changes as its Table 1 states them (options.irrt = "
                  "IRRTOptions.paper() reproduces Table 2; the defaults are tuned, docs/planning.md).");

  py::class_<PlanOptions>(m, "PlanOptions", "How to plan (C++ PlanOptions).")
      .def(py::init<>())
      .def_readwrite("planner", &PlanOptions::planner, "'irrt', 'rrtconnect' or an OMPL planner name ('RRT', 'PRM', ...)")
      .def_readwrite("seed", &PlanOptions::seed)
      .def_readwrite("time_limit", &PlanOptions::timeLimit, "s")
      .def_readwrite("simplify", &PlanOptions::simplify, "OMPL's PathSimplifier afterwards")
      .def_readwrite("irrt", &PlanOptions::irrt)
      .def_readwrite("range", &PlanOptions::range,
                     "rad, > 0: step of rrtconnect and the other planners with a range (not irrt: its step is "
                     "irrt.delta); None: the planner's own default (OMPL's)")
      .def_readwrite("planner_params", &PlanOptions::plannerParams,
                     "dict of str to str: any other parameter of the planner by its OMPL name, in OMPL's text "
                     "form ({'goal_bias': '0.1'} for 'RRT'); not 'range' (the field) nor irrt's (options.irrt)")
      .def_readwrite("checker_name", &PlanOptions::checkerName,
                     "'' (the one that sees the whole scene), 'annulus', 'fcl', 'sdf', 'sdf:CELL_MM'; only for a "
                     "checker built from the scene")
      .def_readwrite("ignore_obstacles", &PlanOptions::ignoreObstacles,
                     "allow checker_name 'annulus' on a scene with 3-D obstacles (they are then not checked)")
      .def_readwrite("sphere_spacing", &PlanOptions::sphereSpacing,
                     "mm, or None (10 mm); only for a checker built from the scene")
      .def_readwrite("body_margin", &PlanOptions::bodyMargin, "mm, or None (0); only for a checker built from the scene")
      .def_readwrite("clearance_floor", &PlanOptions::clearanceFloor, "mm");

  py::class_<PlanProblem>(m, "PlanProblem", "What to plan (C++ PlanProblem).")
      .def(py::init<>())
      .def_readwrite("robot", &PlanProblem::robot, "Robot or None (the checker's, else the prototype)")
      .def_readwrite("scene", &PlanProblem::scene, "Scene or None (the default scene); not with a checker")
      .def_property(
          "checker", [](const PlanProblem& p) { return std::const_pointer_cast<Checker>(p.checker); },
          [](PlanProblem& p, std::shared_ptr<Checker> c) { p.checker = std::move(c); },
          "a ready Checker instead of scene + PlanOptions.checker_name (then those must stay unset)")
      .def_readwrite("start", &PlanProblem::start)
      .def_readwrite("goal", &PlanProblem::goal, "q_goal or None")
      .def_readwrite("goal_position", &PlanProblem::goalPosition, "tool position (mm) or None");

  py::class_<PlanResult>(m, "PlanResult", "The outcome of a plan (C++ PlanResult).")
      .def_property_readonly("status", [](const PlanResult& r) { return toString(r.status); },
                             "'solved', 'invalid_start', 'invalid_goal', 'out_of_bounds', "
                             "'unreachable_target', 'timeout', 'invalid_input' or 'interrupted'")
      .def_readonly("message", &PlanResult::message)
      .def_readonly("reproducible", &PlanResult::reproducible,
                    "False when the planner draws from a random source the seed does not fix")
      .def_readonly("planner", &PlanResult::planner)
      .def_readonly("seed", &PlanResult::seed)
      .def_readonly("checker", &PlanResult::checker, "the collision checker's name ('annulus', 'fcl')")
      .def_readonly("obstacles_ignored", &PlanResult::obstaclesIgnored,
                    "True when the checker could not see the scene's 3-D obstacles (asked for with ignore_obstacles)")
      .def_readonly("robot", &PlanResult::robot, "the Robot planned for (None if the input was rejected early)")
      .def_property_readonly(
          "collision_checker",
          [](const PlanResult& r) { return std::const_pointer_cast<Checker>(r.collisionChecker); },
          "the Checker that certified the path (None if the input was rejected early)")
      .def_property_readonly(
          "path", [](const PlanResult& r) { return rows(r.path, static_cast<Eigen::Index>(r.path.empty() ? 4 : r.path.front().size())); },
          "(N, dof) waypoints, first = start, last = the goal reached; (0, dof) unless solved")
      .def_property_readonly(
          "raw_path",
          [](const PlanResult& r) { return rows(r.rawPath, static_cast<Eigen::Index>(r.rawPath.empty() ? 4 : r.rawPath.front().size())); },
          "(N, dof) waypoints before pruning / simplification")
      .def_readonly("goal", &PlanResult::goal, "the goal configuration reached (the IK branch, for a position goal)")
      .def_property_readonly("metrics", &metricsDict,
                             "dict with the CLI's JSON keys but the paths: status, message, planner, seed, checker, iterations, tree_nodes, leaf_nodes, "
                             "path_nodes_raw, path_nodes, validity_checks, motion_checks, clearance_evaluations, "
                             "plan_time_s, path_length, step_eps")
      .def_property_readonly("solved", &PlanResult::solved)
      .def(
          "trajectory",
          [](const PlanResult& r, const TrajectoryLimits* limits, std::optional<double> duration, bool blend,
             double period, bool enforceLimits) {
            TrajectoryOptions o;
            o.duration = duration;
            o.blend = blend;
            o.period = period;
            o.enforceLimits = enforceLimits;
            const TrajectoryLimits l = limits ? *limits : TrajectoryLimits{};
            py::gil_scoped_release release;
            return makeTrajectory(r, l, o);
          },
          "limits"_a = nullptr, "duration"_a = py::none(), "blend"_a = false, "period"_a = 0.05,
          "enforce_limits"_a = true,
          "The timed path with the plan's own robot and checker (C++ makeTrajectory(result, ...)): cable "
          "columns of the robot that was planned for, blends certified by the checker that certified the path.")
      .def("__bool__", &PlanResult::solved)
      .def("__repr__", [](const PlanResult& r) {
        return "PlanResult(status='" + toString(r.status) + "', path_nodes=" + std::to_string(r.path.size()) +
               ", message='" + r.message + "')";
      });

  m.def(
      "plan_problem",
      [](const PlanProblem& problem, PlanOptions options) {
        if (!options.interrupt) options.interrupt = pythonInterrupt();
        py::gil_scoped_release release;
        return plan(problem, options);
      },
      "problem"_a, py::arg_v("options", PlanOptions{}, "PlanOptions()"),
      "Plans a PlanProblem (C++ ccplan::plan). Never raises for bad input: see .status. Releases the GIL.");
  m.def("clear_plan_cache", &clearPlanCache,
        "Frees the planners that plan() keeps on the calling thread for its next calls with the same "
        "checker (or robot and scene) and options, and the checkers they hold (C++ clearPlanCache).");

  // ccplan.plan's arguments, named once for plan and for the batches' problem dicts.
  auto planArg = [&m](const char* name, auto function, const char* doc) {
    m.def(name, function, "start"_a, "goal"_a, "scene"_a = py::none(), "planner"_a = py::none(),
          "checker"_a = py::none(), "seed"_a = py::none(), "time_limit"_a = py::none(), "prune"_a = py::none(),
          py::kw_only(),
          "robot"_a = nullptr, "options"_a = nullptr, "ignore_obstacles"_a = py::none(), doc);
  };
  planArg("_plan_args", &planArgs,
          "ccplan.plan's arguments as (PlanProblem, PlanOptions), without planning (ccplan.plan_many's dicts).");
  planArg("plan", &planFor,
        R"doc(Plans a collision-free C-space path from start to goal (C++ ccplan::plan).

start: q_init (dof values). goal: q_goal (dof values) or a tool position (3 values, mm; every
IK branch is tried). scene: None (the default scene), a Scene, a dict (the JSON schema) or a
path to a JSON file. planner: 'irrt' (IRRT-Connect, the default), 'rrtconnect', or an OMPL
planner name.
checker: None (the one that sees the whole scene: 'annulus' for a cavity alone, 'sdf' with
3-D obstacles), 'annulus', 'fcl', 'sdf', 'sdf:CELL_MM', or a ready Checker (then scene must be
None: the checker carries its scene). 'annulus' on a scene with 3-D obstacles is refused
('invalid_input') unless ignore_obstacles=True. seed: same seed, same path (default 0).
time_limit: s (default 1). prune: IRRT-Connect's pruning (default on). robot: None = the
checker's robot, else the prototype. options: a PlanOptions for the other settings; planner,
seed, time_limit and prune, when given (not None), override its fields. The
result carries its robot and checker: result.trajectory() uses them.

Bad input is a status, not an exception ('invalid_input', 'out_of_bounds', 'invalid_start',
...), except a scene that cannot be loaded (SceneError) or a wrong argument type (TypeError).
Releases the GIL while planning.)doc");
}
