// The certified motion check (motion/certified_motion.hpp) and the OMPL adapters: the speed bound against
// dense finite differences, accepted motions re-checked densely, the paper's examples.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include "ccplan/planning/ompl/adapters.hpp"
#include "support/scenarios.hpp"
#include "support/test_util.hpp"

using namespace ccplan;

namespace {

using test::randomConfig;

Eigen::VectorXd randomNear(const Robot& robot, const Eigen::VectorXd& q, double radius, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-radius, radius);
  Eigen::VectorXd out = q;
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    out[2 * i] = std::clamp(q[2 * i] + u(rng), robot.segment(i).thetaMin, robot.segment(i).thetaMax);
    out[2 * i + 1] = wrapAngle(q[2 * i + 1] + u(rng));
  }
  return out;
}

}  // namespace

TEST(MotionBound, HoldsAgainstDenseFiniteDifferences) {
  const double d = kPi / 180.0;
  const Robot three({Segment{120, 10, 7.25, {0, 120 * d, 240 * d}}, Segment{100, 8, 7.0, {40 * d, 160 * d, 280 * d}},
                     Segment{80, 6, 6.5, {80 * d, 200 * d, 320 * d}}});
  // Bends up to pi: past theta = 2.33 rad the radial factor (1 - cos t)/t falls, so only its
  // running maximum bounds the speed at the bends an interpolated motion passes through.
  const Robot wide({Segment{173, 18, 7.25, {0, 120 * d, 240 * d}, 0.0, kPi},
                    Segment{101, 12, 7.25, {60 * d, 180 * d, 300 * d}, 0.0, kPi}});
  for (const Robot& robot : {Robot::prototype(), three, wide}) {
    const BackboneGrid grid(robot, 1.0);  // every mm of the backbone
    Eigen::Matrix3Xd p0(3, static_cast<Eigen::Index>(grid.numPoints())), p1 = p0;
    std::mt19937 rng(42);
    double worstRatio = 0.0;
    const int count = test::randomCount(300);
    for (int n = 0; n < count; ++n) {
      const Eigen::VectorXd a = randomConfig(robot, rng);
      const Eigen::VectorXd b = n % 3 == 0 ? randomConfig(robot, rng) : randomNear(robot, a, 0.3, rng);
      Eigen::VectorXd dq(a.size());
      motionDelta(a, b, dq);
      const double bound = pointSpeedBound(robot, a, dq);
      const int steps = 200;
      for (int k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) / steps, h = 1.0 / steps;
        grid.compute(a + t * dq, p0);
        grid.compute(a + (t + h) * dq, p1);
        const double moved = (p1 - p0).colwise().norm().maxCoeff();
        ASSERT_LE(moved, bound * h * (1.0 + 1e-9) + 1e-12) << "config " << n << " t " << t;
        if (bound > 0) worstRatio = std::max(worstRatio, moved / (bound * h));
      }
    }
    // The bound is not vacuous: somewhere the real motion comes within a factor 3 of it.
    EXPECT_GT(worstRatio, 0.33);
  }
}

TEST(CertifiedMotion, PaperExamples) {
  const auto checker = test::defaultAnnulus();
  EXPECT_TRUE(checker->isValid(test::example1Start()));
  EXPECT_TRUE(checker->isValid(test::example1Goal()));
  const MotionCheck m1 = certifiedMotionCheck(*checker, test::example1Start(), test::example1Goal());
  EXPECT_FALSE(m1.valid);  // the straight segment passes through the conductor
  EXPECT_GT(test::denseFirstCollision(*checker, test::example1Start(), test::example1Goal()), 0.0);
  // Everything up to the reported fraction is free.
  EXPECT_LT(test::denseFirstCollision(*checker, test::example1Start(),
                                      interpolateMotion(test::example1Start(), test::example1Goal(), m1.lastValidFraction)),
            0.0);
  const MotionCheck m2 = certifiedMotionCheck(*checker, test::example2Start(), test::example2Goal());
  EXPECT_TRUE(m2.valid);
  EXPECT_DOUBLE_EQ(m2.lastValidFraction, 1.0);
  EXPECT_LT(test::denseFirstCollision(*checker, test::example2Start(), test::example2Goal()), 0.0);
}

