// The distance-field checker against the exact FCL checker: lower bound, 1-Lipschitz,
// isValid, caches, bad input, planning with dense FCL re-checks.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include "support/alloc_counter.hpp"
#include "ccplan/collision/make_checker.hpp"
#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "ccplan/planning/ompl/setup.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/planning/planner.hpp"
#include "support/ompl_paths.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

/** A fresh cache directory per test (removed at the end). */
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("ccplan_sdf_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

template <class Dir>
SdfOptions options(const Dir& dir, double cell = 3.0) {
  SdfOptions o;
  o.cell = cell;
  o.cacheDir = dir.path.string();
  return o;
}

/** The cache directory of the insulator scene's default grid, shared by the tests that only
 *  read it. CTest runs every test in its own process, so the directory lies in the build tree
 *  (not per process): the first test builds the grid, the others load it. The CTest fixture
 *  sdf_shared_cache empties it before each run, so a run never reads a grid an older build
 *  wrote. The cache's own behaviour is tested with fresh directories below. */
struct SharedDir {
  std::filesystem::path path = std::filesystem::path(CCPLAN_BINARY_DIR) / "tests" / "sdf_shared_cache";
};
const SharedDir& sharedDir() {
  static const SharedDir dir;
  return dir;
}

const Scene& insulators() {
  static const Scene s = loadScene(test::sourcePath("scenes/gis550_insulators.json"));
  return s;
}

/** The paper's Example 1, planned with a ready checker (the insulator scene's, here). */
PlanProblem example1With(const CheckerPtr& checker) {
  PlanProblem p;
  p.start = test::example1Start();
  p.goal = test::example1Goal();
  p.checker = checker;
  return p;
}

Eigen::VectorXd randomConfig(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(4);
  q << 2.0943 * u(rng), kTwoPi * u(rng), 2.0943 * u(rng), kTwoPi * u(rng);
  return q;
}

Obstacle primitive(Obstacle::Type type, const Eigen::Vector3d& at, double size, const Eigen::Vector3d& rpy) {
  Obstacle o;
  o.type = type;
  o.size = Eigen::Vector3d(size, 0.7 * size, 1.3 * size);
  o.radius = 0.4 * size;
  o.length = 1.5 * size;
  o.pose.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  o.pose.translation() = at;
  return o;
}

/** A random scene: the default cavity and 3-6 obstacles (box, cylinder, sphere, capsule and
 *  the repository's meshes) placed in the annulus within the robot's reach. */
Scene randomScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s = Scene::defaultScene();
  s.source = "random";
  const int count = 3 + static_cast<int>(4 * u(rng));
  for (int i = 0; i < count; ++i) {
    const double angle = kTwoPi * u(rng), radius = 90.0 + 130.0 * u(rng);
    const Eigen::Vector3d at(-150.0 + radius * std::cos(angle), radius * std::sin(angle), -50.0 + 320.0 * u(rng));
    const Eigen::Vector3d rpy(kTwoPi * u(rng), kTwoPi * u(rng), kTwoPi * u(rng));
    const int kind = static_cast<int>(6 * u(rng));
    if (kind < 4) {
      s.obstacles.push_back(primitive(static_cast<Obstacle::Type>(kind), at, 15.0 + 30.0 * u(rng), rpy));
    } else {
      Obstacle m;
      m.type = Obstacle::Type::Mesh;
      m.meshFile = test::sourcePath(kind == 4 ? "scenes/meshes/post.stl" : "scenes/meshes/basin_segment.obj");
      m.scale = 0.3 + 0.4 * u(rng);
      m.mesh = loadMesh(m.meshFile, m.scale);
      m.pose.linear() = Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      m.pose.translation() = at;
      s.obstacles.push_back(m);
    }
  }
  return s;
}

/** The exact clearance of the model: FCL's, whose shell polygon lies up to its representation
 *  error inside the circle (the sdf checker's shell is the exact circle). */
double exactClearance(const FclChecker& fcl, const Eigen::VectorXd& q) {
  return fcl.clearance(q) + fcl.representationError();
}

/** The value clearance(q) must have: the least of the annulus test's exact cavity clearance
 *  and every sphere's obstacle term G, each computed on its own at the centres of
 *  forEachPoint (body.centres, left in `centres`); the checker's centres come from
 *  BackboneGrid::points and the cavity term's from the annulus test's own kernel, all equal to
 *  rounding. nearContact, if given, counts the terms within the exact margin. */
