#pragma once
/** \file motion/certified_motion.hpp
 *  \brief Straight C-space motions (docs/method.md: linear in theta, shorter arc in phi) and the
 *  certified motion check: an accepted motion is collision-free for the continuous body,
 *  not only at samples.
 *
 *  The bound. Along q(t) = q_a + t dq every backbone point moves at speed at most
 *  sum_j L_j |dq_j| (triangle inequality over the joints), where for segment i with bend
 *  length l_i and distal length D_i (arc length from the end of bend i to the tool):
 *  - theta_i: a point at arc u of the bend moves at |d p / d theta| <= u^2 / (2 l_i) <= l_i / 2
 *    (p(u) = int_0^u (sin kv, cos kv) dv, so |dp/dk| <= u^2/2, and k = theta / l); the frame at
 *    the bend's end turns at unit rate about an axis through that end, so distal points add at
 *    most their distance from it, <= D_i:   L_theta_i = l_i / 2 + D_i.
 *  - phi_i: R = Rz(phi) Ry(theta) Rz(-phi) turns the bend about the segment's z axis (speed =
 *    distance from that axis <= l_i f(theta_i), f(t) = (1 - cos t)/t) and the end frame at
 *    angular rate |z - R z| = 2 sin(theta_i / 2):   L_phi_i = l_i f*(theta_i) + 2 sin(theta_i/2) D_i,
 *    with theta_i the larger of its two end values (theta is linear along the motion, and
 *    f*(t) = max f on [0, t], 2 sin(t/2) are non-decreasing).
 *  Rigid motions of the proximal segments preserve speeds, so the bounds need no proximal
 *  joints. tests/test_motion.cpp checks the bound against dense finite differences.
 *
 *  The check. clearance() is 1-Lipschitz in the sphere centres (collision/checker.hpp), so from a
 *  configuration with clearance c every configuration within c / (sum_j L_j |dq_j|) of it
 *  along the motion is free, on both sides. The check calls clearance below a floor (default
 *  0.1 mm) at any evaluated configuration a collision. It steps by c / bound, or looks ahead to
 *  where a slightly lower clearance would certify back to what is already certified (about
 *  twice as far); a plain step advances by at least floor / bound and at most one look-ahead
 *  waits between two of them, so it ends after at most about 2 bound / floor evaluations. Long
 *  motions are probed first (end, then the checker's quarters or eighths); the march reuses the
 *  probes' values. */

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "ccplan/collision/checker.hpp"

