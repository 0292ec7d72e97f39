// Many threads planning and checking at once share checkers, robots and scenes: every result
// must equal the serial run's, seed for seed. Built with ThreadSanitizer by the test command
// (scripts/test-sanitizers.sh), which then also proves the sharing free of data races.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::randomConfig;

struct Outcome {
  PlanStatus status = PlanStatus::InvalidInput;
  std::vector<Eigen::VectorXd> path;
  std::vector<double> clearances;  ///< of the random configurations of this job
  std::vector<bool> motions;       ///< certified checks from the start to each of them
  bool operator==(const Outcome& o) const {
    return status == o.status && path == o.path && clearances == o.clearances && motions == o.motions;
  }
};

/** One job: a plan with its seed, then clearance and motion checks of seeded random
 *  configurations, all on the shared checker. */
Outcome job(const CheckerPtr& checker, const std::string& planner, std::uint32_t seed, int checks) {
  Outcome out;
  PlanProblem p;
  p.checker = checker;
  p.start = test::example1Start();
  p.goal = test::example1Goal();
  PlanOptions o;
  o.planner = planner;
  o.seed = seed;
  o.timeLimit = 30.0;  // generous: a sanitized build on a loaded machine is slow, and a timeout would differ
  const PlanResult r = plan(p, o);
  out.status = r.status;
  out.path = r.path;
  std::mt19937 rng(seed);
  const Robot& robot = checker->robot();
  for (int i = 0; i < checks; ++i) {
    const Eigen::VectorXd q = randomConfig(robot, rng);
    out.clearances.push_back(checker->clearance(q));
    if (checker->isValid(p.start)) out.motions.push_back(certifiedMotionCheck(*checker, p.start, q).valid);
  }
  return out;
}

}  // namespace

TEST(Concurrency, ThreadsPlanAndCheckLikeTheSerialRun) {
  const Scene gis = Scene::defaultScene();
  const Robot robot = Robot::prototype();
  // Both checkers: the annulus and the 3-D FCL one (its per-thread scratch is the risky part).
  const std::vector<CheckerPtr> checkers = {makeChecker("annulus", gis, BodyModel(robot)),
                                            makeChecker("fcl", gis, BodyModel(robot))};
  const std::vector<std::string> planners = {"irrt", "rrtconnect", "RRT", "EST"};
  const int jobs = std::max(8, test::randomCount(16));
  const int checks = std::max(4, test::randomCount(20));
  struct Spec {
    CheckerPtr checker;
    std::string planner;
    std::uint32_t seed;
  };
  std::vector<Spec> specs;
  for (int j = 0; j < jobs; ++j)
    specs.push_back({checkers[static_cast<std::size_t>(j) % checkers.size()],
                     planners[static_cast<std::size_t>(j / 2) % planners.size()], static_cast<std::uint32_t>(j)});

  std::vector<Outcome> serial;
  for (const Spec& s : specs) serial.push_back(job(s.checker, s.planner, s.seed, checks));
  for (const Outcome& o : serial) ASSERT_EQ(o.status, PlanStatus::Solved);

  // All jobs at once, twice over (the same job in two threads at the same time too).
  const unsigned threads = 8;
  std::vector<Outcome> parallel(specs.size() * 2);
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::size_t k; (k = next.fetch_add(1)) < parallel.size();) {
        const Spec& s = specs[k % specs.size()];
        parallel[k] = job(s.checker, s.planner, s.seed, checks);
      }
    });
  for (std::thread& t : pool) t.join();
  for (std::size_t k = 0; k < parallel.size(); ++k)
    EXPECT_TRUE(parallel[k] == serial[k % specs.size()])
        << "job " << k % specs.size() << " (" << specs[k % specs.size()].planner << ", "
        << specs[k % specs.size()].checker->name() << ", seed " << specs[k % specs.size()].seed << ")";
}
