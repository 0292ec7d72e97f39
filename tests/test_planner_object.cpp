// The reusable Planner: solve() on one Planner gives the path and metrics of a Planner built for
// that solve, seed for seed (whatever was solved before on it), and so does plan() with the
// planners it keeps; tree counts without PlannerData agree with PlannerData's
// graph, two Planners in two threads repeat the serial results, the configured SimpleSetup
// solves to a certified path, and bad input is named.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <random>
#include <thread>

#include <ompl/base/PlannerData.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/MagicConstants.h>

#include "support/alloc_counter.hpp"
#include "ccplan/planning/ompl/setup.hpp"
#include "ccplan/planning/planner.hpp"
#include "support/ompl_paths.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

PlanProblem withChecker(const CheckerPtr& checker, const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  PlanProblem p;
  p.checker = checker;
  p.start = start;
  p.goal = goal;
  return p;
}

/** The reference of every comparison: a Planner built for this one solve, as plan() was before
 *  it kept its planners. */
PlanResult builtAnew(const PlanProblem& p, const PlanOptions& o) {
  return Planner(p, o).solve(p.start, p.goal, p.goalPosition, o.seed);
}

/** The same search: the same waypoints and the same counted work. */
void expectSameRun(const PlanResult& a, const PlanResult& b, const std::string& what) {
  ASSERT_EQ(a.status, b.status) << what << ": " << a.message << " / " << b.message;
  ASSERT_EQ(a.path.size(), b.path.size()) << what;
  for (std::size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i], b.path[i]) << what << " waypoint " << i;
  EXPECT_EQ(a.rawPath.size(), b.rawPath.size()) << what;
  EXPECT_EQ(a.metrics.iterations, b.metrics.iterations) << what;
  EXPECT_EQ(a.metrics.treeNodes, b.metrics.treeNodes) << what;
  EXPECT_EQ(a.metrics.leafNodes, b.metrics.leafNodes) << what;
  EXPECT_EQ(a.metrics.validityChecks, b.metrics.validityChecks) << what;
  EXPECT_EQ(a.metrics.motionChecks, b.metrics.motionChecks) << what;
  EXPECT_EQ(a.metrics.clearanceEvaluations, b.metrics.clearanceEvaluations) << what;
  EXPECT_EQ(a.planner, b.planner) << what;
  EXPECT_EQ(a.seed, b.seed) << what;
}

/** Vertices and vertices of degree <= 1 of OMPL's own graph of a planner. */
std::pair<std::uint64_t, std::uint64_t> plannerDataCounts(const ompl::base::PlannerData& data) {
  std::vector<unsigned> degree(data.numVertices(), 0), edges;
  for (unsigned v = 0; v < data.numVertices(); ++v) {
    data.getEdges(v, edges);
    for (unsigned e : edges) {
      ++degree[v];
      ++degree[e];
    }
  }
  return {data.numVertices(),
          static_cast<std::uint64_t>(std::count_if(degree.begin(), degree.end(), [](unsigned d) { return d <= 1; }))};
}

/** OMPL's own sampler, seeded as a CountingSampler is. */
class OmplSampler : public ompl::base::RealVectorStateSampler {
 public:
  OmplSampler(const ompl::base::StateSpace* space, std::uint32_t seed) : RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/** A checker that counts the clearance evaluations of another (and passes its
 *  isValidWithClearance on, so a planner's cache gets what it would get). */
class CountingChecker final : public Checker {
 public:
  explicit CountingChecker(CheckerPtr inner) : Checker(inner->body()), inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_->isValid(q); }
  bool isValidWithClearance(const Eigen::Ref<const Eigen::VectorXd>& q, double& c) const override {
    return inner_->isValidWithClearance(q, c);
  }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    ++evaluations;
    return inner_->clearance(q);
  }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_->closest(q); }
  int motionProbeParts() const override { return inner_->motionProbeParts(); }
  mutable std::atomic<std::uint64_t> evaluations{0};

 private:
  CheckerPtr inner_;
};

}  // namespace

