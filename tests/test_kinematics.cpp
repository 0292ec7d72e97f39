// FK2, IK1/FK1, Jacobians and IK2 against the paper's numbers, finite differences and an
// independent high-precision series (docs/method.md, "Spaces and maps").
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <utility>
#include <vector>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/collision/body_model.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/collision/fcl_checker.hpp"
#include "ccplan/kinematics/ik.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::vec;
using test::randomConfig;

Robot threeSegmentRobot() {
  const double d = kPi / 180.0;
  return Robot({Segment{120, 10, 7.25, {0, 120 * d, 240 * d}},
                Segment{100, 8, 7.0, {40 * d, 160 * d, 280 * d}},
                Segment{80, 6, 6.5, {80 * d, 200 * d, 320 * d, 20 * d}}});
}

Robot oneSegmentRobot() { return Robot({Segment{150, 20, 7.25, {0.0, 2.0944, 4.18879}}}); }

}  // namespace

TEST(Kinematics, Example1StartMatchesMethodPose) {
  const Robot robot = Robot::prototype();
  const Pose6 p = poseVector(toolPose(robot, vec({kPi / 2, 3 * kPi / 4, 1.10, 5 * kPi / 4})));
  const double expected[6] = {-195.35, 109.28, 110.14, 1.885, -0.785, -1.571};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], expected[i], 0.05) << "axis " << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(p[i], expected[i], 1e-3) << "angle " << i;
}

TEST(Kinematics, RoundedExample1MatchesPaperPrint) {
  const Robot robot = Robot::prototype();
  const Pose6 p = poseVector(toolPose(robot, vec({1.57, 2.36, 1.10, 3.93})));
  const double paper[6] = {-195.35, 109.31, 110.14, 1.89, -0.78, -1.57};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], paper[i], 1.5) << "axis " << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(p[i], paper[i], 0.02) << "angle " << i;
  // The goal is the mirror image y -> -y (phi -> 2 pi - phi).
  const Pose6 g = poseVector(toolPose(robot, vec({1.57, 3.93, 1.10, 2.36})));
  EXPECT_NEAR(g[0], -195.35, 1.5);
  EXPECT_NEAR(g[1], -109.31, 1.5);
  EXPECT_NEAR(g[2], 110.14, 1.5);
}