namespace ccplan {

/** \brief The difference b - a of two configurations along the straight C-space motion:
 *  theta linear, phi along the shorter arc. Into a caller buffer. */
inline void motionDelta(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
                        Eigen::Ref<Eigen::VectorXd> out) {
  for (Eigen::Index i = 0; i + 1 < a.size(); i += 2) {
    out[i] = b[i] - a[i];
    out[i + 1] = angleDiff(a[i + 1], b[i + 1]);
  }
}

/** \brief The configuration a fraction t along the motion a -> b (phi wrapped to [0, 2 pi)). */
inline Eigen::VectorXd interpolateMotion(const Eigen::Ref<const Eigen::VectorXd>& a,
                                         const Eigen::Ref<const Eigen::VectorXd>& b, double t) {
  Eigen::VectorXd d(a.size());
  motionDelta(a, b, d);
  Eigen::VectorXd q = a + t * d;
  for (Eigen::Index i = 1; i < q.size(); i += 2) q[i] = wrapAngle(q[i]);
  return q;
}

/** \brief C-space distance used by the planners: Euclidean, phi differences along the
 *  shorter arc. */
inline double configDistance(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) {
  double s = 0.0;
  for (Eigen::Index i = 0; i + 1 < a.size(); i += 2) {
    const double dt = b[i] - a[i], dp = angleDiff(a[i + 1], b[i + 1]);
    s += dt * dt + dp * dp;
  }
  return std::sqrt(s);
}

namespace detail {
/** Where f(t) = (1 - cos t)/t has its maximum on t >= 0, and that maximum rounded up (a
 *  literal, not a computed constant: a dynamic initializer could be read as 0 by a static
 *  initializer elsewhere, and a bound of 0 would certify anything; tests/test_motion.cpp checks
 *  it against f). */
constexpr double kRadialArgMax = 2.3311223704144226;
constexpr double kRadialMax = 0.7246113537767086;

/** max of f(t) = (1 - cos t)/t on [0, |t|], given sinHalf = sin(|t|/2) (f rises to 0.7246 at
 *  t = 2.3311 and falls after): 2 sin^2(t/2) / t up to there. Taking the sine the caller has
 *  already saves a sin and a cos per segment of every motion check (libm's were 5 % of a
 *  plan's time). */
inline double radialFactor(double t, double sinHalf) {
  const double ta = std::abs(t);
  if (ta >= kRadialArgMax) return kRadialMax;
  return ta < 1e-12 ? 0.5 * ta : 2.0 * sinHalf * sinHalf / ta;
}
}  // namespace detail

/** \brief Per-joint speed gains K of the backbone (see the file comment): every backbone point
 *  moves at most sum_j K_j |dq_j / dt| while each segment's |theta_i| stays at most
 *  thetaUpper(i). thetaUpper(i) is a callable giving segment i's bound; out gets 2 values per
 *  segment (K_theta_i, K_phi_i). The one bound behind the certified motion check and the
 *  certification of blended trajectories. No heap allocation. */
template <class ThetaUpper, class Out>
inline void pointSpeedGains(const Robot& robot, ThetaUpper&& thetaUpper, Out&& out) {
  double distal = robot.totalLength();
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& s = robot.segment(i);
    distal -= s.bendingLength;  // now: arc length from the end of bend i to the tool
    const double th = std::abs(static_cast<double>(thetaUpper(i)));
    const auto j = static_cast<Eigen::Index>(2 * i);
    out[j] = 0.5 * s.bendingLength + distal;
    // One sine serves both terms: th >= kRadialArgMax needs none in radialFactor.
    double sinHalf, cosHalf;
    detail::sinCos(0.5 * std::min(th, kPi), sinHalf, cosHalf);
    out[j + 1] = s.bendingLength * detail::radialFactor(th, sinHalf) + 2.0 * sinHalf * distal;
    distal -= s.rigidLength;
  }
}

/** \brief pointSpeedGains for segment bounds given as a vector (one value per segment). Throws
 *  std::invalid_argument for a wrong size. */
inline Eigen::VectorXd pointSpeedGains(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& thetaUpper) {
  if (static_cast<std::size_t>(thetaUpper.size()) != robot.numSegments())
    throw std::invalid_argument("pointSpeedGains: thetaUpper needs one value per segment");
  Eigen::VectorXd k(static_cast<Eigen::Index>(robot.dof()));
  pointSpeedGains(robot, [&](std::size_t i) { return thetaUpper[static_cast<Eigen::Index>(i)]; }, k);
  return k;
}

/** \brief Speed bound (mm per unit t) of every backbone point along q(t) = a + t dq, t in
 *  [0, 1], where dq is the motionDelta: pointSpeedGains at the larger |theta| of each segment's
 *  two end values (theta is linear along the motion). */
inline double pointSpeedBound(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& a,
                              const Eigen::Ref<const Eigen::VectorXd>& dq) {
  using Buffer = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;
  Buffer k(static_cast<Eigen::Index>(robot.dof()));
  pointSpeedGains(
      robot, [&](std::size_t i) { return std::max(std::abs(a[2 * i]), std::abs(a[2 * i] + dq[2 * i])); }, k);
  double speed = 0.0;
  for (Eigen::Index j = 0; j < k.size(); ++j) speed += k[j] * std::abs(dq[j]);
  return speed;
}

/** \brief The smallest clearance floor accepted, mm. The march steps at least floor / speed,
 *  so a floor > 0 is what makes it end; this one keeps the count of clearance evaluations of
 *  a motion within the joint limits below about 10^7. */
constexpr double kMinClearanceFloor = 1e-3;

