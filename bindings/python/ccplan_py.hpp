#pragma once
/** \file ccplan_py.hpp
 *  \brief What the sources of the Python module ccplan._ccplan share: the bind functions
 *  ccplan_py.cpp calls, the array conventions, the `robot=None` default, Ctrl-C for calls that
 *  release the GIL, and the arguments ccplan.plan and ccplan.Planner share. Internal to
 *  bindings/python.
 *
 *  Batches of configurations are (N, dof) arrays, one configuration per row; points are (M, 3)
 *  arrays, one point per row (the C++ buffers are 3 x M: transposed here). */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/collision/checker.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/kinematics/robot.hpp"
#include "ccplan/planning/plan.hpp"

// One per source, in the order ccplan_py.cpp calls them: a type is bound before the
// functions whose signatures name it, so that their docstrings and the stub show its Python name.
void bindKinematics(pybind11::module_& m);  // kinematics_py.cpp
void bindCollision(pybind11::module_& m);   // collision_py.cpp
void bindTrajectory(pybind11::module_& m);  // trajectory_py.cpp
void bindPlan(pybind11::module_& m);        // plan_py.cpp
void bindSdf(pybind11::module_& m);         // sdf_py.cpp
void bindBatch(pybind11::module_& m);       // batch_py.cpp
void bindStream(pybind11::module_& m);      // stream_py.cpp
void bindViz(pybind11::module_& m);         // viz_py.cpp
void bindPlanner(pybind11::module_& m);     // planner_py.cpp

namespace ccplan {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using BoolVector = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

/** The prototype robot, built once: the default of every `robot=None` argument. */
inline const Robot& prototypeRobot() {
  static const Robot robot = Robot::prototype();
  return robot;
}

inline const Robot& robotOr(const Robot* robot) { return robot ? *robot : prototypeRobot(); }

/** A list of configurations as an (N, dof) array (dof columns even when N = 0). */
inline RowMatrixXd rows(const std::vector<Eigen::VectorXd>& qs, Eigen::Index dof) {
  RowMatrixXd out(static_cast<Eigen::Index>(qs.size()), dof);
  for (std::size_t i = 0; i < qs.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = qs[i].transpose();
  return out;
}

/** The (n, 3) array of the n points fill(pts) writes into a 3 x n buffer for q; ValueError
 *  first when the robot rejects q. */
template <class Fill>
RowMatrixXd pointsFor(const Robot& robot, const Eigen::VectorXd& q, std::size_t n, Fill fill) {
  robot.checkConfig(q);
  Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(n));
  fill(pts);
  return pts.transpose();
}

inline void checkColumns(const RowMatrixXd& qs, const Checker& checker) {
  if (static_cast<std::size_t>(qs.cols()) != checker.robot().dof())
    throw std::invalid_argument("configurations must be an (N, " + std::to_string(checker.robot().dof()) +
                                ") array, got " + std::to_string(qs.cols()) + " columns");
}

/** A checker's batch method over an (N, dof) array: the (N,) result, filled by fill(out) with
 *  the GIL released so that other Python threads run meanwhile. */
template <class T, class Fill>
Eigen::Matrix<T, Eigen::Dynamic, 1> configurationBatch(const Checker& checker, const RowMatrixXd& qs, Fill fill) {
  checkColumns(qs, checker);
  Eigen::Matrix<T, Eigen::Dynamic, 1> out(qs.rows());
  pybind11::gil_scoped_release release;
  fill(out);
  return out;
}

/** None -> the default scene; Scene; dict (the JSON schema); str or os.PathLike -> a file. */
Scene toScene(const pybind11::object& o);

/** Ctrl-C for long C++ calls made with the GIL released: a PlanOptions::interrupt that asks
 *  Python whether a signal arrived. Polled from the planning thread(s), so it takes the GIL,
 *  and at most every 50 ms, so it costs nothing measurable. A pending
 *  KeyboardInterrupt is consumed: the call returns normally with the status "interrupted". */
inline std::function<bool()> pythonInterrupt() {
  using Clock = std::chrono::steady_clock;
  struct State {
    std::atomic<Clock::rep> next{0};
    std::atomic<bool> hit{false};
  };
  auto state = std::make_shared<State>();
  return [state] {
    if (state->hit.load(std::memory_order_relaxed)) return true;
    const Clock::rep now = Clock::now().time_since_epoch().count();
    Clock::rep next = state->next.load(std::memory_order_relaxed);
    if (now < next || !state->next.compare_exchange_strong(
                          next, now + std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(50)).count()))
      return false;
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      state->hit = true;
    }
    return state->hit.load();
  };
}

// The arguments ccplan.plan and ccplan.Planner share, turned into the C++ planning model in one
// place (plan_py.cpp).

/** \brief The named arguments that are not endpoints. */
struct PlanArgs {
  pybind11::object scene, checker;  ///< None, Scene, dict or path; None, a name or a Checker
  const Robot* robot = nullptr;
  const PlanOptions* options = nullptr;
  std::optional<std::string> planner;
  std::optional<std::uint32_t> seed;
  std::optional<double> timeLimit;
  std::optional<bool> prune, ignoreObstacles;
};

/** \brief The arguments as the C++ model, without start and goal: robot, scene and a ready
 *  checker into the PlanProblem; options (or the defaults) with each argument that was given
 *  (not None) written over its field, a checker name and ignore_obstacles included (one value
 *  per setting, whichever way it came). Throws TypeError for a checker of another type. */
std::pair<PlanProblem, PlanOptions> planModelFor(const PlanArgs& args);
/** \brief goal as a configuration (dof values) or a tool position (3 values). */
void setGoal(PlanProblem& problem, const Eigen::VectorXd& goal);


}  // namespace ccplan