TEST(Kinematics, StraightRobotIsALine) {
  const Robot robot = Robot::prototype();
  const Eigen::Isometry3d T = toolPose(robot, vec({0, 1.0, 0, 2.0}));
  EXPECT_NEAR((T.translation() - Eigen::Vector3d(0, 0, 304)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

// Independent reference for one arc: the Taylor series of (1-cos t)/t and sin t/t summed in
// long double until the terms vanish.
static void seriesArc(long double t, long double& f, long double& g) {
  long double term = t / 2.0L;  // t^(2k+1) / (2k+2)!
  f = 0.0L;
  for (int k = 0; k < 30; ++k) {
    f += term;
    term *= -t * t / ((2.0L * k + 3.0L) * (2.0L * k + 4.0L));
  }
  term = 1.0L;
  g = 0.0L;
  for (int k = 0; k < 30; ++k) {
    g += term;
    term *= -t * t / ((2.0L * k + 2.0L) * (2.0L * k + 3.0L));
  }
}

TEST(Kinematics, ExactNearStraight) {
  const double l = 173.0;
  const Eigen::Isometry3d straight = arcTransform(0.0, 0.7, l);
  EXPECT_NEAR((straight.translation() - Eigen::Vector3d(0, 0, l)).norm(), 0.0, 0.0);
  for (double t : {1e-12, 1e-9, 1e-6, 1e-4, 5e-3, 1e-2, 2e-2, 0.3}) {
    for (double phi : {0.0, 0.7, 4.0}) {
      const Eigen::Isometry3d T = arcTransform(t, phi, l);
      long double f, g;
      seriesArc(t, f, g);
      const Eigen::Vector3d ref(static_cast<double>(l * f * std::cos(static_cast<long double>(phi))),
                                static_cast<double>(l * f * std::sin(static_cast<long double>(phi))),
                                static_cast<double>(l * g));
      // Relative accuracy of the bend offset (x, y), not only of the total position.
      const double lateral = std::hypot(ref.x(), ref.y());
      EXPECT_NEAR(std::hypot(T.translation().x(), T.translation().y()), lateral, 1e-14 * lateral + 1e-300)
          << "theta " << t;
      EXPECT_NEAR((T.translation() - ref).norm(), 0.0, 1e-12) << "theta " << t;
      // Continuity with the straight case: the tip moves by at most l * t / 2 + O(t^2).
      EXPECT_LE((T.translation() - straight.translation()).norm(), l * t * 0.5 + 1e-12);
      EXPECT_TRUE(T.linear().isUnitary(1e-12));
    }
  }
}

TEST(Kinematics, BackbonePointsAgreeWithFrames) {
  const Robot robot = Robot::prototype();
  const Eigen::VectorXd q = vec({1.2, 0.4, 0.8, 3.0});
  const auto frames = segmentFrames(robot, q);
  ASSERT_EQ(frames.size(), 4u);
  const BackbonePoint a = backbonePoint(robot, q, 173.0);
  EXPECT_NEAR((a.position - frames[0].translation()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((a.tangent - frames[0].linear().col(2)).norm(), 0.0, 1e-9);
  const BackbonePoint tip = backbonePoint(robot, q, robot.totalLength());
  EXPECT_NEAR((tip.position - toolPose(robot, q).translation()).norm(), 0.0, 1e-9);
  // Points one mm apart along the arc are (slightly less than) one mm apart in space, and the
  // tangent is the derivative of the position.
  for (double s = 0.5; s < robot.totalLength() - 1.0; s += 7.3) {
    const BackbonePoint p0 = backbonePoint(robot, q, s), p1 = backbonePoint(robot, q, s + 1e-4);
    EXPECT_NEAR(((p1.position - p0.position) / 1e-4 - p0.tangent).norm(), 0.0, 1e-3) << s;
  }
  EXPECT_THROW(backbonePoint(robot, q, -1.0), std::invalid_argument);
  EXPECT_THROW(backbonePoint(robot, q, 400.0), std::invalid_argument);
}

TEST(Kinematics, BackboneGridMatchesGeneralPoints) {
  for (const Robot& robot : {Robot::prototype(), oneSegmentRobot(), threeSegmentRobot()}) {
    const BackboneGrid grid(robot, 10.0);
    EXPECT_LE(grid.spacing(), 10.0);
    Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(grid.numPoints()));
    std::mt19937 rng(7);
    for (int n = 0; n < 200; ++n) {
      Eigen::VectorXd q = randomConfig(robot, rng);
      if (n == 0) q.setZero();
      if (n == 1) q[0] = 1e-10;
      grid.compute(q, pts);
      for (std::size_t k = 0; k < grid.numPoints(); ++k) {
        const BackbonePoint b = backbonePoint(robot, q, grid.arcLengths()[k]);
        ASSERT_NEAR((pts.col(static_cast<Eigen::Index>(k)) - b.position).norm(), 0.0, 1e-9)
            << "point " << k << " config " << n;
      }
      ASSERT_NEAR((pts.rightCols<1>() - toolPose(robot, q).translation()).norm(), 0.0, 1e-9);
    }
  }
}

TEST(Kinematics, BackbonePointsIntoACallersBufferWithoutAllocating) {
  // The collision model's hot path: N points (and sphere centres) written into a buffer the
  // caller owns, no heap allocation, for 1, 2 and 3 segments.
  for (const Robot& robot : {Robot::prototype(), oneSegmentRobot(), threeSegmentRobot()}) {
    const BackboneGrid grid(robot, 5.0);
    const BodyModel body(robot);
    Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(grid.numPoints()));
    Eigen::Matrix3Xd centres(3, static_cast<Eigen::Index>(body.numSpheres()));
    std::mt19937 rng(17);
    std::vector<Eigen::VectorXd> qs;
    for (int n = 0; n < 100; ++n) qs.push_back(randomConfig(robot, rng));
    qs[0].setZero();  // straight: the series branch
    ASSERT_TRUE(allocationCounterSeesEigen());
    gCounting = true;
    double sum = 0;
    for (const Eigen::VectorXd& q : qs) {
      grid.compute(q, pts);
      body.centres(q, centres);
      sum += pts(0, pts.cols() - 1) + centres(2, centres.cols() - 1);
    }
    gCounting = false;
    EXPECT_EQ(gAllocations.load(), 0) << robot.numSegments() << " segments";
    EXPECT_TRUE(std::isfinite(sum));
    // And the points are those of the general backbone function.
    grid.compute(qs[5], pts);
    for (std::size_t k = 0; k < grid.numPoints(); k += 7)
      EXPECT_NEAR((pts.col(static_cast<Eigen::Index>(k)) - backbonePoint(robot, qs[5], grid.arcLengths()[k]).position).norm(),
                  0.0, 1e-9);
  }
}

TEST(Kinematics, ToolJacobianNearStraightMatchesFiniteDifferences) {
  // theta_1 -> 0 through the series branch: the Jacobian stays exact (one-sided second-order
  // differences in theta_1, which cannot go below 0; central ones in the other joints) and
  // tends continuously to the straight segment's.
  const Robot robot = Robot::prototype();
  const Eigen::MatrixXd J0 = toolJacobian(robot, vec({0.0, 0.7, 0.8, 2.0}));
  for (const double t : {1e-12, 1e-9, 1e-6, 1e-4}) {
    const Eigen::VectorXd q = vec({t, 0.7, 0.8, 2.0});
    const Eigen::MatrixXd J = toolJacobian(robot, q);
    const double h = 1e-5;
    for (Eigen::Index j = 0; j < 4; ++j) {
      auto at = [&](double d) {
        Eigen::VectorXd x = q;
        x[j] += d;
        return toolPose(robot, x);
      };
      Eigen::Vector3d v, w;
      if (j == 0) {
        const Eigen::Isometry3d T0 = at(0.0), T1 = at(h), T2 = at(2 * h);
        v = (-3.0 * T0.translation() + 4.0 * T1.translation() - T2.translation()) / (2 * h);
        const Eigen::AngleAxisd d1(T1.linear() * T0.linear().transpose()), d2(T2.linear() * T0.linear().transpose());
        w = (4.0 * d1.axis() * d1.angle() - d2.axis() * d2.angle()) / (2 * h);
      } else {
        const Eigen::Isometry3d Tp = at(h), Tm = at(-h);
        v = (Tp.translation() - Tm.translation()) / (2 * h);
        const Eigen::AngleAxisd d(Tp.linear() * Tm.linear().transpose());
        w = d.axis() * d.angle() / (2 * h);
      }
      EXPECT_NEAR((J.block<3, 1>(0, j) - v).norm(), 0.0, 1e-5 * (1.0 + v.norm())) << "theta1 " << t << " joint " << j;
      EXPECT_NEAR((J.block<3, 1>(3, j) - w).norm(), 0.0, 1e-6) << "theta1 " << t << " joint " << j;
    }
    // Continuity with theta_1 = 0: the difference shrinks linearly with theta_1.
    EXPECT_LE((J - J0).cwiseAbs().maxCoeff(), 1e3 * t) << "theta1 " << t;
  }
}

TEST(Kinematics, ToolJacobianMatchesFiniteDifferences) {
  for (const Robot& robot : {Robot::prototype(), oneSegmentRobot(), threeSegmentRobot()}) {
    std::mt19937 rng(11);
    for (int n = 0; n < 100; ++n) {
      Eigen::VectorXd q = randomConfig(robot, rng);
      for (Eigen::Index i = 0; i < q.size(); i += 2) q[i] = std::max(q[i], 1e-3);
      for (Eigen::Index i = 0; i < q.size(); i += 2) q[i] = std::min(q[i], robot.segment(0).thetaMax - 1e-3);
      if (n == 0) q[0] = 2e-3;  // through the series branch
      const auto J = toolJacobian(robot, q);
      const double h = 1e-6;
      for (Eigen::Index j = 0; j < q.size(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Eigen::Isometry3d Tp = toolPose(robot, qp), Tm = toolPose(robot, qm);
        const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
        const Eigen::AngleAxisd d(Tp.linear() * Tm.linear().transpose());
        const Eigen::Vector3d w = d.axis() * d.angle() / (2 * h);
        EXPECT_NEAR((J.block<3, 1>(0, j) - v).norm(), 0.0, 1e-5 * (1.0 + v.norm())) << "joint " << j;
        EXPECT_NEAR((J.block<3, 1>(3, j) - w).norm(), 0.0, 1e-6) << "joint " << j;
      }
    }
  }
}

TEST(Cables, SignAndCoupling) {
  const Robot robot = Robot::prototype();
  // Bending segment 1 towards hole 1 (phi = 0) shortens cable 1 by r theta.
  const Eigen::VectorXd dl = cableChanges(robot, vec({0.5, 0.0, 0.0, 0.0}));
  EXPECT_NEAR(dl[0], -7.25 * 0.5, 1e-12);
  EXPECT_NEAR(dl[0] + dl[1] + dl[2], 0.0, 1e-12);  // a segment's own changes sum to 0
  // Segment 2's cables pass through segment 1 and change with it (proximal coupling).
  EXPECT_NEAR(dl[3], -7.25 * 0.5 * std::cos(kPi / 3), 1e-12);
  const Eigen::VectorXd dl2 = cableChanges(robot, vec({0.0, 0.0, 0.8, kPi}));
  EXPECT_NEAR(dl2[0], 0.0, 1e-12);
  EXPECT_NEAR(dl2[4], -7.25 * 0.8, 1e-12);  // hole at 180 deg, bend towards it
}

TEST(Cables, RoundTripOnRandomConfigurations) {
  const int count = test::randomCount(10000);
  for (const Robot& robot : {Robot::prototype(), oneSegmentRobot(), threeSegmentRobot()}) {
    std::mt19937 rng(2025);
    for (int n = 0; n < count; ++n) {
      const Eigen::VectorXd q = randomConfig(robot, rng);
      const CableSolution s = configFromCables(robot, cableChanges(robot, q));
      ASSERT_LT(s.residualMm, 1e-9);
      ASSERT_TRUE(s.withinLimits);
      for (std::size_t i = 0; i < robot.numSegments(); ++i) {
        ASSERT_NEAR(s.q[2 * i], q[2 * i], 1e-9) << n;
        // phi is only defined where the segment bends.
        if (q[2 * i] > 1e-6) {
          ASSERT_NEAR(angleDiff(s.q[2 * i + 1], q[2 * i + 1]), 0.0, 1e-9 / q[2 * i]) << n;
        }
      }
    }
  }
}

TEST(Cables, InconsistentDataIsLeastSquares) {
  const Robot robot = Robot::prototype();
  const Eigen::VectorXd q = vec({0.9, 1.0, 0.5, 4.0});
  Eigen::VectorXd dl = cableChanges(robot, q);
  dl.array() += 0.3;  // a common offset (pretension) is outside the model
  const CableSolution s = configFromCables(robot, dl);
  EXPECT_NEAR(s.residualMm, 0.3 * std::sqrt(6.0), 1e-9);  // orthogonal to the model's range
  EXPECT_NEAR(s.q[0], 0.9, 1e-9);
  EXPECT_THROW(configFromCables(robot, vec({1, 2, 3})), std::invalid_argument);
  EXPECT_THROW(configFromCables(robot, vec({1, 2, 3, NAN, 0, 0})), std::invalid_argument);
  const CableSolution big = configFromCables(robot, cableChanges(robot, q) * 5.0);
  EXPECT_FALSE(big.withinLimits);
}

TEST(Cables, JacobianMatchesFiniteDifferences) {
  const Robot robot = threeSegmentRobot();
  std::mt19937 rng(5);
  for (int n = 0; n < 50; ++n) {
    const Eigen::VectorXd q = randomConfig(robot, rng);
    const Eigen::MatrixXd J = cableJacobian(robot, q);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += 1e-6;
      qm[j] -= 1e-6;
      if (j % 2 == 0 && qm[j] < 0) continue;
      const Eigen::VectorXd fd = (cableChanges(robot, qp) - cableChanges(robot, qm)) / 2e-6;
      EXPECT_NEAR((J.col(j) - fd).norm(), 0.0, 1e-6);
    }
  }
}

TEST(Ik, Example1GoalAndMirror) {
  const Robot robot = Robot::prototype();
  const Eigen::VectorXd goal = vec({1.57, 3.93, 1.10, 2.36});
  const Eigen::Vector3d x = toolPose(robot, goal).translation();
  IkTarget target;
  target.position = x;
  const IkResult r = solveIk(robot, target);
  ASSERT_TRUE(r.found) << r.message;
  for (const IkSolution& s : r.solutions)
    EXPECT_LT((toolPose(robot, s.q).translation() - x).norm(), 0.01);
  IkTarget mirrored = target;
  mirrored.position.y() = -x.y();
  const IkResult m = solveIk(robot, mirrored);
  ASSERT_TRUE(m.found);
  // Every branch has its mirror image (phi -> 2 pi - phi) among the mirrored target's.
  for (const IkSolution& s : r.solutions) {
    Eigen::VectorXd mq = s.q;
    mq[1] = wrapAngle(-mq[1]);
    mq[3] = wrapAngle(-mq[3]);
    double best = 1e9;
    for (const IkSolution& t : m.solutions) {
      double d = 0;
      for (int i = 0; i < 4; i += 2)
        d += std::abs(t.q[i] - mq[i]) + mq[i] * std::abs(angleDiff(t.q[i + 1], mq[i + 1]));
      best = std::min(best, d);
    }
    EXPECT_LT(best, 1e-3);
  }
}

TEST(Ik, PositionAndAxisRecoversTheConfiguration) {
  const Robot robot = Robot::prototype();
  for (const Eigen::VectorXd& q : {vec({1.57, 3.93, 1.10, 2.36}), vec({1.57, 2.36, 1.10, 3.93}),
                                   vec({0.6, 1.0, 0.9, 5.0})}) {
    const Eigen::Isometry3d T = toolPose(robot, q);
    IkTarget target;
    target.position = T.translation();
    target.axis = T.linear().col(2);
    const IkResult r = solveIk(robot, target);
    ASSERT_TRUE(r.found) << r.message;
    bool hit = false;
    for (const IkSolution& s : r.solutions) {
      EXPECT_LT(s.positionErrorMm, 0.01);
      EXPECT_LT(s.axisErrorRad, 1e-5);
      if ((s.q.head<1>() - q.head<1>()).norm() < 1e-4 && std::abs(s.q[2] - q[2]) < 1e-4 &&
          std::abs(angleDiff(s.q[1], q[1])) < 1e-4 && std::abs(angleDiff(s.q[3], q[3])) < 1e-4)
        hit = true;
    }
    EXPECT_TRUE(hit);
  }
}

TEST(Ik, UnreachableTargetReportsBestResidual) {
  const Robot robot = Robot::prototype();
  IkTarget target;
  target.position = Eigen::Vector3d(0, 0, 400);  // beyond the 304 mm straight reach
  const IkResult r = solveIk(robot, target);
  EXPECT_FALSE(r.found);
  EXPECT_NEAR(r.bestResidual, 96.0, 0.5);
  EXPECT_FALSE(r.message.empty());
  target.position = Eigen::Vector3d(NAN, 0, 0);
  EXPECT_THROW(solveIk(robot, target), std::invalid_argument);
  target.position = Eigen::Vector3d(0, 0, 300);
  target.axis = Eigen::Vector3d::Zero();
  EXPECT_THROW(solveIk(robot, target), std::invalid_argument);
}

TEST(Ik, OtherSegmentCounts) {
  for (const Robot& robot : {oneSegmentRobot(), threeSegmentRobot()}) {
    std::mt19937 rng(3);
    const Eigen::VectorXd q = randomConfig(robot, rng);
    IkTarget target;
    target.position = toolPose(robot, q).translation();
    const IkResult r = solveIk(robot, target);
    ASSERT_TRUE(r.found) << r.message;
    EXPECT_LT(r.solutions.front().positionErrorMm, 0.01);
  }
}

TEST(Robot, RejectsBadModels) {
  EXPECT_THROW(Robot({}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{-1, 0, 7, {0, 2, 4}}}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{100, -1, 7, {0, 2, 4}}}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{100, 0, 7, {0, 2}}}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{100, 0, 7, {0, 2, 2}}}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{100, 0, 7, {0, 2, 4}}, Segment{100, 0, 7, {0, 1, 3}}}), std::invalid_argument);
  EXPECT_THROW(Robot({Segment{NAN, 0, 7, {0, 2, 4}}}), std::invalid_argument);
  try {
    Robot({Segment{100, 0, 7, {0, 2, 4}}, Segment{0, 0, 7, {1, 3, 5}}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("segment 2"), std::string::npos) << e.what();
  }
  const Robot robot = Robot::prototype();
  EXPECT_THROW(toolPose(robot, vec({1, 2, 3})), std::invalid_argument);
  EXPECT_THROW(toolPose(robot, vec({NAN, 0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(toolPose(robot, vec({3.0, 0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(toolPose(robot, vec({-0.1, 0, 0, 0})), std::invalid_argument);
}

TEST(Kinematics, InlineSinCosMatchesLibm) {
  // The collision hot path's own sin/cos (detail::sinCos): within 2e-16 of libm's over the
  // reduced range, at the quadrant boundaries and far out (where it defers to libm).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<double> xs = {0.0, -0.0, 1e-300, kPi / 4, -kPi / 4, kPi / 2, kPi, -kPi, 3 * kPi / 4,
                            kTwoPi, 1e5, -1e5, 1e5 + 1.0, 1e12};
  for (int n = 0; n < 20000; ++n) xs.push_back(u(rng));
  for (int n = -40; n <= 40; ++n) xs.push_back(n * kPi / 4 + 1e-12 * n);
  for (const double x : xs) {
    double s = 0.0, c = 0.0;
    detail::sinCos(x, s, c);
    ASSERT_NEAR(s, std::sin(x), 2e-16 * std::max(1.0, std::abs(x) / 1e4)) << x;
    ASSERT_NEAR(c, std::cos(x), 2e-16 * std::max(1.0, std::abs(x) / 1e4)) << x;
  }
  for (double x = 0.0; x <= detail::kSmallAngle; x += 1e-3) {
    double s = 0.0, c = 0.0;
    detail::sinCosSmall(x, s, c);
    ASSERT_NEAR(s, std::sin(x), 1.2e-16) << x;
    ASSERT_NEAR(c, std::cos(x), 1.2e-16) << x;
  }
  // The multi-lane forms (planarDistanceRange's), lane by lane against libm and the scalar
  // form (one quadrant rule), which they must equal to rounding.
  const auto expectLanes = [](const auto& x) {
    auto s = x, c = x;
    detail::sinCos(x, s, c);
    for (int l = 0; l < x.size(); ++l) {
      const double tol = 2.5e-16 * std::max(1.0, std::abs(x[l]) / 1e4);
      ASSERT_NEAR(s[l], std::sin(x[l]), tol) << x[l];
      ASSERT_NEAR(c[l], std::cos(x[l]), tol) << x[l];
      double s1 = 0.0, c1 = 0.0;
      detail::sinCos(x[l], s1, c1);
      if (std::abs(x[l]) <= 1e5) {
        ASSERT_NEAR(s[l], s1, 2.5e-16) << x[l];
        ASSERT_NEAR(c[l], c1, 2.5e-16) << x[l];
      }
    }
  };
  // Two lanes: each angle paired with a neighbour and with an angle libm has to take.
  for (std::size_t n = 0; n < xs.size(); ++n) {
    expectLanes(Eigen::Array2d(xs[n], n % 3 == 0 ? 1e12 : xs[(n + 7) % xs.size()]));
    ASSERT_FALSE(HasFatalFailure());
  }
  // Four lanes (phi and theta / 2 of two segments): every lane position, with a lane that
  // sends the whole call to libm now and then.
  for (std::size_t n = 0; n < xs.size(); ++n) {
    Eigen::Array4d x;
    for (int l = 0; l < 4; ++l) x[l] = xs[(n + 5 * static_cast<std::size_t>(l)) % xs.size()];
    if (n % 5 == 0) x[static_cast<int>(n % 4)] = -1e12;
    expectLanes(x);
    ASSERT_FALSE(HasFatalFailure());
  }
  for (double x = 0.0; x <= detail::kTinyAngle; x += 1e-4) {
    Eigen::Array2d s, c;
    detail::sinCosTiny(Eigen::Array2d(x, -x), s, c);
    ASSERT_NEAR(s[0], std::sin(x), 1.2e-16) << x;
    ASSERT_NEAR(s[1], -std::sin(x), 1.2e-16) << x;
    ASSERT_NEAR(c[0], std::cos(x), 1.2e-16) << x;
    ASSERT_NEAR(c[1], std::cos(x), 1.2e-16) << x;
  }
}

namespace {

/** Robots and spacings for the backbone kernels' tests: 1-3 segments, the default spacing,
 *  finer ones, and bends too long for the recurrence (the forEachPoint path). */
struct KernelCase {
  Robot robot;
  double spacing;
};
std::vector<KernelCase> kernelCases() {
  // 0.7 mm: 248 points on the first bend, the longest chains the recurrence takes.
  return {{Robot::prototype(), 10.0}, {Robot::prototype(), 3.0}, {Robot::prototype(), 0.7},
          {Robot::prototype(), 0.5},  {oneSegmentRobot(), 10.0}, {threeSegmentRobot(), 7.0}};
}

/** The least and greatest |P_xy - O| over the grid's points, computed plainly from the
 *  closed-form Eq. (1) kinematics (backbonePoint at the grid's arc lengths). */
std::pair<double, double> planarRangeReference(const BackboneGrid& grid, const Eigen::VectorXd& q,
                                               const Eigen::Vector2d& o) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const double s : grid.arcLengths()) {
    const Eigen::Vector3d p = backbonePoint(grid.robot(), q, s).position;
    const double d = (p.head<2>() - o).norm();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {lo, hi};
}

/** Random configurations over the joint limits, with straight and near-straight bends, bends
 *  at the limits and unwrapped or huge phi mixed in. */
Eigen::VectorXd hardConfig(const Robot& robot, std::mt19937& rng, int n) {
  Eigen::VectorXd q = randomConfig(robot, rng);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& seg = robot.segment(i);
    double& theta = q[static_cast<Eigen::Index>(2 * i)];
    double& phi = q[static_cast<Eigen::Index>(2 * i + 1)];
    switch ((n + 3 * static_cast<int>(i)) % 11) {
      case 0: theta = 0.0; break;
      case 1: theta = std::pow(10.0, -1.0 - 120.0 * u(rng)); break;  // 1e-121 .. 1e-1
      case 2: theta = seg.thetaMax; break;
      case 3: theta = seg.thetaMin; break;
      case 4: phi = -50.0 + 100.0 * u(rng); break;
      case 5: phi = 1e6 * (u(rng) - 0.5); break;  // beyond the inline reduction
      default: break;
    }
  }
  return q;
}

}  // namespace

TEST(Kinematics, PlanarDistanceRangeMatchesClosedFormPoints) {
  // BackboneGrid::planarDistanceRange (the annulus test's kernel: recurrences, two lanes)
  // against the per-point closed form, for 1-3 segments, the default spacing, a finer one, and
  // one whose bends are too long for the recurrence (the forEachPoint path).
  const int count = test::randomCount(3000);
  const Eigen::Vector2d o(-150.0, 20.0);
  for (const KernelCase& c : kernelCases()) {
    const BackboneGrid grid(c.robot, c.spacing);
    std::mt19937 rng(29);
    const int n = c.spacing < 1.0 ? std::max(1, count / 20) : count;
    for (int k = 0; k < n; ++k) {
      const Eigen::VectorXd q = hardConfig(c.robot, rng, k);
      double lo2 = 0.0, hi2 = 0.0;
      grid.planarDistanceRange(q, o.x(), o.y(), lo2, hi2);
      const auto [lo, hi] = planarRangeReference(grid, q, o);
      ASSERT_NEAR(std::sqrt(lo2), lo, 1e-9) << "q = " << q.transpose() << " spacing " << c.spacing;
      ASSERT_NEAR(std::sqrt(hi2), hi, 1e-9) << "q = " << q.transpose() << " spacing " << c.spacing;
    }
  }
}

TEST(Kinematics, PointsMatchClosedFormAndForEachPoint) {
  // BackboneGrid::points (the sdf checker's centres: planarDistanceRange's recurrences with z,
  // four points per register) against the per-point closed form and forEachPoint, for the
  // cases of the test above: 1-3 segments, rigid parts, the recurrence's longest bends and
  // longer ones (the forEachPoint path). Entries past numPoints() are scratch and must not
  // reach the slack's end.
  const int count = test::randomCount(3000);
  for (const KernelCase& c : kernelCases()) {
    const BackboneGrid grid(c.robot, c.spacing);
    const std::size_t n = grid.numPoints(), size = n + BackboneGrid::kPointsSlack;
    // One guard entry past the slack in each array.
    std::vector<double> x(size + 1), y(size + 1), z(size + 1);
    std::mt19937 rng(31);
    const int configs = c.spacing < 1.0 ? std::max(1, count / 20) : count;
    for (int k = 0; k < configs; ++k) {
      const Eigen::VectorXd q = hardConfig(c.robot, rng, k);
      x[size] = y[size] = z[size] = 12345.0;
      grid.points(q, x.data(), y.data(), z.data());
      ASSERT_EQ(x[size], 12345.0);
      ASSERT_EQ(y[size], 12345.0);
      ASSERT_EQ(z[size], 12345.0);
      grid.forEachPoint(q, [&](std::size_t i, const Eigen::Vector3d& p) {
        const Eigen::Vector3d exact = backbonePoint(c.robot, q, grid.arcLengths()[i]).position;
        const Eigen::Vector3d got(x[i], y[i], z[i]);
        EXPECT_LT((got - exact).norm(), 1e-9) << "point " << i << " q = " << q.transpose() << " spacing " << c.spacing;
        EXPECT_LT((got - p).norm(), 1e-9) << "point " << i << " q = " << q.transpose() << " spacing " << c.spacing;
        return !HasFailure();
      });
      ASSERT_FALSE(HasFailure());
    }
  }
}

TEST(Kinematics, PlanarDistanceRangeLanesMatchSingleCallsAndClosedForm) {
  // planarDistanceRangeLanes (4 configurations per pass) against planarDistanceRange
  // one by one and against the per-point closed form, for 1-3 segments and lanes that mix the
  // h series and the full sinCos. The lanes run the single call's operations in its order,
  // so they differ from it only where the compiler fuses a multiply-add differently: both
  // are within 1e-9 mm of the closed form (bit for bit without FMA contraction). Lanes it
  // must refuse (a straight bend, |phi| beyond the inline reduction) are reported, nothing
  // written.
  const int count = test::randomCount(3000);
  const Eigen::Vector2d o(-150.0, 20.0);
  struct Case { Robot robot; double spacing; };
  const std::vector<Case> cases = {{Robot::prototype(), 10.0}, {Robot::prototype(), 3.0},
                                   {oneSegmentRobot(), 10.0},  {threeSegmentRobot(), 7.0}};
  constexpr int N = 4;
  for (const Case& c : cases) {
    const BackboneGrid grid(c.robot, c.spacing);
    std::mt19937 rng(37);
    int taken = 0, refused = 0;
    for (int k = 0; k < count; ++k) {
      std::vector<Eigen::VectorXd> qs;
      // hardConfig's special values in some lanes only, so that lanes differ.
      for (int l = 0; l < N; ++l)
        qs.push_back(k % 3 == 0 ? hardConfig(c.robot, rng, k * N + l) : randomConfig(c.robot, rng));
      const double* ptr[N];
      for (int l = 0; l < N; ++l) ptr[l] = qs[static_cast<std::size_t>(l)].data();
      double lo[N], hi[N];
      std::fill(lo, lo + N, -7.0);
      std::fill(hi, hi + N, -7.0);
      bool expectTaken = true;
      for (const auto& q : qs)
        for (Eigen::Index i = 0; i < q.size(); i += 2)
          if (q[i] < 1e-100 || std::abs(q[i + 1]) > 1e5) expectTaken = false;
      const bool ok = grid.planarDistanceRangeLanes<N>(ptr, o.x(), o.y(), lo, hi);
      ASSERT_EQ(ok, expectTaken) << "k = " << k;
      if (!ok) {
        ++refused;
        for (int l = 0; l < N; ++l) ASSERT_TRUE(lo[l] == -7.0 && hi[l] == -7.0);
        continue;
      }
      ++taken;
      for (int l = 0; l < N; ++l) {
        const Eigen::VectorXd& q = qs[static_cast<std::size_t>(l)];
        double lo1 = 0.0, hi1 = 0.0;
        grid.planarDistanceRange(q, o.x(), o.y(), lo1, hi1);
        const auto [loRef, hiRef] = planarRangeReference(grid, q, o);
        ASSERT_NEAR(std::sqrt(lo[l]), loRef, 1e-9) << "lane " << l << " q = " << q.transpose();
        ASSERT_NEAR(std::sqrt(hi[l]), hiRef, 1e-9) << "lane " << l << " q = " << q.transpose();
        ASSERT_NEAR(std::sqrt(lo[l]), std::sqrt(lo1), 1e-9) << "lane " << l << " q = " << q.transpose();
        ASSERT_NEAR(std::sqrt(hi[l]), std::sqrt(hi1), 1e-9) << "lane " << l << " q = " << q.transpose();
      }
    }
    EXPECT_GT(taken, count / 2);
    EXPECT_GT(refused, 0);
  }
}

TEST(Kinematics, CheckerBatchesEqualSingleCalls) {
  // Checker::clearanceBatch / isValidBatch (the annulus checker's passes over several
  // configurations, the default one-by-one loop of the others) against clearance / isValid:
  // within 1e-9 mm (bit for bit for fcl), the same decision wherever the clearance is not
  // within that of 0, over batch sizes that leave remainders, columns outside the limits or
  // NaN, and two threads.
  const Robot robot = Robot::prototype();
  const BodyModel body(robot);
  const AnnulusChecker annulus(body, *Scene::defaultScene().cavity);
  const FclChecker fcl(body, Scene::defaultScene());
  std::mt19937 rng(41);
  for (const Checker* checker : {static_cast<const Checker*>(&annulus), static_cast<const Checker*>(&fcl)}) {
    for (const int n : {1, 3, 4, 7, 9, 600}) {
      Eigen::MatrixXd qs(4, n);
      for (int j = 0; j < n; ++j) qs.col(j) = j % 5 == 3 ? hardConfig(robot, rng, j) : randomConfig(robot, rng);
      if (n > 4) qs(0, 2) = robot.segment(0).thetaMax + 0.5;  // outside the limits
      if (n > 6) qs(1, 5) = std::numeric_limits<double>::quiet_NaN();
      for (const int threads : {1, 2}) {
        Eigen::VectorXd c(n);
        Eigen::Matrix<bool, Eigen::Dynamic, 1> v(n);
        checker->clearanceBatch(qs, c, threads);
        checker->isValidBatch(qs, v, threads);
        for (int j = 0; j < n; ++j) {
          const double one = checker->clearance(qs.col(j));
          const bool exact = checker->name() != "annulus";
          if (exact || !std::isfinite(one)) {
            ASSERT_TRUE(c[j] == one) << checker->name() << " column " << j;
          } else {
            ASSERT_NEAR(c[j], one, 1e-9) << checker->name() << " column " << j;
          }
          if (std::abs(one) > 1e-9) {
            ASSERT_EQ(v[j], checker->isValid(qs.col(j))) << checker->name() << " column " << j;
          }
        }
      }
    }
    Eigen::VectorXd wrong(2);
    EXPECT_THROW(checker->clearanceBatch(Eigen::MatrixXd::Zero(4, 3), wrong, 1), std::invalid_argument);
  }
}

TEST(Kinematics, AnnulusCheckerMatchesClosedFormPoints) {
  // isValid and clearance of the annulus test (the paper's Fig. 7) against the plain
  // min / max over the closed-form points: the same clearance to 1e-9 mm, the same decision
  // wherever the reference is not within that of the boundary.
  const Robot robot = Robot::prototype();
  const BodyModel body(robot);
  const Cavity cavity = *Scene::defaultScene().cavity;
  const AnnulusChecker annulus(body, cavity);
  const int count = test::randomCount(20000);
  std::mt19937 rng(31);
  int free = 0;
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd q = hardConfig(robot, rng, k);
    const auto [lo, hi] = planarRangeReference(body.grid(), q, cavity.center);
    const double ref = std::min(lo - annulus.minRadius(), annulus.maxRadius() - hi);
    ASSERT_NEAR(annulus.clearance(q), ref, 1e-9) << "q = " << q.transpose();
    if (std::abs(ref) > 1e-9) {
      ASSERT_EQ(annulus.isValid(q), ref >= 0.0) << "q = " << q.transpose();
    }
    free += ref >= 0.0 ? 1 : 0;
  }
  EXPECT_GT(free, count / 20);  // both outcomes are exercised
  EXPECT_LT(free, count - count / 20);
}

TEST(Kinematics, AngleWrapAndDifferenceMatchAReference) {
  // wrapAngle in [0, 2 pi) and angleDiff in [-pi, pi), against long-double arithmetic, on
  // wrapped inputs (the fast path) and on arbitrary ones (the fmod path).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> wrapped(0.0, kTwoPi), wide(-1e4, 1e4);
  const long double twoPi = 2.0L * 3.141592653589793238462643383279502884L;
  for (int n = 0; n < 20000; ++n) {
    const double a = n % 2 ? wrapped(rng) : wide(rng), b = n % 3 ? wrapped(rng) : wide(rng);
    const double w = wrapAngle(a);
    ASSERT_GE(w, 0.0);
    ASSERT_LT(w, kTwoPi);
    // A few ulps of the inputs: b - a itself rounds.
    const long double tol = 1e-15L * (8.0L + std::abs(a) + std::abs(b));
    ASSERT_NEAR(std::remainder(static_cast<long double>(w) - a, twoPi), 0.0L, tol) << a;
    const double d = angleDiff(a, b);
    ASSERT_GE(d, -kPi);
    ASSERT_LT(d, kPi);
    ASSERT_NEAR(std::remainder(static_cast<long double>(b) - a - d, twoPi), 0.0L, tol) << a << " " << b;
  }
  EXPECT_EQ(angleDiff(0.0, kPi), -kPi);  // the half-open interval's end
  EXPECT_EQ(angleDiff(1.0, 1.0), 0.0);
  EXPECT_EQ(wrapAngle(-1e-20), 0.0);     // rounds to 2 pi, which is not in [0, 2 pi)
}

TEST(Ik, SolutionsStayWithinTheThetaLimitsAndReachTheTarget) {
  // Random reachable targets (FK of random q, also near the limits): every returned solution
  // is inside [thetaMin, thetaMax], phi in [0, 2 pi), and FK of it hits the target.
  for (const Robot& robot : {Robot::prototype(), threeSegmentRobot()}) {
    std::mt19937 rng(17);
    const int count = test::randomCount(robot.numSegments() == 2 ? 20 : 4);  // 3 segments: 512 seeds each
    for (int n = 0; n < count; ++n) {
      Eigen::VectorXd q = randomConfig(robot, rng);
      if (n % 4 == 0) q[0] = robot.segment(0).thetaMax;  // a target only reachable at the limit
      IkTarget target;
      target.position = toolPose(robot, q).translation();
      const IkResult r = solveIk(robot, target);
      ASSERT_TRUE(r.found) << r.message << " target " << target.position.transpose();
      for (const IkSolution& s : r.solutions) {
        for (std::size_t i = 0; i < robot.numSegments(); ++i) {
          EXPECT_GE(s.q[2 * i], robot.segment(i).thetaMin - 1e-12);
          EXPECT_LE(s.q[2 * i], robot.segment(i).thetaMax + 1e-12);
          EXPECT_GE(s.q[2 * i + 1], 0.0);
          EXPECT_LT(s.q[2 * i + 1], kTwoPi);
        }
        EXPECT_LT((toolPose(robot, s.q).translation() - target.position).norm(), 1e-3);
      }
    }
  }
}

TEST(Kinematics, CollisionTestsDoNotAllocate) {
  // The rest of the hot path: the annulus test (isValid, clearance, and their batches on the
  // calling thread), the certified motion check over it, and the FCL checker in the default scene (after one warm-up call per
  // thread, which may size its per-thread buffers).
  const Robot robot = Robot::prototype();
  const BodyModel body(robot);
  const AnnulusChecker annulus(body, *Scene::defaultScene().cavity);
  const FclChecker fcl(body, Scene::defaultScene());
  std::mt19937 rng(23);
  std::vector<Eigen::VectorXd> qs;
  for (int n = 0; n < 200; ++n) qs.push_back(randomConfig(robot, rng));
  const Eigen::VectorXd a = vec({1.57, 2.36, 1.10, 3.93}), b = vec({1.57, 3.93, 1.10, 2.36});
  const Eigen::VectorXd c = vec({1.2, 2.5, 1.0, 3.5});
  double sum = fcl.clearance(qs[0]) + static_cast<double>(fcl.isValid(qs[0]));
  Eigen::MatrixXd batch(4, 24);
  for (Eigen::Index j = 0; j < batch.cols(); ++j) batch.col(j) = qs[static_cast<std::size_t>(j)];
  Eigen::VectorXd batchClearance(batch.cols());
  Eigen::Matrix<bool, Eigen::Dynamic, 1> batchValid(batch.cols());
  gAllocations = 0;
  gCounting = true;
  int free = 0;
  for (const Eigen::VectorXd& q : qs) {
    free += annulus.isValid(q) ? 1 : 0;
    sum += std::max(annulus.clearance(q), -1e3);
  }
  annulus.clearanceBatch(batch, batchClearance, 1);  // the passes over several configurations
  annulus.isValidBatch(batch, batchValid, 1);
  sum += batchClearance.cwiseMax(-1e3).sum() + static_cast<double>(batchValid.count());
  const MotionCheck blocked = certifiedMotionCheck(annulus, a, b);
  const MotionCheck short1 = certifiedMotionCheck(annulus, a, c);
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0) << "annulus and certified motion check";
  EXPECT_GT(free, 0);
  EXPECT_LT(free, 200);
  EXPECT_FALSE(blocked.valid);  // Example 1's straight motion collides
  EXPECT_GT(short1.evaluations, 0u);
  gAllocations = 0;
  gCounting = true;
  for (const Eigen::VectorXd& q : qs) {
    free += fcl.isValid(q) ? 1 : 0;
    sum += std::max(fcl.clearance(q), -1e3);
  }
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0) << "FCL checker";
  EXPECT_TRUE(std::isfinite(sum));
}
