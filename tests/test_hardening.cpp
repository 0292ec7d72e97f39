// Bad input, faults and odd values at every library entry point: each gets a clear answer
// (a status or an exception naming what is wrong) in bounded time.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "ccplan/collision/body_model.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/ik.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "support/scenarios.hpp"

using namespace ccplan;
namespace fs = std::filesystem;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/** Throws, and the message contains every one of the given parts. */
template <class E, class F>
void expectThrowWith(F&& f, std::initializer_list<const char*> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const char* p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

/** A scratch directory removed afterwards. */
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "ccplan-hardening-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/** Clearance is the same everywhere: the march's worst case (every step exactly floor / speed). */
class ConstantChecker : public Checker {
 public:
  explicit ConstantChecker(double c) : Checker(BodyModel(Robot::prototype())), c_(c) {}
  std::string name() const override { return "constant"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return clearance(q) >= 0.0; }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>&) const override { return c_; }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>&) const override { return {}; }

 private:
  double c_;
};

/** The tool may not cross the plane y = 0 (Example 1's start and goal lie on opposite sides):
 *  a problem without a path. |tip y| is 1-Lipschitz in the last sphere centre. */
class TipWallChecker : public Checker {
 public:
  TipWallChecker() : Checker(BodyModel(Robot::prototype())) {}
  std::string name() const override { return "tip-wall"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return clearance(q) >= 0.0; }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    if (!q.allFinite() || !robot().inBounds(q)) return -std::numeric_limits<double>::infinity();
    return std::abs(toolPose(robot(), q).translation().y()) - 2.0;
  }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>&) const override { return {}; }
};

/** The start used by the goal-below-the-floor cases: free by the checker (clearance 0.028 mm)
 *  but below the certified motion check's 0.1 mm floor. */
Eigen::VectorXd belowFloorConfig() {
  return Eigen::Vector4d(1.6018878173828126, 3.638560180664063, 1.166741943359375, 2.18498779296875);
}

}  // namespace

// 1. Deep nesting and huge texts end at once with a short message.
TEST(Hardening, DeeplyNestedSceneIsRefusedQuicklyWithAShortMessage) {
  for (std::size_t depth : {kMaxSceneDepth + 1, std::size_t{100000}, std::size_t{1000000}}) {
    const std::string text = "{\"cavity\":" + std::string(depth, '[');
    const auto t0 = std::chrono::steady_clock::now();
    try {
      parseScene(text, ".", "deep.json");
      ADD_FAILURE() << "accepted depth " << depth;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("nested deeper than 64"), std::string::npos) << e.what();
      EXPECT_LT(std::string(e.what()).size(), 200u);
    }
    EXPECT_LT(secondsSince(t0), 1.0) << depth;  // the depth check is a linear scan: no quadratic blow-up
  }
  // Brackets inside strings do not count; legal depth parses.
  EXPECT_THROW(parseScene("{\"obstacles\": [{\"type\": \"[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\"}]}"),
               SceneError);  // unknown type, not "nested"
  try {
    parseScene("{\"obstacles\": [{\"type\": \"" + std::string(100, '[') + "\"}]}");
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).find("nested"), std::string::npos) << e.what();
  }
  // A long syntax error path or message is clipped.
  try {
    parseScene("{\"" + std::string(100000, 'k') + "\": [1, 2,, 3]}");
    ADD_FAILURE();
  } catch (const SceneError& e) {
    EXPECT_LT(std::string(e.what()).size(), 600u) << std::string(e.what()).substr(0, 300);
  }
  expectThrowWith<SceneError>([] { parseScene(std::string(kMaxSceneBytes + 1, ' ')); }, {"bytes", "allowed"});
}

// 6. Only regular files of bounded size; "-" is refused.
TEST(Hardening, SceneFilesMustBeRegularAndBounded) {
  TempDir dir;
  expectThrowWith<SceneError>([&] { loadScene(dir.path.string()); }, {"is a directory"});
  expectThrowWith<SceneError>([] { loadScene("-"); }, {"standard input"});
  expectThrowWith<SceneError>([] { loadScene(""); }, {"empty path"});
  expectThrowWith<SceneError>([&] { loadScene((dir.path / "missing.json").string()); }, {"no such file"});
  if (fs::exists("/dev/zero")) expectThrowWith<SceneError>([] { loadScene("/dev/zero"); }, {"not a regular file"});
  const fs::path fifo = dir.path / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  expectThrowWith<SceneError>([&] { loadScene(fifo.string()); }, {"not a regular file"});  // did block forever
  EXPECT_LT(secondsSince(t0), 1.0);
  const fs::path big = dir.path / "big.json";
  {
    std::ofstream f(big);
    f << "{}";
  }
  fs::resize_file(big, kMaxSceneBytes + 1);
  expectThrowWith<SceneError>([&] { loadScene(big.string()); }, {"more than the", "allowed for a scene file"});
  const fs::path ok = dir.path / "ok.json";
  {
    std::ofstream f(ok);
    f << "{\"obstacles\": [{\"type\": \"sphere\", \"radius\": 5}]}";
  }
  EXPECT_EQ(loadScene(ok.string()).obstacles.size(), 1u);
}

