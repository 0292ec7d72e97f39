// FclChecker against the annulus test (docs/method.md, "Collision model") and against analytic
// distances; the paper's examples in both scenes; obstacle names; thread safety; the factory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/collision/point_mesh_tree.hpp"
#include "support/exhaustive_oracle.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::vec;
using test::randomConfig;

/** The straight C-space segment (linear in theta, shorter arc in phi; docs/method.md). */
Eigen::VectorXd interpolate(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t) {
  Eigen::VectorXd q = a;
  for (Eigen::Index i = 0; i < a.size(); i += 2) {
    q[i] = a[i] + t * (b[i] - a[i]);
    q[i + 1] = wrapAngle(a[i + 1] + t * angleDiff(a[i + 1], b[i + 1]));
  }
  return q;
}

/** Dense sampled check of a straight motion (a test oracle, not the certified validator). */
bool straightMotionFree(const Checker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b, int samples = 2000) {
  for (int i = 0; i <= samples; ++i)
    if (!c.isValid(interpolate(a, b, static_cast<double>(i) / samples))) return false;
  return true;
}

// The paper's Example 1 (docs/method.md).
const Eigen::VectorXd kEx1Start = vec({1.57, 2.36, 1.10, 3.93});
const Eigen::VectorXd kEx1Goal = vec({1.57, 3.93, 1.10, 2.36});
// Example 2 ("small change"): docs/method.md gives no numbers, so the suite uses Example 1's start
// and a goal a little away from it, q_goal = (1.40, 2.20, 1.00, 3.80): every joint moves by
// 0.10-0.17 rad, and its straight motion is free in the default scene with the annulus test
// (checked below, as docs/method.md requires of Example 2) and in the 3-D insulator scene.
const Eigen::VectorXd kEx2Start = kEx1Start;
const Eigen::VectorXd kEx2Goal = vec({1.40, 2.20, 1.00, 3.80});

Scene insulatorScene() { return loadScene(test::sourcePath("scenes/gis550_insulators.json")); }

/** The straight robot (q = 0) is the z axis from 0 to 304 mm: analytic distances are easy. */
Scene oneObstacle(Obstacle o) {
  Scene s;
  s.source = "test";
  o.name = "thing";
  s.obstacles.push_back(std::move(o));
  return s;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

}  // namespace

TEST(FclChecker, RepresentationErrorIsTheInscribedPolygonsSagitta) {
  const BodyModel body(Robot::prototype());
  const FclChecker fcl(body, Scene::defaultScene());
  EXPECT_NEAR(fcl.representationError(), 250.0 * (1.0 - std::cos(kPi / 128)), 1e-12);
  EXPECT_NEAR(fcl.representationError(), 0.0753, 1e-4);
  EXPECT_EQ(fcl.numObjects(), 1u + 128u);
  FclOptions o;
  o.shellSides = 64;
  EXPECT_NEAR(FclChecker(body, Scene::defaultScene(), o).representationError(), 0.3011, 1e-4);
  Scene none;
  EXPECT_EQ(FclChecker(body, none).representationError(), 0.0);
}

