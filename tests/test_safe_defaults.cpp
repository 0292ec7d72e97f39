// Safe by default: with no checker named, plans see the whole scene; "annulus" on 3-D
// obstacles is refused unless they are ignored on purpose; a ready checker cannot be mixed
// with a second description of the scene or body; results carry their robot and checker, and
// trajectories derived from them use both; the checkers' signed clearance is a signed
// distance on both sides of every cavity surface.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "ccplan/kinematics/cables.hpp"
#include "ccplan/collision/make_checker.hpp"
#include "ccplan/planning/plan.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::randomConfig;

/** A free configuration with more than minClearance mm by checker (fails the test after
 *  100 000 draws rather than looping). */
Eigen::VectorXd freeConfig(const Checker& checker, std::mt19937& rng, double minClearance) {
  for (int i = 0; i < 100000; ++i) {
    const Eigen::VectorXd q = randomConfig(checker.robot(), rng);
    if (checker.clearance(q) > minClearance) return q;
  }
  ADD_FAILURE() << "no configuration with clearance > " << minClearance << " mm found";
  return randomConfig(checker.robot(), rng);
}

/** The default cavity with n random boxes, spheres and cylinders placed in the annulus, in
 *  the robot's reach (z 40..300 mm), as scene JSON. */
Scene randomObstacleScene(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> angle(0.0, kTwoPi), radius(95.0, 200.0), z(40.0, 300.0), size(10.0, 35.0);
  std::ostringstream os;
  os << R"({"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10},)"
     << R"("obstacles": [)";
  for (int i = 0; i < n; ++i) {
    double x = 0.0, y = 0.0;
    do {  // not over the base, where every configuration starts (the scene would have no free one)
      const double a = angle(rng), r = radius(rng);
      x = -150.0 + r * std::cos(a);
      y = r * std::sin(a);
    } while (std::hypot(x, y) < 80.0);
    const double h = z(rng), s = size(rng);
    os << (i ? "," : "");
    switch (i % 3) {
      case 0: os << R"({"type": "box", "size": [)" << s << "," << s << "," << s << "]"; break;
      case 1: os << R"({"type": "sphere", "radius": )" << 0.5 * s; break;
      default: os << R"({"type": "cylinder", "radius": )" << 0.5 * s << R"(, "length": )" << 2 * s; break;
    }
    os << R"(, "pose": {"xyz": [)" << x << "," << y << "," << h << "]}}";
  }
  os << "]}";
  return parseScene(os.str(), ".", "random-obstacles");
}

PlanProblem problemIn(const Scene& scene, const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  PlanProblem p;
  p.scene = scene;
  p.start = start;
  p.goal = goal;
  return p;
}

}  // namespace

TEST(SafeDefaults, DefaultCheckerSeesTheWholeScene) {
  EXPECT_EQ(defaultCheckerName(Scene::defaultScene()), "annulus");
  const Scene insulators = loadScene(test::sourcePath("scenes/gis550_insulators.json"));
  ASSERT_FALSE(insulators.obstacles.empty());
  EXPECT_NE(defaultCheckerName(insulators), "annulus");
  // No name: the default; it sees the obstacles.
  const CheckerPtr c = makeChecker("", insulators, BodyModel(Robot::prototype()));
  EXPECT_EQ(c->name(), defaultCheckerName(insulators));
}

