/** \file planner_py.cpp
 *  \brief Python binding of the reusable planner (C++ ccplan::Planner, planning/planner.hpp):
 *  ccplan.Planner(...).solve(start, goal, seed=...) returns the PlanResult ccplan.plan
 *  returns for the same arguments and seed. */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "ccplan/planning/planner.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ccplan {
namespace {

/** A Planner with Python's Ctrl-C (a fresh interrupt per solve: one Ctrl-C ends one solve) and
 *  a guard against two Python threads solving on it at once (solve() is not reentrant). */
class PyPlanner {
 public:
  PyPlanner(const py::object& scene, const py::object& checker, const Robot* robot,
            const std::optional<std::string>& planner, std::optional<double> timeLimit, std::optional<bool> prune,
            std::optional<std::uint32_t> seed, const PlanOptions* options, std::optional<bool> ignoreObstacles)
      : interrupt_(std::make_shared<std::function<bool()>>()),
        planner_(makePlanner(scene, checker, robot, planner, timeLimit, prune, seed, options, ignoreObstacles)) {}

  PlanResult solve(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, std::optional<std::uint32_t> seed) {
    PlanProblem endpoints;
    endpoints.start = start;
    setGoal(endpoints, goal);
    bool idle = false;
    if (!busy_.compare_exchange_strong(idle, true))
      throw std::runtime_error("Planner.solve is running in another thread: use one Planner per thread");
    struct Release {
      std::atomic<bool>& flag;
      ~Release() { flag = false; }
    } release{busy_};
    if (userInterrupt_)
      *interrupt_ = userInterrupt_;
    else
      *interrupt_ = pythonInterrupt();
    py::gil_scoped_release nogil;
    return planner_.solve(endpoints.start, endpoints.goal, endpoints.goalPosition, seed);
  }

  const Planner& planner() const { return planner_; }

 private:
  Planner makePlanner(const py::object& scene, const py::object& checker, const Robot* robot,
                      const std::optional<std::string>& planner, std::optional<double> timeLimit,
                      std::optional<bool> prune, std::optional<std::uint32_t> seed, const PlanOptions* options,
                      std::optional<bool> ignoreObstacles) {
    auto [problem, o] = planModelFor({scene, checker, robot, options, planner, seed, timeLimit, prune, ignoreObstacles});
    userInterrupt_ = o.interrupt;
    o.interrupt = [current = interrupt_] { return *current && (*current)(); };
    return Planner(problem, o);
  }

  std::shared_ptr<std::function<bool()>> interrupt_;  ///< the interrupt of the current solve
  std::function<bool()> userInterrupt_;
  std::atomic<bool> busy_{false};
  Planner planner_;
};

}  // namespace
}  // namespace ccplan

void bindPlanner(py::module_& m) {
  using namespace ccplan;
  py::class_<PyPlanner>(m, "Planner", R"doc(A reusable planner (C++ ccplan::Planner): built once for a robot and a
collision checker, then solve(start, goal) any number of times without rebuilding the state
space, the checker or the OMPL planner. solve(..., seed=s) returns what ccplan.plan(...,
seed=s) returns for the same arguments.

The arguments are ccplan.plan's: scene (None, Scene, dict or path), checker (None, a name or a
ready Checker: then scene must be None), planner ('irrt', 'rrtconnect' or an OMPL planner
name), time_limit (s), prune, seed (the default seed of solve), robot, options (a PlanOptions;
planner, time_limit, prune and seed, when given, override its fields), ignore_obstacles. Bad arguments raise ValueError
(unknown planner or checker, bad option, a checker given with a scene).

One Planner per thread: solve() releases the GIL, and calling it from a second thread while
one runs raises RuntimeError.)doc")
      .def(py::init<const py::object&, const py::object&, const Robot*, const std::optional<std::string>&,
                    std::optional<double>, std::optional<bool>, std::optional<std::uint32_t>, const PlanOptions*,
                    std::optional<bool>>(),
           "scene"_a = py::none(), "checker"_a = py::none(), py::kw_only(), "robot"_a = nullptr,
           "planner"_a = py::none(), "time_limit"_a = py::none(), "prune"_a = py::none(), "seed"_a = py::none(),
           "options"_a = nullptr,
           "ignore_obstacles"_a = py::none())
      .def("solve", &PyPlanner::solve, "start"_a, "goal"_a, "seed"_a = py::none(),
           "Plans from start to goal: q_goal (dof values) or a tool position (3 values, mm; every IK branch is "
           "tried). seed: None = the Planner's seed. Bad start or goal is a status ('invalid_input', "
           "'out_of_bounds', 'invalid_start', ...), as for ccplan.plan. Releases the GIL.")
      .def_property_readonly("robot", [](const PyPlanner& p) { return p.planner().robot(); })
      .def_property_readonly("checker", [](const PyPlanner& p) { return std::const_pointer_cast<Checker>(p.planner().checker()); })
      .def_property_readonly("planner", [](const PyPlanner& p) { return p.planner().plannerName(); },
                             "the planner's name as results report it")
      .def_property_readonly("options", [](const PyPlanner& p) { return p.planner().options(); });
}