/** \brief Throws std::invalid_argument unless floor is finite and >= kMinClearanceFloor; the one
 *  validation used by the C++ API, the planner, the command line and Python. */
inline void validateClearanceFloor(double floor) {
  if (floor >= kMinClearanceFloor && std::isfinite(floor)) return;
  throw std::invalid_argument("clearance floor must be finite and >= " + std::to_string(kMinClearanceFloor) +
                              " mm (got " + std::to_string(floor) + ")");
}

/** \brief "Free" for start, goal and `ccplan check` alike: the configuration's clearance
 *  reaches the certified motion check's floor, so a motion can leave it. */
inline bool isFree(const Checker& checker, const Eigen::Ref<const Eigen::VectorXd>& q, double floor = 0.1) {
  return checker.clearance(q) >= floor;
}

/** \brief Outcome of a certified motion check. */
struct MotionCheck {
  bool valid = false;
  double lastValidFraction = 0.0;  ///< every t in [0, this] is certified free (clearance >= floor)
  std::size_t evaluations = 0;     ///< clearance evaluations spent
  /** Only with MotionDepth::probeLong: a long motion whose end and probes all reached the
   *  floor and that was not marched (valid is false: not certified yet). */
  bool probedOnly = false;
};

/** \brief The certified march's look-ahead guess: it evaluates where a clearance of this
 *  fraction of the frontier's would certify back to the frontier (motion/certified_motion.hpp,
 *  the march). 0.6, 0.75 and 0.9 measured: 0.75 spends the fewest evaluations per plan of
 *  Example 1 (docs/planning.md). */
constexpr double kAheadGuess = 0.75;

/** \brief Interior probes of a long motion, at most: the eighths t = (i + 1) / 8, i = 0..6 (a
 *  checker may probe only the quarters or the middle of them, Checker::motionProbeParts). */
constexpr int kMotionProbes = 7;

/** \brief A motion is long, and probed first, when its point-speed bound exceeds this many times
 *  its start clearance (more than this many plain steps of the march). */
constexpr double kMotionProbeRatio = 4.0;

/** \brief The clearances at the two ends of a motion, and at its probes, when already known
 *  (NaN: not known). In: each must be bit for bit checker.clearance() at that configuration (a
 *  planner's cache of earlier evaluations at the same configuration; probes as an earlier check
 *  of the same a -> b gave them). Out: also those the check evaluated. */
struct MotionEnds {
  double start = std::numeric_limits<double>::quiet_NaN();
  double end = std::numeric_limits<double>::quiet_NaN();
  double probes[kMotionProbes];  ///< at t = (i + 1) / 8 (NaN also where the check left it out: inside a certified end interval, or an eighth its checker does not probe)
  MotionEnds() { std::fill(std::begin(probes), std::end(probes), std::numeric_limits<double>::quiet_NaN()); }
};

/** \brief How far a certified motion check goes: the whole check, or, for a motion long enough
 *  to be probed first, only its probes (the march's own clearance evaluations, kept in
 *  MotionEnds), so that a lazy planner certifies it later, if a path uses it, from there: the
 *  two together spend what one whole check does. */
enum class MotionDepth { certify, probeLong };

/** \brief Certified check of the straight motion a -> b (see the file comment), with the
 *  clearances at its ends and probes that are known already (ends). The outcome (valid and
 *  lastValidFraction) is that of the check without them; what they save is evaluations: a
 *  known start or probe is not evaluated again, and a known end clearance c_b >= floor
 *  certifies the last (c_b - floor) / speed of the motion (the same Lipschitz bound, from the
 *  other end), so the march stops where it reaches that interval. With depth probeLong a
 *  motion that is probed (more than kMotionProbeRatio steps of its start clearance long) ends after
 *  its probes: probedOnly when they all reach the floor. a and b must be within the joint
 *  limits (theta between them then is too). No heap allocation for robots of up to 8
 *  segments. */
