// planMany against its truth, the serial plan(): same problems, same seeds, the same results
// in input order, whatever the thread count; bad input stays one problem's status; one
// interrupt ends the whole batch.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "ccplan/planning/plan_many.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

PlanProblem problem(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  PlanProblem p;
  p.scene = Scene::defaultScene();
  p.start = start;
  p.goal = goal;
  return p;
}

/** Example 1 (8 seeds' worth when paired with per-problem options), Example 2 and random free
 *  pairs of the default scene. */
std::vector<PlanProblem> suite(int randomPairs) {
  std::vector<PlanProblem> out;
  for (int i = 0; i < 8; ++i) out.push_back(problem(test::example1Start(), test::example1Goal()));
  out.push_back(problem(test::example2Start(), test::example2Goal()));
  const auto checker = test::defaultAnnulus();
  std::mt19937 rng(7);
  auto freeConfig = [&] {
    for (;;) {
      Eigen::VectorXd q(4);
      q << std::uniform_real_distribution<double>(0.0, 2.0 * kPi / 3.0)(rng),
          std::uniform_real_distribution<double>(0.0, kTwoPi)(rng),
          std::uniform_real_distribution<double>(0.0, 2.0 * kPi / 3.0)(rng),
          std::uniform_real_distribution<double>(0.0, kTwoPi)(rng);
      if (checker->clearance(q) >= 1.0) return q;
    }
  };
  for (int i = 0; i < randomPairs; ++i) {
    const Eigen::VectorXd a = freeConfig();
    out.push_back(problem(a, freeConfig()));
  }
  return out;
}

void expectSameRun(const PlanResult& a, const PlanResult& b, std::size_t i) {
  SCOPED_TRACE("problem " + std::to_string(i));
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.planner, b.planner);
  EXPECT_EQ(a.checker, b.checker);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.rawPath, b.rawPath);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.metrics.iterations, b.metrics.iterations);
  EXPECT_EQ(a.metrics.treeNodes, b.metrics.treeNodes);
  EXPECT_EQ(a.metrics.validityChecks, b.metrics.validityChecks);
  EXPECT_EQ(a.metrics.motionChecks, b.metrics.motionChecks);
  EXPECT_EQ(a.metrics.pathLength, b.metrics.pathLength);
}

PlanOptions generous(std::uint32_t seed, const std::string& planner = "irrt") {
  PlanOptions o;
  o.seed = seed;
  o.planner = planner;
  o.timeLimit = 30.0;  // a timeout would differ between runs; a loaded machine is slow
  return o;
}

}  // namespace

TEST(PlanMany, SharedOptionsEqualTheSerialRunInInputOrder) {
  const std::vector<PlanProblem> problems = suite(6);
  const PlanOptions options = generous(3);
  std::vector<PlanResult> serial;
  for (const PlanProblem& p : problems) serial.push_back(plan(p, options));
  for (unsigned threads : {1u, 2u, 5u, 0u}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const std::vector<PlanResult> batch = planMany(problems, options, threads);
    ASSERT_EQ(batch.size(), problems.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      EXPECT_TRUE(batch[i].solved()) << batch[i].message;
      expectSameRun(batch[i], serial[i], i);
    }
  }
}

TEST(PlanMany, OptionsPerProblemEqualTheSerialRunSeedForSeed) {
  const std::vector<PlanProblem> problems = suite(4);
  std::vector<PlanOptions> options;
  for (std::size_t i = 0; i < problems.size(); ++i)
    options.push_back(generous(static_cast<std::uint32_t>(100 + i), i % 3 == 2 ? "rrtconnect" : "irrt"));
  const std::vector<PlanResult> batch = planMany(problems, options, 3);
  ASSERT_EQ(batch.size(), problems.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const PlanResult serial = plan(problems[i], options[i]);
    EXPECT_TRUE(serial.solved()) << serial.message;
    expectSameRun(batch[i], serial, i);
    // The checker that certified the path is in the result, and it agrees: a dense re-check.
    ASSERT_TRUE(batch[i].collisionChecker);
    EXPECT_TRUE(test::densePathFree(*batch[i].collisionChecker, batch[i].path));
  }
  // Example 1 under eight seeds is eight different searches, not one copied eight times.
  EXPECT_FALSE(batch[0].metrics.iterations == batch[1].metrics.iterations && batch[0].path == batch[1].path);
}