double minimumOfTerms(const SdfChecker& sdf, const AnnulusChecker& cavity, const BodyModel& body,
                      const Eigen::VectorXd& q, Eigen::Matrix3Xd& centres, int* nearContact = nullptr) {
  body.centres(q, centres);
  double expected = cavity.clearance(q);
  for (Eigen::Index k = 0; k < centres.cols(); ++k) {
    const double g = sdf.sphereObstacleClearance(centres.col(k));
    if (nearContact && g < SdfChecker::kExactMargin) ++*nearContact;
    expected = std::min(expected, g);
  }
  return expected;
}

}  // namespace

TEST(Sdf, NeverAboveTheExactClearanceInTheInsulatorScene) {
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const FclChecker fcl(body, insulators());
  std::mt19937 rng(1401);
  const int n = test::randomCount(3000);
  int near = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd q = randomConfig(rng);
    const double exact = exactClearance(fcl, q), c = sdf.clearance(q);
    ASSERT_LE(c, exact + 1e-9) << "q " << q.transpose();
    if (std::abs(fcl.clearance(q)) < 10.0) ++near;
    // isValid is exact away from the FCL polygon's sagitta.
    if (std::abs(fcl.clearance(q)) > fcl.representationError() + 1e-6) {
      ASSERT_EQ(sdf.isValid(q), fcl.isValid(q)) << "q " << q.transpose();
    }
    ASSERT_EQ(sdf.isValid(q), c >= 0.0) << "q " << q.transpose();
  }
  EXPECT_GT(near, n / 20);  // the sample reaches the surfaces
}

// clearance() prunes spheres by block bounds and defers exact queries; whatever it skips,
// its value must be the minimum of its terms, each computed on its own: the annulus test's
// exact cavity clearance and every sphere's obstacle term G.
TEST(Sdf, ClearanceIsTheMinimumOfItsTerms) {
  // The default body (34 spheres: the centres pass, four at a time) and a body of more spheres
  // than the checker's stack buffers (SdfChecker::kMaxCentres: sphere by sphere); isValid must
  // agree with the clearance's sign on both paths.
  for (const double spacing : {BodyModel::kDefaultSpacing, 0.5}) {
    const BodyModel body(Robot::prototype(), spacing);
    ASSERT_EQ(spacing < 1.0, body.numSpheres() > SdfChecker::kMaxCentres) << body.numSpheres();
    const SdfChecker sdf(body, insulators(), options(sharedDir()));
    const AnnulusChecker cavity(body, *insulators().cavity);
    std::mt19937 rng(1402);
    const int n = spacing < 1.0 ? std::max(1, test::randomCount(3000) / 10) : test::randomCount(3000);
    Eigen::Matrix3Xd centres(3, static_cast<Eigen::Index>(body.numSpheres()));
    int nearContact = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd q = randomConfig(rng);
      const double expected = minimumOfTerms(sdf, cavity, body, q, centres, &nearContact);
      const double got = sdf.clearance(q);
      ASSERT_NEAR(got, expected, 1e-9) << "q " << q.transpose() << " spacing " << spacing;
      ASSERT_EQ(sdf.isValid(q), got >= 0.0) << "q " << q.transpose() << " clearance " << got << " spacing " << spacing;
    }
    EXPECT_GT(nearContact, n / 20);  // the exact queries are exercised
  }
}

