#pragma once
// The solution of an OMPL SimpleSetup as ccplan waypoints, for the tests that compare it with
// plan()'s or a Planner's path.
#include <vector>

#include <Eigen/Core>
#include <ompl/geometric/SimpleSetup.h>

#include "ccplan/planning/ompl/adapters.hpp"

namespace ccplan::test {

/** The waypoints of setup's solution path (dof values per state, from the setup's space). */
inline std::vector<Eigen::VectorXd> solutionWaypoints(const ompl::geometric::SimpleSetup& setup) {
  const auto& path = setup.getSolutionPath();
  const unsigned dof = setup.getStateSpace()->getDimension();
  std::vector<Eigen::VectorXd> out;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) out.emplace_back(ConfigSpace::view(path.getState(i), dof));
  return out;
}

}  // namespace ccplan::test