TEST(PlanMany, BadInputIsThatProblemsStatus) {
  std::vector<PlanProblem> problems = suite(0);
  problems[1].start[2] = std::numeric_limits<double>::quiet_NaN();
  problems[3].goal = Eigen::VectorXd::Zero(5);
  problems[5].checker = test::defaultAnnulus();  // beside a scene: a conflict
  std::vector<PlanOptions> options(problems.size(), generous(1));
  options[6].checkerName = "no-such-checker";
  const std::vector<PlanResult> batch = planMany(problems, options, 2);
  ASSERT_EQ(batch.size(), problems.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    SCOPED_TRACE("problem " + std::to_string(i));
    const PlanResult serial = plan(problems[i], options[i]);
    EXPECT_EQ(batch[i].status, serial.status);
    if (i == 1 || i == 3 || i == 5 || i == 6) {
      EXPECT_EQ(batch[i].status, PlanStatus::InvalidInput);
      EXPECT_EQ(batch[i].message, serial.message);  // names what is wrong (a solved one's has its time)
      EXPECT_FALSE(batch[i].message.empty());
    } else {
      EXPECT_TRUE(batch[i].solved()) << batch[i].message;
    }
  }
}

TEST(PlanMany, MismatchedOptionCountIsEveryProblemsStatus) {
  const std::vector<PlanProblem> problems = suite(0);
  const std::vector<PlanResult> batch = planMany(problems, std::vector<PlanOptions>(2), 2);
  ASSERT_EQ(batch.size(), problems.size());
  for (const PlanResult& r : batch) {
    EXPECT_EQ(r.status, PlanStatus::InvalidInput);
    EXPECT_NE(r.message.find("2 option sets for 9 problems"), std::string::npos) << r.message;
  }
  EXPECT_TRUE(planMany({}, PlanOptions{}).empty());
}

TEST(PlanMany, OneInterruptEndsTheWholeBatch) {
  // RRTstar refines until its time limit: with none, only the interrupt ends a plan. Two
  // workers, six problems: the call returns only if the running plans see the stop, and the
  // four not yet started are not planned at all.
  std::vector<PlanProblem> problems(6, problem(test::example2Start(), test::example2Goal()));
  PlanOptions o = generous(0, "RRTstar");
  o.timeLimit = std::numeric_limits<double>::infinity();
  const auto t0 = std::chrono::steady_clock::now();
  o.interrupt = [t0] { return std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200); };
  const std::vector<PlanResult> batch = planMany(problems, o, 2);
  ASSERT_EQ(batch.size(), problems.size());
  int notStarted = 0;
  for (const PlanResult& r : batch) {
    if (r.message.find("before this problem started") != std::string::npos) {
      EXPECT_EQ(r.status, PlanStatus::Interrupted);
      EXPECT_EQ(r.metrics.iterations, 0u);
      ++notStarted;
    }
  }
  EXPECT_EQ(notStarted, 4);

  // Per-problem options: the one problem whose interrupt fires stops the others too.
  std::vector<PlanOptions> each(problems.size(), o);
  for (PlanOptions& e : each) e.interrupt = nullptr;
  const auto t1 = std::chrono::steady_clock::now();
  each[0].interrupt = [t1] { return std::chrono::steady_clock::now() - t1 > std::chrono::milliseconds(200); };
  const std::vector<PlanResult> batch2 = planMany(problems, each, 2);
  int interrupted = 0;
  for (const PlanResult& r : batch2)
    interrupted += r.message.find("before this problem started") != std::string::npos;
  EXPECT_EQ(interrupted, 4);
}