inline MotionCheck certifiedMotionCheck(const Checker& checker, const Eigen::Ref<const Eigen::VectorXd>& a,
                                        const Eigen::Ref<const Eigen::VectorXd>& b, double floor, MotionEnds& ends,
                                        MotionDepth depth = MotionDepth::certify) {
  using Buffer = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;
  validateClearanceFloor(floor);
  MotionCheck out;
  Buffer dq(a.size()), q(a.size());
  motionDelta(a, b, dq);
  const double speed = pointSpeedBound(checker.robot(), a, dq);
  // Non-finite input, or a motion that would need more than 10^9 steps (far outside the joint
  // limits): not certifiable, so not accepted. Every other march ends within speed / floor.
  if (!std::isfinite(speed) || speed > 1e9 * floor) return out;
  // At t = 1 the clearance of b itself (a + dq may differ from b in the last bits, and by
  // 2 pi in phi): the value a cache may keep for b.
  auto clearanceAt = [&](double t) {
    if (t == 1.0) {
      if (std::isnan(ends.end)) {
        ++out.evaluations;
        ends.end = checker.clearance(b);
      }
      return ends.end;
    }
    q = a + t * dq;
    ++out.evaluations;
    return checker.clearance(q);
  };
  if (std::isnan(ends.start)) {
    ++out.evaluations;
    ends.start = checker.clearance(a);
  }
  const auto accept = [&] {
    out.valid = true;
    out.lastValidFraction = 1.0;
    return out;
  };
  const double c0 = ends.start;
  if (!(c0 >= floor)) return out;  // also NaN
  if (speed <= 0.0) return accept();
  out.lastValidFraction = (c0 - floor) / speed;
  // Every t in [tEnd(), 1] is free when the end's clearance is known to be >= floor (without
  // it, tEnd() = 1: the march evaluates the end itself).
  const auto tEnd = [&] { return ends.end >= floor ? 1.0 - (ends.end - floor) / speed : 1.0; };
  if (out.lastValidFraction >= tEnd()) return accept();
  // A motion more than kMotionProbeRatio steps of c0 long is first probed at its end, then at the
  // multiples of 1 / checker.motionProbeParts() (quarters or eighths) in bisection order (1/2,
  // 1/4, 3/4, 1/8, ...; those inside the start's or the end's certified interval are left out,
  // NaN in ends.probes, as are the eighths a coarser checker does not probe): most colliding
  // motions are rejected there in a few evaluations (pruning and the greedy step try long
  // ones), and the march below goes on from the probes of a free one. Accepting still needs the
  // march, so soundness is unchanged; a rejection by a probe reports only the certified start
  // interval as lastValidFraction. Ratio: the fewest clearance evaluations per plan of Example 1
  // (ratios 1-16 measured; 2 and 4 within 1 %); the parts per checker: Checker::motionProbeParts.
  constexpr int kParts = kMotionProbes + 1;
  const auto probeT = [](int i) { return static_cast<double>(i + 1) / kParts; };  // probe i's t
  const double* probeC = ends.probes;
  int probes = 0;
  if (speed / c0 > kMotionProbeRatio) {
    const int parts = checker.motionProbeParts();
    if (parts != 2 && parts != 4 && parts != kParts)
      throw std::logic_error("checker '" + checker.name() + "': motionProbeParts() must be 2, 4 or 8 (got " +
                             std::to_string(parts) + ")");
    if (!(clearanceAt(1.0) >= floor)) return out;
    const double endSafe = tEnd();  // the end is known from here on
    probes = kMotionProbes;
    for (int step = kParts / 2; step >= kParts / parts; step /= 2)
      for (int j = step; j < kParts; j += 2 * step) {
        double& c = ends.probes[j - 1];
        if (std::isnan(c)) {
          // Inside the start's or the end's certified interval a probe cannot refute; the march
          // covers it from that end instead (the probe stays NaN: not evaluated).
          if (probeT(j - 1) <= out.lastValidFraction || probeT(j - 1) >= endSafe) continue;
          c = clearanceAt(probeT(j - 1));
        }
        if (!(c >= floor)) return out;
      }
    if (depth == MotionDepth::probeLong) {
      out.probedOnly = true;
      return out;
    }
  }
  const double tStop = tEnd();
  // March: from a clearance c every configuration within c / speed along the motion is free,
  // and within (c - floor) / speed its clearance is at least the floor (Lipschitz, both ways).
  // Two kinds of step:
  // - look ahead: evaluate where a clearance of kAheadGuess c would certify back to the
  //   frontier (the safe interval's end), beyond the plain step; where the clearance does not
  //   drop that fast along the motion (most of it) the step is about twice the plain one. A
  //   look-ahead point that does not reach the frontier waits (pending) until the march reaches
  //   its interval, as a probe does; the march takes plain steps meanwhile. When the guess would
  //   reach the next probe's interval (after the last probe: the end's certified interval,
  //   known by then on a probed motion), the look-ahead goes to the middle of the gap to it,
  //   which one point can close.
  // - plain: to t + c / speed, where the clearance may have fallen to 0: with c >= floor there
  //   every point between is free (the last floor / speed only >= 0), and the march moves on by
  //   at least floor / speed, so it ends.
  // A known point (probe or pending) whose certified interval the frontier has reached is where
  // the march goes on from, instead of evaluating again. Every evaluated point must reach the
  // floor. The march reads the end only through tStop: where it stops, and, on a probed motion
  // (whose end is evaluated before the probes, known or not before the call), where the last
  // look-ahead aims; so a known end changes only the count.
  double t = 0.0, c = c0, safe = out.lastValidFraction;
  // The first probe from i on that was evaluated (a probe left out is NaN).
  const auto knownFrom = [&](int i) {
    while (i < probes && std::isnan(probeC[i])) ++i;
    return i;
  };
  int next = knownFrom(0);
  double aheadT = -1.0, aheadC = 0.0;  // the pending look-ahead point (aheadT < 0: none)
  const auto backOf = [&](double tp, double cp) { return tp - (cp - floor) / speed; };
  for (;;) {
    while (next < probes && backOf(probeT(next), probeC[next]) <= safe) {
      const double probeSafe = probeT(next) + (probeC[next] - floor) / speed;
      if (probeT(next) > t && probeSafe > safe) {
        t = probeT(next);
        c = probeC[next];
        safe = probeSafe;
      }
      next = knownFrom(next + 1);
    }
    if (aheadT >= 0.0 && backOf(aheadT, aheadC) <= safe) {
      const double aheadSafe = aheadT + (aheadC - floor) / speed;
      if (aheadT > t && aheadSafe > safe) {
        t = aheadT;
        c = aheadC;
        safe = aheadSafe;
      }
      aheadT = -1.0;
      continue;  // a probe may be reached from there
    }
    if (safe >= tStop) return accept();
    out.lastValidFraction = safe;
    if (aheadT < 0.0) {
      const double reach = (kAheadGuess * c - floor) / speed;
      const double back = next < probes ? backOf(probeT(next), probeC[next]) : (probes > 0 ? tStop : 2.0);
      double lookT = safe + reach;
      if (lookT + reach >= back) lookT = 0.5 * (safe + back);
      lookT = std::min(1.0, lookT);
      if (lookT > t + c / speed) {
        const double cl = clearanceAt(lookT);
        if (!(cl >= floor)) return out;
        aheadT = lookT;
        aheadC = cl;
        continue;
      }
    }
    t = std::min(1.0, t + c / speed);
    c = clearanceAt(t);
    if (!(c >= floor)) return out;
    safe = t + (c - floor) / speed;
    if (t >= 1.0) return accept();
  }
}

/** \brief Certified check of the straight motion a -> b (see the file comment), both ends
 *  evaluated. */
inline MotionCheck certifiedMotionCheck(const Checker& checker, const Eigen::Ref<const Eigen::VectorXd>& a,
                                        const Eigen::Ref<const Eigen::VectorXd>& b, double floor = 0.1) {
  MotionEnds ends;
  return certifiedMotionCheck(checker, a, b, floor, ends);
}

}  // namespace ccplan