TEST(PlannerObject, CountingSamplerDrawsAsOmplsSampler) {
  // Every draw of every kind, bit for bit, over more than one regeneration of the generator's
  // state, for a new sampler, for one re-seeded after drawing with another seed, and for one
  // re-seeded with its own seed (the generator rewinds: once after a longer run of draws than
  // the next one, once after a shorter one, so the rewound state is replayed and extended).
  const auto spacePtr = std::make_shared<ConfigSpace>(Robot::prototype());
  const ConfigSpace& space = *spacePtr;
  ompl::base::ScopedState<> mine(spacePtr), ref(spacePtr), near(spacePtr);
  enum Mode { fresh, reseeded, sameLongFirst, sameShortFirst };
  for (std::uint32_t seed : {0u, 1u, 2u, 5489u, 123456789u, 4294967295u}) {
    for (Mode mode : {fresh, reseeded, sameLongFirst, sameShortFirst}) {
      CountingSampler sampler(&space, nullptr, mode == reseeded ? seed + 1 : seed);
      if (mode == reseeded) {
        for (int i = 0; i < 50; ++i) sampler.sampleGaussian(mine.get(), near.get(), 0.3);
        sampler.reseed(seed);
      }
      if (mode == sameLongFirst || mode == sameShortFirst) {
        // Runs of draws within the first generation (under 624 words), each from the seed.
        for (int run : mode == sameLongFirst ? std::vector<int>{60, 5, 20} : std::vector<int>{5, 60, 20}) {
          OmplSampler check(&space, seed);
          for (int i = 0; i < run; ++i) {
            sampler.sampleUniform(mine.get());
            check.sampleUniform(ref.get());
            for (unsigned k = 0; k < space.getDimension(); ++k)
              ASSERT_EQ(mine->as<ConfigSpace::StateType>()->values[k], ref->as<ConfigSpace::StateType>()->values[k])
                  << "seed " << seed << " mode " << mode << " run of " << run << " draw " << i;
          }
          sampler.reseed(seed);
        }
      }
      OmplSampler omplSampler(&space, seed);
      space.copyState(near.get(), mine.get());
      for (int i = 0; i < 500; ++i) {  // 500 draws of 4 values, 2 words each: 6 regenerations
        if (i % 7 == 3) {
          sampler.sampleUniformNear(mine.get(), near.get(), 0.4);
          omplSampler.sampleUniformNear(ref.get(), near.get(), 0.4);
        } else if (i % 5 == 2) {
          sampler.sampleGaussian(mine.get(), near.get(), 0.25);
          omplSampler.sampleGaussian(ref.get(), near.get(), 0.25);
        } else {
          sampler.sampleUniform(mine.get());
          omplSampler.sampleUniform(ref.get());
        }
        for (unsigned k = 0; k < space.getDimension(); ++k)
          ASSERT_EQ(mine->as<ConfigSpace::StateType>()->values[k], ref->as<ConfigSpace::StateType>()->values[k])
              << "seed " << seed << " mode " << mode << " draw " << i << " value " << k;
        space.copyState(near.get(), mine.get());
      }
    }
  }
}

TEST(PlannerObject, SolveOnAReusedPlannerEqualsPlanSeedForSeed) {
  const auto checker = test::defaultAnnulus();
  // Every planner ccplan reuses with clear() (the others are made anew per solve).
  for (const char* name : {"irrt", "rrtconnect", "RRT", "EST", "BiEST", "SBL", "LazyRRT", "TRRT", "BiTRRT"}) {
    PlanOptions o;
    o.planner = name;
    o.timeLimit = 5.0;
    Planner planner(checker, o);
    // Seeds out of order and the two examples interleaved: nothing of one solve leaks into the next.
    for (std::uint32_t seed : {3u, 0u, 7u, 0u, 12u}) {
      for (int example = 1; example <= 2; ++example) {
        const Eigen::VectorXd start = example == 1 ? test::example1Start() : test::example2Start();
        const Eigen::VectorXd goal = example == 1 ? test::example1Goal() : test::example2Goal();
        PlanOptions fresh = o;
        fresh.seed = seed;
        const PlanResult expected = builtAnew(withChecker(checker, start, goal), fresh);
        const PlanResult got = planner.solve(start, goal, seed);
        const std::string what = std::string(name) + " example " + std::to_string(example) + " seed " +
                                 std::to_string(seed);
        if (std::string(name) == "BiTRRT") {  // unseeded: only the outcome is comparable
          EXPECT_EQ(got.status, expected.status) << what;
          continue;
        }
        ASSERT_TRUE(expected.solved()) << what << ": " << expected.message;
        expectSameRun(got, expected, what);
        EXPECT_TRUE(test::densePathFree(*checker, got.path)) << what;
      }
    }
  }
}