TEST(SafeDefaults, AnnulusOnThreeDimensionalObstaclesIsRefusedUnlessIgnoredOnPurpose) {
  const Scene insulators = loadScene(test::sourcePath("scenes/gis550_insulators.json"));
  const BodyModel body(Robot::prototype());
  try {
    makeChecker("annulus", insulators, body);
    FAIL() << "annulus on 3-D obstacles was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot see"), std::string::npos) << e.what();
  }
  EXPECT_EQ(makeChecker("annulus", insulators, body, /*ignoreObstacles=*/true)->name(), "annulus");

  const PlanProblem p = problemIn(insulators, test::example2Start(), test::example2Goal());
  PlanOptions annulus;
  annulus.checkerName = "annulus";
  PlanResult r = plan(p, annulus);
  EXPECT_EQ(r.status, PlanStatus::InvalidInput);
  EXPECT_NE(r.message.find("ignore"), std::string::npos) << r.message;
  annulus.ignoreObstacles = true;
  r = plan(p, annulus);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_TRUE(r.obstaclesIgnored);
  EXPECT_EQ(r.checker, "annulus");
  EXPECT_NE(r.message.find("ignored"), std::string::npos) << r.message;
  // Without obstacles nothing is ignored.
  const PlanProblem plain = problemIn(Scene::defaultScene(), test::example2Start(), test::example2Goal());
  EXPECT_FALSE(plan(plain, annulus).obstaclesIgnored);
}

TEST(SafeDefaults, DefaultPlansInThreeDimensionalScenesAreClearByTheExactModelDensely) {
  // Random free pairs (> 2 mm by the exact 3-D checker) in the insulator scene and in random
  // obstacle scenes; the default plan() must return paths the exact checker finds free densely.
  std::mt19937 rng(20261215);
  std::vector<Scene> scenes{loadScene(test::sourcePath("scenes/gis550_insulators.json"))};
  for (int i = 0; i < 2; ++i) scenes.push_back(randomObstacleScene(rng, 6 + 3 * i));
  const int pairs = test::randomCount(3);
  for (const Scene& scene : scenes) {
    const auto exact = std::make_shared<FclChecker>(BodyModel(Robot::prototype()), scene);
    int solved = 0;
    for (int k = 0; k < pairs; ++k) {
      const Eigen::VectorXd a = freeConfig(*exact, rng, 2.0), b = freeConfig(*exact, rng, 2.0);
      PlanOptions o;
      o.seed = static_cast<std::uint32_t>(k);
      o.timeLimit = 10.0;
      const PlanResult r = plan(problemIn(scene, a, b), o);
      EXPECT_FALSE(r.obstaclesIgnored);
      if (r.status == PlanStatus::Timeout) continue;  // a hard pair: nothing unsafe returned
      ASSERT_TRUE(r.solved()) << scene.source << ": " << r.message;
      ++solved;
      EXPECT_TRUE(test::densePathFree(*exact, r.path)) << scene.source << " pair " << k << " (" << r.checker << ")";
    }
    EXPECT_GT(solved, 0) << scene.source;
  }
}

TEST(SafeDefaults, AReadyCheckerCannotBeMixedWithASecondSceneOrBodyDescription) {
  const auto checker = test::defaultAnnulus();
  PlanProblem p;
  p.checker = checker;
  p.start = test::example2Start();
  p.goal = test::example2Goal();
  ASSERT_TRUE(plan(p).solved());

  PlanProblem withScene = p;
  withScene.scene = loadScene(test::sourcePath("scenes/gis550_insulators.json"));
  EXPECT_EQ(plan(withScene).status, PlanStatus::InvalidInput);
  PlanOptions withName;
  withName.checkerName = "fcl";
  EXPECT_EQ(plan(p, withName).status, PlanStatus::InvalidInput);
  PlanOptions withIgnore;
  withIgnore.ignoreObstacles = true;
  EXPECT_EQ(plan(p, withIgnore).status, PlanStatus::InvalidInput);
  PlanOptions spacing;
  spacing.sphereSpacing = 5.0;
  EXPECT_EQ(plan(p, spacing).status, PlanStatus::InvalidInput);
  PlanOptions margin;
  margin.bodyMargin = 3.0;
  const PlanResult rm = plan(p, margin);
  EXPECT_EQ(rm.status, PlanStatus::InvalidInput);
  EXPECT_NE(rm.message.find("bodyMargin"), std::string::npos) << rm.message;

  // A checker of another robot than the problem's.
  Segment s1 = Robot::prototype().segment(0), s2 = Robot::prototype().segment(1);
  s1.cableRadius = s2.cableRadius = 5.0;
  PlanProblem otherRobot = p;
  otherRobot.robot = Robot({s1, s2});
  const PlanResult ro = plan(otherRobot);
  EXPECT_EQ(ro.status, PlanStatus::InvalidInput);
  EXPECT_NE(ro.message.find("another robot"), std::string::npos) << ro.message;

  // Body options do reach a checker built from the scene.
  PlanProblem fromScene = problemIn(Scene::defaultScene(), test::example1Start(), test::example1Goal());
  PlanOptions thick;
  thick.bodyMargin = 2.0;
  const PlanResult rt = plan(fromScene, thick);
  ASSERT_TRUE(rt.solved()) << rt.message;
  EXPECT_DOUBLE_EQ(rt.collisionChecker->body().margin(), 2.0);
}