TEST(CertifiedMotion, AcceptedMotionsAreDenselyFree) {
  const auto checker = test::defaultAnnulus();
  const Robot& robot = checker->robot();
  std::mt19937 rng(7);
  const int wanted = test::randomCount(1000);
  int accepted = 0, rejected = 0, tries = 0;
  while (accepted < wanted && tries < 400 * wanted) {
    ++tries;
    const Eigen::VectorXd a = randomConfig(robot, rng);
    if (!checker->isValid(a)) continue;
    // Every other motion starts within 3 mm of contact, where the march takes small steps; every
    // third goes to a configuration anywhere (often across the conductor: rejections), the
    // others to one within 0.4 rad.
    if (tries % 2 == 0 && checker->clearance(a) >= 3.0) continue;
    const Eigen::VectorXd b = tries % 3 == 0 ? randomConfig(robot, rng) : randomNear(robot, a, 0.4, rng);
    if (!checker->isValid(b)) continue;
    const MotionCheck m = certifiedMotionCheck(*checker, a, b);
    if (!m.valid) {
      ++rejected;
      // The part before lastValidFraction is free as promised.
      if (m.lastValidFraction > 0.0) {
        ASSERT_LT(test::denseFirstCollision(*checker, a, interpolateMotion(a, b, m.lastValidFraction)), 0.0);
      }
      continue;
    }
    ++accepted;
    ASSERT_LT(test::denseFirstCollision(*checker, a, b), 0.0) << "accepted motion " << accepted << " collides";
  }
  EXPECT_EQ(accepted, wanted);
  EXPECT_GT(rejected, wanted / 20);  // the sample did contain motions near obstacles
}

TEST(CertifiedMotion, LookAheadAcceptsWhatIsClearAndSpendsLessThanAPlainMarch) {
  // The march's look-ahead steps (motion/certified_motion.hpp) against a plain march written
  // here from the bound alone (step c / speed from the start until the end, no probes, no
  // look-ahead), on long motions (1 to 2.5 rad per joint) whose configurations all stay above
  // twice the floor (the least clearance of a dense sample every 0.02 of t, less the bound's
  // travel over 0.01): both must accept, since no evaluated point can fall below the floor, and
  // the check must spend fewer evaluations. Measured on this sample: 0.86 of the plain count
  // (0.84 at CCPLAN_TEST_SCALE=0.2), and 0.93 (0.90) with the look-ahead off (kAheadGuess = 0),
  // which fails the bound below; the probes, which a long motion pays first, keep it high. The
  // soundness of what it accepts is AcceptedMotionsAreDenselyFree's.
  const auto checker = test::defaultAnnulus();
  const Robot& robot = checker->robot();
  constexpr double floor = 0.1;
  std::mt19937 rng(21);
  const int wanted = test::randomCount(400);
  int clear = 0, tries = 0;
  std::size_t plainCount = 0, checkCount = 0;
  Eigen::VectorXd d(robot.dof());
  while (clear < wanted && tries < 100 * wanted) {
    ++tries;
    const Eigen::VectorXd a = randomConfig(robot, rng);
    const Eigen::VectorXd b = randomNear(robot, a, 1.0 + 0.5 * (tries % 4), rng);
    motionDelta(a, b, d);
    const double speed = pointSpeedBound(robot, a, d);
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 50; ++k) least = std::min(least, checker->clearance(interpolateMotion(a, b, k / 50.0)));
    if (!(least - 0.01 * speed >= 2.0 * floor)) continue;
    ++clear;
    const MotionCheck m = certifiedMotionCheck(*checker, a, b, floor);
    ASSERT_TRUE(m.valid) << "motion " << tries << " stays above " << least - 0.01 * speed << " mm";
    std::size_t plain = 1;
    for (double t = 0.0, c = checker->clearance(a); t < 1.0; ++plain) {
      t = std::min(1.0, t + c / speed);
      c = t >= 1.0 ? checker->clearance(b) : checker->clearance(interpolateMotion(a, b, t));
      ASSERT_GE(c, floor);
    }
    plainCount += plain;
    checkCount += m.evaluations;
  }
  ASSERT_EQ(clear, wanted);
  EXPECT_LT(static_cast<double>(checkCount), 0.88 * static_cast<double>(plainCount))
      << checkCount << " evaluations against a plain march's " << plainCount;
}