// The block table has a border of -inf blocks and no bounds test: a centre outside the grid
// or on its far faces must fall to the exact path, never to a block or a sample of another
// place. A grid much smaller than the robot's reach (one small obstacle, the narrowest band)
// puts centres inside, outside and in the border blocks of most configurations.
TEST(Sdf, ClearanceIsTheMinimumOfItsTermsAroundASmallGrid) {
  Scene scene = Scene::defaultScene();
  scene.source = "small grid";
  scene.obstacles.push_back(primitive(Obstacle::Type::Sphere, Eigen::Vector3d(30.0, 20.0, 230.0), 50.0,
                                      Eigen::Vector3d::Zero()));
  const TempDir dir;
  SdfOptions o = options(dir);
  o.band = 4.0 * o.cell;
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, scene, o);
  const AnnulusChecker cavity(body, *scene.cavity);
  const DistanceGrid& grid = *sdf.grid();
  for (const int n : {grid.nx(), grid.ny(), grid.nz()}) ASSERT_EQ((n - 1) % DistanceGrid::kBlock, 0) << n;
  const Eigen::Array3d last(grid.nx() - 1, grid.ny() - 1, grid.nz() - 1);
  std::mt19937 rng(1403);
  const int n = test::randomCount(3000);
  Eigen::Matrix3Xd centres(3, static_cast<Eigen::Index>(body.numSpheres()));
  int inside = 0, outside = 0, farBlock = 0, mixed = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd q = randomConfig(rng);
    const double expected = minimumOfTerms(sdf, cavity, body, q, centres);
    int in = 0;
    for (Eigen::Index k = 0; k < centres.cols(); ++k) {
      const Eigen::Array3d u = (centres.col(k) - grid.origin()).array() / grid.cell();
      if ((u >= 0.0).all() && (u <= last).all()) {
        ++in;
        // In the last block of an axis: next to the border blocks the far faces read.
        if ((u > last - DistanceGrid::kBlock).any()) ++farBlock;
      } else {
        ++outside;
      }
    }
    inside += in;
    if (in > 0 && in < centres.cols()) ++mixed;
    const double got = sdf.clearance(q);
    ASSERT_NEAR(got, expected, 1e-9) << "q " << q.transpose();
    ASSERT_EQ(sdf.isValid(q), got >= 0.0) << "q " << q.transpose() << " clearance " << got;
  }
  EXPECT_GT(mixed, n / 10) << "configurations with centres both inside and outside the grid";
  EXPECT_GT(farBlock, n / 10) << "centres in the grid's last blocks";
  EXPECT_GT(inside, n / 2) << "outside " << outside;
}

TEST(Sdf, NeverAboveTheExactClearanceNearEverySurfaceKind) {
  // One obstacle of each kind in front of the robot, configurations kept only when some
  // sphere is within 8 mm of contact (by FCL), grid cells of 2, 3 and 5 mm.
  const BodyModel body(Robot::prototype());
  for (int kind = 0; kind < 5; ++kind) {
    Scene s = Scene::defaultScene();
    if (kind < 4) {
      s.obstacles.push_back(primitive(static_cast<Obstacle::Type>(kind), Eigen::Vector3d(-20.0, 60.0, 200.0), 40.0,
                                      Eigen::Vector3d(0.3, 0.5, 0.7)));
    } else {
      Obstacle m;
      m.type = Obstacle::Type::Mesh;
      m.meshFile = test::sourcePath("scenes/meshes/post.stl");
      m.mesh = loadMesh(m.meshFile, 1.0);
      m.pose.translation() = Eigen::Vector3d(-60.0, 120.0, 60.0);
      s.obstacles.push_back(m);
    }
    const FclChecker fcl(body, s);
    for (double cell : {2.0, 3.0, 5.0}) {
      TempDir dir;
      const SdfChecker sdf(body, s, options(dir, cell));
      std::mt19937 rng(77 + kind);
      int kept = 0, tries = 0;
      const int want = test::randomCount(150);
      while (kept < want && tries < 400 * want) {
        ++tries;
        const Eigen::VectorXd q = randomConfig(rng);
        const Contact c = fcl.closest(q);
        if (std::abs(c.clearance) > 8.0 || c.obstacle == "shell" || c.obstacle == "conductor") continue;
        ++kept;
        ASSERT_LE(sdf.clearance(q), exactClearance(fcl, q) + 1e-9) << "kind " << kind << " cell " << cell;
        ASSERT_EQ(sdf.isValid(q), fcl.isValid(q)) << "kind " << kind << " cell " << cell << " q " << q.transpose();
      }
      EXPECT_EQ(kept, want) << "kind " << kind;
    }
  }
}

TEST(Sdf, SphereTermBelowTheExactDistanceAtCellNodesEdgesAndFaces) {
  // Points snapped to grid nodes, edge midpoints and face centres around every obstacle of
  // the insulator scene: where interpolation is exact or worst.
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const ObstacleDistance exact(insulators());
  const DistanceGrid& g = *sdf.grid();
  const double r = body.sphereRadius() + insulators().cavity->dangerThreshold;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::AlignedBox3d& b = exact.bounds();
  const int n = test::randomCount(20000);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d x = b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    x.array() += (Eigen::Array3d(u(rng), u(rng), u(rng)) - 0.5) * 60.0;
    for (int k = 0; k < 3; ++k) {
      const double cellPos = std::round((x[k] - g.origin()[k]) / g.cell());
      const int snap = static_cast<int>(4 * u(rng));  // node, half cell, a hair off, free
      if (snap == 0) x[k] = g.origin()[k] + cellPos * g.cell();
      if (snap == 1) x[k] = g.origin()[k] + (cellPos + 0.5) * g.cell();
      if (snap == 2) x[k] = g.origin()[k] + cellPos * g.cell() + 1e-9;
    }
    const double t = exact.distance(x, 1e9) - r;
    ASSERT_LE(sdf.sphereObstacleClearance(x), t + 1e-9) << x.transpose();
  }
}