// 12. Coordinates and mesh scales in a validated range.
TEST(Hardening, SceneMagnitudesAndMeshScaleAreBounded) {
  expectThrowWith<SceneError>([] { parseScene("{\"obstacles\": [{\"type\": \"sphere\", \"radius\": 1e300}]}"); },
                              {"obstacles[0].radius", "within"});
  expectThrowWith<SceneError>(
      [] { parseScene("{\"obstacles\": [{\"type\": \"box\", \"size\": [1,1,1], \"pose\": {\"xyz\": [0, -2e7, 0]}}]}"); },
      {"obstacles[0].pose.xyz[1]", "within"});
  const std::string post = std::string(CCPLAN_SOURCE_DIR) + "/scenes/meshes/post.stl";
  for (double scale : {1e20, 1e7, 1e-9, 0.0, -1.0, std::numeric_limits<double>::quiet_NaN()})
    expectThrowWith<SceneError>([&] { loadMesh(post, scale); }, {"scale"});
  EXPECT_NO_THROW(loadMesh(post, 2.0));
  // Within the scale range but beyond the coordinate bound after scaling.
  expectThrowWith<SceneError>([&] { loadMesh(post, 1e6); }, {"farther than"});
}

// 2. One floor validation everywhere, and a march that ends.
TEST(Hardening, MotionFloorIsValidatedAndTheMarchEnds) {
  const auto checker = test::defaultAnnulus();
  const Eigen::VectorXd a = test::example2Start(), b = test::example2Goal();
  for (double floor : {0.0, -1.0, 1e-9, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()})
    expectThrowWith<std::invalid_argument>([&] { certifiedMotionCheck(*checker, a, b, floor); },
                                           {"clearance floor must be finite and >= 0.001"});
  EXPECT_NO_THROW(validateClearanceFloor(kMinClearanceFloor));
  // Clearance exactly at the floor everywhere: the march advances floor / speed per step and
  // ends (it never moved with a floor of 0).
  const ConstantChecker atFloor(kMinClearanceFloor);
  const Eigen::VectorXd c = Eigen::Vector4d(0.1, 0.0, 0.1, 0.0), d = Eigen::Vector4d(0.2, 0.5, 0.2, 0.5);
  Eigen::VectorXd dq(4);
  motionDelta(c, d, dq);
  const double speed = pointSpeedBound(atFloor.robot(), c, dq);
  const MotionCheck m = certifiedMotionCheck(atFloor, c, d, kMinClearanceFloor);
  EXPECT_TRUE(m.valid);
  EXPECT_LE(static_cast<double>(m.evaluations), speed / kMinClearanceFloor + 10.0);
  // plan() reports a bad floor as a status.
  PlanProblem p;
  p.start = a;
  p.goal = b;
  PlanOptions o;
  o.clearanceFloor = 0.0;
  const PlanResult r = plan(p, o);
  EXPECT_EQ(r.status, PlanStatus::InvalidInput);
  EXPECT_NE(r.message.find("clearance floor"), std::string::npos) << r.message;
}

// 3. Any positive limit works, infinity included; 0, negative and NaN are refused.
TEST(Hardening, HugeAndInfiniteTimeLimitsWork) {
  PlanProblem p;
  p.start = test::example1Start();
  p.goal = test::example1Goal();
  for (double limit : {9e9, 1e10, 2e10, 1e300, std::numeric_limits<double>::infinity()}) {
    PlanOptions o;
    o.timeLimit = limit;
    const PlanResult r = plan(p, o);
    EXPECT_EQ(r.status, PlanStatus::Solved) << limit << ": " << r.message;
    EXPECT_GT(r.metrics.iterations, 0u) << limit;
  }
  for (double limit : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()}) {
    PlanOptions o;
    o.timeLimit = limit;
    const PlanResult r = plan(p, o);
    EXPECT_EQ(r.status, PlanStatus::InvalidInput) << limit;
    EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
  }
}