TEST(PlannerObject, PlanKeepsPlannersThatPlanAsNewOnes) {
  // plan() keeps the planners of the set-ups it used last on each thread (planning/plan.hpp);
  // whatever it kept, a call returns what a Planner built for it returns. Set-ups that differ
  // in one part of the key each (the checker object, the robot, the scene, an option), more
  // of them than it keeps, called in a shuffled order with varying seeds.
  clearPlanCache();
  const auto a = test::defaultAnnulus();
  // Another checker object of the same scene, with a thicker body (so that its plans differ).
  const auto b = std::make_shared<AnnulusChecker>(BodyModel(Robot::prototype(), BodyModel::kDefaultSpacing, 3.0),
                                                  *Scene::defaultScene().cavity);
  Scene boxed = Scene::defaultScene();
  Obstacle box;
  box.size = Eigen::Vector3d(10, 10, 10);
  box.pose.translation() = Eigen::Vector3d(-150, -180, 600);
  boxed.obstacles.push_back(box);
  std::vector<std::pair<PlanProblem, PlanOptions>> setups;
  const auto add = [&](PlanProblem p, PlanOptions o) { setups.emplace_back(std::move(p), std::move(o)); };
  PlanProblem onA = withChecker(a, test::example1Start(), test::example1Goal());
  PlanProblem fromScene;
  fromScene.start = test::example1Start();
  fromScene.goal = test::example1Goal();
  add(onA, {});
  add(withChecker(b, test::example1Start(), test::example1Goal()), {});
  PlanProblem withRobot = onA;
  withRobot.robot = Robot::prototype();  // equal to the checker's
  add(withRobot, {});
  add(fromScene, {});
  Segment s1 = Robot::prototype().segment(0), s2 = Robot::prototype().segment(1);
  s1.thetaMax = s2.thetaMax = 2.0;  // other joint limits: other samples
  PlanProblem otherRobot = fromScene;
  otherRobot.robot = Robot({s1, s2});
  add(otherRobot, {});
  PlanProblem inNarrower = fromScene;
  inNarrower.scene = Scene::defaultScene();
  inNarrower.scene->cavity->dangerThreshold = 12.0;
  add(inNarrower, {});
  PlanProblem inBoxed = fromScene;
  inBoxed.scene = boxed;
  PlanOptions fcl;
  fcl.checkerName = "fcl";
  add(inBoxed, fcl);
  PlanOptions o;
  o.planner = "rrtconnect";
  add(onA, o);
  o.range = 3.0;
  add(onA, o);
  o = {};
  o.planner = "RRT";
  add(onA, o);
  o.plannerParams["goal_bias"] = "0.5";
  add(onA, o);
  o = {};
  o.irrt.delta = 1.5;
  add(onA, o);
  o = {};
  o.irrt.lazy = false;
  add(onA, o);
  o = {};
  o.simplify = true;
  add(onA, o);
  o = {};
  o.clearanceFloor = 0.3;
  add(onA, o);
  o = {};
  o.sphereSpacing = 8.0;
  add(fromScene, o);
  ASSERT_GT(setups.size(), kPlanCacheSize);  // some are dropped and built again
  std::vector<std::size_t> order;
  for (int round = 0; round < 3; ++round)
    for (std::size_t i = 0; i < setups.size(); ++i) order.push_back(i);
  std::mt19937 rng(11);
  std::shuffle(order.begin(), order.end(), rng);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& [problem, options] = setups[order[k]];
    PlanOptions seeded = options;
    seeded.seed = static_cast<std::uint32_t>(k % 5);
    const std::string what = "set-up " + std::to_string(order[k]) + ", call " + std::to_string(k);
    const PlanResult got = plan(problem, seeded);
    ASSERT_TRUE(got.solved()) << what << ": " << got.message;
    expectSameRun(got, builtAnew(problem, seeded), what);
  }
}