TEST(Sdf, SphereTermIsOneLipschitz) {
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const ObstacleDistance exact(insulators());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::AlignedBox3d& b = exact.bounds();
  const int n = test::randomCount(50000);
  const double reach = Robot::prototype().totalLength();
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x =
        b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const double len = std::pow(10.0, -3.0 + 4.0 * u(rng));  // 1 um .. 10 mm
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const Eigen::Vector3d y = x + len * dir;
    // The contract covers the centres a sphere can reach: within the robot's length of the base.
    if (std::max(x.norm(), y.norm()) > reach) continue;
    const double gx = sdf.sphereObstacleClearance(x), gy = sdf.sphereObstacleClearance(y);
    worst = std::max(worst, std::abs(gx - gy) / len);
    ASSERT_LE(std::abs(gx - gy), len * (1.0 + 1e-9) + 1e-9) << x.transpose() << " -> " << y.transpose();
  }
  EXPECT_GT(worst, 0.5);  // the pairs do see the slope
}

TEST(Sdf, LevelSlopeBoundsTheInterpolantsGradient) {
  // An independent trilinear interpolant of the stored samples, differentiated by central
  // differences inside random cells: its gradient never exceeds the slope bound of its level.
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const DistanceGrid& g = *sdf.grid();
  auto interp = [&](int i, int j, int k, const Eigen::Vector3d& t) {
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
      const int a = c & 1, b = (c >> 1) & 1, e = (c >> 2) & 1;
      v += (a ? t.x() : 1 - t.x()) * (b ? t.y() : 1 - t.y()) * (e ? t.z() : 1 - t.z()) * g.at(i + a, j + b, k + e);
    }
    return v;
  };
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // A fixed count, not scaled: the closing checks assert what the sample contains (a cell
  // whose gradient comes within 20 % of its level's bound), and 1e5 lookups take milliseconds.
  const int n = 100000;
  double worst = 0.0, steepest = 0.0;
  for (int s = 0; s < n; ++s) {
    const int i = static_cast<int>(u(rng) * (g.nx() - 1)), j = static_cast<int>(u(rng) * (g.ny() - 1)),
              k = static_cast<int>(u(rng) * (g.nz() - 1));
    const Eigen::Vector3d t(0.01 + 0.98 * u(rng), 0.01 + 0.98 * u(rng), 0.01 + 0.98 * u(rng));
    Eigen::Vector3d grad;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = 1e-4 * Eigen::Vector3d::Unit(a);
      grad[a] = (interp(i, j, k, t + e) - interp(i, j, k, t - e)) / (2e-4 * g.cell());
    }
    const double level = interp(i, j, k, t);
    const auto bin = static_cast<std::size_t>((level - g.levelLo()) / g.levelWidth());
    ASSERT_LT(bin, g.levelSlope().size());
    ASSERT_LE(grad.norm(), g.levelSlope()[bin] * (1.0 + 1e-6) + 1e-9) << "cell " << i << " " << j << " " << k;
    worst = std::max(worst, grad.norm() / std::max(g.levelSlope()[bin], 1e-12));
    steepest = std::max(steepest, grad.norm());
  }
  EXPECT_GT(worst, 0.8);      // the bound is not loose everywhere
  EXPECT_GT(steepest, 0.99);  // the samples do have unit slopes
  // Exact samples of a 1-Lipschitz function: no level's bound exceeds sqrt(3) (plus rounding).
  for (double l : g.levelSlope()) EXPECT_LE(l, std::sqrt(3.0) * (1.0 + 1e-5));
  EXPECT_GE(sdf.lipschitz(), 1.0);
  EXPECT_LT(sdf.lipschitz(), std::sqrt(3.0));
}

