// Quintic time scaling (the paper's Eq. 7-8), trajectories from paths, limits, blending with
// certified fallback, export, and the allocation-free evaluate() (docs/method.md, "Trajectory").
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "support/scenarios.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::vec;
using test::randomConfig;

/** The straight C-space segment a -> b at s in [0, 1] (theta linear, phi the shorter arc). */
Eigen::VectorXd lerp(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double s) {
  Eigen::VectorXd q = a;
  for (Eigen::Index j = 0; j < a.size(); ++j)
    q[j] = j % 2 == 0 ? a[j] + s * (b[j] - a[j]) : wrapAngle(a[j] + s * angleDiff(a[j], b[j]));
  return q;
}

/** Independent, certified check of a straight segment at 0.1 mm: no backbone point moves
 *  more than 2 L mm per rad of any joint (every tangent turns at most 2 rad per rad), so
 *  samples whose point motion is <= 0.1 mm apart, each with clearance >= 0.1 mm, cover it. */
bool straightSegmentFree(const Checker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double k = 2.0 * checker.robot().totalLength();
  double dq = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j)
    dq += std::abs(j % 2 == 0 ? b[j] - a[j] : angleDiff(a[j], b[j]));
  const int n = std::max(1, static_cast<int>(std::ceil(k * dq / 0.1)));
  for (int i = 0; i <= n; ++i)
    if (!(checker.clearance(lerp(a, b, static_cast<double>(i) / n)) >= 0.1)) return false;
  return true;
}

/** A checker that sees no obstacles: shows what an unverified blend would do. */
class NoObstacles final : public Checker {
 public:
  using Checker::Checker;
  std::string name() const override { return "none"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return robot().inBounds(q); }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    return robot().inBounds(q) ? 1e6 : -std::numeric_limits<double>::infinity();
  }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>&) const override { return {}; }
};

AnnulusChecker defaultChecker(const Robot& robot) {
  return AnnulusChecker(BodyModel(robot), *Scene::defaultScene().cavity);
}

/** A collision-free path near the paper's Example 1 start, built by hand (each straight
 *  segment checked by straightSegmentFree in the tests). */
std::vector<Eigen::VectorXd> example1Neighbourhood() {
  return {vec({1.5708, 2.3562, 1.10, 3.9270}), vec({1.64, 2.00, 0.98, 3.91}),
          vec({1.73, 1.80, 0.93, 3.51}),       vec({1.59, 2.24, 0.29, 2.95}),
          vec({1.83, 2.56, 0.84, 3.09}),       vec({1.43, 2.59, 1.17, 2.88}),
          vec({1.27, 2.58, 1.47, 2.88}),       vec({0.98, 2.39, 1.30, 3.00})};
}

/** A free path whose blend through waypoint 1 would cut into the conductor. */
std::vector<Eigen::VectorXd> cornerPath() {
  return {vec({1.59, 4.56, 1.16, 2.24}), vec({1.12, 4.87, 0.99, 2.31}), vec({0.75, 4.92, 1.23, 2.12}),
          vec({0.80, 4.98, 1.07, 2.35}), vec({0.85, 4.85, 1.58, 2.63})};
}

struct Peaks {
  double jointVelocity = 0, jointAcceleration = 0, cableVelocity = 0, cableAcceleration = 0;
  Eigen::VectorXd jointVelocityRatio, jointAccelerationRatio;
};

/** Largest rate / limit of every kind, sampling every dt over [t0, t1]. */
Peaks samplePeaks(const Trajectory& tr, double t0, double t1, double dt = 1e-3) {
  const auto n = static_cast<Eigen::Index>(tr.dof()), m = static_cast<Eigen::Index>(tr.numCables());
  const Eigen::VectorXd vl = tr.limits().jointVelocityLimits(tr.dof());
  const Eigen::VectorXd al = tr.limits().jointAccelerationLimits(tr.dof());
  Eigen::VectorXd q(n), qd(n), qdd(n), dl(m), dld(m), dldd(m);
  Peaks p;
  const int steps = static_cast<int>(std::ceil((t1 - t0) / dt));
  for (int i = 0; i <= steps; ++i) {
    tr.evaluate(std::min(t1, t0 + i * dt), q, qd, qdd, dl, dld, dldd);
    p.jointVelocity = std::max(p.jointVelocity, qd.cwiseAbs().cwiseQuotient(vl).maxCoeff());
    p.jointAcceleration = std::max(p.jointAcceleration, qdd.cwiseAbs().cwiseQuotient(al).maxCoeff());
    p.cableVelocity = std::max(p.cableVelocity, dld.cwiseAbs().maxCoeff() / tr.limits().cableVelocity);
    p.cableAcceleration =
        std::max(p.cableAcceleration, dldd.cwiseAbs().maxCoeff() / tr.limits().cableAcceleration);
  }
  return p;
}

template <typename F>
std::string thrownMessage(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<nothing thrown>";
}

}  // namespace

// ---- Quintic ----------------------------------------------------------------------------------