TEST(CertifiedMotion, KnownEndClearancesChangeOnlyTheCount) {
  // The ends' clearances given (as a planner's cache gives them) leave the outcome as it is,
  // bit for bit, and save evaluations: the start's, and the march's last steps, which the
  // end's clearance certifies from the other side.
  const auto checker = test::defaultAnnulus();
  const Robot& robot = checker->robot();
  std::mt19937 rng(11);
  const int count = test::randomCount(3000);
  std::size_t plain = 0, known = 0;
  int valid = 0, invalid = 0;
  for (int n = 0; n < count; ++n) {
    const Eigen::VectorXd a = randomConfig(robot, rng);
    const Eigen::VectorXd b = n % 4 == 0 ? randomConfig(robot, rng) : randomNear(robot, a, 0.3 + 0.1 * (n % 5), rng);
    const MotionCheck m0 = certifiedMotionCheck(*checker, a, b);
    MotionEnds ends;
    ends.start = checker->clearance(a);
    ends.end = checker->clearance(b);
    const MotionCheck m1 = certifiedMotionCheck(*checker, a, b, 0.1, ends);
    ASSERT_EQ(m0.valid, m1.valid) << "motion " << n;
    ASSERT_EQ(m0.lastValidFraction, m1.lastValidFraction) << "motion " << n;
    ASSERT_LT(m1.evaluations, std::max<std::size_t>(m0.evaluations, 1)) << "motion " << n;
    // Only the start known: the same again, and the end comes back once the march evaluated it.
    MotionEnds startOnly;
    startOnly.start = ends.start;
    const MotionCheck m2 = certifiedMotionCheck(*checker, a, b, 0.1, startOnly);
    ASSERT_EQ(m0.valid, m2.valid);
    ASSERT_EQ(m0.lastValidFraction, m2.lastValidFraction);
    ASSERT_EQ(m2.evaluations + 1, m0.evaluations);
    if (!std::isnan(startOnly.end)) {
      ASSERT_EQ(startOnly.end, ends.end);
    }
    plain += m0.evaluations;
    known += m1.evaluations;
    (m0.valid ? valid : invalid) += 1;
  }
  EXPECT_GT(valid, count / 10);
  EXPECT_GT(invalid, count / 10);
  EXPECT_LT(static_cast<double>(known), 0.9 * static_cast<double>(plain));
}

TEST(MotionBound, RadialFactorIsTheRunningMaximumOfItsFunction) {
  // radialFactor(t, sin(t/2)) = max of (1 - cos s)/s over s in [0, t], from the sine the gains
  // already have; its constant past the maximum is not below the maximum. The reference is the
  // definition in long double (its cancellation near 0 stays below 1e-12 relative here).
  const auto f = [](double s) {
    const long double x = s;
    return s < 1e-12 ? 0.5 * s : static_cast<double>((1.0L - std::cos(x)) / x);
  };
  EXPECT_GE(detail::kRadialMax, f(detail::kRadialArgMax));
  EXPECT_GE(detail::kRadialMax, f(detail::kRadialArgMax * (1.0 + 1e-9)));
  EXPECT_GE(detail::kRadialMax, f(detail::kRadialArgMax * (1.0 - 1e-9)));
  double runningMax = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const double t = kPi * k / 4000.0;
    runningMax = std::max(runningMax, f(t));
    const double r = detail::radialFactor(t, std::sin(0.5 * t));
    ASSERT_GE(r, runningMax * (1.0 - 1e-12)) << "t " << t;
    ASSERT_LE(r, detail::kRadialMax) << "t " << t;
    ASSERT_EQ(detail::radialFactor(-t, std::sin(0.5 * t)), r) << "t " << t;
  }
}

