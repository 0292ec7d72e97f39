// The benchmarks' dense path re-check (bench/bench_util.hpp) along both interpolations: the
// shorter arc in phi that ccplan's motions take, and the plain linear interpolation of the
// four numbers that OMPL's RealVectorStateSpace takes. Truth: a brute-force scan of the same
// motion at a far finer step than the re-check's.
#include <gtest/gtest.h>

#include "../bench/bench_util.hpp"

namespace {

using namespace ccplan;

/** First fraction at which the motion a + t d is invalid, scanning n + 1 equidistant samples;
 *  -1 when none is. */
double bruteFirstCollision(const Checker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& d, long n) {
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n);
    Eigen::VectorXd q = a + t * d;
    for (Eigen::Index i = 1; i < q.size(); i += 2) q[i] = wrapAngle(q[i]);
    if (!checker.isValid(q)) return t;
  }
  return -1.0;
}

TEST(DenseRecheck, LinearInterpolationTurnsTheLongWayAndIsCheckedThere) {
  const Scene scene = Scene::defaultScene();
  const CheckerPtr checker = bench::makeBenchChecker("annulus", scene);
  // Segment 1's bending plane turns from phi = 0.2 to phi = 6.1: the shorter arc passes phi = 0,
  // the linear interpolation passes phi = pi. Segment 2's fixed bend breaks the mirror symmetry
  // of the two ways round in the chamber. Find a configuration at which the first is free and
  // the second is not (a coarse scan picks, the fine one is the truth).
  const long coarse = 2000, fine = 200000;
  for (double theta2 : {0.5, 1.0, 1.5})
    for (double phi2 : {0.0, 0.5 * kPi, kPi, 1.5 * kPi})
      for (double theta = 0.2; theta <= 2.0; theta += 0.1) {
        Eigen::VectorXd a(4), b(4);
        a << theta, 0.2, theta2, phi2;
        b << theta, 6.1, theta2, phi2;
        Eigen::VectorXd shortD(4);
        motionDelta(a, b, shortD);
        const Eigen::VectorXd linearD = b - a;
        if (!checker->isValid(a) || !checker->isValid(b)) continue;
        if (bruteFirstCollision(*checker, a, shortD, coarse) >= 0.0 ||
            bruteFirstCollision(*checker, a, linearD, coarse) < 0.0)
          continue;
        const double shortTruth = bruteFirstCollision(*checker, a, shortD, fine);
        const double linearTruth = bruteFirstCollision(*checker, a, linearD, fine);
        if (shortTruth >= 0.0 || linearTruth < 0.0) continue;

        EXPECT_LT(bench::denseFirstCollision(*checker, a, b, 0.1, bench::Interpolation::ShorterArc), 0.0);
        const double linear = bench::denseFirstCollision(*checker, a, b, 0.1, bench::Interpolation::Linear);
        ASSERT_GE(linear, 0.0) << a.transpose();
        // The re-check samples every 0.1 mm of point motion; the scan is far finer: both find
        // the same first collision, within the re-check's step in t.
        const double step = 0.1 / pointSpeedBound(checker->robot(), a, linearD);
        EXPECT_NEAR(linear, linearTruth, step + 1.0 / static_cast<double>(fine)) << a.transpose();
        EXPECT_TRUE(bench::densePathFree(*checker, {a, b}, 0.1, bench::Interpolation::ShorterArc));
        EXPECT_FALSE(bench::densePathFree(*checker, {a, b}, 0.1, bench::Interpolation::Linear));
        return;
      }
  FAIL() << "no bend found whose shorter arc is free and whose linear interpolation collides";
}

}  // namespace
