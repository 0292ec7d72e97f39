#pragma once
/** \file planning/planner.hpp
 *  \brief A reusable planner: built once for a robot and a collision checker (and the
 *  options), then solve(start, goal) any number of times. The state space, the OMPL
 *  SpaceInformation with its validity checker and certified motion validator, the body model,
 *  the checker and the OMPL planner object are built once; each solve() clears the planner's
 *  trees and re-seeds its random sources, so solve() with seed s returns the same path and
 *  metrics as a Planner built anew for that solve. plan() solves on such planners, which it
 *  keeps per thread (planning/plan.hpp).
 *
 *  Thread safety: one Planner per thread. solve() is not reentrant and a Planner must not be
 *  used from two threads at once; distinct Planners may run concurrently, also when they
 *  share one checker (checkers are const and thread-safe). */

#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "ccplan/planning/plan.hpp"

namespace ccplan {

class Planner {
 public:
  /** \brief Builds the planner for the problem's robot and checker (a ready
   *  PlanProblem::checker, or one built from its scene with the options' collision settings,
   *  see PlanProblem); the
   *  problem's start, goal and goalPosition are not read (they are solve()'s arguments).
   *  Throws std::invalid_argument naming what is wrong: an unknown planner or checker, a bad
   *  option (time limit, clearance floor, range, planner parameters, IRRT-Connect options), a
   *  checker given together with a scene or collision settings. */
  explicit Planner(const PlanProblem& problem, const PlanOptions& options = {});
  /** \brief Builds the planner for a ready checker (and its robot). */
  explicit Planner(CheckerPtr checker, const PlanOptions& options = {});
  ~Planner();
  Planner(Planner&&) noexcept;
  Planner& operator=(Planner&&) noexcept;
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /** \brief Plans from start to goal (configurations), with seed (unset: options().seed).
   *  Never throws for bad input: that is a status with a message, as for plan(). */
  PlanResult solve(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                   std::optional<std::uint32_t> seed = std::nullopt);
  /** \brief Plans from start to a tool position (mm), every valid IK2 branch a goal. */
  PlanResult solveToPosition(const Eigen::VectorXd& start, const Eigen::Vector3d& goalPosition,
                             std::optional<std::uint32_t> seed = std::nullopt);
  /** \brief plan()'s step: the goal as a configuration or a position, exactly one of the two
   *  set (both or none: InvalidInput). */
  PlanResult solve(const Eigen::VectorXd& start, const std::optional<Eigen::VectorXd>& goal,
                   const std::optional<Eigen::Vector3d>& goalPosition, std::optional<std::uint32_t> seed);

  const Robot& robot() const;
  const CheckerPtr& checker() const;
  const PlanOptions& options() const;
  /** \brief The planner's name as results report it ("irrt", "rrtconnect", "RRT", ...). */
  const std::string& plannerName() const;

 private:
  friend PlanResult plan(const PlanProblem& problem, const PlanOptions& options);
  /** \brief plan()'s solve on a planner it keeps: the problem's endpoints and seed, and this
   *  call's time limit and interrupt (the planner forgets the interrupt afterwards: it may
   *  refer to the caller's stack). */
  PlanResult solveFor(const PlanProblem& problem, const PlanOptions& options);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ccplan
