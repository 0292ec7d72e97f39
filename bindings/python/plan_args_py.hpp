#pragma once
// The arguments ccplan.plan and ccplan.Planner share, turned into the C++ planning model in one
// place (defined in ccplan_py.cpp).
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "ccplan/planning/plan.hpp"

namespace ccplan {

/** \brief robot, scene (None, Scene, dict or path) and checker (None, a name or a Checker) as
 *  a PlanProblem without start and goal. Throws TypeError for a checker of another type. */
PlanProblem problemFor(const pybind11::object& scene, const pybind11::object& checker, const Robot* robot,
                       bool ignoreObstacles);
/** \brief goal as a configuration (dof values) or a tool position (3 values). */
void setGoal(PlanProblem& problem, const Eigen::VectorXd& goal);
/** \brief options (or the defaults) with the named arguments written over their fields. */
PlanOptions optionsFor(const PlanOptions* options, const std::string& planner, std::uint32_t seed, double timeLimit,
                       bool prune);

}  // namespace ccplan
