#pragma once
// Loading a start and goal configuration(s) into an OMPL ProblemDefinition, with goal objects
// that are kept and refilled (a reused planner loads each solve's endpoints into the same
// ones). Shared by the Planner and ompl_setup::makeSimpleSetup. Internal to the library.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>

#include "ccplan/planning/ompl/adapters.hpp"

namespace ccplan::detail {

class ProblemLoader {
 public:
  explicit ProblemLoader(const ompl::base::SpaceInformationPtr& si)
      : one_(std::make_shared<ompl::base::GoalState>(si)),
        many_(std::make_shared<ompl::base::GoalStates>(si)),
        scratch_(si) {
    // A goal is reached when the tree holds it (the planners connect exactly).
    one_->setThreshold(1e-9);
    many_->setThreshold(1e-9);
  }

  /** Replaces pdef's start state, goal and solutions: one goal configuration as a GoalState,
   *  several (IK2 branches) as GoalStates. */
  void load(const ConfigSpace& space, const Eigen::VectorXd& start, const std::vector<Eigen::VectorXd>& goals,
            ompl::base::ProblemDefinition& pdef) {
    ompl::base::State* s = scratch_.get();
    pdef.clearSolutionPaths();
    // A loaded start state and goal state are refilled rather than freed and copied anew.
    if (pdef.getStartStateCount() == 1) {
      space.fromEigen(start, pdef.getStartState(0));
    } else {
      pdef.clearStartStates();
      space.fromEigen(start, s);
      pdef.addStartState(s);
    }
    if (goals.size() == 1) {
      if (ompl::base::State* g = one_->getState()) {
        space.fromEigen(goals.front(), g);
      } else {
        space.fromEigen(goals.front(), s);
        one_->setState(s);
      }
      pdef.setGoal(one_);
    } else {
      many_->clear();
      for (const Eigen::VectorXd& q : goals) {
        space.fromEigen(q, s);
        many_->addState(s);
      }
      pdef.setGoal(many_);
    }
  }

 private:
  std::shared_ptr<ompl::base::GoalState> one_;
  std::shared_ptr<ompl::base::GoalStates> many_;
  ompl::base::ScopedState<> scratch_;
};

}  // namespace ccplan::detail