/** Agreement of the two methods: 10 000 random configurations of the default scene. */
TEST(FclChecker, AgreesWithTheAnnulusTestOnRandomConfigurations) {
  const BodyModel body(Robot::prototype());
  const Scene scene = Scene::defaultScene();
  const AnnulusChecker annulus(body, *scene.cavity);
  const FclChecker fcl(body, scene);
  const double err = fcl.representationError(), tol = 1e-6;
  // Penetration up to the sphere radius plus the danger threshold (no sphere centre beyond a
  // surface) is exact; deeper ones past the shell are only guaranteed negative (header).
  const double exactDepth = body.sphereRadius() + scene.cavity->dangerThreshold;
  std::mt19937 rng(20250603);
  const int n = test::randomCount(10000);
  int valid = 0, decided = 0, exact = 0, deep = 0;
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd q = randomConfig(body.robot(), rng);
    const double ca = annulus.clearance(q), cf = fcl.clearance(q);
    const bool va = annulus.isValid(q), vf = fcl.isValid(q);
    valid += va;
    if (std::abs(ca) > err + tol) {
      ++decided;
      ASSERT_EQ(va, vf) << "q = " << q.transpose() << " annulus clearance " << ca << " fcl " << cf;
    }
    if (vf) {
      ASSERT_TRUE(va) << "fcl is conservative: q = " << q.transpose();  // free space only shrinks
    }
    if (ca >= -exactDepth) {
      ++exact;
      ASSERT_LE(cf, ca + tol) << q.transpose();
      ASSERT_GE(cf, ca - err - tol) << q.transpose();
      worst = std::max(worst, ca - cf);
    } else {
      ++deep;
      ASSERT_LT(cf, 0.0) << q.transpose();
    }
    // isValid and clearance tell the same story (up to touching).
    if (std::abs(cf) > 1e-9) {
      ASSERT_EQ(vf, cf > 0.0) << q.transpose() << " clearance " << cf;
    }
  }
  EXPECT_GT(valid, n / 5);
  EXPECT_GT(decided, n * 9 / 10);
  EXPECT_GT(exact, n / 2);
  if (n >= 10000) {
    EXPECT_GT(worst, 0.5 * err);  // the documented error is real, not loose
  }
  RecordProperty("valid", valid);
  RecordProperty("deep_penetrations", deep);
}

TEST(FclChecker, BoxInTheAnnulusRejectsWhatTheAnnulusAccepts) {
  const BodyModel body(Robot::prototype());
  Scene scene = Scene::defaultScene();
  Obstacle box;
  box.type = Obstacle::Type::Box;
  box.size = Eigen::Vector3d(40, 40, 40);
  box.pose = at(-97, 96, 110);  // on Example 1's start body, in the annulus
  box.name = "obstacles[0] (box)";
  scene.obstacles.push_back(box);
  const AnnulusChecker annulus(body, *scene.cavity);
  const FclChecker fcl(body, scene);
  EXPECT_TRUE(annulus.isValid(kEx1Start));
  EXPECT_FALSE(fcl.isValid(kEx1Start));
  const Contact c = fcl.closest(kEx1Start);
  EXPECT_EQ(c.obstacle, "obstacles[0] (box)");
  EXPECT_LT(c.clearance, 0.0);
  std::mt19937 rng(3);
  int rejected = 0;
  for (int i = 0; i < test::randomCount(2000); ++i) {
    const Eigen::VectorXd q = randomConfig(body.robot(), rng);
    if (annulus.clearance(q) > fcl.representationError() + 1e-6 && !fcl.isValid(q)) ++rejected;
    if (fcl.isValid(q)) {
      ASSERT_TRUE(annulus.isValid(q));
    }
  }
  EXPECT_GT(rejected, 0);
}

TEST(FclChecker, PaperExamplesInBothScenes) {
  const BodyModel body(Robot::prototype());
  const Scene def = Scene::defaultScene();
  const AnnulusChecker annulus(body, *def.cavity);
  const FclChecker fclDefault(body, def);
  const FclChecker fcl3d(body, insulatorScene());
  for (const Checker* c : {static_cast<const Checker*>(&annulus), static_cast<const Checker*>(&fclDefault),
                           static_cast<const Checker*>(&fcl3d)}) {
    EXPECT_TRUE(c->isValid(kEx1Start)) << c->name();
    EXPECT_TRUE(c->isValid(kEx1Goal)) << c->name();
    EXPECT_TRUE(c->isValid(kEx2Goal)) << c->name();
    EXPECT_GT(c->clearance(kEx1Start), 20.0) << c->name();
    // docs/method.md: Example 1's straight segment passes through the conductor; Example 2's is free.
    EXPECT_FALSE(straightMotionFree(*c, kEx1Start, kEx1Goal)) << c->name();
    EXPECT_TRUE(straightMotionFree(*c, kEx2Start, kEx2Goal)) << c->name();
  }
  EXPECT_EQ(fclDefault.closest(interpolate(kEx1Start, kEx1Goal, 0.5)).obstacle, "conductor");
}