// 13 (Python's Ctrl-C): the interrupt hook ends a run that could not end otherwise.
TEST(Hardening, InterruptEndsAnUnlimitedRun) {
  PlanProblem p;
  p.start = test::example1Start();
  p.goal = test::example1Goal();
  p.checker = std::make_shared<TipWallChecker>();  // no path exists, no deadline
  for (const char* planner : {"irrt", "PRM"}) {
    PlanOptions o;
    o.planner = planner;
    o.timeLimit = std::numeric_limits<double>::infinity();
    int polls = 0;
    o.interrupt = [&polls] { return ++polls > 2000; };
    const PlanResult r = plan(p, o);
    EXPECT_EQ(r.status, PlanStatus::Interrupted) << planner << ": " << r.message;
    EXPECT_EQ(toString(r.status), "interrupted");
    EXPECT_GT(polls, 2000) << planner;
    EXPECT_TRUE(r.path.empty());
  }
}

// 4. One definition of free: below the motion floor is not free, for start and goal alike.
TEST(Hardening, StartOrGoalBelowTheMotionFloorIsInvalid) {
  const auto checker = test::defaultAnnulus();
  const Eigen::VectorXd q = belowFloorConfig();
  const double c = checker->clearance(q);
  ASSERT_TRUE(checker->isValid(q));
  ASSERT_GT(c, 0.0);
  ASSERT_LT(c, 0.1);
  EXPECT_FALSE(isFree(*checker, q, 0.1));
  EXPECT_TRUE(isFree(*checker, q, kMinClearanceFloor));

  PlanProblem p;
  p.checker = checker;
  p.start = test::example1Start();
  p.goal = q;
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r = plan(p);
  EXPECT_LT(secondsSince(t0), 0.5);  // did spend the whole limit, then timeout
  EXPECT_EQ(r.status, PlanStatus::InvalidGoal);
  EXPECT_NE(r.message.find("floor of 0.100 mm"), std::string::npos) << r.message;
  std::swap(p.start, *p.goal);
  r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::InvalidStart);
  EXPECT_NE(r.message.find("floor"), std::string::npos) << r.message;
  // With a floor below its clearance it is a valid start again (and the run proceeds).
  PlanOptions o;
  o.clearanceFloor = 0.01;
  r = plan(p, o);
  EXPECT_NE(r.status, PlanStatus::InvalidStart) << r.message;
}

// 6. Sample counts bounded by memory, and writeCsv streams exactly toCsv's text.
TEST(Hardening, TrajectorySamplesAreBoundedAndStreamed) {
  PlanProblem p;
  p.start = test::example2Start();
  p.goal = test::example2Goal();
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  const Trajectory t = makeTrajectory(r);
  TempDir dir;
  const std::string file = (dir.path / "t.csv").string();
  t.writeCsv(file, 0.01);
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, t.toCsv(0.01));
  // More than 1e8 samples, or a table beyond 1 GiB in memory: a clear error, nothing built.
  expectThrowWith<std::invalid_argument>([&] { t.writeCsv(file, t.duration() / 2e8); }, {"more than 1e8 samples"});
  const double tooMany = t.duration() / 2e7;  // 2e7 rows x 12 columns x 8 bytes = 1.9 GB
  expectThrowWith<std::invalid_argument>([&] { t.sample(tooMany); }, {"1 GiB"});
  expectThrowWith<std::invalid_argument>([&] { t.toJson(t.duration() / 3e6); }, {"1 GiB"});
  // A write that fails is an error, not a short file.
  if (fs::exists("/dev/full"))
    expectThrowWith<std::runtime_error>([&] { t.writeCsv("/dev/full", 0.001); }, {"cannot write /dev/full"});
}

// 7. The backbone spacing has a validated range (it overflowed a double -> int conversion).
TEST(Hardening, TinySphereSpacingIsRefused) {
  const Robot robot = Robot::prototype();
  for (double spacing : {1e-300, 1e-9, 1e-6, 1e-4})
    expectThrowWith<std::invalid_argument>([&] { BodyModel(robot, spacing); }, {"gives more than 1000000 points"});
  EXPECT_NO_THROW(BodyModel(robot, 0.01));
  EXPECT_EQ(BodyModel(robot, 10.0).numSpheres(), BackboneGrid(robot, 10.0).numPoints());
}

