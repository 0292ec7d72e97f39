#include "ccplan/planning/plan_many.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <system_error>
#include <thread>

namespace ccplan {
namespace {

PlanResult notPlanned(PlanStatus status, std::string message, const PlanOptions& options) {
  PlanResult r;
  r.status = status;
  r.message = std::move(message);
  r.planner = options.planner;
  r.seed = options.seed;
  return r;
}

/** The batch: options(i) gives problem i's options (shared or per problem). */
template <class OptionsOf>
std::vector<PlanResult> runBatch(const std::vector<PlanProblem>& problems, OptionsOf optionsOf, unsigned threads) {
  const std::size_t n = problems.size();
  std::vector<PlanResult> results(n);
  if (n == 0) return results;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n));

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      const PlanOptions& given = optionsOf(i);
      if (stop.load(std::memory_order_relaxed) || (given.interrupt && given.interrupt())) {
        stop = true;
        results[i] = notPlanned(PlanStatus::Interrupted, "the batch was interrupted before this problem started", given);
        continue;
      }
      // Each plan polls the batch's flag too, so one interrupt ends every running plan.
      PlanOptions o = given;
      o.interrupt = [&stop, &given] {
        if (stop.load(std::memory_order_relaxed)) return true;
        if (given.interrupt && given.interrupt()) {
          stop = true;
          return true;
        }
        return false;
      };
      try {
        results[i] = plan(problems[i], o);
      } catch (const std::exception& e) {
        // plan() reports bad input as a status; anything else thrown (out of memory) stays this
        // problem's, so one problem cannot end the batch.
        results[i] = notPlanned(PlanStatus::InvalidInput, std::string("planning failed: ") + e.what(), given);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  try {
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  } catch (const std::system_error&) {
    // fewer threads than asked for (the system refused more): the ones running finish the batch
  }
  worker();
  for (std::thread& t : pool) t.join();
  return results;
}

}  // namespace

std::vector<PlanResult> planMany(const std::vector<PlanProblem>& problems, const PlanOptions& options,
                                 unsigned threads) {
  return runBatch(problems, [&](std::size_t) -> const PlanOptions& { return options; }, threads);
}

std::vector<PlanResult> planMany(const std::vector<PlanProblem>& problems, const std::vector<PlanOptions>& options,
                                 unsigned threads) {
  if (options.size() != problems.size()) {
    std::vector<PlanResult> results(problems.size());
    const std::string message = "planMany: " + std::to_string(options.size()) + " option sets for " +
                                std::to_string(problems.size()) + " problems (give one per problem, or one shared)";
    for (std::size_t i = 0; i < problems.size(); ++i)
      results[i] = notPlanned(PlanStatus::InvalidInput, message, options.empty() ? PlanOptions{} : options[std::min(i, options.size() - 1)]);
    return results;
  }
  return runBatch(problems, [&](std::size_t i) -> const PlanOptions& { return options[i]; }, threads);
}

}  // namespace ccplan