TEST(FclChecker, ClosestNamesTheObstacle) {
  const BodyModel body(Robot::prototype());
  const FclChecker fcl(body, Scene::defaultScene());
  const AnnulusChecker annulus(body, *Scene::defaultScene().cavity);
  // Bent towards the conductor (-x) and away from it (+x, towards the shell at x = 100).
  for (const auto& [q, name] : {std::pair{vec({1.2, kPi, 0.0, 0.0}), "conductor"},
                                std::pair{vec({0.4, 0.0, 0.0, 0.0}), "shell"},
                                std::pair{kEx1Start, "conductor"}}) {
    const Contact f = fcl.closest(q), a = annulus.closest(q);
    EXPECT_EQ(f.obstacle, name) << q.transpose();
    EXPECT_EQ(a.obstacle, name) << q.transpose();
    EXPECT_EQ(f.sphere, a.sphere) << q.transpose();
    EXPECT_NEAR(f.clearance, a.clearance, fcl.representationError() + 1e-9);
    EXPECT_EQ(f.arcLength, body.grid().arcLengths()[static_cast<std::size_t>(f.sphere)]);
    EXPECT_EQ(f.clearance, fcl.clearance(q));
  }
  // Scene obstacles are named by their "name", else "obstacles[i] (type)".
  const FclChecker fcl3d(body, insulatorScene());
  EXPECT_EQ(fcl3d.closest(kEx2Goal).obstacle, "post_insulator");
  EXPECT_EQ(fcl3d.closest(kEx1Goal).obstacle, "support_post");
  Obstacle s;
  s.type = Obstacle::Type::Sphere;
  s.radius = 10;
  s.pose = at(50, 0, 100);
  Scene unnamed;
  unnamed.obstacles.push_back(s);
  EXPECT_EQ(FclChecker(body, unnamed).closest(vec({0, 0, 0, 0})).obstacle, "obstacles[0] (sphere)");
  const Contact out = fcl.closest(vec({3.0, 0, 0, 0}));
  EXPECT_EQ(out.obstacle, "joint limits");
  EXPECT_EQ(out.clearance, -std::numeric_limits<double>::infinity());
}

/** Every primitive against its analytic distance from the straight robot (the z axis). */
TEST(FclChecker, PrimitivesMatchAnalyticDistances) {
  const BodyModel body(Robot::prototype());
  const double rho = body.sphereRadius();
  const Eigen::VectorXd straight = vec({0, 0, 0, 0});
  const double zc = body.grid().arcLengths()[10];  // a sphere centre's height on the straight robot
  Obstacle o;
  o.type = Obstacle::Type::Sphere;
  o.radius = 20;
  o.pose = at(100, 0, zc);
  EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), 100 - 20 - rho, 1e-6);
  o.pose = at(25, 0, zc);  // penetrating: the signed distance is minus the depth
  EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), 25 - 20 - rho, 1e-6);
  EXPECT_FALSE(FclChecker(body, oneObstacle(o)).isValid(straight));

  o.type = Obstacle::Type::Box;
  o.size = Eigen::Vector3d(20, 40, 60);
  o.pose = at(60, 0, 100);  // face at x = 50
  EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), 50 - rho, 1e-6);
  o.pose.linear() = Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  {
    // Nearest point of the turned box to the axis: clamp (axis - centre) in the box frame.
    const Eigen::Vector2d local = Eigen::Rotation2Dd(-kPi / 4) * Eigen::Vector2d(-60, 0);
    const Eigen::Vector2d clamped(std::clamp(local.x(), -10.0, 10.0), std::clamp(local.y(), -20.0, 20.0));
    const double d = (Eigen::Vector2d(60, 0) + Eigen::Rotation2Dd(kPi / 4) * clamped).norm();
    EXPECT_NEAR(d, 39.43, 0.01);
    EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), d - rho, 1e-6);
  }

  o.type = Obstacle::Type::Cylinder;  // along z, radius 15, centred at x = 80
  o.radius = 15;
  o.length = 100;
  o.pose = at(80, 0, 150);
  EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), 80 - 15 - rho, 1e-6);

  o.type = Obstacle::Type::Capsule;  // lying along x (rpy pitch pi/2), its end cap towards the robot
  o.radius = 5;
  o.length = 60;
  o.pose = at(100, 0, zc);
  o.pose.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(FclChecker(body, oneObstacle(o)).clearance(straight), 100 - 30 - 5 - rho, 1e-6);

  // A danger threshold applies to obstacles too (it comes with the cavity).
  Scene s = Scene::defaultScene();
  o.type = Obstacle::Type::Sphere;
  o.radius = 10;
  o.pose = at(-40, 0, zc);  // 40 mm from the backbone, 110 from the conductor axis
  s.obstacles.push_back(o);
  EXPECT_NEAR(FclChecker(body, s).clearance(straight), 40 - 10 - rho - 10, 1e-6);
}