TEST(Quintic, BoundaryConditionsHoldForRandomValues) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> val(-2.0, 2.0), dur(0.2, 5.0), start(-3.0, 3.0);
  const int n = test::randomCount(2000);
  for (int i = 0; i < n; ++i) {
    const double t0 = start(rng), tf = t0 + dur(rng);
    const double q0 = val(rng), v0 = val(rng), a0 = val(rng), q1 = val(rng), v1 = val(rng), a1 = val(rng);
    const Quintic p(t0, tf, q0, v0, a0, q1, v1, a1);
    double q, qd, qdd;
    p.evaluate(t0, q, qd, qdd);
    EXPECT_NEAR(q, q0, 1e-12);
    EXPECT_NEAR(qd, v0, 1e-12);
    EXPECT_NEAR(qdd, a0, 1e-12);
    p.evaluate(tf, q, qd, qdd);
    EXPECT_NEAR(q, q1, 1e-12);
    EXPECT_NEAR(qd, v1, 1e-12);
    EXPECT_NEAR(qdd, a1, 1e-12);
    // Eq. 7-8's coefficients in powers of (t - t0).
    const double T = tf - t0, h = q1 - q0;
    const auto a = p.coefficients();
    EXPECT_NEAR(a[0], q0, 1e-12);
    EXPECT_NEAR(a[1], v0, 1e-12);
    EXPECT_NEAR(a[2], a0 / 2, 1e-12);
    const double a3 = (20 * h - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T * T) / (2 * std::pow(T, 3));
    const double a4 = (-30 * h + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T * T) / (2 * std::pow(T, 4));
    const double a5 = (12 * h - 6 * (v1 + v0) * T + (a1 - a0) * T * T) / (2 * std::pow(T, 5));
    EXPECT_NEAR(a[3], a3, 1e-9 * (1 + std::abs(a3)));
    EXPECT_NEAR(a[4], a4, 1e-9 * (1 + std::abs(a4)));
    EXPECT_NEAR(a[5], a5, 1e-9 * (1 + std::abs(a5)));
    // Derivatives are those of the polynomial (central differences in the middle).
    const double tm = t0 + 0.37 * T, e = 1e-6;
    EXPECT_NEAR(p.velocity(tm), (p.position(tm + e) - p.position(tm - e)) / (2 * e), 1e-5);
    EXPECT_NEAR(p.acceleration(tm), (p.velocity(tm + e) - p.velocity(tm - e)) / (2 * e), 1e-4);
  }
}

TEST(Quintic, RestToRestPeaksAreFifteenEighthsAndTenOverRootThree) {
  for (const double delta : {1.0, -0.7, 2.5}) {
    for (const double T : {0.5, 2.0, 7.0}) {
      const Quintic p = Quintic::restToRest(1.0, 1.0 + T, 0.3, 0.3 + delta);
      EXPECT_NEAR(p.velocity(1.0 + T / 2), 15.0 / 8.0 * delta / T, 1e-12);
      const double tau = 0.5 - std::sqrt(3.0) / 6.0;
      EXPECT_NEAR(p.acceleration(1.0 + tau * T), 10.0 / std::sqrt(3.0) * delta / (T * T), 1e-12);
      EXPECT_NEAR(p.acceleration(1.0 + (1 - tau) * T), -10.0 / std::sqrt(3.0) * delta / (T * T), 1e-12);
      double vmax = 0, amax = 0;
      for (int i = 0; i <= 100000; ++i) {
        const double t = 1.0 + T * i / 100000.0;
        vmax = std::max(vmax, std::abs(p.velocity(t)));
        amax = std::max(amax, std::abs(p.acceleration(t)));
      }
      // Dense sampling finds nothing larger (and, up to the sampling, the peaks themselves).
      const double v = 15.0 / 8.0 * std::abs(delta) / T, a = 10.0 / std::sqrt(3.0) * std::abs(delta) / (T * T);
      EXPECT_LE(vmax, v * (1 + 1e-12));
      EXPECT_GE(vmax, v * (1 - 1e-8));
      EXPECT_LE(amax, a * (1 + 1e-12));
      EXPECT_GE(amax, a * (1 - 1e-8));
    }
  }
}

