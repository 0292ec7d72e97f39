// IRRT-Connect, the stock RRTConnect baseline and the plan() facade on the paper's examples:
// every path re-checked densely (independently of the motion validator), statuses for bad
// input, time limits, determinism across threads.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/planning/ompl/adapters.hpp"
#include "ccplan/planning/ompl/setup.hpp"
#include "../bench/problem_suite.hpp"
#include "support/ompl_paths.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

PlanProblem problem(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  PlanProblem p;
  p.start = start;
  p.goal = goal;
  return p;
}

bool samePath(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

/** The tool may not cross the plane y = 0 (a thin wall plate): start and goal of Example 1
 *  lie on opposite sides, so no path exists. clearance stays 1-Lipschitz in the sphere
 *  centres (|tip y| is), so the certified motion check remains sound. */
class TipWallChecker : public Checker {
 public:
  TipWallChecker() : Checker(BodyModel(Robot::prototype())), inner_(*test::defaultAnnulus()) {}
  std::string name() const override { return "tip-wall"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return clearance(q) >= 0.0; }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    const double c = inner_.clearance(q);
    if (!std::isfinite(c)) return c;
    return std::min(c, std::abs(toolPose(robot(), q).translation().y()) - 2.0);
  }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_.closest(q); }

 private:
  AnnulusChecker inner_;
};

}  // namespace

class PaperExamples : public ::testing::TestWithParam<std::tuple<int, std::string>> {};