namespace {
/** The annulus test with another motionProbeParts(). */
class ProbePartsChecker final : public Checker {
 public:
  ProbePartsChecker(CheckerPtr inner, int parts) : Checker(inner->body()), inner_(std::move(inner)), parts_(parts) {}
  std::string name() const override { return "parts" + std::to_string(parts_); }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_->isValid(q); }
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_->clearance(q); }
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return inner_->closest(q); }
  int motionProbeParts() const override { return parts_; }

 private:
  CheckerPtr inner_;
  int parts_;
};
}  // namespace

TEST(CertifiedMotion, LongMotionsAreProbedAtTheCheckersParts) {
  // A long motion free at its probes stops after them (probeLong) with the checker's parts
  // evaluated and no other eighth (those in a certified end interval are left out too). A
  // checker naming other parts is refused with a message that names it.
  const auto annulus = test::defaultAnnulus();
  const Robot& robot = annulus->robot();
  EXPECT_EQ(annulus->motionProbeParts(), 4);
  std::mt19937 rng(13);
  int probedOnly[3] = {0, 0, 0};
  for (int n = 0; n < test::randomCount(600); ++n) {
    const Eigen::VectorXd a = randomConfig(robot, rng), b = randomNear(robot, a, 1.5, rng);
    for (const int parts : {2, 4, 8}) {
      const ProbePartsChecker checker(annulus, parts);
      MotionEnds ends;
      const MotionCheck m = certifiedMotionCheck(checker, a, b, 0.1, ends, MotionDepth::probeLong);
      if (!m.probedOnly) continue;
      ++probedOnly[parts / 4];
      int evaluated = 0;
      for (int i = 0; i < kMotionProbes; ++i) {
        if ((i + 1) % (8 / parts) != 0) {
          ASSERT_TRUE(std::isnan(ends.probes[i])) << "parts " << parts << " probe " << i;
        }
        evaluated += !std::isnan(ends.probes[i]);
      }
      ASSERT_LE(evaluated, parts - 1);
    }
  }
  EXPECT_GT(probedOnly[0], 0);
  EXPECT_GT(probedOnly[1], 0);
  EXPECT_GT(probedOnly[2], 0);
  const ProbePartsChecker bad(annulus, 3);
  const Eigen::VectorXd a = test::example1Start(), b = test::example1Goal();
  try {
    (void)certifiedMotionCheck(bad, a, b);
    FAIL() << "motionProbeParts() 3 was accepted";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'parts3'"), std::string::npos) << e.what();
  }
}