TEST(PlannerObject, AKeptPlannerTakesEachCallsLimitAndInterruptAndForgetsThem) {
  clearPlanCache();
  const PlanProblem p = withChecker(test::defaultAnnulus(), test::example1Start(), test::example1Goal());
  ASSERT_TRUE(plan(p).solved());
  // The interrupt reaches the kept planner, and it is not kept: what it holds is released.
  auto held = std::make_shared<int>(0);
  PlanOptions stop;
  stop.interrupt = [held] { return true; };
  EXPECT_EQ(plan(p, stop).status, PlanStatus::Interrupted);
  stop.interrupt = nullptr;
  EXPECT_EQ(held.use_count(), 1);
  ASSERT_TRUE(plan(p).solved());
  // The time limit is checked on every call, not only when the planner is built.
  PlanOptions bad;
  bad.timeLimit = std::numeric_limits<double>::quiet_NaN();
  const PlanResult r = plan(p, bad);
  EXPECT_EQ(r.status, PlanStatus::InvalidInput);
  EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
  // A plan() from inside a kept solve (its interrupt callback) builds its own planner and
  // leaves the outer one alone; clearPlanCache() there does nothing.
  PlanResult inner;
  bool nested = false;
  PlanOptions planning;
  planning.interrupt = [&] {
    if (!nested) {
      nested = true;
      inner = plan(p);
      clearPlanCache();
    }
    return false;
  };
  const PlanResult outer = plan(p, planning);
  ASSERT_TRUE(nested);
  expectSameRun(inner, builtAnew(p, {}), "plan() inside a kept solve");
  expectSameRun(outer, builtAnew(p, {}), "the kept solve around it");
  // clearPlanCache frees the kept planners and the checkers they hold.
  PlanProblem own = p;
  own.checker = std::make_shared<AnnulusChecker>(BodyModel(Robot::prototype()), *Scene::defaultScene().cavity);
  std::weak_ptr<const Checker> ownChecker = own.checker;
  ASSERT_TRUE(plan(own).solved());
  own.checker.reset();
  EXPECT_FALSE(ownChecker.expired());  // kept
  clearPlanCache();
  EXPECT_TRUE(ownChecker.expired());
}

TEST(PlannerObject, GoalPositionAndSimplifyAndOptionsSeedMatchPlan) {
  const auto checker = test::defaultAnnulus();
  PlanOptions o;
  o.simplify = true;
  o.seed = 5;
  Planner planner(checker, o);
  const Eigen::Vector3d target(-195.35, -109.28, 110.14);  // Example 1's goal position
  for (int round = 0; round < 2; ++round) {
    PlanProblem p;
    p.checker = checker;
    p.start = test::example1Start();
    p.goalPosition = target;
    expectSameRun(planner.solveToPosition(test::example1Start(), target), builtAnew(p, o), "goal position");
    expectSameRun(plan(p, o), builtAnew(p, o), "goal position, plan()");
    const PlanProblem toGoal = withChecker(checker, test::example1Start(), test::example1Goal());
    expectSameRun(planner.solve(test::example1Start(), test::example1Goal()), builtAnew(toGoal, o), "options' seed");
  }
}

TEST(PlannerObject, TreeCountsWithoutPlannerDataMatchOmplsGraph) {
  // The planner counts its own trees; OMPL's PlannerData of the same search (the SimpleSetup
  // plan() solves, same seed) is the independent count.
  const auto checker = test::defaultAnnulus();
  for (const char* name : {"irrt", "rrtconnect"})
    for (std::uint32_t seed = 0; seed < 6; ++seed)
      for (int example = 1; example <= 2; ++example) {
        PlanProblem p = example == 1 ? withChecker(checker, test::example1Start(), test::example1Goal())
                                     : withChecker(checker, test::example2Start(), test::example2Goal());
        PlanOptions o;
        o.planner = name;
        o.seed = seed;
        const PlanResult r = plan(p, o);
        ASSERT_TRUE(r.solved()) << r.message;
        auto setup = ompl_setup::makeSimpleSetup(p, o);
        ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
        ompl::base::PlannerData data(setup->getSpaceInformation());
        setup->getPlannerData(data);
        const auto counts = plannerDataCounts(data);
        EXPECT_EQ(r.metrics.treeNodes, counts.first) << name << " seed " << seed;
        EXPECT_EQ(r.metrics.leafNodes, counts.second) << name << " seed " << seed;
        EXPECT_TRUE(r.metrics.graphCounted);
        EXPECT_GT(r.metrics.leafNodes, 0u);
        EXPECT_LT(r.metrics.leafNodes, r.metrics.treeNodes + 1);
      }
}