TEST(Sdf, ExactWithinTheMarginOfContactAndFreeAsTheExactTest) {
  // Within m of contact a sphere's value is its exact clearance; everywhere it is at least
  // min(t, m), so "free" (clearance >= the motion floor, <= m) means the same as by FCL.
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const ObstacleDistance exact(insulators());
  const double r = body.sphereRadius() + insulators().cavity->dangerThreshold;
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::AlignedBox3d& b = exact.bounds();
  const double reach = Robot::prototype().totalLength();
  int within = 0;
  const int n = test::randomCount(40000);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x = b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (x.norm() > reach) continue;
    const double t = exact.distance(x, 1e9) - r, g = sdf.sphereObstacleClearance(x);
    ASSERT_LE(g, t + 1e-9);
    const double m = SdfChecker::kExactMargin;
    ASSERT_GE(g, std::min(t, m) - 1e-9) << x.transpose();
    if (t <= m) {
      ++within;
      ASSERT_NEAR(g, t, 1e-9) << x.transpose();
    }
  }
  EXPECT_GT(within, n / 400);
  const FclChecker fcl(body, insulators());
  const int m = test::randomCount(3000);
  for (int i = 0; i < m; ++i) {
    const Eigen::VectorXd q = randomConfig(rng);
    const double c = fcl.clearance(q);
    if (std::abs(c - 0.1) <= fcl.representationError() + 1e-6) continue;  // the FCL polygon's sagitta
    ASSERT_EQ(isFree(sdf, q), isFree(fcl, q)) << "q " << q.transpose();
  }
}

TEST(Sdf, NearContactValueIsTheDefinitionsWhetherOrNotItQueries) {
  // Below the margin, G = min(t, 2 m - phi(I)) (docs/sdf.md, step 4). The checker skips the
  // exact query where I - e(x) - r, with e(x) the interpolation error at x's own place in its
  // cell, already reaches 2 m - phi; the value must stay the definition's. Points at random and
  // near grid nodes (where e(x) is smallest), against the exact distance.
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  const ObstacleDistance exact(insulators());
  const DistanceGrid& g = *sdf.grid();
  const double r = body.sphereRadius() + insulators().cavity->dangerThreshold;
  const double m = SdfChecker::kExactMargin;
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::AlignedBox3d& b = exact.bounds();
  const double reach = Robot::prototype().totalLength();
  int nearZone = 0, capped = 0;
  const int n = test::randomCount(100000);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d x = b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (i % 2 == 1) {  // a node, moved by up to a tenth of a cell
      const Eigen::Vector3d node = ((x - g.origin()) / g.cell()).array().round().matrix() * g.cell() + g.origin();
      x = node + 0.1 * g.cell() * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    }
    if (x.norm() > reach) continue;
    const double f = sdf.rescaledLevel(x);
    if (!(f < m)) continue;  // outside the grid, or G = phi there
    ++nearZone;
    const double t = exact.distance(x, 1e9) - r, cap = 2.0 * m - f;
    if (t > cap + 1e-6) ++capped;
    ASSERT_NEAR(sdf.sphereObstacleClearance(x), std::min(t, cap), 1e-9) << x.transpose();
  }
  EXPECT_GT(nearZone, n / 100);
  EXPECT_GT(capped, nearZone / 20);  // the zone where a query may be skipped is exercised
}

TEST(Sdf, ClearanceIsOneLipschitzInTheCentres) {
  // Pairs of nearby configurations: |c(a) - c(b)| <= the largest centre displacement.
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::Matrix3Xd pa(3, static_cast<Eigen::Index>(body.numSpheres())), pb = pa;
  const int n = test::randomCount(5000);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd a = randomConfig(rng);
    Eigen::VectorXd b = a;
    for (Eigen::Index k = 0; k < 4; ++k) b[k] += 0.01 * nd(rng);
    b[0] = std::clamp(b[0], 0.0, 2.0943);
    b[2] = std::clamp(b[2], 0.0, 2.0943);
    b[1] = wrapAngle(b[1]);
    b[3] = wrapAngle(b[3]);
    body.centres(a, pa);
    body.centres(b, pb);
    const double move = (pa - pb).colwise().norm().maxCoeff();
    ASSERT_LE(std::abs(sdf.clearance(a) - sdf.clearance(b)), move * (1.0 + 1e-9) + 1e-9);
  }
}

TEST(Sdf, RandomScenesLowerBoundAndIsValid) {
  const BodyModel body(Robot::prototype());
  std::mt19937 rng(2024);
  const int scenes = test::randomCount(6);
  for (int s = 0; s < scenes; ++s) {
    const Scene scene = randomScene(rng);
    TempDir dir;
    const SdfChecker sdf(body, scene, options(dir, 4.0));
    const FclChecker fcl(body, scene);
    for (int i = 0; i < test::randomCount(400); ++i) {
      const Eigen::VectorXd q = randomConfig(rng);
      ASSERT_LE(sdf.clearance(q), exactClearance(fcl, q) + 1e-9) << "scene " << s;
      if (std::abs(fcl.clearance(q)) > fcl.representationError() + 1e-6) {
        ASSERT_EQ(sdf.isValid(q), fcl.isValid(q));
      }
    }
  }
}