TEST(CertifiedMotion, ProbedThenCertifiedIsTheWholeCheck) {
  // MotionDepth::probeLong stops a long motion after its probes; certifying it afterwards from
  // the probes it kept gives the whole check's outcome, bit for bit, and the two spend its
  // evaluations between them. A short motion is certified (or refused) at once. The probes
  // that lie in the start's or the end's certified interval are left out, in both calls.
  const auto checker = test::defaultAnnulus();
  const Robot& robot = checker->robot();
  std::mt19937 rng(12);
  const int count = test::randomCount(3000);
  int probedFree = 0, probedRefuted = 0, atOnce = 0, skipped = 0;
  for (int n = 0; n < count; ++n) {
    const Eigen::VectorXd a = randomConfig(robot, rng);
    const Eigen::VectorXd b = n % 4 == 0 ? randomConfig(robot, rng) : randomNear(robot, a, 0.3 + 0.4 * (n % 5), rng);
    const MotionCheck whole = certifiedMotionCheck(*checker, a, b);
    MotionEnds ends;
    const MotionCheck probed = certifiedMotionCheck(*checker, a, b, 0.1, ends, MotionDepth::probeLong);
    if (!probed.probedOnly) {
      ASSERT_EQ(probed.valid, whole.valid) << "motion " << n;
      ASSERT_EQ(probed.lastValidFraction, whole.lastValidFraction) << "motion " << n;
      ASSERT_EQ(probed.evaluations, whole.evaluations) << "motion " << n;
      ++atOnce;
      continue;
    }
    ASSERT_FALSE(probed.valid);
    // Every probe reached the floor, except those inside the start's or the end's certified
    // interval, which are not evaluated (NaN): there a probe cannot refute; and the eighths
    // between the checker's coarser probes (the annulus probes quarters).
    {
      const int stride = 8 / checker->motionProbeParts();
      ASSERT_EQ(stride, 2);
      Eigen::VectorXd dq(a.size());
      motionDelta(a, b, dq);
      const double speed = pointSpeedBound(robot, a, dq);
      const double startSafe = (ends.start - 0.1) / speed, endSafe = 1.0 - (ends.end - 0.1) / speed;
      for (int i = 0; i < kMotionProbes; ++i) {
        const double t = (i + 1) / 8.0;
        if ((i + 1) % stride != 0) {
          ASSERT_TRUE(std::isnan(ends.probes[i])) << "motion " << n << " probe " << i;
        } else if (t <= startSafe || t >= endSafe) {
          ASSERT_TRUE(std::isnan(ends.probes[i])) << "motion " << n << " probe " << i;
          ++skipped;
        } else {
          ASSERT_GE(ends.probes[i], 0.1) << "motion " << n << " probe " << i;
        }
      }
    }
    const MotionCheck certified = certifiedMotionCheck(*checker, a, b, 0.1, ends);
    ASSERT_EQ(certified.valid, whole.valid) << "motion " << n;
    ASSERT_EQ(certified.lastValidFraction, whole.lastValidFraction) << "motion " << n;
    ASSERT_EQ(probed.evaluations + certified.evaluations, whole.evaluations) << "motion " << n;
    (whole.valid ? probedFree : probedRefuted) += 1;
  }
  // Every kind occurred: long motions free at the probes that the march accepts or refutes,
  // and motions decided at once.
  EXPECT_GT(probedFree, count / 50);
  EXPECT_GT(probedRefuted, 0);
  EXPECT_GT(atOnce, count / 10);
  EXPECT_GT(skipped, 0);  // probes inside a certified end interval occurred
}

TEST(ClearanceCache, ReturnsOnlyWhatWasStoredForTheSameBits) {
  const std::size_t dof = 4;
  ClearanceCache cache(dof, 3);  // 8 slots: most of the 200 configurations below collide
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 6.0);
  std::vector<Eigen::Vector4d> qs;
  for (int n = 0; n < 200; ++n) qs.emplace_back(u(rng), u(rng), u(rng), u(rng));
  auto value = [](const Eigen::Vector4d& q) { return q.sum(); };
  int hits = 0;
  for (std::size_t n = 0; n < qs.size(); ++n) {
    cache.store(qs[n].data(), value(qs[n]));
    EXPECT_EQ(cache.find(qs[n].data()), value(qs[n]));
    for (std::size_t m = 0; m <= n; ++m) {  // an overwritten entry is missing, never another's value
      const double c = cache.find(qs[m].data());
      if (std::isnan(c)) continue;
      ++hits;
      ASSERT_EQ(c, value(qs[m]));
    }
  }
  EXPECT_GT(hits, 200);
  Eigen::Vector4d near = qs.back();
  near[2] = std::nextafter(near[2], 10.0);  // one bit off
  EXPECT_TRUE(std::isnan(cache.find(near.data())));
  cache.store(qs.back().data(), std::numeric_limits<double>::quiet_NaN());  // not stored
  EXPECT_EQ(cache.find(qs.back().data()), value(qs.back()));
  cache.clear();
  for (const auto& q : qs) EXPECT_TRUE(std::isnan(cache.find(q.data())));
}