TEST(SafeDefaults, TrajectoryOfAResultUsesItsRobotAndChecker) {
  // A robot with 5 mm cable radius: its trajectory's cable columns are its own IK1.
  Segment s1 = Robot::prototype().segment(0), s2 = Robot::prototype().segment(1);
  s1.cableRadius = s2.cableRadius = 5.0;
  const Robot robot({s1, s2});
  PlanProblem p = problemIn(Scene::defaultScene(), test::example1Start(), test::example1Goal());
  p.robot = robot;
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  ASSERT_TRUE(r.robot.has_value());
  EXPECT_TRUE(*r.robot == robot);
  EXPECT_TRUE(r.collisionChecker->robot() == robot);
  TrajectoryOptions blend;
  blend.blend = true;  // needs a checker: the result's
  const Trajectory tr = makeTrajectory(r, {}, blend);
  EXPECT_TRUE(tr.robot() == robot);
  const TrajectoryState s0 = tr.state(0.0);
  const Eigen::VectorXd expected = cableChanges(robot, r.path.front());
  EXPECT_LT((s0.cables - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((cableChanges(Robot::prototype(), r.path.front()) - expected).cwiseAbs().maxCoeff(), 1.0);
  // A checker of another robot cannot certify this robot's blends.
  EXPECT_THROW(Trajectory(robot, r.path, {}, blend, test::defaultAnnulus().get()), std::invalid_argument);
  // An unsolved result has no trajectory.
  PlanResult failed;
  EXPECT_THROW(makeTrajectory(failed), std::invalid_argument);
}

TEST(SafeDefaults, SignedClearanceAgreesAcrossCheckersDeepInsideEverySurface) {
  // The annulus test is exact for the cavity; the FCL checker's shell is the inscribed
  // polygon, so the two agree within its representation error, on both sides of the shell
  // and the conductor, however deep the body goes.
  const Robot robot = Robot::prototype();
  const Scene scene = Scene::defaultScene();
  const AnnulusChecker annulus(BodyModel(robot), *scene.cavity);
  const FclChecker fcl(BodyModel(robot), scene);
  const double tol = fcl.representationError() + 1e-6;
  std::mt19937 rng(7);
  double deepest = 0.0;
  int inside = 0;
  for (int i = 0; i < test::randomCount(3000); ++i) {
    const Eigen::VectorXd q = randomConfig(robot, rng);
    const double ca = annulus.clearance(q), cf = fcl.clearance(q);
    ASSERT_LE(cf, ca + 1e-6) << "fcl says more free than the exact annulus";
    ASSERT_GE(cf, ca - tol) << "q " << q.transpose() << ": annulus " << ca << ", fcl " << cf;
    deepest = std::min(deepest, ca);
    inside += ca < 0.0;
  }
  EXPECT_GT(inside, 100);
  EXPECT_LT(deepest, -50.0);  // deep penetrations were compared, not only grazing ones
}