TEST(Sdf, CacheIsReusedAndADamagedOrStaleFileIsRebuilt) {
  TempDir dir;
  const BodyModel body(Robot::prototype());
  const SdfOptions o = options(dir, 6.0);
  std::string file;
  std::vector<float> reference;
  {
    const SdfChecker a(body, insulators(), o);
    EXPECT_EQ(a.gridInfo().source, "built");
    file = a.gridInfo().file;
    ASSERT_TRUE(std::filesystem::exists(file));
    reference.assign(a.grid()->data(), a.grid()->data() + a.grid()->numNodes());
    const SdfChecker shared(body, insulators(), o);
    EXPECT_EQ(shared.gridInfo().source, "memory");
    EXPECT_EQ(shared.grid(), a.grid());
  }
  auto check = [&](const std::string& expectSource, const std::string& noteHas) {
    const SdfChecker c(body, insulators(), o);
    EXPECT_EQ(c.gridInfo().source, expectSource) << c.gridInfo().cacheNote;
    if (!noteHas.empty()) {
      EXPECT_NE(c.gridInfo().cacheNote.find(noteHas), std::string::npos) << noteHas << ": " << c.gridInfo().cacheNote;
    }
    ASSERT_EQ(c.grid()->numNodes(), reference.size());
    EXPECT_TRUE(std::equal(reference.begin(), reference.end(), c.grid()->data()));
  };
  check("disk", "");
  const auto size = std::filesystem::file_size(file);
  {  // a flipped payload byte
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    char c = 0;
    f.read(&c, 1);
    f.seekp(static_cast<std::streamoff>(size / 2));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  check("built", "checksum");
  check("disk", "");
  {  // a damaged size field (the x node count, after magic, version, key, origin, cell, band
     // and the largest sample): refused before anything of that size is allocated
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8 + 4 + 16 + 24 + 8 + 8 + 8);
    const std::int32_t huge = 4001;  // 4000 cells: whole blocks, so only the size check refuses it
    f.write(reinterpret_cast<const char*>(&huge), 4);
  }
  check("built", "truncated payload");
  {  // an x node count that is not whole blocks (the checker's block table relies on them)
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8 + 4 + 16 + 24 + 8 + 8 + 8);
    const std::int32_t partial = 4000;
    f.write(reinterpret_cast<const char*>(&partial), 4);
  }
  check("built", "bad grid size");
  std::filesystem::resize_file(file, size - 7);
  check("built", "truncated");
  std::filesystem::resize_file(file, 20);
  check("built", "truncated header");
  {  // another scene's grid under this name: its key does not match
    Scene other = insulators();
    other.obstacles.pop_back();
    const SdfChecker c(body, other, o);
    std::filesystem::copy_file(c.gridInfo().file, file, std::filesystem::copy_options::overwrite_existing);
  }
  check("built", "key mismatch");
  {  // garbage
    std::ofstream f(file, std::ios::binary | std::ios::trunc);
    for (int i = 0; i < 20; ++i) f << "not a grid at all, just text long enough to fill a header; ";
  }
  check("built", "not a ccplan");
}

TEST(Sdf, KeyFollowsContentAndSettings) {
  TempDir dir;
  const BodyModel body(Robot::prototype());
  const SdfChecker a(body, insulators(), options(dir, 6.0));
  Scene moved = insulators();
  moved.obstacles[3].pose.translation().x() += 0.5;
  const SdfChecker b(body, moved, options(dir, 6.0));
  EXPECT_NE(a.grid()->key(), b.grid()->key());
  Scene scaled = insulators();
  scaled.obstacles[0].mesh = loadMesh(scaled.obstacles[0].meshFile, 1.01);  // the mesh's content
  const SdfChecker c(body, scaled, options(dir, 6.0));
  EXPECT_NE(a.grid()->key(), c.grid()->key());
  const SdfChecker d(body, insulators(), options(dir, 5.0));
  EXPECT_NE(a.grid()->key(), d.grid()->key());
}