TEST(CertifiedMotion, OmplValidatorOverloadsAndCounts) {
  const auto checker = test::defaultAnnulus();
  auto space = std::make_shared<ConfigSpace>(checker->robot());
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  auto counters = std::make_shared<RunCounters>();
  si->setStateValidityChecker(std::make_shared<CheckerValidity>(si, checker, counters));
  auto mv = std::make_shared<CertifiedMotionValidator>(si, checker, 0.1, counters);
  si->setMotionValidator(mv);
  si->setup();
  ompl::base::ScopedState<> a(space), b(space), c(space), last(space);
  space->fromEigen(test::example1Start(), a.get());
  space->fromEigen(test::example1Goal(), b.get());
  space->fromEigen(test::example2Goal(), c.get());
  EXPECT_TRUE(si->isValid(a.get()));
  EXPECT_FALSE(si->checkMotion(a.get(), b.get()));
  EXPECT_TRUE(si->checkMotion(a.get(), c.get()));
  std::pair<ompl::base::State*, double> lv(last.get(), -1.0);
  EXPECT_FALSE(si->checkMotion(a.get(), b.get(), lv));
  EXPECT_GT(lv.second, 0.0);
  EXPECT_LT(lv.second, 1.0);
  EXPECT_TRUE(si->isValid(last.get()));
  EXPECT_NEAR(space->distance(last.get(), a.get()), lv.second * space->distance(a.get(), b.get()), 1e-9);
  EXPECT_EQ(mv->getValidMotionCount(), 1u);
  EXPECT_EQ(mv->getInvalidMotionCount(), 2u);
  EXPECT_EQ(counters->motionChecks.load(), 3u);
  EXPECT_GT(si->getStateValidityChecker()->clearance(a.get()), 0.0);
}

TEST(ConfigSpace, ShorterArcAndBounds) {
  const Robot robot = Robot::prototype();
  auto space = std::make_shared<ConfigSpace>(robot);
  ompl::base::ScopedState<> a(space), b(space), m(space);
  space->fromEigen(Eigen::Vector4d(0.5, 0.1, 0.5, 6.2), a.get());
  space->fromEigen(Eigen::Vector4d(0.7, 6.2, 0.5, 0.1), b.get());
  // phi differences of 0.1 + (2 pi - 6.2) = 0.183 along the short way across 0.
  const double dphi = 0.1 + (kTwoPi - 6.2);
  EXPECT_NEAR(space->distance(a.get(), b.get()), std::sqrt(0.04 + 2 * dphi * dphi), 1e-12);
  space->interpolate(a.get(), b.get(), 0.5, m.get());
  const Eigen::VectorXd mid = space->view(m.get());
  EXPECT_NEAR(mid[0], 0.6, 1e-12);
  EXPECT_NEAR(angleDiff(mid[1], wrapAngle(0.1 - dphi / 2)), 0.0, 1e-12);
  EXPECT_GE(mid[1], 0.0);
  EXPECT_LT(mid[1], kTwoPi);
  ompl::base::ScopedState<> out(space);
  out[0] = 3.0;  // theta above 2 pi / 3
  out[1] = -1.0;
  out[2] = 0.2;
  out[3] = 7.0;
  EXPECT_FALSE(space->satisfiesBounds(out.get()));
  space->enforceBounds(out.get());
  EXPECT_TRUE(space->satisfiesBounds(out.get()));
  EXPECT_NEAR(out[0], 2 * kPi / 3, 1e-12);
  EXPECT_NEAR(out[1], kTwoPi - 1.0, 1e-12);
}