TEST(PlannerObject, SimpleSetupSolvesToPlansPathAndItIsCertified) {
  const auto checker = test::defaultAnnulus();
  PlanProblem p = withChecker(checker, test::example1Start(), test::example1Goal());
  PlanOptions o;
  o.seed = 4;
  auto setup = ompl_setup::makeSimpleSetup(p, o);
  EXPECT_EQ(setup->getPlanner()->getName(), "IRRTConnect");
  // OMPL's generic parameters reach it (set to the value plan() uses, so the paths agree).
  EXPECT_TRUE(setup->getPlanner()->params().setParam("delta", std::to_string(o.irrt.delta)));
  ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
  const std::vector<Eigen::VectorXd> waypoints = test::solutionWaypoints(*setup);
  EXPECT_TRUE(test::densePathFree(*checker, waypoints));
  const PlanResult r = plan(p, o);
  ASSERT_EQ(waypoints.size(), r.path.size());
  for (std::size_t i = 0; i < waypoints.size(); ++i) EXPECT_EQ(waypoints[i], r.path[i]);
  // Another OMPL planner by name, and what plan() rejects is rejected with the same message.
  o.planner = "RRT";
  auto rrt = ompl_setup::makeSimpleSetup(p, o);
  ASSERT_EQ(rrt->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
  p.start = Eigen::Vector4d(0.0, 0.0, 0.0, 0.0);
  p.start[0] = 5.0;
  try {
    ompl_setup::makeSimpleSetup(p, o);
    ADD_FAILURE() << "out-of-bounds start accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), plan(p, o).message);
  }
}

TEST(PlannerObject, UnsetRangeIsThePlannersOwnDefault) {
  // As in OMPL: an unset range is what RRTConnect's SelfConfig picks, a fraction of the
  // space's extent, whatever irrt.delta says.
  const auto checker = test::defaultAnnulus();
  const PlanProblem p = withChecker(checker, test::example1Start(), test::example1Goal());
  PlanOptions unset;
  unset.planner = "rrtconnect";
  unset.irrt.delta = 0.7;
  const double extent = ompl_setup::makeSimpleSetup(p, unset)->getSpaceInformation()->getMaximumExtent();
  PlanOptions ompls = unset;
  ompls.range = extent * ompl::magic::MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION;
  PlanOptions delta = unset;
  delta.range = 0.7;
  const PlanResult a = plan(p, unset), b = plan(p, ompls), c = plan(p, delta);
  ASSERT_TRUE(a.solved() && b.solved() && c.solved());
  expectSameRun(a, b, "range unset vs OMPL's default range");
  EXPECT_NE(a.metrics.iterations + a.metrics.motionChecks, c.metrics.iterations + c.metrics.motionChecks);
}

TEST(PlannerObject, PlannerParamsReachOmplsParameterSet) {
  // A parameter set to the value OMPL's planner already has repeats the default run; another
  // value changes the search. Names and values the planner does not take are named.
  const auto checker = test::defaultAnnulus();
  const PlanProblem p = withChecker(checker, test::example1Start(), test::example1Goal());
  PlanOptions base;
  base.planner = "RRT";
  const std::string ownBias =
      ompl_setup::makeSimpleSetup(p, base)->getPlanner()->params().getParam("goal_bias")->getValue();
  PlanOptions same = base, other = base;
  same.plannerParams["goal_bias"] = ownBias;
  other.plannerParams["goal_bias"] = "0.5";
  const PlanResult a = plan(p, base), b = plan(p, same), c = plan(p, other);
  ASSERT_TRUE(a.solved() && b.solved() && c.solved()) << a.message << " / " << c.message;
  expectSameRun(a, b, "goal_bias at OMPL's own value");
  EXPECT_NE(a.metrics.iterations + a.metrics.motionChecks, c.metrics.iterations + c.metrics.motionChecks);

  auto refused = [&](PlanOptions o, const std::string& key, const std::string& value, const std::string& word) {
    o.plannerParams[key] = value;
    const PlanResult r = plan(p, o);
    EXPECT_EQ(r.status, PlanStatus::InvalidInput) << key;
    EXPECT_NE(r.message.find("'" + key + "'"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find(word), std::string::npos) << r.message;
    EXPECT_THROW(Planner(checker, o), std::invalid_argument) << key;
  };
  refused(base, "goal_bia", "0.1", "goal_bias");  // the message lists what RRT has
  refused(base, "goal_bias", "abc", "refused");
  refused(base, "range", "1", "PlanOptions::range");
  refused(PlanOptions{}, "delta", "1", "PlanOptions::irrt");
}

TEST(PlannerObject, ClearanceCacheSavesEvaluationsAndLeavesThePathsAsTheyAre) {
  // The Planner caches clearances by configuration (irrt, rrtconnect); the SimpleSetup of the
  // same problem has no cache. Same waypoints, bit for bit, and fewer clearance evaluations.
  auto counting = std::make_shared<CountingChecker>(test::defaultAnnulus());
  std::mt19937 rng(5);
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> problems = {
      {test::example1Start(), test::example1Goal()}, {test::example2Start(), test::example2Goal()}};
  while (problems.size() < 6) {
    const Eigen::VectorXd a = test::randomConfig(counting->robot(), rng), b = test::randomConfig(counting->robot(), rng);
    if (isFree(*counting, a) && isFree(*counting, b)) problems.emplace_back(a, b);
  }
  for (const char* name : {"irrt", "rrtconnect"}) {
    std::uint64_t cached = 0, uncached = 0;
    PlanOptions o;
    o.planner = name;
    Planner planner(counting, o);
    for (std::size_t k = 0; k < problems.size(); ++k)
      for (std::uint32_t seed = 0; seed < 4; ++seed) {
        const std::string what = std::string(name) + " problem " + std::to_string(k) + " seed " + std::to_string(seed);
        counting->evaluations = 0;
        const PlanResult r = planner.solve(problems[k].first, problems[k].second, seed);
        ASSERT_TRUE(r.solved()) << what << ": " << r.message;
        cached += counting->evaluations;
        o.seed = seed;
        auto setup = ompl_setup::makeSimpleSetup(withChecker(counting, problems[k].first, problems[k].second), o);
        counting->evaluations = 0;
        ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION) << what;
        uncached += counting->evaluations;
        const std::vector<Eigen::VectorXd> path = test::solutionWaypoints(*setup);
        ASSERT_EQ(path.size(), r.path.size()) << what;
        for (std::size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(path[i], r.path[i]) << what << " waypoint " << i;
      }
    EXPECT_LT(static_cast<double>(cached), 0.9 * static_cast<double>(uncached)) << name;
  }
}

TEST(PlannerObject, TwoPlannersInTwoThreadsRepeatTheSerialResults) {
  const auto checker = test::defaultAnnulus();
  auto runAll = [&](const std::string& name, std::vector<PlanResult>& out) {
    PlanOptions o;
    o.planner = name;
    Planner planner(checker, o);
    for (std::uint32_t seed = 0; seed < 12; ++seed)
      out.push_back(seed % 2 ? planner.solve(test::example2Start(), test::example2Goal(), seed)
                             : planner.solve(test::example1Start(), test::example1Goal(), seed));
  };
  std::vector<PlanResult> serialIrrt, serialRrtc, threadIrrt, threadRrtc;
  runAll("irrt", serialIrrt);
  runAll("rrtconnect", serialRrtc);
  std::thread a([&] { runAll("irrt", threadIrrt); });
  std::thread b([&] { runAll("rrtconnect", threadRrtc); });
  a.join();
  b.join();
  for (std::size_t i = 0; i < serialIrrt.size(); ++i) {
    expectSameRun(threadIrrt[i], serialIrrt[i], "irrt " + std::to_string(i));
    expectSameRun(threadRrtc[i], serialRrtc[i], "rrtconnect " + std::to_string(i));
  }
}

TEST(PlannerObject, BadInputIsNamed) {
  const auto checker = test::defaultAnnulus();
  auto throwsNaming = [](const std::function<void()>& f, const std::string& word) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no exception naming " << word;
  };
  PlanOptions o;
  o.planner = "nope";
  throwsNaming([&] { Planner(checker, o); }, "nope");
  o = PlanOptions{};
  o.timeLimit = 0.0;
  throwsNaming([&] { Planner(checker, o); }, "time limit");
  o = PlanOptions{};
  o.irrt.delta = -1.0;
  throwsNaming([&] { Planner(checker, o); }, "delta");
  o = PlanOptions{};
  o.range = 0.0;  // unset means the planner's default; zero is no step
  throwsNaming([&] { Planner(checker, o); }, "range");
  o = PlanOptions{};
  o.range = 1.0;  // IRRT-Connect's step is irrt.delta: a range for it would be ignored
  throwsNaming([&] { Planner(checker, o); }, "irrt.delta");
  o = PlanOptions{};
  o.bodyMargin = 2.0;
  throwsNaming([&] { Planner(checker, o); }, "bodyMargin");
  throwsNaming([&] { Planner(CheckerPtr{}, PlanOptions{}); }, "checker");
  PlanOptions named;
  named.checkerName = "lidar";
  throwsNaming([&] { Planner(PlanProblem{}, named); }, "lidar");

  // Per-solve input is a status, and the planner stays usable.
  Planner planner(checker);
  EXPECT_EQ(planner.solve(Eigen::Vector4d(NAN, 0, 0, 0), test::example1Goal()).status, PlanStatus::InvalidInput);
  EXPECT_EQ(planner.solve(test::example1Start(), Eigen::Vector4d(2.5, 0, 0, 0)).status, PlanStatus::OutOfBounds);
  EXPECT_EQ(planner.solve(test::example1Start(), Eigen::Vector3d(0, 0, 0)).status, PlanStatus::InvalidInput);
  EXPECT_EQ(planner.solve(test::example1Start(), std::nullopt, std::nullopt, 0).status, PlanStatus::InvalidInput);
  EXPECT_TRUE(planner.solve(test::example1Start(), test::example1Goal()).solved());
}

TEST(PlannerObject, ReusedSolveAllocatesLessThanABuild) {
  // A reused solve allocates the search's trees, the path and the result; a new Planner builds
  // the space, SpaceInformation, checkers' adapters and planner besides. Counted, not timed.
  const auto checker = test::defaultAnnulus();
  const PlanProblem p = withChecker(checker, test::example2Start(), test::example2Goal());
  Planner planner(checker);
  planner.solve(p.start, *p.goal, 1);  // warm-up: the scratch vectors grow once
  gAllocations = 0;
  gCounting = true;
  const PlanResult reused = planner.solve(p.start, *p.goal, 1);
  gCounting = false;
  const long reusedAllocations = gAllocations.load();
  gAllocations = 0;
  gCounting = true;
  PlanOptions o;
  o.seed = 1;
  const PlanResult built = builtAnew(p, o);
  gCounting = false;
  const long builtAllocations = gAllocations.load();
  expectSameRun(reused, built, "example 2");
  EXPECT_LT(reusedAllocations, builtAllocations);
  RecordProperty("reused_allocations", static_cast<int>(reusedAllocations));
  RecordProperty("plan_allocations", static_cast<int>(builtAllocations));
  std::printf("allocations per solve: reused %ld, built anew %ld\n", reusedAllocations, builtAllocations);
}

TEST(PlannerObject, SteadyStateReusedSolveAllocationsAreBounded) {
  // A reused solve allocates the trees' motions and states, the path and the result; not a
  // sampler, a generator, a stream for its message or new endpoint states. The bounds are the
  // most of 20 seeds of each example with a few to spare.
  const auto checker = test::defaultAnnulus();
  Planner planner(checker);
  for (int example = 1; example <= 2; ++example) {
    const Eigen::VectorXd start = example == 1 ? test::example1Start() : test::example2Start();
    const Eigen::VectorXd goal = example == 1 ? test::example1Goal() : test::example2Goal();
    for (std::uint32_t seed = 0; seed < 3; ++seed) planner.solve(start, goal, seed);  // warm-up
    long most = 0;
    for (std::uint32_t seed = 0; seed < 20; ++seed) {
      gAllocations = 0;
      gCounting = true;
      const PlanResult r = planner.solve(start, goal, seed);
      gCounting = false;
      ASSERT_TRUE(r.solved()) << r.message;
      most = std::max(most, gAllocations.load());
    }
    std::printf("example %d: at most %ld allocations per reused solve\n", example, most);
    // Example 1: lazy edges (IRRTOptions::lazy) refuted now and then are cut with their
    // subtrees, which the trees regrow (122 at most here; the bound was 112 before lazy).
    EXPECT_LE(most, example == 1 ? 130 : 55) << "example " << example;
  }
}