TEST(Sdf, BuildIsDeterministicAcrossThreadCounts) {
  TempDir d1, d2;
  const BodyModel body(Robot::prototype());
  SdfOptions o1 = options(d1, 7.0), o2 = options(d2, 7.0);
  o1.threads = 1;
  o1.diskCache = o2.diskCache = false;
  std::vector<float> one;
  {
    const SdfChecker a(body, insulators(), o1);
    one.assign(a.grid()->data(), a.grid()->data() + a.grid()->numNodes());
  }
  o2.threads = 2;
  const SdfChecker b(body, insulators(), o2);
  EXPECT_EQ(b.gridInfo().source, "built");
  ASSERT_EQ(b.grid()->numNodes(), one.size());
  EXPECT_TRUE(std::equal(one.begin(), one.end(), b.grid()->data()));
}

TEST(Sdf, BadInputIsRejected) {
  const BodyModel body(Robot::prototype());
  TempDir dir;
  SdfOptions o = options(dir);
  o.cell = 0.0;
  EXPECT_THROW(SdfChecker(body, insulators(), o), std::invalid_argument);
  o.cell = std::nan("");
  EXPECT_THROW(SdfChecker(body, insulators(), o), std::invalid_argument);
  o = options(dir);
  o.band = 1.0;
  EXPECT_THROW(SdfChecker(body, insulators(), o), std::invalid_argument);
  EXPECT_THROW(makeChecker("sdf:abc", insulators(), body), std::invalid_argument);
  EXPECT_THROW(makeChecker("sdf:0", insulators(), body), std::invalid_argument);
  EXPECT_EQ(sdfOptionsFromName("sdf:2.5").cell, 2.5);
  Scene bad = insulators();
  bad.obstacles[1].radius = -1.0;
  EXPECT_THROW(SdfChecker(body, bad, options(dir)), std::invalid_argument);
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  EXPECT_FALSE(sdf.isValid(Eigen::Vector4d(NAN, 0, 0, 0)));
  EXPECT_EQ(sdf.clearance(Eigen::Vector4d(3.0, 0, 0, 0)), -std::numeric_limits<double>::infinity());
}

TEST(Sdf, ScenesWithoutObstaclesOrCavity) {
  const BodyModel body(Robot::prototype());
  TempDir dir;
  const SdfChecker empty(body, Scene::defaultScene(), options(dir));
  const AnnulusChecker annulus(body, *Scene::defaultScene().cavity);
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = randomConfig(rng);
    EXPECT_NEAR(empty.clearance(q), annulus.clearance(q), 1e-9);
    EXPECT_EQ(empty.isValid(q), annulus.isValid(q));
  }
  Scene open = insulators();
  open.cavity.reset();
  const SdfChecker noCavity(body, open, options(dir));
  const FclChecker fcl(body, open);
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = randomConfig(rng);
    ASSERT_LE(noCavity.clearance(q), fcl.clearance(q) + 1e-9);
    ASSERT_EQ(noCavity.isValid(q), fcl.isValid(q));
  }
}

TEST(Sdf, HotPathDoesNotAllocate) {
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  std::mt19937 rng(4);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 200; ++i) qs.push_back(randomConfig(rng));
  double acc = 0.0;
  gAllocations = 0;
  gCounting = true;
  for (const Eigen::VectorXd& q : qs) acc += sdf.clearance(q) + (sdf.isValid(q) ? 1.0 : 0.0);
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0);
  EXPECT_TRUE(std::isfinite(acc) || std::isinf(acc));
}

TEST(Sdf, BatchMatchesSingleCalls) {
  const BodyModel body(Robot::prototype());
  const SdfChecker sdf(body, insulators(), options(sharedDir()));
  std::mt19937 rng(6);
  Eigen::MatrixXd qs(4, 2000);
  for (Eigen::Index i = 0; i < qs.cols(); ++i) qs.col(i) = randomConfig(rng);
  Eigen::VectorXd c(qs.cols());
  Eigen::Matrix<bool, Eigen::Dynamic, 1> v(qs.cols());
  sdf.clearanceBatch(qs, c, 2);
  sdf.isValidBatch(qs, v, 2);
  for (Eigen::Index i = 0; i < qs.cols(); ++i) {
    ASSERT_EQ(c[i], sdf.clearance(qs.col(i)));
    ASSERT_EQ(v[i], sdf.isValid(qs.col(i)));
  }
}

TEST(Sdf, Example1InTheInsulatorSceneIsSafeByTheDenseFclRecheck) {
  const BodyModel body(Robot::prototype());
  auto sdf = std::make_shared<SdfChecker>(body, insulators(), options(sharedDir()));
  const FclChecker fcl(body, insulators());
  const PlanProblem p = example1With(sdf);
  const int seeds = test::randomCount(100);
  int solved = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    PlanOptions o;
    o.seed = static_cast<std::uint32_t>(seed);
    const PlanResult r = plan(p, o);
    if (!r.solved()) continue;
    ++solved;
    ASSERT_TRUE(test::densePathFree(fcl, r.path)) << "seed " << seed;
  }
  EXPECT_EQ(solved, seeds);
}

