#pragma once
/** \file planning/ompl/setup.hpp
 *  \brief OMPL at the edge, for users who want OMPL's own tools: the configured
 *  ompl::geometric::SimpleSetup of a problem (ompl::tools::Benchmark, setParam, OMPL's
 *  simplifiers and PlannerData), and the building blocks the ccplan::Planner is made of. The
 *  planning facade (planning/plan.hpp, planning/planner.hpp) includes no OMPL header; this one does. */

#include <cstdint>
#include <memory>
#include <string>

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/SimpleSetup.h>

#include "ccplan/planning/ompl/adapters.hpp"
#include "ccplan/planning/plan.hpp"

namespace ccplan::ompl_setup {

/** \brief The OMPL set-up that plan(problem, options) solves: ccplan's C-space, the checker's
 *  validity, the certified motion validator, a counting sampler seeded with options.seed, the
 *  start and the goal (every free IK2 branch of a goal position), and the planner options
 *  name (seeded, its range set as plan() sets it). SimpleSetup::solve then returns plan()'s
 *  path before simplification (the seed fixes it as it does plan()'s). Throws
 *  std::invalid_argument with the same message plan() would give as a status. */
ompl::geometric::SimpleSetupPtr makeSimpleSetup(const PlanProblem& problem, const PlanOptions& options = {});

/** \brief A SpaceInformation for a checker, set up: the space, its validity and motion
 *  checkers and its sampler, counting into counters. The sampler reads *seed each time a
 *  planner allocates one (so a reused planner draws from the seed of its current solve). */
struct SpaceParts {
  std::shared_ptr<ConfigSpace> space;
  ompl::base::SpaceInformationPtr si;
  std::shared_ptr<RunCounters> counters;
  std::shared_ptr<std::uint32_t> seed;
  std::shared_ptr<CheckerValidity> validity;
  std::shared_ptr<CertifiedMotionValidator> motionValidator;
  /** Null unless useClearanceCache(): then shared by validity and motionValidator. */
  std::shared_ptr<ClearanceCache> cache;
  /** \brief Lets the validity and motion checks share a ClearanceCache: only for a planner
   *  that checks in the planning thread alone (irrt, rrtconnect). Paths are unchanged (see
   *  certifiedMotionCheck with MotionEnds); clearance evaluations fall. */
  void useClearanceCache();
};
SpaceParts makeSpaceInformation(const CheckerPtr& checker, double clearanceFloor, std::uint32_t seed);

/** \brief What ccplan adds to the OMPL planners it builds: re-seeding its own random
 *  generator (OMPL gives no public access to it), whether clear() returns the planner to
 *  the state of a new one, and counting its trees without OMPL's PlannerData. */
class PlannerHooks {
 public:
  virtual ~PlannerHooks() = default;
  virtual void reseed(std::uint32_t seed) = 0;
  /** \brief true: after clear() and reseed(s) the planner solves as a new one with seed s. */
  virtual bool reusable() const = 0;
  /** \brief Vertices of both trees and those of degree <= 1 (the paper's leaf nodes), as
   *  PlannerData's graph would have them; false if this planner cannot count itself. */
  virtual bool countTrees(std::uint64_t& nodes, std::uint64_t& leaves) const = 0;
};

/** \brief The name results report for a planner name ("irrt" for "irrt" and "IRRTConnect",
 *  "rrtconnect" for "rrtconnect" and "RRTConnect", OMPL's name otherwise); "" if unknown. */
std::string canonicalPlannerName(const std::string& name);
/** \brief The known planner names, for messages. */
std::string plannerNames();
/** \brief The canonical name of options.planner once the name and the options are checked
 *  (what every planner build starts with); throws std::invalid_argument naming what is wrong. */
std::string checkedPlannerName(const PlanOptions& options);

/** \brief The planner of a canonical name on si: IRRT-Connect with options.irrt, otherwise
 *  OMPL's planner; seeded with seed where OMPL allows, its "range" parameter options.range
 *  (unset: options.irrt.delta). Not set up. Throws
 *  std::invalid_argument for an unknown name or bad IRRT-Connect settings. */
ompl::base::PlannerPtr makePlanner(const std::string& canonicalName, const ompl::base::SpaceInformationPtr& si,
                                   const PlanOptions& options, std::uint32_t seed);

/** \brief The planner's ccplan hooks (null for OMPL planners ccplan cannot seed). */
PlannerHooks* hooks(const ompl::base::PlannerPtr& planner);

}  // namespace ccplan::ompl_setup
