#pragma once
/** \file planning/plan_many.hpp
 *  \brief Many problems at once: plan() over a batch on a small thread pool, results in input
 *  order, each one the same (seed for seed) as the serial plan() of its problem. */

#include <cstddef>
#include <vector>

#include "ccplan/planning/plan.hpp"

namespace ccplan {

/** \brief Plans every problem with the same options. threads = 0: one per hardware thread
 *  (std::thread::hardware_concurrency), never more than there are problems. Results are in
 *  input order and equal plan(problems[i], options) (same seed, same path: plan() shares
 *  nothing mutable between calls). Never throws for bad input: a malformed problem is that
 *  problem's status. options.interrupt stops the whole batch: it is polled from every worker
 *  thread at once (so it must be thread-safe), and once it says stop, the running plans end
 *  Interrupted and the problems not yet started are Interrupted without being planned. */
std::vector<PlanResult> planMany(const std::vector<PlanProblem>& problems, const PlanOptions& options = {},
                                 unsigned threads = 0);

/** \brief As above with options per problem (options.size() == problems.size(), else every
 *  result is InvalidInput naming the sizes). Any problem's interrupt saying stop stops the
 *  whole batch. */
std::vector<PlanResult> planMany(const std::vector<PlanProblem>& problems, const std::vector<PlanOptions>& options,
                                 unsigned threads = 0);

}  // namespace ccplan