TEST_P(PaperExamples, EverySeedSolvedAndDenselyFree) {
  const int example = std::get<0>(GetParam());
  const std::string planner = std::get<1>(GetParam());
  const auto checker = test::defaultAnnulus();
  PlanProblem p = example == 1 ? problem(test::example1Start(), test::example1Goal())
                               : problem(test::example2Start(), test::example2Goal());
  p.checker = checker;
  const int runs = test::randomCount(100);
  for (int seed = 0; seed < runs; ++seed) {
    PlanOptions o;
    o.planner = planner;
    o.seed = static_cast<std::uint32_t>(seed);
    const PlanResult r = plan(p, o);
    ASSERT_TRUE(r.solved()) << "seed " << seed << ": " << r.message;
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_LT(configDistance(r.path.front(), p.start), 1e-9);
    EXPECT_LT(configDistance(r.path.back(), *p.goal), 1e-9);
    ASSERT_TRUE(test::densePathFree(*checker, r.path)) << "seed " << seed << " path collides";
    // The raw path is the trees' path before pruning. Its edges are certified unless lazy
    // pruning passed them by (IRRT-Connect's defaults: such an edge was only probed, and the
    // returned path does not use it); its waypoints are tree nodes, free in every case.
    if (planner == "irrt") {
      for (const Eigen::VectorXd& q : r.rawPath) ASSERT_TRUE(checker->isValid(q)) << "seed " << seed;
    } else {
      ASSERT_TRUE(test::densePathFree(*checker, r.rawPath)) << "seed " << seed << " raw path collides";
    }
    EXPECT_LE(test::pathLength(r.path), test::pathLength(r.rawPath) + 1e-9);
    EXPECT_LE(r.path.size(), r.rawPath.size());
    EXPECT_EQ(r.metrics.pathNodes, r.path.size());
    // Example 2's straight motion is free: the defaults' direct test returns it unsampled.
    if (planner == "irrt" && example == 2)
      EXPECT_EQ(r.path.size(), 2u);
    else
      EXPECT_GT(r.metrics.iterations, 0u);
    EXPECT_GE(r.metrics.treeNodes, 2u);
    EXPECT_GT(r.metrics.motionChecks, 0u);
    EXPECT_NEAR(r.metrics.pathLength, test::pathLength(r.path), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, PaperExamples,
                         ::testing::Combine(::testing::Values(1, 2), ::testing::Values("irrt", "rrtconnect")),
                         [](const auto& info) {
                           return "Example" + std::to_string(std::get<0>(info.param)) + "_" + std::get<1>(info.param);
                         });

TEST(Planner, AblationsAndOtherOmplPlannersSolve) {
  PlanProblem p = problem(test::example1Start(), test::example1Goal());
  const auto checker = test::defaultAnnulus();
  p.checker = checker;
  for (int off = 0; off < 4; ++off) {
    PlanOptions o;
    o.irrt.stepPrior = off != 0;
    o.irrt.greedyStep = off != 1;
    o.irrt.balance = off != 2;
    o.irrt.prune = off != 3;
    for (std::uint32_t seed = 0; seed < 10; ++seed) {
      o.seed = seed;
      const PlanResult r = plan(p, o);
      ASSERT_TRUE(r.solved()) << "ablation " << off << ": " << r.message;
      ASSERT_TRUE(test::densePathFree(*checker, r.path));
      if (off == 3) {
        EXPECT_EQ(r.path.size(), r.rawPath.size());
      }
    }
  }
  for (const char* name : {"RRT", "BiEST", "KPIECE1"}) {
    PlanOptions o;
    o.planner = name;
    o.timeLimit = 5.0;
    const PlanResult r = plan(p, o);
    ASSERT_TRUE(r.solved()) << name << ": " << r.message;
    EXPECT_EQ(r.planner, name);
    EXPECT_TRUE(test::densePathFree(*checker, r.path)) << name;
    EXPECT_GT(r.metrics.iterations, 0u) << name;
  }
}

TEST(Planner, SimplificationKeepsPathsFree) {
  PlanProblem p = problem(test::example1Start(), test::example1Goal());
  const auto checker = test::defaultAnnulus();
  p.checker = checker;
  PlanOptions o;
  o.planner = "rrtconnect";
  o.simplify = true;
  const PlanResult r = plan(p, o);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_TRUE(test::densePathFree(*checker, r.path));
  EXPECT_LE(test::pathLength(r.path), test::pathLength(r.rawPath) + 1e-9);
}

TEST(Planner, GoalAsToolPosition) {
  const Robot robot = Robot::prototype();
  PlanProblem p;
  p.start = test::example1Start();
  p.goalPosition = toolPose(robot, test::example1Goal()).translation();
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_LT((toolPose(robot, r.path.back()).translation() - *p.goalPosition).norm(), 0.01);
  EXPECT_TRUE(test::densePathFree(*test::defaultAnnulus(), r.path));

  p.goalPosition = Eigen::Vector3d(0, 0, 500);
  const PlanResult u = plan(p);
  EXPECT_EQ(u.status, PlanStatus::UnreachableTarget) << u.message;
  EXPECT_NE(u.message.find("residual"), std::string::npos);
}

TEST(Planner, BadInputGetsAStatus) {
  const Eigen::VectorXd ok = test::example1Start();
  // Straight up from the base: free. Bent hard towards the conductor: not.
  const Eigen::VectorXd inConductor = Eigen::Vector4d(2.0, kPi, 0.0, 0.0);
  ASSERT_FALSE(test::defaultAnnulus()->isValid(inConductor));

  PlanResult r = plan(problem(inConductor, ok));
  EXPECT_EQ(r.status, PlanStatus::InvalidStart);
  EXPECT_NE(r.message.find("sphere"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("clearance"), std::string::npos) << r.message;

  r = plan(problem(ok, inConductor));
  EXPECT_EQ(r.status, PlanStatus::InvalidGoal) << r.message;
  EXPECT_NE(r.message.find("sphere"), std::string::npos) << r.message;

  r = plan(problem(ok, Eigen::Vector4d(2.5, 0, 0, 0)));
  EXPECT_EQ(r.status, PlanStatus::OutOfBounds) << r.message;
  EXPECT_NE(r.message.find("theta1"), std::string::npos) << r.message;

  r = plan(problem(Eigen::Vector4d(NAN, 0, 0, 0), ok));
  EXPECT_EQ(r.status, PlanStatus::InvalidInput) << r.message;

  r = plan(problem(Eigen::Vector3d(0, 0, 0), ok));
  EXPECT_EQ(r.status, PlanStatus::InvalidInput) << r.message;

  PlanOptions o;
  o.planner = "nope";
  r = plan(problem(ok, test::example2Goal()), o);
  EXPECT_EQ(r.status, PlanStatus::InvalidInput);
  EXPECT_NE(r.message.find("nope"), std::string::npos);

  o = PlanOptions{};
  o.timeLimit = -1;
  EXPECT_EQ(plan(problem(ok, test::example2Goal()), o).status, PlanStatus::InvalidInput);
  o = PlanOptions{};
  o.irrt.delta = 0.0;
  EXPECT_EQ(plan(problem(ok, test::example2Goal()), o).status, PlanStatus::InvalidInput);

  PlanProblem noGoal;
  noGoal.start = ok;
  EXPECT_EQ(plan(noGoal).status, PlanStatus::InvalidInput);
  PlanOptions badChecker;
  badChecker.checkerName = "lidar";
  EXPECT_EQ(plan(problem(ok, test::example2Goal()), badChecker).status, PlanStatus::InvalidInput);
  EXPECT_EQ(toString(PlanStatus::InvalidStart), "invalid_start");
}

TEST(Planner, UnsolvableEndsWithTimeoutWithinTheLimit) {
  PlanProblem p = problem(test::example1Start(), test::example1Goal());
  p.checker = std::make_shared<TipWallChecker>();
  ASSERT_TRUE(p.checker->isValid(p.start));
  ASSERT_TRUE(p.checker->isValid(*p.goal));
  // OMPL's planners too (KPIECE1 used to take 3 s on a 1 s limit, reporting 1.000 s): the
  // whole call within 10 % of the limit plus 0.15 s (set-up, and freeing the planner's memory
  // after the clock stops), and plan_time_s the wall time of the search and what follows it.
  for (const char* planner : {"irrt", "rrtconnect", "KPIECE1", "BKPIECE1", "SBL", "PRM"}) {
    PlanOptions o;
    o.planner = planner;
    o.timeLimit = 0.5;
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = plan(p, o);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, PlanStatus::Timeout) << planner << ": " << r.message;
    EXPECT_LE(elapsed, 0.5 * 1.1 + 0.15) << planner << " plan_time_s " << r.metrics.planTimeS;
    EXPECT_GE(r.metrics.planTimeS, 0.5) << planner;
    EXPECT_LE(r.metrics.planTimeS, elapsed) << planner;
    EXPECT_TRUE(r.path.empty());
  }
}

TEST(Planner, SameSeedSamePathAlsoInParallel) {
  const auto checker = test::defaultAnnulus();
  auto run = [&](const std::string& planner, std::uint32_t seed) {
    PlanProblem p = problem(test::example1Start(), test::example1Goal());
    p.checker = checker;
    PlanOptions o;
    o.planner = planner;
    o.seed = seed;
    return plan(p, o).path;
  };
  std::vector<std::vector<Eigen::VectorXd>> serial;
  for (std::uint32_t s = 0; s < 8; ++s) serial.push_back(run(s % 2 ? "rrtconnect" : "irrt", s / 2));
  std::vector<std::future<std::vector<Eigen::VectorXd>>> futures;
  for (std::uint32_t s = 0; s < 8; ++s)
    futures.push_back(std::async(std::launch::async, run, s % 2 ? "rrtconnect" : "irrt", s / 2));
  for (std::uint32_t s = 0; s < 8; ++s) EXPECT_TRUE(samePath(futures[s].get(), serial[s])) << "run " << s;
  // And different seeds explore differently.
  EXPECT_FALSE(samePath(run("irrt", 0), run("irrt", 1)) && samePath(run("irrt", 1), run("irrt", 2)));
}

TEST(IRRTOptions, PaperPresetIsThePapersAlgorithm) {
  // Table 1: multiples 0.5, 1, 1.5, 2 of eps in increasing order, in extend and connect; all four
  // changes on; nothing that is not in the paper.
  const IRRTOptions s = IRRTOptions::paper();
  EXPECT_EQ(s.multipliers, (std::vector<double>{0.5, 1.0, 1.5, 2.0}));
  EXPECT_TRUE(s.stepPrior && s.greedyStep && s.greedyConnect && s.balance && s.prune);
  EXPECT_FALSE(s.largestFirst);
  EXPECT_FALSE(s.tryDirect);
  EXPECT_GE(s.t1, s.t2);
  // Behaviour, not only fields: on Example 2 (straight motion free, checked densely here) the
  // paper grows trees and prunes down to the straight motion; the defaults return it unsampled.
  const auto checker = test::defaultAnnulus();
  ASSERT_TRUE(test::densePathFree(*checker, {test::example1Start(), test::example2Goal()}));
  PlanProblem p = problem(test::example1Start(), test::example2Goal());
  p.checker = checker;
  PlanOptions paper;
  paper.irrt = s;
  const PlanResult rp = plan(p, paper);
  ASSERT_TRUE(rp.solved()) << rp.message;
  EXPECT_GT(rp.metrics.iterations, 0u);
  EXPECT_EQ(rp.path.size(), 2u);
  const PlanResult rd = plan(p, PlanOptions{});
  ASSERT_TRUE(rd.solved()) << rd.message;
  EXPECT_EQ(rd.metrics.iterations, 0u);
  EXPECT_EQ(rd.path.size(), 2u);
}

TEST(IRRTOptions, DefaultsSolveTheSuiteCertified) {
  // The paper's examples and random colliding pairs in the default scene (the tuning suite's
  // first parts), every path re-checked densely.
  bench::SuiteOptions so;
  so.randomPairs = static_cast<std::size_t>(test::randomCount(6));
  so.include3d = false;
  const auto suite = bench::problemSuite(so);
  ASSERT_EQ(suite.size(), 2u + so.randomPairs);  // the two examples and every random pair
  for (const bench::SuiteProblem& sp : suite)
    for (std::uint32_t seed = 0; seed < 3; ++seed) {
      PlanProblem p = problem(sp.start, sp.goal);
      p.checker = sp.checker;
      PlanOptions o;
      o.seed = seed;
      const PlanResult r = plan(p, o);
      ASSERT_TRUE(r.solved()) << sp.name << " seed " << seed << ": " << r.message;
      EXPECT_LT(configDistance(r.path.front(), sp.start), 1e-9);
      EXPECT_LT(configDistance(r.path.back(), sp.goal), 1e-9);
      EXPECT_TRUE(test::densePathFree(*sp.checker, r.path)) << sp.name << " seed " << seed;
      if (sp.part == "random_default") {
        EXPECT_GE(r.path.size(), 3u) << "the straight motion collides";
      }
    }
}

TEST(IRRTConnect, LazyEdgesInTheAnnulusAreProbedByTheMarchAndCertifiedFromThere) {
  // In the default scene (the annulus: its validity test costs a clearance) a lazy long edge
  // is probed by its certified march's first evaluations and certified from them when a
  // joining path uses it. Every path is densely free, some edges are refuted (the cut is
  // exercised), and the lazy search evaluates no more than the eager one (probing every edge
  // by validity tests at its end and eighths, as for sdf, spent 17 % more on Example 1).
  bench::SuiteOptions so;
  so.randomPairs = static_cast<std::size_t>(test::randomCount(10));
  so.include3d = false;
  const auto suite = bench::problemSuite(so);
  const int seeds = test::randomCount(20);
  std::size_t refuted = 0, bypassed = 0, evaluations[2] = {0, 0};
  for (const bench::SuiteProblem& sp : suite)
    for (const bool lazy : {true, false})
      for (int seed = 0; seed < seeds; ++seed) {
        PlanProblem p = problem(sp.start, sp.goal);
        p.checker = sp.checker;
        PlanOptions o;
        o.seed = static_cast<std::uint32_t>(seed);
        o.irrt.lazy = lazy;
        auto setup = ompl_setup::makeSimpleSetup(p, o);
        ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION) << sp.name << " seed " << seed;
        const auto* irrt = dynamic_cast<const IRRTConnect*>(setup->getPlanner().get());
        ASSERT_NE(irrt, nullptr);
        if (lazy) {
          refuted += irrt->stats().refutedEdges;
          bypassed += irrt->stats().bypassedEdges;
        } else {
          EXPECT_EQ(irrt->stats().refutedEdges, 0u);
          EXPECT_EQ(irrt->stats().bypassedEdges, 0u);
        }
        const std::vector<Eigen::VectorXd> waypoints = test::solutionWaypoints(*setup);
        ASSERT_TRUE(test::densePathFree(*sp.checker, waypoints)) << sp.name << " seed " << seed << " lazy " << lazy;
        // Lazy pruning certifies only the tree edges it keeps, and it keeps what pruning the
        // whole path would: prunePath on the raw path (every edge of which is free when none
        // was refuted) gives the same waypoints.
        if (lazy && irrt->stats().refutedEdges == 0) {
          const auto& si = setup->getSpaceInformation();
          std::vector<ompl::base::State*> raw;
          for (const Eigen::VectorXd& q : irrt->rawPath()) {
            raw.push_back(si->allocState());
            std::copy(q.data(), q.data() + q.size(), raw.back()->as<ompl::base::RealVectorStateSpace::StateType>()->values);
          }
          const auto pruned = IRRTConnect::prunePath(si, {raw.begin(), raw.end()});
          ASSERT_EQ(pruned.size(), waypoints.size()) << sp.name << " seed " << seed;
          for (std::size_t i = 0; i < pruned.size(); ++i)
            EXPECT_EQ(ConfigSpace::view(pruned[i], waypoints[i].size()), waypoints[i]) << sp.name << " seed " << seed;
          for (ompl::base::State* s : raw) si->freeState(s);
        }
        // plan() solves the same (it adds a clearance cache, which changes no outcome) and counts.
        const PlanResult r = plan(p, o);
        ASSERT_TRUE(r.solved()) << sp.name << " seed " << seed;
        // The annulus's validity test is a clearance evaluation: count both.
        evaluations[lazy ? 1 : 0] += r.metrics.clearanceEvaluations + r.metrics.validityChecks;
      }
  std::printf("%zu edges refuted, %zu passed by pruning; clearance evaluations and validity tests eager %zu, lazy %zu\n",
              refuted, bypassed, evaluations[0], evaluations[1]);
  EXPECT_GT(bypassed, 0u);  // shortcuts pass deferred edges by
  // Refuted edges are rare here (4 in the 240 lazy plans of the default sample, none in the
  // first 2 pairs x 4 seeds a sanitizer run takes), so the cut is asserted at full scale only.
  if (seeds >= 20) {
    EXPECT_GT(refuted, 0u);
  }
  EXPECT_LE(evaluations[1], evaluations[0]);
}

TEST(IRRTConnect, ParametersAreOmplParams) {
  auto space = std::make_shared<ConfigSpace>(Robot::prototype());
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker([](const ompl::base::State*) { return true; });
  si->setup();
  IRRTConnect planner(si);
  EXPECT_EQ(planner.getName(), "IRRTConnect");
  for (const char* name : {"delta", "t1", "t2", "multipliers", "step_prior", "greedy_step", "greedy_connect",
                           "largest_first", "try_direct", "lazy", "balance", "prune", "range"})
    EXPECT_TRUE(planner.params().hasParam(name)) << name;
  EXPECT_TRUE(planner.params().setParam("delta", "0.25"));
  EXPECT_DOUBLE_EQ(planner.getDelta(), 0.25);
  EXPECT_TRUE(planner.params().setParam("multipliers", "0.5,1,3"));
  EXPECT_EQ(planner.getMultipliers(), "0.5,1,3");
  EXPECT_THROW(planner.params().setParam("multipliers", "1,0.5"), ompl::Exception);  // must increase
  EXPECT_EQ(planner.getMultipliers(), "0.5,1,3");
}

TEST(IRRTConnect, PruningKeepsTheFarthestVisibleWaypoint) {
  // Free space: every waypoint sees every other, so pruning leaves start and goal.
  auto space = std::make_shared<ConfigSpace>(Robot::prototype());
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker([](const ompl::base::State*) { return true; });
  si->setup();
  std::vector<ompl::base::ScopedState<>> states;
  for (int i = 0; i < 6; ++i) {
    states.emplace_back(space);
    space->fromEigen(Eigen::Vector4d(0.1 * i, 0.2 * i, 0.1, 0.3), states.back().get());
  }
  std::vector<const ompl::base::State*> path;
  for (auto& s : states) path.push_back(s.get());
  const auto pruned = IRRTConnect::prunePath(si, path);
  ASSERT_EQ(pruned.size(), 2u);
  EXPECT_EQ(pruned.front(), path.front());
  EXPECT_EQ(pruned.back(), path.back());
  // Told that start -> goal was refused (the planner's direct attempt), pruning does not take
  // it even where it is free: start, the farthest waypoint before the goal, the goal.
  const auto told = IRRTConnect::prunePath(si, path, true);
  ASSERT_EQ(told.size(), 3u);
  EXPECT_EQ(told[1], path[4]);
  EXPECT_EQ(told[2], path.back());
  // A wall at 0.22 < theta1 < 0.28 below phi1 = 0.6: from the start the scan (from the goal
  // backwards) first sees waypoint 3, which then sees the goal.
  const double zig[6][2] = {{0, 0}, {0.1, 0.2}, {0.2, 0.8}, {0.3, 1.2}, {0.4, 0.4}, {0.5, 0.0}};
  for (int i = 0; i < 6; ++i) space->fromEigen(Eigen::Vector4d(zig[i][0], zig[i][1], 0.1, 0.3), states[i].get());
  si->setStateValidityChecker([](const ompl::base::State* s) {
    const double* v = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return !(v[0] > 0.22 && v[0] < 0.28 && v[1] < 0.6);
  });
  si->setStateValidityCheckingResolution(0.0005);
  si->setup();
  for (int i = 1; i < 6; ++i) ASSERT_TRUE(si->checkMotion(path[i - 1], path[i])) << i;
  const auto p2 = IRRTConnect::prunePath(si, path);
  ASSERT_EQ(p2.size(), 3u);
  EXPECT_EQ(p2[1], path[3]);
  EXPECT_EQ(p2[2], path[5]);
}