// 8. phi is wrapped one way, accurate at every magnitude, and the plan's path starts where FK
// puts the unwrapped start.
TEST(Hardening, HugePhiWrapsTheWayFkSeesIt) {
  for (double x : {1e4 + 0.5, 1e13, 1e17, 1e300, -1e17, -1e300, 123456789.0, -7.0,
                   std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()}) {
    const double w = wrapAngle(x);
    EXPECT_GE(w, 0.0) << x;
    EXPECT_LT(w, kTwoPi) << x;
    EXPECT_NEAR(std::sin(w), std::sin(x), 1e-12) << x;
    EXPECT_NEAR(std::cos(w), std::cos(x), 1e-12) << x;
  }
  EXPECT_NEAR(angleDiff(1e17, 1e17 + 16.0), angleDiff(wrapAngle(1e17), wrapAngle(1e17 + 16.0)), 1e-12);
  const Robot robot = Robot::prototype();
  PlanProblem p;
  p.start = Eigen::Vector4d(0.3, 1e17, 1.1, 3.93);
  p.goal = test::example2Goal();
  const PlanResult r = plan(p);
  ASSERT_TRUE(r.solved()) << r.message;
  const double gap = (toolPose(robot, r.path.front()).translation() - toolPose(robot, p.start).translation()).norm();
  EXPECT_LT(gap, 1e-9) << "path[0] is " << gap << " mm from FK of the start";  // phi wrapped without losing digits
}

// 11. The IK axis is normalised without overflow; a zero axis is refused.
TEST(Hardening, IkAxisIsNormalisedSafely) {
  const Robot robot = Robot::prototype();
  const Eigen::Vector3d target = toolPose(robot, test::example1Start()).translation();
  const Eigen::Vector3d axis = toolPose(robot, test::example1Start()).linear().col(2);
  IkTarget big;
  big.position = target;
  big.axis = axis * 1e200;  // the norm overflows to infinity; normalized() gave a zero vector
  IkTarget unit = big;
  unit.axis = axis;
  const IkResult rb = solveIk(robot, big), ru = solveIk(robot, unit);
  ASSERT_TRUE(ru.found);
  ASSERT_TRUE(rb.found);
  EXPECT_EQ(rb.solutions.size(), ru.solutions.size());
  for (const IkSolution& s : rb.solutions) {
    const Eigen::Vector3d z = toolPose(robot, s.q).linear().col(2);
    EXPECT_NEAR(std::atan2(z.cross(axis).norm(), z.dot(axis)), s.axisErrorRad, 1e-9);
  }
  IkTarget zero = big;
  zero.axis = Eigen::Vector3d::Zero();
  expectThrowWith<std::invalid_argument>([&] { solveIk(robot, zero); }, {"zero length"});
  IkTarget tiny = big;
  tiny.axis = axis * 1e-300;
  EXPECT_TRUE(solveIk(robot, tiny).found);
}

// 13. Cable changes whose inversion would overflow are refused (the CLI printed null).
TEST(Hardening, HugeCableChangesAreRefused) {
  const Robot robot = Robot::prototype();
  Eigen::VectorXd dl = Eigen::VectorXd::Zero(6);
  dl[0] = -1e308;
  expectThrowWith<std::invalid_argument>([&] { configFromCables(robot, dl); }, {"cable change 1", "1e6"});
  dl[0] = -5.0;
  const CableSolution s = configFromCables(robot, dl);
  EXPECT_TRUE(s.q.allFinite());
  EXPECT_TRUE(std::isfinite(s.residualMm));
}

// 9. Same seed, same path, for every planner that says it is reproducible (and with simplify).
TEST(Hardening, ReproduciblePlannersRepeatSeedForSeed) {
  const char* const planners[] = {"irrt", "rrtconnect", "RRT", "RRTConnect", "RRTstar", "BiTRRT", "TRRT", "LazyRRT",
                                  "PRM", "PRMstar", "LazyPRM", "EST", "BiEST", "SBL", "KPIECE1", "BKPIECE1",
                                  "LBKPIECE1", "STRIDE", "FMT", "BFMT", "BITstar"};
  const auto checker = test::defaultAnnulus();
  int compared = 0;
  for (const char* name : planners)
    for (bool simplify : {false, true}) {
      auto run = [&] {
        PlanProblem p;
        p.checker = checker;
        p.start = test::example1Start();
        p.goal = test::example1Goal();
        PlanOptions o;
        o.planner = name;
        o.seed = 7;
        o.simplify = simplify;
        o.timeLimit = 1.0;
        return plan(p, o);
      };
      const PlanResult a = run();
      EXPECT_EQ(a.reproducible, isReproducible(name, simplify)) << name;
      if (!a.reproducible || !a.solved()) continue;
      const PlanResult b = run();
      if (!b.solved()) continue;
      ++compared;
      ASSERT_EQ(a.path.size(), b.path.size()) << name << (simplify ? " + simplify" : "");
      for (std::size_t i = 0; i < a.path.size(); ++i)
        EXPECT_EQ(a.path[i], b.path[i]) << name << (simplify ? " + simplify" : "") << " waypoint " << i;
    }
  EXPECT_GE(compared, 16);  // of 26: a planner may miss the limit on a loaded machine
  EXPECT_FALSE(isReproducible("KPIECE1"));
  EXPECT_TRUE(isReproducible("SBL"));
}