TEST(FclChecker, MeshObstaclesCollideAndHaveNegativeClearanceInside) {
  const BodyModel body(Robot::prototype());
  const double rho = body.sphereRadius();
  Obstacle m;
  m.type = Obstacle::Type::Mesh;
  m.meshFile = test::sourcePath("scenes/meshes/post.stl");  // loaded by the checker
  m.pose = at(60, 0, -20);  // core radius 12, sheds 20
  const Eigen::VectorXd straight = vec({0, 0, 0, 0});
  const FclChecker far(body, oneObstacle(m));
  EXPECT_NEAR(far.clearance(straight), 60 - 20 - rho, 0.2);  // shed polygons: 24 sides
  EXPECT_TRUE(far.isValid(straight));
  m.pose = at(25, 0, -20);
  const FclChecker near(body, oneObstacle(m));
  EXPECT_FALSE(near.isValid(straight));
  EXPECT_LT(near.clearance(straight), 0.0);
  EXPECT_EQ(near.closest(straight).obstacle, "thing");
  // Consistency of the two answers over random configurations of the 3-D scene.
  const FclChecker fcl(body, insulatorScene());
  std::mt19937 rng(11);
  for (int i = 0; i < test::randomCount(1000); ++i) {
    const Eigen::VectorXd q = randomConfig(body.robot(), rng);
    const double c = fcl.clearance(q);
    if (std::abs(c) > 1e-9) {
      ASSERT_EQ(fcl.isValid(q), c > 0.0) << q.transpose() << " clearance " << c;
    }
  }
}

/** The fast queries (the cavity by sector, the obstacles through the tree pruned by the best
 *  distance so far) against the exhaustive oracle (every sphere against every object). */
TEST(FclChecker, FastQueriesMatchTheExhaustiveOracle) {
  const BodyModel body(Robot::prototype());
  for (const Scene& scene : {Scene::defaultScene(), insulatorScene()}) {
    const FclChecker fast(body, scene);
    const test::ExhaustiveOracle oracle(body, scene);
    // Deeper than this past the shell wall the oracle may find a deeper box (header).
    const double deep = -(body.sphereRadius() + scene.cavity->dangerThreshold);
    std::mt19937 rng(17);
    int compared = 0;
    for (int i = 0; i < test::randomCount(200); ++i) {
      const Eigen::VectorXd q = randomConfig(body.robot(), rng);
      const double cf = fast.clearance(q), co = oracle.clearance(q);
      ASSERT_EQ(fast.isValid(q), oracle.isValid(q)) << q.transpose() << " clearance " << cf << " oracle " << co;
      if (co > deep) {
        ASSERT_NEAR(cf, co, 1e-9) << q.transpose();
        ++compared;
        const Contact a = fast.closest(q), b = oracle.closest(q);
        ASSERT_EQ(a.clearance, cf);
        if (a.obstacle != b.obstacle) {
          ASSERT_NEAR(a.clearance, b.clearance, 1e-9) << "a tie: " << a.obstacle << " vs " << b.obstacle;
        }
      } else {
        ASSERT_LT(cf, 0.0) << q.transpose();
      }
    }
    EXPECT_GT(compared, test::randomCount(200) / 2);
  }
}