TEST(Quintic, RejectsBadInput) {
  EXPECT_THROW(Quintic(1.0, 1.0, 0, 0, 0, 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(Quintic(1.0, 0.5, 0, 0, 0, 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(Quintic(0.0, 1.0, std::nan(""), 0, 0, 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(Quintic(0.0, INFINITY, 0, 0, 0, 1, 0, 0), std::invalid_argument);
}

// ---- rest-to-rest trajectories ------------------------------------------------------------------

TEST(Trajectory, RestToRestSweepsExactlyTheStraightSegments) {
  const Robot robot = Robot::prototype();
  const auto path = example1Neighbourhood();
  const Trajectory tr(robot, path);
  ASSERT_EQ(tr.pieces().size(), path.size() - 1);
  Eigen::VectorXd q(4), qd(4), qdd(4);
  for (const TrajectoryPiece& s : tr.pieces()) {
    EXPECT_FALSE(s.blended);
    const Eigen::VectorXd& a = path[s.fromWaypoint];
    const Eigen::VectorXd& b = path[s.toWaypoint];
    // Rest at both ends.
    for (const double t : {s.startTime, s.startTime + s.duration}) {
      tr.evaluateJoints(t, q, qd, qdd);
      EXPECT_LT(qd.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT(qdd.cwiseAbs().maxCoeff(), 1e-12);
    }
    tr.evaluateJoints(s.startTime + s.duration, q, qd, qdd);
    EXPECT_LT((q - lerp(a, b, 1.0)).cwiseAbs().maxCoeff(), 1e-12);
    // Every instant is q_a + s dq for one s in [0, 1] (same s for every joint).
    const Eigen::Index lead = [&] {
      Eigen::Index k = 0;
      double best = -1;
      for (Eigen::Index j = 0; j < 4; ++j) {
        const double d = std::abs(j % 2 == 0 ? b[j] - a[j] : angleDiff(a[j], b[j]));
        if (d > best) best = d, k = j;
      }
      return k;
    }();
    for (double t = s.startTime; t <= s.startTime + s.duration; t += 1e-3) {
      tr.evaluateJoints(t, q, qd, qdd);
      const double d = lead % 2 == 0 ? b[lead] - a[lead] : angleDiff(a[lead], b[lead]);
      const double frac = (lead % 2 == 0 ? q[lead] - a[lead] : angleDiff(a[lead], q[lead])) / d;
      ASSERT_GE(frac, -1e-12);
      ASSERT_LE(frac, 1 + 1e-12);
      const Eigen::VectorXd on = lerp(a, b, frac);
      for (Eigen::Index j = 0; j < 4; ++j)
        ASSERT_NEAR(j % 2 == 0 ? q[j] - on[j] : angleDiff(on[j], q[j]), 0.0, 1e-9) << "t " << t;
    }
  }
}

TEST(Trajectory, LimitsHoldAndBindWhenSampledEveryMillisecond) {
  const Robot robot = Robot::prototype();
  std::mt19937 rng(21);
  const int n = test::randomCount(12);
  TrajectoryLimits custom;
  custom.jointVelocity = vec({0.3, 0.8, 0.6, 1.2});
  custom.jointAcceleration = vec({0.5, 1.5, 1.0, 3.0});
  custom.cableVelocity = 6.0;
  custom.cableAcceleration = 40.0;
  for (int i = 0; i < n; ++i) {
    std::vector<Eigen::VectorXd> path;
    for (int k = 0; k < 4; ++k) path.push_back(randomConfig(robot, rng));
    if (i % 3 == 1) path[2] = path[1] + vec({0.0, 0.05, 0.0, -0.02});  // a short, phi-only leg
    for (const TrajectoryLimits& limits : {TrajectoryLimits{}, custom}) {
      const Trajectory tr(robot, path, limits);
      for (const TrajectoryPiece& s : tr.pieces()) {
        const Peaks p = samplePeaks(tr, s.startTime, s.startTime + s.duration);
        const double tol = 1 + 1e-9;
        EXPECT_LE(p.jointVelocity, tol);
        EXPECT_LE(p.jointAcceleration, tol);
        EXPECT_LE(p.cableVelocity, tol);
        EXPECT_LE(p.cableAcceleration, tol);
        // The smallest duration: some limit is reached.
        const double active = std::max({p.jointVelocity, std::sqrt(p.jointAcceleration), p.cableVelocity,
                                        std::sqrt(p.cableAcceleration)});
        EXPECT_GT(active, 0.999) << "segment " << s.fromWaypoint << " is slower than the limits need";
      }
    }
  }
}

TEST(Trajectory, DerivativesAreConsistent) {
  const Robot robot = Robot::prototype();
  std::mt19937 rng(5);
  std::vector<Eigen::VectorXd> path{randomConfig(robot, rng), randomConfig(robot, rng), randomConfig(robot, rng)};
  const Trajectory tr(robot, path);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double e = 1e-6;
  for (int i = 0; i < 200; ++i) {
    const double t = e + (tr.duration() - 2 * e) * u(rng);
    const TrajectoryState s = tr.state(t), lo = tr.state(t - e), hi = tr.state(t + e);
    for (Eigen::Index j = 0; j < 4; ++j) {
      const double dq = j % 2 == 0 ? hi.position[j] - lo.position[j] : angleDiff(lo.position[j], hi.position[j]);
      EXPECT_NEAR(s.velocity[j], dq / (2 * e), 1e-6);
      EXPECT_NEAR(s.acceleration[j], (hi.velocity[j] - lo.velocity[j]) / (2 * e), 1e-5);
    }
    for (Eigen::Index k = 0; k < 6; ++k) {
      EXPECT_NEAR(s.cableVelocity[k], (hi.cables[k] - lo.cables[k]) / (2 * e), 1e-5);
      EXPECT_NEAR(s.cableAcceleration[k], (hi.cableVelocity[k] - lo.cableVelocity[k]) / (2 * e), 1e-4);
    }
    EXPECT_LT((s.cables - cableChanges(robot, s.position)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Trajectory, FreePathStaysCollisionFreeEveryMillisecond) {
  const Robot robot = Robot::prototype();
  const AnnulusChecker checker = defaultChecker(robot);
  const auto path = example1Neighbourhood();
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    ASSERT_TRUE(straightSegmentFree(checker, path[i], path[i + 1])) << "segment " << i;
  const Trajectory tr(robot, path);
  Eigen::VectorXd q(4), qd(4), qdd(4);
  for (double t = 0; t <= tr.duration() + 1e-3; t += 1e-3) {
    tr.evaluateJoints(t, q, qd, qdd);
    ASSERT_TRUE(checker.isValid(q)) << "t = " << t << " q = " << q.transpose();
  }
}

TEST(Trajectory, PhiCrossingZeroMovesTheShortWay) {
  const Robot robot = Robot::prototype();
  const std::vector<Eigen::VectorXd> path{vec({0.8, 6.0, 0.5, 0.2}), vec({0.9, 0.3, 0.6, 6.1}),
                                          vec({1.0, 0.5, 0.6, 5.9})};
  // The same motion written without the wrap.
  const std::vector<Eigen::VectorXd> unwrapped{vec({0.8, 6.0, 0.5, 0.2}),
                                               vec({0.9, 0.3 + kTwoPi, 0.6, 6.1 - kTwoPi}),
                                               vec({1.0, 0.5 + kTwoPi, 0.6, 5.9 - kTwoPi})};
  const Trajectory tr(robot, path), ref(robot, unwrapped);
  EXPECT_NEAR(tr.duration(), ref.duration(), 1e-12);
  // Short leg: phi1 moves +0.583 rad, phi2 -0.383 rad; not the long way round (~5.7 rad).
  EXPECT_LT(tr.pieces()[0].duration, 3.0);
  Eigen::VectorXd q(4), qd(4), qdd(4), r(4), rd(4), rdd(4);
  for (double t = 0; t <= tr.duration(); t += 1e-3) {
    tr.evaluateJoints(t, q, qd, qdd);
    ref.evaluateJoints(t, r, rd, rdd);
    ASSERT_GE(q[1], 0.0);
    ASSERT_LT(q[1], kTwoPi);
    ASSERT_NEAR(angleDiff(r[1], q[1]), 0.0, 1e-12);
    ASSERT_NEAR(angleDiff(r[3], q[3]), 0.0, 1e-12);
    // phi1 stays on the short arc [6.0, 2 pi) u [0, 0.5].
    ASSERT_TRUE(q[1] >= 6.0 - 1e-12 || q[1] <= 0.5 + 1e-12) << q[1];
    ASSERT_TRUE(q[3] >= 5.9 - 1e-12 || q[3] <= 0.2 + 1e-12) << q[3];
    ASSERT_GE(qd[1], -1e-12);  // phi1 only increases through 0
  }
  // And blended.
  const NoObstacles none{BodyModel(robot)};
  TrajectoryOptions blend;
  blend.blend = true;
  const Trajectory tb(robot, path, {}, blend, &none);
  EXPECT_EQ(tb.numBlendedPieces(), 2u);
  for (double t = 0; t <= tb.duration(); t += 1e-3) {
    tb.evaluateJoints(t, q, qd, qdd);
    ASSERT_TRUE(q[1] >= 6.0 - 1e-12 || q[1] <= 0.5 + 1e-12) << q[1];
  }
}

TEST(Trajectory, CableColumnsEqualIK1OfJointColumns) {
  const Robot robot = Robot::prototype();
  const Trajectory tr(robot, example1Neighbourhood());
  EXPECT_EQ(tr.csvHeader(), "t,theta1,phi1,theta2,phi2,dl1_1,dl1_2,dl1_3,dl2_1,dl2_2,dl2_3");
  const Eigen::MatrixXd table = tr.sample();
  ASSERT_EQ(table.cols(), 11);
  EXPECT_EQ(table.rows(), static_cast<Eigen::Index>(std::floor(tr.duration() / 0.05)) + 2);
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    if (r + 1 < table.rows()) {
      EXPECT_NEAR(table(r, 0), 0.05 * static_cast<double>(r), 1e-12);
    }
    const Eigen::VectorXd q = table.row(r).segment(1, 4).transpose();
    const Eigen::VectorXd dl = table.row(r).segment(5, 6).transpose();
    EXPECT_LT((dl - cableChanges(robot, q)).cwiseAbs().maxCoeff(), 1e-12) << "row " << r;
  }
  // The last row is the goal, at the end.
  EXPECT_DOUBLE_EQ(table(table.rows() - 1, 0), tr.duration());
  const Eigen::VectorXd goal = example1Neighbourhood().back();
  EXPECT_LT((table.row(table.rows() - 1).segment(1, 4).transpose() - goal).cwiseAbs().maxCoeff(), 1e-12);

  // CSV text: the header and then the table.
  const std::string csv = tr.toCsv();
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, tr.csvHeader());
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, table.rows());
  const std::string file = std::string(CCPLAN_BINARY_DIR) + "/test_trajectory_out.csv";
  tr.writeCsv(file);
  std::ifstream f(file);
  std::stringstream back;
  back << f.rdbuf();
  EXPECT_EQ(back.str(), csv);
  std::remove(file.c_str());
  EXPECT_THROW(tr.writeCsv("/nonexistent-dir/x.csv"), std::runtime_error);
}

TEST(Trajectory, OtherRobotsGetTheAnalogousHeader) {
  const double d = kPi / 180.0;
  const Robot robot({Segment{120, 10, 7.25, {0, 120 * d, 240 * d}},
                     Segment{100, 8, 7.0, {40 * d, 160 * d, 280 * d}},
                     Segment{80, 6, 6.5, {80 * d, 200 * d, 320 * d, 20 * d}}});
  const Trajectory tr(robot, {vec({0.1, 0, 0.2, 1, 0.3, 2}), vec({0.5, 1, 0.1, 2, 0.9, 3})});
  EXPECT_EQ(tr.csvHeader(),
            "t,theta1,phi1,theta2,phi2,theta3,phi3,dl1_1,dl1_2,dl1_3,dl2_1,dl2_2,dl2_3,dl3_1,dl3_2,dl3_3,dl3_4");
  const Eigen::MatrixXd table = tr.sample(0.1);
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    const Eigen::VectorXd q = table.row(r).segment(1, 6).transpose();
    EXPECT_LT((table.row(r).segment(7, 10).transpose() - cableChanges(robot, q)).cwiseAbs().maxCoeff(), 1e-12);
  }
  const Peaks p = samplePeaks(tr, 0, tr.duration());
  EXPECT_LE(std::max({p.jointVelocity, p.jointAcceleration, p.cableVelocity, p.cableAcceleration}), 1 + 1e-9);
}

TEST(Trajectory, DurationScalesEverySegment) {
  const Robot robot = Robot::prototype();
  const auto path = example1Neighbourhood();
  const Trajectory fast(robot, path);
  TrajectoryOptions opt;
  opt.duration = 2.5 * fast.duration();
  const Trajectory slow(robot, path, {}, opt);
  EXPECT_DOUBLE_EQ(slow.duration(), 2.5 * fast.duration());
  EXPECT_NEAR(slow.minimumDuration(), fast.duration(), 1e-12);
  for (std::size_t k = 0; k < fast.pieces().size(); ++k)
    EXPECT_NEAR(slow.pieces()[k].duration, 2.5 * fast.pieces()[k].duration, 1e-9);
  for (double t = 0; t <= fast.duration(); t += 0.01) {
    const TrajectoryState a = fast.state(t), b = slow.state(2.5 * t);
    for (Eigen::Index j = 0; j < 4; ++j) {
      EXPECT_NEAR(angleDiff(a.position[j], b.position[j]), 0.0, 1e-9);
      EXPECT_NEAR(b.velocity[j], a.velocity[j] / 2.5, 1e-9);
      EXPECT_NEAR(b.acceleration[j], a.acceleration[j] / 6.25, 1e-9);
    }
  }
  // Shorter than the limits allow: an error, unless explicitly allowed.
  opt.duration = 0.5 * fast.duration();
  EXPECT_NE(thrownMessage([&] { Trajectory(robot, path, {}, opt); }).find("shorter than"), std::string::npos);
  opt.enforceLimits = false;
  const Trajectory rushed(robot, path, {}, opt);
  EXPECT_DOUBLE_EQ(rushed.duration(), 0.5 * fast.duration());
  EXPECT_GT(samplePeaks(rushed, 0, rushed.duration()).jointVelocity, 1.5);
}

TEST(Trajectory, SingleWaypointAndDuplicates) {
  const Robot robot = Robot::prototype();
  const Eigen::VectorXd q0 = vec({0.5, 7.0, 0.2, -1.0});  // phi given unwrapped
  const Trajectory still(robot, {q0});
  EXPECT_EQ(still.duration(), 0.0);
  EXPECT_TRUE(still.pieces().empty());
  const TrajectoryState s = still.state(3.0);
  EXPECT_NEAR(s.position[1], wrapAngle(7.0), 1e-15);
  EXPECT_NEAR(s.position[3], wrapAngle(-1.0), 1e-15);
  EXPECT_EQ(s.velocity.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(still.sample().rows(), 1);
  // With a duration: a hold.
  TrajectoryOptions opt;
  opt.duration = 1.0;
  const Trajectory hold(robot, {q0}, {}, opt);
  EXPECT_EQ(hold.duration(), 1.0);
  EXPECT_EQ(hold.sample().rows(), 21);
  EXPECT_NEAR(hold.state(0.4).position[0], 0.5, 1e-15);
  // Repeated waypoints (also equal modulo 2 pi) are merged.
  const Eigen::VectorXd q1 = vec({0.9, 1.0, 0.4, 2.0});
  const Trajectory a(robot, {q0, q1}), b(robot, {q0, q0, vec({0.5, 7.0 - kTwoPi, 0.2, -1.0}), q1, q1});
  EXPECT_EQ(b.pieces().size(), 1u);
  EXPECT_EQ(b.pieces()[0].fromWaypoint, 0u);  // the first of the merged run
  EXPECT_EQ(b.pieces()[0].toWaypoint, 3u);
  EXPECT_NEAR(a.duration(), b.duration(), 1e-12);
}

// ---- planned paths ---------------------------------------------------------------------------------

TEST(Trajectory, PlannedExample1IsCollisionFreeEveryMillisecond) {
  // Paths from the planner itself (both planners, several seeds), timed rest-to-rest and
  // blended: every configuration sampled every 1 ms passes the checker, and no limit is
  // exceeded.
  const Robot robot = Robot::prototype();
  const auto checker = test::defaultAnnulus();
  PlanProblem problem;
  problem.checker = checker;
  problem.start = test::example1Start();
  problem.goal = test::example1Goal();
  TrajectoryOptions blend;
  blend.blend = true;
  Eigen::VectorXd q(4), qd(4), qdd(4);
  for (const char* planner : {"irrt", "rrtconnect"}) {
    for (int seed = 0; seed < test::randomCount(3); ++seed) {
      PlanOptions o;
      o.planner = planner;
      o.seed = static_cast<std::uint32_t>(seed);
      const PlanResult r = plan(problem, o);
      ASSERT_TRUE(r.solved()) << planner << " seed " << seed << ": " << r.message;
      ASSERT_GE(r.path.size(), 3u);  // Example 1's straight motion is blocked by the conductor
      for (const Trajectory& tr : {Trajectory(robot, r.path), Trajectory(robot, r.path, {}, blend, checker.get())}) {
        for (double t = 0; t <= tr.duration() + 1e-3; t += 1e-3) {
          tr.evaluateJoints(t, q, qd, qdd);
          ASSERT_TRUE(checker->isValid(q)) << planner << " seed " << seed << " t = " << t << " q = " << q.transpose();
        }
        const Peaks p = samplePeaks(tr, 0, tr.duration());
        EXPECT_LE(std::max({p.jointVelocity, p.jointAcceleration, p.cableVelocity, p.cableAcceleration}), 1 + 1e-9);
        // Starts at the start, ends at the goal, at rest.
        tr.evaluateJoints(0.0, q, qd, qdd);
        EXPECT_LT((q - r.path.front()).cwiseAbs().maxCoeff(), 1e-12);
        tr.evaluateJoints(tr.duration(), q, qd, qdd);
        for (Eigen::Index j = 0; j < 4; ++j) EXPECT_NEAR(angleDiff(r.path.back()[j], q[j]), 0.0, 1e-12);
        EXPECT_LT(qd.cwiseAbs().maxCoeff(), 1e-12);
      }
    }
  }
}

TEST(Trajectory, DirectProblemIsASingleQuintic) {
  // Example 2: the straight motion is free, IRRT-Connect (with pruning) returns start and goal,
  // and the trajectory is one rest-to-rest quintic: every joint peaks at 15/8 dq_j / T in
  // velocity and 10/sqrt(3) dq_j / T^2 in acceleration (dense sampling, not the formula used
  // inside).
  const Robot robot = Robot::prototype();
  PlanProblem problem;
  problem.checker = test::defaultAnnulus();
  problem.start = test::example2Start();
  problem.goal = test::example2Goal();
  const PlanResult r = plan(problem, {});
  ASSERT_TRUE(r.solved()) << r.message;
  ASSERT_EQ(r.path.size(), 2u);
  const Trajectory tr(robot, r.path);
  ASSERT_EQ(tr.pieces().size(), 1u);
  const double T = tr.duration();
  EXPECT_EQ(tr.pieces()[0].duration, T);
  Eigen::VectorXd dq(4);
  for (Eigen::Index j = 0; j < 4; ++j)
    dq[j] = j % 2 == 0 ? r.path[1][j] - r.path[0][j] : angleDiff(r.path[0][j], r.path[1][j]);
  Eigen::VectorXd q(4), qd(4), qdd(4), vmax = Eigen::VectorXd::Zero(4), amax = Eigen::VectorXd::Zero(4);
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    tr.evaluateJoints(T * i / n, q, qd, qdd);
    vmax = vmax.cwiseMax(qd.cwiseAbs());
    amax = amax.cwiseMax(qdd.cwiseAbs());
  }
  for (Eigen::Index j = 0; j < 4; ++j) {
    EXPECT_NEAR(vmax[j], 15.0 / 8.0 * std::abs(dq[j]) / T, 1e-9) << "joint " << j;
    EXPECT_NEAR(amax[j], 10.0 / std::sqrt(3.0) * std::abs(dq[j]) / (T * T), 1e-6) << "joint " << j;
  }
}

// ---- blending ----------------------------------------------------------------------------------

TEST(Trajectory, BlendPassesWaypointsCollisionFreeWithinLimits) {
  const Robot robot = Robot::prototype();
  const AnnulusChecker checker = defaultChecker(robot);
  const auto path = example1Neighbourhood();
  TrajectoryOptions opt;
  opt.blend = true;
  const Trajectory rest(robot, path), tb(robot, path, {}, opt, &checker);
  EXPECT_EQ(tb.numBlendFallbacks(), 0u);
  EXPECT_EQ(tb.numBlendedPieces(), path.size() - 1);
  EXPECT_GT(tb.numBlendChecks(), 0u);
  EXPECT_LT(tb.duration(), rest.duration());
  // Some interior waypoint is passed moving.
  double passing = 0;
  for (std::size_t k = 1; k < tb.pieces().size(); ++k)
    passing = std::max(passing, tb.state(tb.pieces()[k].startTime).velocity.cwiseAbs().maxCoeff());
  EXPECT_GT(passing, 0.05);
  // Collision-free every millisecond, within every limit, and C2 (no velocity jumps).
  Eigen::VectorXd q(4), qd(4), qdd(4), pd(4), pdd(4);
  tb.evaluateJoints(0, q, pd, pdd);
  for (double t = 0; t <= tb.duration() + 1e-3; t += 1e-3) {
    tb.evaluateJoints(t, q, qd, qdd);
    ASSERT_TRUE(checker.isValid(q)) << "t = " << t;
    ASSERT_LT((qd - pd).cwiseAbs().maxCoeff(), 5e-3);
    ASSERT_LT((qdd - pdd).cwiseAbs().maxCoeff(), 5e-2);
    pd = qd;
    pdd = qdd;
  }
  const Peaks p = samplePeaks(tb, 0, tb.duration());
  EXPECT_LE(std::max({p.jointVelocity, p.jointAcceleration, p.cableVelocity, p.cableAcceleration}), 1 + 1e-9);
}

TEST(Trajectory, BlendFallsBackWhereItWouldCollide) {
  const Robot robot = Robot::prototype();
  const AnnulusChecker checker = defaultChecker(robot);
  const auto path = cornerPath();
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    ASSERT_TRUE(straightSegmentFree(checker, path[i], path[i + 1])) << "segment " << i;
  TrajectoryOptions opt;
  opt.blend = true;
  Eigen::VectorXd q(4), qd(4), qdd(4);
  // Unverified (no obstacles seen), the blend cuts into the conductor...
  const NoObstacles none{BodyModel(robot)};
  const Trajectory naive(robot, path, {}, opt, &none);
  EXPECT_EQ(naive.numBlendedPieces(), 4u);
  double worst = INFINITY;
  for (double t = 0; t <= naive.duration(); t += 1e-3) {
    naive.evaluateJoints(t, q, qd, qdd);
    worst = std::min(worst, checker.clearance(q));
  }
  EXPECT_LT(worst, -1.0);
  // ... so against the real checker the first leg falls back to rest-to-rest, and the rest of
  // the path is still blended (re-timed from the new stop at waypoint 1).
  const Trajectory tb(robot, path, {}, opt, &checker);
  EXPECT_GE(tb.numBlendFallbacks(), 1u);
  ASSERT_EQ(tb.pieces().size(), 4u);
  EXPECT_FALSE(tb.pieces()[0].blended);
  EXPECT_TRUE(tb.pieces()[2].blended);
  EXPECT_TRUE(tb.pieces()[3].blended);
  const double stopAt = tb.pieces()[1].startTime;
  EXPECT_LT(tb.state(stopAt).velocity.cwiseAbs().maxCoeff(), 1e-12);
  for (double t = 0; t <= tb.duration() + 1e-3; t += 1e-3) {
    tb.evaluateJoints(t, q, qd, qdd);
    ASSERT_TRUE(checker.isValid(q)) << "t = " << t;
  }
  const Peaks p = samplePeaks(tb, 0, tb.duration());
  EXPECT_LE(std::max({p.jointVelocity, p.jointAcceleration, p.cableVelocity, p.cableAcceleration}), 1 + 1e-9);
}

TEST(Trajectory, RandomBlendsRespectLimitsAndJointBounds) {
  const Robot robot = Robot::prototype();
  const NoObstacles none{BodyModel(robot)};
  std::mt19937 rng(8);
  TrajectoryOptions opt;
  opt.blend = true;
  std::size_t blended = 0, legs = 0;
  for (int i = 0; i < test::randomCount(8); ++i) {
    std::vector<Eigen::VectorXd> path{randomConfig(robot, rng)};
    std::normal_distribution<double> step(0.0, 0.4);
    while (path.size() < 6) {
      Eigen::VectorXd q = path.back();
      for (Eigen::Index j = 0; j < 4; ++j) q[j] += step(rng);
      if (i % 2 == 0) q[0] = std::min(std::abs(q[0]), robot.segment(0).thetaMax);  // graze theta = 0
      if (robot.inBounds(q)) path.push_back(q);
    }
    const Trajectory tb(robot, path, {}, opt, &none);
    blended += tb.numBlendedPieces();
    legs += tb.pieces().size();
    // Blending is for speed: never slower than stopping at every waypoint.
    EXPECT_LE(tb.duration(), Trajectory(robot, path).duration() * (1.0 + 1e-12));
    const Peaks p = samplePeaks(tb, 0, tb.duration());
    EXPECT_LE(std::max({p.jointVelocity, p.jointAcceleration, p.cableVelocity, p.cableAcceleration}), 1 + 1e-9);
    Eigen::VectorXd q(4), qd(4), qdd(4);
    for (double t = 0; t <= tb.duration(); t += 1e-3) {
      tb.evaluateJoints(t, q, qd, qdd);
      ASSERT_TRUE(robot.inBounds(q)) << "t = " << t << " q = " << q.transpose();
    }
  }
  EXPECT_GT(blended, legs / 3);  // the blends are exercised, not all refused
}

TEST(Trajectory, BlendWithoutCheckerIsRefused) {
  const Robot robot = Robot::prototype();
  TrajectoryOptions opt;
  opt.blend = true;
  EXPECT_NE(thrownMessage([&] { Trajectory(robot, example1Neighbourhood(), {}, opt); })
                .find("blend needs a collision checker"),
            std::string::npos);
}

/** The prototype with bends allowed up to pi (Robot allows it; the prototype stops at 2 pi / 3). */
Robot wideBendRobot() {
  const double d = kPi / 180.0;
  return Robot({Segment{173, 18, 7.25, {0, 120 * d, 240 * d}, 0.0, kPi},
                Segment{101, 12, 7.25, {60 * d, 180 * d, 300 * d}, 0.0, kPi}});
}

TEST(Trajectory, PointMotionGainsBoundSphereMotion) {
  for (const Robot& robot : {Robot::prototype(), wideBendRobot()}) {
  const BodyModel body(robot);
  std::mt19937 rng(3);
  // Small steps (the derivative bound) and large ones (its integral along a straight motion,
  // on which theta stays below the larger end value).
  std::normal_distribution<double> small(0.0, 1e-3), large(0.0, 0.3);
  Eigen::Matrix3Xd a(3, body.numSpheres()), b(3, body.numSpheres());
  for (int i = 0; i < test::randomCount(4000); ++i) {
    const Eigen::VectorXd q = randomConfig(robot, rng);
    Eigen::VectorXd q2 = q;
    for (Eigen::Index j = 0; j < 4; ++j) q2[j] += i % 2 ? small(rng) : large(rng);
    if (!robot.inBounds(q2)) continue;
    const Eigen::VectorXd upper = vec({std::max(q[0], q2[0]), std::max(q[2], q2[2])});
    const Eigen::VectorXd k = pointSpeedGains(robot, upper);
    body.centres(q, a);
    body.centres(q2, b);
    const double moved = (a - b).colwise().norm().maxCoeff();
    EXPECT_LE(moved, k.dot((q2 - q).cwiseAbs()) * (1 + 1e-6) + 1e-12);
  }
  }
}

TEST(Trajectory, BlendOfAWideBendRobotIsCollisionFreeWhenReCheckedDensely) {
  // Planned paths of a robot whose bends reach pi, blended, then re-checked every 0.2 ms by
  // isValid (independent of the blend certificate and its speed bound).
  const Robot robot = wideBendRobot();
  const auto checker = std::make_shared<AnnulusChecker>(BodyModel(robot), *Scene::defaultScene().cavity);
  std::mt19937 rng(11);
  int checked = 0, blended = 0;
  // At least the scaled count of paths and at least one that has a blended piece (a reduced
  // scale's single path may have none), so the blends are what gets re-checked.
  const int want = test::randomCount(4);
  for (int attempt = 0; attempt < 200 && (checked < want || blended == 0); ++attempt) {
    Eigen::VectorXd a = randomConfig(robot, rng), b = randomConfig(robot, rng);
    a[0] = 2.4 + 0.7 * std::uniform_real_distribution<double>(0, 1)(rng);  // past the radial factor's peak
    if (!checker->isValid(a) || !checker->isValid(b)) continue;
    PlanProblem problem;
    problem.robot = robot;
    problem.checker = checker;
    problem.start = a;
    problem.goal = b;
    PlanOptions po;
    po.seed = static_cast<std::uint32_t>(attempt);
    const PlanResult r = plan(problem, po);
    if (!r.solved() || r.path.size() < 3) continue;
    TrajectoryOptions opt;
    opt.blend = true;
    const Trajectory tr(robot, r.path, {}, opt, checker.get());
    blended += static_cast<int>(tr.numBlendedPieces());
    Eigen::VectorXd q(4), qd(4), qdd(4);
    for (double t = 0; t <= tr.duration() + 2e-4; t += 2e-4) {
      tr.evaluateJoints(std::min(t, tr.duration()), q, qd, qdd);
      ASSERT_TRUE(checker->isValid(q)) << "attempt " << attempt << " t = " << t;
    }
    ++checked;
  }
  EXPECT_GE(checked, want);
  EXPECT_GT(blended, 0);
}

// ---- real-time evaluation -----------------------------------------------------------------------

TEST(Trajectory, EvaluateDoesNotAllocate) {
  const Robot robot = Robot::prototype();
  const AnnulusChecker checker = defaultChecker(robot);
  TrajectoryOptions opt;
  opt.blend = true;
  const Trajectory tr(robot, example1Neighbourhood(), {}, opt, &checker);
  Eigen::VectorXd q(4), qd(4), qdd(4), dl(6), dld(6), dldd(6);
  ASSERT_TRUE(allocationCounterSeesEigen());
  gCounting = true;
  double sum = 0;
  for (int i = -10; i < 5000; ++i) {
    const double t = i * 0.003;
    tr.evaluate(t, q, qd, qdd, dl, dld);
    tr.evaluate(t, q, qd, qdd, dl, dld, dldd);
    tr.evaluateJoints(t, q, qd, qdd);
    sum += q[0] + dl[0] + dld[0] + dldd[0];
  }
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// ---- export ---------------------------------------------------------------------------------

TEST(Trajectory, JsonExport) {
  const Robot robot = Robot::prototype();
  const Trajectory tr(robot, example1Neighbourhood());
  const nlohmann::json j = nlohmann::json::parse(tr.toJson(0.1));
  EXPECT_EQ(j.at("format"), "ccplan.trajectory");
  EXPECT_DOUBLE_EQ(j.at("duration_s").get<double>(), tr.duration());
  EXPECT_DOUBLE_EQ(j.at("period_s").get<double>(), 0.1);
  EXPECT_EQ(j.at("columns").size(), 11u);
  EXPECT_EQ(j.at("columns")[5], "dl1_1");
  EXPECT_EQ(j.at("pieces").size(), 7u);
  EXPECT_EQ(j.at("waypoints").size(), 8u);
  const Eigen::MatrixXd table = tr.sample(0.1);
  ASSERT_EQ(j.at("samples").size(), static_cast<std::size_t>(table.rows()));
  EXPECT_DOUBLE_EQ(j.at("samples")[3][7].get<double>(), table(3, 7));
  EXPECT_DOUBLE_EQ(j.at("limits").at("cable_velocity_mm_s").get<double>(), 10.0);
}

// ---- bad input -----------------------------------------------------------------------------------

TEST(Trajectory, BadInputThrowsNamingTheProblem) {
  const Robot robot = Robot::prototype();
  const auto path = example1Neighbourhood();
  auto withOptions = [&](auto edit) {
    TrajectoryOptions o;
    edit(o);
    return thrownMessage([&] { Trajectory(robot, path, {}, o); });
  };
  auto withLimits = [&](auto edit) {
    TrajectoryLimits l;
    edit(l);
    return thrownMessage([&] { Trajectory(robot, path, l); });
  };
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos ? ::testing::AssertionSuccess()
                                               : ::testing::AssertionFailure() << "message: " << msg;
  };
  EXPECT_TRUE(has(withOptions([](TrajectoryOptions& o) { o.duration = -1.0; }), "TrajectoryOptions.duration must be > 0"));
  EXPECT_TRUE(has(withOptions([](TrajectoryOptions& o) { o.duration = 0.0; }), "TrajectoryOptions.duration must be > 0"));
  EXPECT_TRUE(has(withOptions([](TrajectoryOptions& o) { o.duration = std::nan(""); }), "TrajectoryOptions.duration"));
  EXPECT_TRUE(has(withOptions([](TrajectoryOptions& o) { o.period = 0.0; }), "TrajectoryOptions.period must be > 0"));
  EXPECT_TRUE(has(withOptions([](TrajectoryOptions& o) { o.period = -0.05; }), "TrajectoryOptions.period"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.cableVelocity = std::nan(""); }), "TrajectoryLimits.cableVelocity"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.thetaAcceleration = 0.0; }), "TrajectoryLimits.thetaAcceleration"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.phiVelocity = -1.0; }), "TrajectoryLimits.phiVelocity"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.cableAcceleration = INFINITY; }), "TrajectoryLimits.cableAcceleration"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.jointVelocity = vec({1, 1, 1}); }), "TrajectoryLimits.jointVelocity has 3 values"));
  EXPECT_TRUE(has(withLimits([](TrajectoryLimits& l) { l.jointAcceleration = vec({1, std::nan(""), 1, 1}); }),
                  "TrajectoryLimits.jointAcceleration[1]"));
  EXPECT_TRUE(has(thrownMessage([&] { Trajectory(robot, {}); }), "path is empty"));
  EXPECT_TRUE(has(thrownMessage([&] { Trajectory(robot, {path[0], vec({1, 2, 3})}); }), "path[1]: configuration has 3 values"));
  EXPECT_TRUE(has(thrownMessage([&] { Trajectory(robot, {path[0], vec({1, std::nan(""), 0.5, 1})}); }), "path[1]: phi1 is not finite"));
  EXPECT_TRUE(has(thrownMessage([&] { Trajectory(robot, {vec({3.0, 0, 0.5, 1})}); }), "path[0]: theta1"));
  const AnnulusChecker checker = defaultChecker(robot);
  const Robot three({Segment{120, 10, 7.25, {0, 2, 4}}, Segment{100, 8, 7, {1, 3, 5}}, Segment{80, 6, 6.5, {0.5, 2.5, 4.5}}});
  TrajectoryOptions blend;
  blend.blend = true;
  EXPECT_TRUE(has(thrownMessage([&] { Trajectory(three, {vec({0.1, 0, 0.1, 0, 0.1, 0})}, {}, blend, &checker); }),
                  "checker models another robot than the trajectory's (4 vs 6 joints"));

  const Trajectory tr(robot, path);
  EXPECT_TRUE(has(thrownMessage([&] { tr.sample(0.0); }), "period must be > 0"));
  EXPECT_TRUE(has(thrownMessage([&] { tr.toCsv(-1.0); }), "period must be > 0"));
  EXPECT_TRUE(has(thrownMessage([&] { tr.sample(1e-12); }), "more than 1e8 samples"));
  Eigen::VectorXd q(4), qd(4), qdd(4), dl(6), dld(6), bad(5);
  EXPECT_TRUE(has(thrownMessage([&] { tr.evaluate(std::nan(""), q, qd, qdd, dl, dld); }), "t is NaN"));
  EXPECT_TRUE(has(thrownMessage([&] { tr.evaluate(0.0, bad, qd, qdd, dl, dld); }), "joint buffers must have 4"));
  EXPECT_TRUE(has(thrownMessage([&] { tr.evaluate(0.0, q, qd, qdd, dl, bad); }), "cable buffers must have 6"));
  // Clamping: before the start and after the end.
  tr.evaluate(-5.0, q, qd, qdd, dl, dld);
  EXPECT_LT((q - path.front()).cwiseAbs().maxCoeff(), 1e-12);
  tr.evaluate(1e9, q, qd, qdd, dl, dld);
  EXPECT_LT((q - path.back()).cwiseAbs().maxCoeff(), 1e-12);
}