TEST(Sdf, LazyEdgesOnThePathAreCertifiedAndRefutedOnesCut) {
  // IRRT-Connect's lazy edges (the default): an edge passes its end and eighths by isValid
  // and is certified only on a path joining the trees. In the insulator scene some fail
  // then and are cut; every returned path is still free by FCL's dense re-check, and the
  // search with lazy edges off is certified the same way.
  const BodyModel body(Robot::prototype());
  auto sdf = std::make_shared<SdfChecker>(body, insulators(), options(sharedDir()));
  const FclChecker fcl(body, insulators());
  const PlanProblem p = example1With(sdf);
  const int seeds = test::randomCount(20);
  std::size_t refuted = 0;
  for (const bool lazy : {true, false}) {
    for (int seed = 0; seed < seeds; ++seed) {
      PlanOptions o;
      o.seed = static_cast<std::uint32_t>(seed);
      o.irrt.lazy = lazy;
      auto setup = ompl_setup::makeSimpleSetup(p, o);
      ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION) << "seed " << seed;
      const auto* irrt = dynamic_cast<const IRRTConnect*>(setup->getPlanner().get());
      ASSERT_NE(irrt, nullptr);
      if (!lazy) {
        EXPECT_EQ(irrt->stats().refutedEdges, 0u);
      }
      refuted += irrt->stats().refutedEdges;
      ASSERT_TRUE(test::densePathFree(fcl, test::solutionWaypoints(*setup))) << "seed " << seed << " lazy " << lazy;
    }
  }
  std::printf("%zu edges refuted in %d lazy plans\n", refuted, seeds);
  EXPECT_GT(refuted, 0u);  // the cut is exercised
}

TEST(Sdf, PlannersClearanceCacheLeavesThePathsAsTheyAre) {
  // The Planner's cache of clearances (sdf gives none from isValid) against the SimpleSetup of
  // the same problem, which has none: the same waypoints, bit for bit.
  const BodyModel body(Robot::prototype());
  auto sdf = std::make_shared<SdfChecker>(body, insulators(), options(sharedDir()));
  const PlanProblem p = example1With(sdf);
  Planner planner(sdf);
  for (std::uint32_t seed = 0; seed < 3; ++seed) {
    const PlanResult r = planner.solve(p.start, *p.goal, seed);
    ASSERT_TRUE(r.solved()) << r.message;
    PlanOptions o;
    o.seed = seed;
    auto setup = ompl_setup::makeSimpleSetup(p, o);
    ASSERT_EQ(setup->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
    const std::vector<Eigen::VectorXd> path = test::solutionWaypoints(*setup);
    ASSERT_EQ(path.size(), r.path.size()) << "seed " << seed;
    for (std::size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(path[i], r.path[i]) << "seed " << seed;
  }
}

TEST(Sdf, RandomProblemsInRandomScenesAreSafeByTheDenseFclRecheck) {
  const BodyModel body(Robot::prototype());
  std::mt19937 rng(31);
  const int scenes = test::randomCount(8);
  int solved = 0;
  for (int s = 0; s < scenes; ++s) {
    const Scene scene = randomScene(rng);
    TempDir dir;
    auto sdf = std::make_shared<SdfChecker>(body, scene, options(dir, 4.0));
    const FclChecker fcl(body, scene);
    for (int k = 0; k < 5; ++k) {
      PlanProblem p;
      p.checker = sdf;
      auto freeConfig = [&]() -> std::optional<Eigen::VectorXd> {
        for (int t = 0; t < 2000; ++t) {
          Eigen::VectorXd q = randomConfig(rng);
          if (sdf->isValid(q)) return q;
        }
        return std::nullopt;  // an obstacle over the base blocks every configuration
      };
      const auto start = freeConfig(), goal = freeConfig();
      if (!start || !goal) break;
      p.start = *start;
      p.goal = *goal;
      PlanOptions o;
      o.seed = static_cast<std::uint32_t>(k);
      o.timeLimit = 0.5;
      const PlanResult r = plan(p, o);
      if (!r.solved()) continue;
      ++solved;
      ASSERT_TRUE(test::densePathFree(fcl, r.path)) << "scene " << s << " problem " << k;
    }
  }
  EXPECT_GT(solved, scenes);  // most random problems have a path
}