/** Regression: an FCL assertion `index != static_cast<std::size_t>(-1)` (fcl/narrowphase/
 *  distance-inl.h) aborted distance queries in the 3-D scene. FCL 0.7's signed distance runs a
 *  collision query once the distance query calls a pair overlapping and asserts that it found
 *  a contact; for a mesh the two use different tolerances, so a sphere just touching a
 *  triangle can be "overlapping" for one and not for the other (FCL issue #584). The checker
 *  does not use FCL's signed distance. Here: configurations on the boundary of the free space
 *  of the insulator scene (bisected to 1e-12 along motions from free to colliding), i.e.
 *  spheres grazing the meshes and primitives, where the two tolerances disagree. */
TEST(FclChecker, GrazingContactsWithMeshesNeitherCrashNorDisagree) {
  const BodyModel body(Robot::prototype());
  const Scene scene = insulatorScene();
  const FclChecker fcl(body, scene);
  const test::ExhaustiveOracle oracle(body, scene);
  std::mt19937 rng(23);
  int grazing = 0, meshes = 0;
  for (int i = 0; i < test::randomCount(400); ++i) {
    const Eigen::VectorXd a = randomConfig(body.robot(), rng), b = randomConfig(body.robot(), rng);
    if (!fcl.isValid(a) || fcl.isValid(b)) continue;
    double lo = 0.0, hi = 1.0;  // a free, b not
    for (int k = 0; k < 45; ++k) {
      const double mid = 0.5 * (lo + hi);
      (fcl.isValid(interpolate(a, b, mid)) ? lo : hi) = mid;
    }
    for (double t : {lo, hi}) {
      const Eigen::VectorXd q = interpolate(a, b, t);
      const double c = fcl.clearance(q);
      ASSERT_TRUE(std::isfinite(c)) << q.transpose();
      ASSERT_LT(std::abs(c), 1e-6) << q.transpose();  // the boundary: clearance about 0
      ASSERT_NEAR(c, oracle.clearance(q), 1e-9) << q.transpose();
      const Contact contact = fcl.closest(q);
      ASSERT_EQ(contact.clearance, c);
      ASSERT_FALSE(contact.obstacle.empty());
      meshes += contact.obstacle == "basin_insulator" || contact.obstacle == "post_insulator";
      ++grazing;
    }
  }
  EXPECT_GT(grazing, test::randomCount(400) / 10);
  EXPECT_GT(meshes, 0);  // some of them graze a mesh
  RecordProperty("grazing", grazing);
  RecordProperty("grazing_meshes", meshes);
}

TEST(FclChecker, GroupedProbesGiveTheSameAnswers) {
  const BodyModel body(Robot::prototype());
  const Scene scene = insulatorScene();
  FclOptions single;
  single.sphereGroup = 1;
  const FclChecker a(body, scene, single), b(body, scene);
  std::mt19937 rng(5);
  for (int i = 0; i < test::randomCount(3000); ++i) {
    const Eigen::VectorXd q = randomConfig(body.robot(), rng);
    ASSERT_EQ(a.isValid(q), b.isValid(q)) << q.transpose();
  }
}

TEST(FclChecker, ConcurrentCallsMatchSerialOnes) {
  const BodyModel body(Robot::prototype());
  const FclChecker fcl(body, insulatorScene());
  std::mt19937 rng(9);
  const int n = test::randomCount(200);
  std::vector<Eigen::VectorXd> qs;
  std::vector<char> valid;
  std::vector<double> clearance;
  for (int i = 0; i < n; ++i) {
    qs.push_back(randomConfig(body.robot(), rng));
    valid.push_back(fcl.isValid(qs.back()));
    clearance.push_back(fcl.clearance(qs.back()));
  }
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 2; ++k)
        for (int i = 0; i < n; ++i) {
          const std::size_t j = static_cast<std::size_t>((i * 7 + t * 13 + k) % n);
          if (fcl.isValid(qs[j]) != static_cast<bool>(valid[j]) || fcl.clearance(qs[j]) != clearance[j] ||
              fcl.closest(qs[j]).clearance != clearance[j])
            ++mismatches[static_cast<std::size_t>(t)];
        }
    });
  for (auto& th : threads) th.join();
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

