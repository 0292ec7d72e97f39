#pragma once
// The OMPL-free steps of planning that the Planner, plan() and ompl_setup::makeSimpleSetup
// share: checking the options, and turning the user's start and goal (a configuration or a
// tool position) into configurations the planner may use. Internal to the library.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/planning/plan.hpp"

namespace ccplan::detail {

/** \brief "" when the options are usable for the planner of canonical name plannerName (the
 *  name itself and the IRRT-Connect options are checked where the planner is built), else
 *  what is wrong. */
std::string optionsError(const PlanOptions& options, const std::string& plannerName);

/** \brief "" for a usable time limit (> 0 s, or infinity), else what is wrong: the part of
 *  optionsError that plan() checks on every call (a kept planner is not built again). */
std::string timeLimitError(double timeLimit);

/** \brief The start and the goal configuration(s) of one solve. */
struct Endpoints {
  Eigen::VectorXd start;               ///< phi wrapped
  std::vector<Eigen::VectorXd> goals;  ///< one, or every free IK2 branch of a goal position
};

/** \brief Checks start and goal (exactly one of goal, goalPosition non-null) against the robot,
 *  the checker and the certified motion check's floor; fills out, or sets result.status and
 *  result.message and returns false (the statuses of PlanStatus). */
bool resolveEndpoints(const Checker& checker, double clearanceFloor, const Eigen::VectorXd& start,
                      const Eigen::VectorXd* goal, const Eigen::Vector3d* goalPosition, Endpoints& out,
                      PlanResult& result);

}  // namespace ccplan::detail