TEST(FclChecker, EdgeCasesAndBadInput) {
  const BodyModel body(Robot::prototype());
  const FclChecker fcl(body, Scene::defaultScene());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(fcl.isValid(vec({nan, 0, 0, 0})));
  EXPECT_EQ(fcl.clearance(vec({0.5, 0, nan, 0})), -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(fcl.isValid(vec({0.5, 0, 0.5})));  // wrong size
  EXPECT_FALSE(fcl.isValid(vec({2.5, 0, 0, 0})));  // beyond theta_max
  // An empty scene is free space.
  const FclChecker empty(body, Scene{});
  EXPECT_TRUE(empty.isValid(kEx1Start));
  EXPECT_EQ(empty.clearance(kEx1Start), std::numeric_limits<double>::infinity());
  EXPECT_EQ(empty.closest(kEx1Start).sphere, -1);
  // Bad options and obstacles.
  FclOptions o;
  o.shellSides = 4;
  EXPECT_THROW(FclChecker(body, Scene::defaultScene(), o), std::invalid_argument);
  o = FclOptions{};
  o.sphereGroup = 0;
  EXPECT_THROW(FclChecker(body, Scene::defaultScene(), o), std::invalid_argument);
  Obstacle bad;
  bad.type = Obstacle::Type::Sphere;
  bad.radius = -1;
  EXPECT_THROW(FclChecker(body, oneObstacle(bad)), std::invalid_argument);
  bad.type = Obstacle::Type::Mesh;
  EXPECT_THROW(FclChecker(body, oneObstacle(bad)), std::invalid_argument);
  Scene badCavity = Scene::defaultScene();
  badCavity.cavity->conductorRadius = 300;
  EXPECT_THROW(FclChecker(body, badCavity), SceneError);
}

// The point-mesh tree (the mesh term of fcl's clearance and of the sdf checker's samples and
// exact queries) against the case-by-case closest point of every triangle (Ericson, Real-Time
// Collision Detection, 5.1.5), brute force: the repository's meshes under a pose, and a soup
// of random, flat (collinear corners), pointlike, sliver and all but vanishing triangles;
// points near the surfaces (vertices, edges, faces, a hair off them) and far from them. Count
// scaled by CCPLAN_TEST_SCALE.
TEST(PointMeshTree, MatchesTheClosestPointOfEveryTriangle) {
  const auto segmentSq = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
    const double len = (b - a).squaredNorm();
    const double u = len > 0.0 ? std::clamp((p - a).dot(b - a) / len, 0.0, 1.0) : 0.0;
    return (p - a - u * (b - a)).squaredNorm();
  };
  const auto closestSq = [&segmentSq](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                      const Eigen::Vector3d& p) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    // Ericson's case split divides by the area: a triangle of (almost) none is its edges.
    if (ab.cross(ac).squaredNorm() <= 1e-12 * ab.squaredNorm() * ac.squaredNorm())
      return std::min({segmentSq(a, b, p), segmentSq(a, c, p), segmentSq(b, c, p)});
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (ap - d1 / (d1 - d3) * ab).squaredNorm();
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (ap - d2 / (d2 - d6) * ac).squaredNorm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
      return (bp - (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)).squaredNorm();
    const double denom = 1.0 / (va + vb + vc);
    return (ap - ab * (vb * denom) - ac * (vc * denom)).squaredNorm();
  };
  std::mt19937 rng(314);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto rnd = [&](double s) { return Eigen::Vector3d(s * u(rng), s * u(rng), s * u(rng)); };
  Mesh soup;
  for (int t = 0; t < 300; ++t) {
    Eigen::Vector3d a = rnd(100.0);
    Eigen::Vector3d b = a + rnd(20.0), c = a + rnd(20.0);
    switch (t % 6) {
      case 0: c = a + 0.5 * (b - a); break;         // flat: collinear corners
      case 1: b = c = a; break;                     // a point
      case 2: c = b; break;                         // a segment
      case 3: c = b + 1e-9 * rnd(1.0); break;       // a sliver
      case 4:                                       // edges below 1e-154 mm, at the origin
        if (t % 12 == 4) {
          b = 1e-160 * rnd(1.0);
          c = 1e-161 * rnd(1.0);
          a = Eigen::Vector3d::Zero();
        }
        break;
      default: break;
    }
    const int k = static_cast<int>(soup.vertices.size());
    soup.vertices.insert(soup.vertices.end(), {a, b, c});
    soup.triangles.push_back({k, k + 1, k + 2});
  }
  std::vector<Mesh> meshes{*loadMesh(test::sourcePath("scenes/meshes/basin_segment.obj")),
                           *loadMesh(test::sourcePath("scenes/meshes/post.stl")), soup};
  const int samples = test::randomCount(4000);
  for (const Mesh& mesh : meshes) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(-150.0, 20.0, 250.0);
    const PointMeshTree tree(mesh, pose);
    std::vector<Eigen::Vector3d> world;
    for (const Eigen::Vector3d& v : mesh.vertices) world.push_back(pose * v);
    for (int k = 0; k < samples; ++k) {
      const auto& t = mesh.triangles[static_cast<std::size_t>(k) % mesh.triangles.size()];
      const Eigen::Vector3d& a = world[static_cast<std::size_t>(t[0])];
      const Eigen::Vector3d& b = world[static_cast<std::size_t>(t[1])];
      const Eigen::Vector3d& c = world[static_cast<std::size_t>(t[2])];
      const double w0 = 0.5 * (u(rng) + 1.0), w1 = 0.5 * (u(rng) + 1.0) * (1.0 - w0);
      Eigen::Vector3d p;
      switch (k % 5) {
        case 0: p = a + rnd(1e-6); break;                                // at a vertex
        case 1: p = a + w0 * (b - a) + rnd(1e-3); break;                 // near an edge
        case 2: p = a + w0 * (b - a) + w1 * (c - a) + rnd(2.0); break;   // near a face
        case 3: p = a + w0 * (b - a) + w1 * (c - a) + rnd(30.0); break;  // within a few triangles
        default: p = pose * Eigen::Vector3d::Zero() + rnd(400.0); break; // anywhere about it
      }
      double brute = std::numeric_limits<double>::infinity();
      for (const auto& s : mesh.triangles)
        brute = std::min(brute, closestSq(world[static_cast<std::size_t>(s[0])], world[static_cast<std::size_t>(s[1])],
                                          world[static_cast<std::size_t>(s[2])], p));
      brute = std::sqrt(brute);
      double d = -1.0;
      ASSERT_TRUE(tree.distance(p, std::numeric_limits<double>::infinity(), &d)) << "point " << k;
      ASSERT_NEAR(d, brute, 1e-9 * (1.0 + brute)) << "point " << k << " of a mesh of " << mesh.triangles.size();
      // Below a limit a little above the distance it is found; with one a little below it, not.
      double e = -1.0;
      EXPECT_TRUE(tree.distance(p, brute * (1.0 + 1e-6) + 1e-6, &e)) << "point " << k;
      EXPECT_NEAR(e, brute, 1e-9 * (1.0 + brute));
      if (brute > 1e-5) {
        EXPECT_FALSE(tree.distance(p, brute * (1.0 - 1e-6) - 1e-9, &e)) << "point " << k;
      }
    }
  }
}

TEST(CheckerFactory, BuildsByNameAndRejectsTheRest) {
  const BodyModel body(Robot::prototype());
  const Scene def = Scene::defaultScene();
  EXPECT_EQ(makeChecker("annulus", def, body)->name(), "annulus");
  EXPECT_EQ(makeChecker("fcl", def, body)->name(), "fcl");
  EXPECT_THROW(makeChecker("ode", def, body), std::invalid_argument);
  try {
    makeChecker("annulus", Scene{}, body);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs a scene with a cavity"), std::string::npos) << e.what();
  }
  EXPECT_EQ(makeChecker("fcl", Scene{}, body)->clearance(kEx1Start), std::numeric_limits<double>::infinity());
  EXPECT_EQ(defaultCheckerName(def), "annulus");
  EXPECT_EQ(defaultCheckerName(insulatorScene()), "sdf");
  EXPECT_EQ(defaultCheckerName(Scene{}), "fcl");
}
