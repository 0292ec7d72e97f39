// A Trajectory's timing (quintic time scaling under the joint and cable limits), blending
// and its certification; the sampled tables are trajectory_tables.cpp's.
#include "ccplan/trajectory/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "ccplan/collision/checker.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "io/format.hpp"

namespace ccplan {

namespace {

/** Relative margin added to every duration the limits dictate, so peaks found numerically
 *  (to ~1e-15) land strictly inside the limits. */
constexpr double kLimitSlack = 1e-9;
constexpr double kScaleTie = 1e-12;  // rounding of scale's few operations, far below kLimitSlack
/** Samples per leg when searching peak rates; each local maximum is then refined by
 *  golden-section search. The rates are low-order trigonometric polynomials in time, so 128
 *  samples resolve every peak. */
constexpr int kPeakSamples = 128;
constexpr int kGoldenIterations = 40;
/** Blend certification gives up (and falls back) after this many clearance evaluations per
 *  piece, i.e. when the curve grazes an obstacle. */
constexpr std::size_t kMaxCertifySteps = 200000;

/** IK1 and its first two time derivatives, allocation-free. With u = psi - phi_i,
 *  dl   = -sum_i r_i theta_i cos u,
 *  dl'  = -sum_i r_i (theta_i' cos u + theta_i phi_i' sin u)   (the IK1 Jacobian times qdot),
 *  dl'' = -sum_i r_i (theta_i'' cos u + (2 theta_i' phi_i' + theta_i phi_i'') sin u
 *                     - theta_i phi_i'^2 cos u).
 *  Segment i contributes to every cable that ends at segment i or beyond (a contiguous tail). */
void cableRates(const detail::CableTable& table, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd,
                const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> dl,
                Eigen::Ref<Eigen::VectorXd> dld, double* dldd) {
  dl.setZero();
  dld.setZero();
  const std::size_t m = table.cosPsi.size(), n = table.radius.size();
  if (dldd) std::fill(dldd, dldd + m, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ti = static_cast<Eigen::Index>(2 * i), pi = ti + 1;
    const double r = table.radius[i], th = q[ti], thd = qd[ti], phd = qd[pi];
    const double cp = std::cos(q[pi]), sp = std::sin(q[pi]);
    for (std::size_t k = table.first[i]; k < m; ++k) {
      const double c = table.cosPsi[k] * cp + table.sinPsi[k] * sp;  // cos(psi - phi)
      const double s = table.sinPsi[k] * cp - table.cosPsi[k] * sp;  // sin(psi - phi)
      const auto ek = static_cast<Eigen::Index>(k);
      dl[ek] -= r * th * c;
      dld[ek] -= r * (thd * c + th * phd * s);
      if (dldd) dldd[k] -= r * (qdd[ti] * c + (2.0 * thd * phd + th * qdd[pi]) * s - th * phd * phd * c);
    }
  }
}

/** Joint and cable state along one leg, evaluated into owned buffers (construction only). */
struct LegState {
  detail::CableTable table;
  Eigen::VectorXd vLim, aLim;
  double cableV, cableA;
  Eigen::VectorXd q, qd, qdd, dl, dld, dldd;

  LegState(const Robot& r, const TrajectoryLimits& limits)
      : table(r),
        vLim(limits.jointVelocityLimits(r.dof())),
        aLim(limits.jointAccelerationLimits(r.dof())),
        cableV(limits.cableVelocity),
        cableA(limits.cableAcceleration) {
    const auto n = static_cast<Eigen::Index>(r.dof());
    const auto m = static_cast<Eigen::Index>(r.numCables());
    q.resize(n);
    qd.resize(n);
    qdd.resize(n);
    dl.resize(m);
    dld.resize(m);
    dldd.resize(m);
  }

  void joints(const Quintic* qs, double t) {
    for (Eigen::Index j = 0; j < q.size(); ++j) qs[j].evaluate(t, q[j], qd[j], qdd[j]);
  }

  /** max over joints and cables of |rate| / limit, for velocity and for acceleration. */
  std::pair<double, double> ratios(const Quintic* qs, double t) {
    joints(qs, t);
    cableRates(table, q, qd, qdd, dl, dld, dldd.data());
    double rv = 0.0, ra = 0.0;
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      rv = std::max(rv, std::abs(qd[j]) / vLim[j]);
      ra = std::max(ra, std::abs(qdd[j]) / aLim[j]);
    }
    for (Eigen::Index k = 0; k < dl.size(); ++k) {
      rv = std::max(rv, std::abs(dld[k]) / cableV);
      ra = std::max(ra, std::abs(dldd[k]) / cableA);
    }
    return {rv, ra};
  }

};

/** Golden-section maximisation of f on [a, b] (f unimodal there); returns the best value. */
template <typename F>
double goldenMax(F&& f, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f(x1), f2 = f(x2);
  double best = std::max(std::max(f(a), f(b)), std::max(f1, f2));
  for (int it = 0; it < kGoldenIterations; ++it) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f(x2);
      best = std::max(best, f2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f(x1);
      best = std::max(best, f1);
    }
  }
  return best;
}

/** Peak velocity and acceleration ratios (rate / limit, maximised over joints, cables and
 *  time) of the piece qs[0..dof). Dense samples, then each sampled local maximum near the
 *  largest is refined by golden-section search. */
std::pair<double, double> peakRatios(LegState& probe, const Quintic* qs) {
  const double t0 = qs[0].startTime(), T = qs[0].duration();
  std::vector<double> fv(kPeakSamples + 1), fa(kPeakSamples + 1);
  for (int i = 0; i <= kPeakSamples; ++i) {
    const auto r = probe.ratios(qs, t0 + T * i / kPeakSamples);
    fv[static_cast<std::size_t>(i)] = r.first;
    fa[static_cast<std::size_t>(i)] = r.second;
  }
  auto refine = [&](const std::vector<double>& f, bool acc) {
    double best = *std::max_element(f.begin(), f.end());
    const double sampledBest = best;
    for (int i = 0; i <= kPeakSamples; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const bool left = i == 0 || f[ui] >= f[ui - 1];
      const bool right = i == kPeakSamples || f[ui] >= f[ui + 1];
      if (!left || !right || f[ui] < 0.8 * sampledBest) continue;
      const double a = t0 + T * std::max(0, i - 1) / kPeakSamples;
      const double b = t0 + T * std::min(kPeakSamples, i + 1) / kPeakSamples;
      best = std::max(best, goldenMax(
                                [&](double t) {
                                  const auto r = probe.ratios(qs, t);
                                  return acc ? r.second : r.first;
                                },
                                a, b));
    }
    return best;
  };
  return {refine(fv, false), refine(fa, true)};
}

/** Bernstein coefficients on [0, 1] of sum_k c_k tau^k (degree 5):
 *  b_i = sum_{k <= i} C(i, k) / C(5, k) c_k. The polynomial lies in their convex hull. */
std::array<double, 6> toBernstein(const std::array<double, 6>& c) {
  static const double binom[6][6] = {{1, 0, 0, 0, 0, 0},  {1, 1, 0, 0, 0, 0},
                                     {1, 2, 1, 0, 0, 0},  {1, 3, 3, 1, 0, 0},
                                     {1, 4, 6, 4, 1, 0},  {1, 5, 10, 10, 5, 1}};
  std::array<double, 6> b{};
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k <= i; ++k) b[static_cast<std::size_t>(i)] += binom[i][k] / binom[5][k] * c[static_cast<std::size_t>(k)];
  return b;
}

/** True iff the polynomial with Bernstein coefficients b stays in [lo, hi] on its interval
 *  (certified: hull test, de Casteljau subdivision where inconclusive). */
bool bernsteinWithin(const std::array<double, 6>& b, double lo, double hi, int depth) {
  const auto [mn, mx] = std::minmax_element(b.begin(), b.end());
  if (*mn >= lo && *mx <= hi) return true;
  if (b[0] < lo || b[0] > hi || b[5] < lo || b[5] > hi) return false;  // a real value is out
  if (depth == 0) return false;                                        // undecided: refuse
  std::array<double, 6> left{}, right{}, w = b;
  for (int r = 0; r < 6; ++r) {
    left[static_cast<std::size_t>(r)] = w[0];
    right[static_cast<std::size_t>(5 - r)] = w[static_cast<std::size_t>(5 - r)];
    for (int i = 0; i < 5 - r; ++i)
      w[static_cast<std::size_t>(i)] = 0.5 * (w[static_cast<std::size_t>(i)] + w[static_cast<std::size_t>(i) + 1]);
  }
  return bernsteinWithin(left, lo, hi, depth - 1) && bernsteinWithin(right, lo, hi, depth - 1);
}

/** Certifies a blended piece against checker: every theta stays within its limits (Bernstein
 *  range test) and the clearance stays >= 0. Clearance is 1-Lipschitz in sphere-centre motion
 *  (collision/checker.hpp), and every centre moves at most M = sum_j K_j V_j mm per second (K_j:
 *  pointSpeedGains of motion/certified_motion.hpp, the motion check's bound, V_j >= |qdot_j| from the Bernstein hull of the derivative). From a
 *  configuration of clearance c the next c / M seconds are therefore free: the walk below is a
 *  certified (not sampled) check. */
bool certifySegment(const Checker& checker, const Robot& robot, const Quintic* qs,
                    std::size_t& checks) {
  const std::size_t n = robot.numSegments(), dof = robot.dof();
  const double t0 = qs[0].startTime(), T = qs[0].duration(), tf = t0 + T;
  Eigen::VectorXd thetaUpper(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = robot.segment(i);
    const auto b = toBernstein(qs[2 * i].normalizedCoefficients());
    // Exact limits here: rounding of the evaluated values then stays far inside the 1e-12
    // tolerance of Robot::inBounds, so the checker never sees an out-of-bounds theta.
    if (!bernsteinWithin(b, s.thetaMin, s.thetaMax, 16)) return false;
    thetaUpper[static_cast<Eigen::Index>(i)] =
        std::min(*std::max_element(b.begin(), b.end()), s.thetaMax);
  }
  const Eigen::VectorXd gains = pointSpeedGains(robot, thetaUpper);
  double speed = 0.0;  // mm/s bound on every sphere centre
  for (std::size_t j = 0; j < dof; ++j) {
    const auto b = toBernstein(qs[j].normalizedCoefficients());
    double v = 0.0;
    for (std::size_t i = 0; i < 5; ++i) v = std::max(v, 5.0 * std::abs(b[i + 1] - b[i]));
    speed += gains[static_cast<Eigen::Index>(j)] * v / T;
  }
  Eigen::VectorXd q(static_cast<Eigen::Index>(dof));
  double t = t0;
  for (std::size_t step = 0; step < kMaxCertifySteps; ++step) {
    for (std::size_t j = 0; j < dof; ++j) q[static_cast<Eigen::Index>(j)] = qs[j].position(std::min(t, tf));
    for (std::size_t i = 0; i < n; ++i) q[static_cast<Eigen::Index>(2 * i + 1)] = wrapAngle(q[static_cast<Eigen::Index>(2 * i + 1)]);
    ++checks;
    const double c = checker.clearance(q);
    if (!(c > 0.0)) return false;
    if (t >= tf) return true;
    if (speed <= 0.0) return true;  // nothing moves
    t += c * (1.0 - 1e-9) / speed;  // a hair short of the bound: rounding cannot overstep it
    if (t >= tf) t = tf;  // check the end configuration too
  }
  return false;
}

/** Blend velocity of one joint at a waypoint from the average velocities of the legs before
 *  and after it: the smaller one when both move the same way, else 0 (stop there). Like the
 *  Fritsch-Carlson rule for monotone splines, it avoids overshoot, and a joint at a limit
 *  (which must reverse there) stops. */
double blendVelocity(double before, double after) {
  if (before > 0.0 && after > 0.0) return std::min(before, after);
  if (before < 0.0 && after < 0.0) return std::max(before, after);
  return 0.0;
}

/** One leg: the straight C-space line between two waypoints that differ. */
struct Leg {
  std::size_t from = 0, to = 0;  // path indices
  Eigen::VectorXd qa, dq;        // start (as given) and shorter-arc difference
  double restDuration = 0.0;     // shortest rest-to-rest duration
};

void buildQuintics(std::size_t dof, const Leg& leg, double t0, double T,
                   const Eigen::VectorXd& va, const Eigen::VectorXd& vb, Quintic* out) {
  for (std::size_t j = 0; j < dof; ++j) {
    const auto ej = static_cast<Eigen::Index>(j);
    out[j] = Quintic(t0, t0 + T, leg.qa[ej], va[ej], 0.0, leg.qa[ej] + leg.dq[ej], vb[ej], 0.0);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Eigen::VectorXd TrajectoryLimits::jointVelocityLimits(std::size_t dof) const {
  validate(dof);
  if (jointVelocity.size() > 0) return jointVelocity;
  Eigen::VectorXd v(static_cast<Eigen::Index>(dof));
  for (Eigen::Index j = 0; j < v.size(); ++j) v[j] = j % 2 == 0 ? thetaVelocity : phiVelocity;
  return v;
}

Eigen::VectorXd TrajectoryLimits::jointAccelerationLimits(std::size_t dof) const {
  validate(dof);
  if (jointAcceleration.size() > 0) return jointAcceleration;
  Eigen::VectorXd a(static_cast<Eigen::Index>(dof));
  for (Eigen::Index j = 0; j < a.size(); ++j)
    a[j] = j % 2 == 0 ? thetaAcceleration : phiAcceleration;
  return a;
}

void TrajectoryLimits::validate(std::size_t dof) const {
  detail::requirePositive(thetaVelocity, "TrajectoryLimits.thetaVelocity");
  detail::requirePositive(thetaAcceleration, "TrajectoryLimits.thetaAcceleration");
  detail::requirePositive(phiVelocity, "TrajectoryLimits.phiVelocity");
  detail::requirePositive(phiAcceleration, "TrajectoryLimits.phiAcceleration");
  detail::requirePositive(cableVelocity, "TrajectoryLimits.cableVelocity");
  detail::requirePositive(cableAcceleration, "TrajectoryLimits.cableAcceleration");
  auto perJoint = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() == 0) return;
    if (static_cast<std::size_t>(v.size()) != dof)
      throw std::invalid_argument(std::string("TrajectoryLimits.") + name + " has " +
                                  std::to_string(v.size()) + " values, the robot has " +
                                  std::to_string(dof) + " joints");
    for (Eigen::Index j = 0; j < v.size(); ++j)
      detail::requirePositive(v[j], std::string("TrajectoryLimits.") + name + "[" + std::to_string(j) + "]");
  };
  perJoint(jointVelocity, "jointVelocity");
  perJoint(jointAcceleration, "jointAcceleration");
}

detail::CableTable::CableTable(const Robot& robot) {
  first.push_back(0);
  for (const Segment& s : robot.segments()) {
    for (double psi : s.holeAngles) {
      cosPsi.push_back(std::cos(psi));
      sinPsi.push_back(std::sin(psi));
    }
    first.push_back(cosPsi.size());
    radius.push_back(s.cableRadius);
  }
}


// ---------------------------------------------------------------------------------------------

Trajectory::Trajectory(const Robot& robot, const std::vector<Eigen::VectorXd>& path,
                       const TrajectoryLimits& limits, const TrajectoryOptions& options,
                       const Checker* checker)
    : robot_(robot), cables_(robot), limits_(limits), options_(options), waypoints_(path) {
  const std::size_t dof = robot_.dof();
  // ---- input checks
  limits_.validate(dof);
  if (options_.duration) detail::requirePositive(*options_.duration, "TrajectoryOptions.duration");
  detail::requirePositive(options_.period, "TrajectoryOptions.period");
  if (path.empty()) throw std::invalid_argument("path is empty: a trajectory needs at least one waypoint");
  for (std::size_t i = 0; i < path.size(); ++i) {
    try {
      robot_.checkConfig(path[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("path[" + std::to_string(i) + "]: " + e.what());
    }
  }
  if (options_.blend) {
    if (!checker)
      throw std::invalid_argument(
          "TrajectoryOptions.blend needs a collision checker: blended curves leave the "
          "certified straight legs and must be re-certified");
  }
  // A checker of another robot would certify blends of a body that is not the one moving.
  if (checker && checker->robot() != robot_)
    throw std::invalid_argument("the checker models another robot than the trajectory's (" +
                                std::to_string(checker->robot().dof()) + " vs " + std::to_string(dof) +
                                " joints, or other lengths, cable radii or limits): build both for the same robot");
  hold_ = path.front();
  for (std::size_t i = 0; i < robot_.numSegments(); ++i)
    hold_[static_cast<Eigen::Index>(2 * i + 1)] = wrapAngle(hold_[static_cast<Eigen::Index>(2 * i + 1)]);

  // ---- legs: straight lines between waypoints that differ, each with its rest-to-rest time
  LegState probe(robot_, limits_);
  std::vector<Leg> legs;
  std::size_t from = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    Leg leg;
    leg.from = from;
    leg.to = i;
    leg.qa = path[from];
    leg.dq.resize(static_cast<Eigen::Index>(dof));
    for (std::size_t s = 0; s < robot_.numSegments(); ++s) {
      const auto t = static_cast<Eigen::Index>(2 * s), p = t + 1;
      leg.dq[t] = path[i][t] - path[from][t];
      leg.dq[p] = angleDiff(path[from][p], path[i][p]);
    }
    if (leg.dq.cwiseAbs().maxCoeff() == 0.0) continue;  // same configuration: merged
    // Unit-time rest-to-rest quintic; its rates scale as 1/T and 1/T^2, so the shortest T is
    // max(peak velocity ratio, sqrt(peak acceleration ratio)). For the joints this is
    // T >= 15/8 |dq| / v and T >= sqrt(10/sqrt(3) |dq| / a); the cables' rates are IK1's
    // Jacobian times qdot along the leg, found by peak search.
    std::vector<Quintic> unit(dof);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof));
    buildQuintics(dof, leg, 0.0, 1.0, zero, zero, unit.data());
    const auto r = peakRatios(probe, unit.data());
    leg.restDuration = std::max(r.first, std::sqrt(r.second)) * (1.0 + kLimitSlack);
    legs.push_back(std::move(leg));
    from = i;
  }
  const std::size_t nLegs = legs.size();

  // ---- timing: per leg duration and boundary velocities (node k = start of leg k)
  std::vector<double> durations(nLegs);
  for (std::size_t k = 0; k < nLegs; ++k) durations[k] = legs[k].restDuration;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof));
  std::vector<Eigen::VectorXd> nodeVel(nLegs + 1, zero);
  std::vector<char> blendedLeg(nLegs, 0);

  if (options_.blend && nLegs >= 2) {
    // Stops: nodes where the trajectory comes to rest. Start with the ends; a leg whose blend
    // cannot be certified makes both its nodes stops (so it becomes rest-to-rest, certified by
    // the planner) and its neighbours are re-timed and re-certified. Stops only grow, so this
    // ends. Between stops, pieces are timed independently: v = a = 0 at a stop, so scaling a
    // piece's time keeps the whole trajectory C2.
    std::vector<char> stop(nLegs + 1, 0), failed(nLegs, 0);
    stop.front() = stop.back() = 1;
    // Certification results by nominal (unscaled) boundary velocities: the shape of a blended
    // leg depends only on them and on its rest-to-rest duration, not on the piece's scaling.
    std::vector<Eigen::VectorXd> certVa(nLegs), certVb(nLegs);
    std::vector<char> certOk(nLegs, 0), certKnown(nLegs, 0);
    for (;;) {
      std::vector<Eigen::VectorXd> nominal(nLegs + 1, zero);
      for (std::size_t w = 1; w < nLegs; ++w) {
        if (stop[w]) continue;
        for (std::size_t j = 0; j < dof; ++j) {
          const auto ej = static_cast<Eigen::Index>(j);
          nominal[w][ej] = blendVelocity(legs[w - 1].dq[ej] / legs[w - 1].restDuration,
                                         legs[w].dq[ej] / legs[w].restDuration);
        }
        if (nominal[w].cwiseAbs().maxCoeff() == 0.0) stop[w] = 1;  // every joint stops anyway
      }
      bool anyFailed = false, anyStopped = false;
      std::size_t a = 0;
      while (a < nLegs) {
        std::size_t b = a + 1;  // piece: legs a..b-1, nodes a and b are stops
        while (!stop[b]) ++b;
        if (b - a == 1) {
          durations[a] = legs[a].restDuration;
          nodeVel[a] = nodeVel[b] = zero;
          blendedLeg[a] = 0;
          a = b;
          continue;
        }
        // Nominal timing (rest-to-rest durations, blend velocities), then one time scale for
        // the piece: the smallest at which its peak rates meet the limits.
        std::vector<Quintic> qs((b - a) * dof);
        double rv = 0.0, ra = 0.0, t0 = 0.0;
        for (std::size_t k = a; k < b; ++k) {
          Quintic* seg = qs.data() + (k - a) * dof;
          buildQuintics(dof, legs[k], t0, legs[k].restDuration, nominal[k], nominal[k + 1], seg);
          t0 += legs[k].restDuration;
          const auto r = peakRatios(probe, seg);
          rv = std::max(rv, r.first);
          ra = std::max(ra, r.second);
        }
        const double scale = std::max(rv, std::sqrt(ra)) * (1.0 + kLimitSlack);
        if (scale > 1.0 + kScaleTie) {
          // One time scale for the piece: above 1 it would take longer blended than stopping
          // at each of its waypoints, so it stops there instead (blending never slows a path).
          // A piece whose peaks are those of its rest-to-rest legs is a tie, exactly 1 up to
          // rounding (which differs with FMA): it blends.
          for (std::size_t w = a + 1; w < b; ++w) stop[w] = 1;
          anyStopped = true;
          a = b;
          continue;
        }
        for (std::size_t k = a; k < b; ++k) {
          durations[k] = legs[k].restDuration * scale;
          blendedLeg[k] = nominal[k].cwiseAbs().maxCoeff() > 0.0 ||
                          nominal[k + 1].cwiseAbs().maxCoeff() > 0.0;
        }
        for (std::size_t w = a; w <= b; ++w) nodeVel[w] = nominal[w] / scale;
        // Certify each blended leg (the path does not depend on the scale).
        for (std::size_t k = a; k < b; ++k) {
          if (!blendedLeg[k]) continue;
          if (!(certKnown[k] && certVa[k] == nominal[k] && certVb[k] == nominal[k + 1])) {
            certOk[k] = certifySegment(*checker, robot_, qs.data() + (k - a) * dof, blendChecks_);
            certKnown[k] = 1;
            certVa[k] = nominal[k];
            certVb[k] = nominal[k + 1];
          }
          if (!certOk[k]) {
            failed[k] = 1;
            stop[k] = stop[k + 1] = 1;
            anyFailed = true;
          }
        }
        a = b;
      }
      if (!anyFailed && !anyStopped) break;
    }
    blendFallbacks_ = static_cast<std::size_t>(std::count(failed.begin(), failed.end(), 1));
  }

  // ---- duration: shortest, or the user's (every leg stretched by the same factor)
  minimumDuration_ = 0.0;
  for (double d : durations) minimumDuration_ += d;
  double scale = 1.0;
  bool holdOnly = false;
  if (options_.duration) {
    const double want = *options_.duration;
    if (nLegs == 0) {
      holdOnly = true;
    } else {
      if (want < minimumDuration_ * (1.0 - 1e-12) && options_.enforceLimits)
        throw std::invalid_argument("TrajectoryOptions.duration = " + detail::formatNumber(want, 9) +
                                    " s is shorter than the " + detail::formatNumber(minimumDuration_, 9) +
                                    " s the velocity and acceleration limits allow (set "
                                    "enforceLimits = false, in Python enforce_limits=False, "
                                    "to exceed the limits)");
      scale = want / minimumDuration_;
    }
  }

  // ---- quintics
  breaks_.assign(1, 0.0);
  if (holdOnly) {
    Leg hold;
    hold.qa = path.front();
    hold.dq = zero;
    quintics_.resize(dof);
    buildQuintics(dof, hold, 0.0, *options_.duration, zero, zero, quintics_.data());
    breaks_.push_back(*options_.duration);
    pieces_.push_back({0, 0, 0.0, *options_.duration, false});
  } else {
    quintics_.resize(nLegs * dof);
    double t0 = 0.0;
    for (std::size_t k = 0; k < nLegs; ++k) {
      const double T = durations[k] * scale;
      buildQuintics(dof, legs[k], t0, T, nodeVel[k] / scale, nodeVel[k + 1] / scale,
                    quintics_.data() + k * dof);
      pieces_.push_back({legs[k].from, legs[k].to, t0, T, blendedLeg[k] != 0});
      t0 += T;
      breaks_.push_back(t0);
    }
    if (options_.duration && nLegs > 0) breaks_.back() = *options_.duration;
  }
  duration_ = breaks_.back();
}

std::size_t Trajectory::numBlendedPieces() const {
  return static_cast<std::size_t>(
      std::count_if(pieces_.begin(), pieces_.end(), [](const TrajectoryPiece& s) { return s.blended; }));
}

std::size_t Trajectory::pieceAt(double t) const {
  // breaks_ = [0, t1, ..., duration]; piece k covers [t_k, t_{k+1}), the last one up to the end.
  const auto first = breaks_.begin() + 1, last = breaks_.end() - 1;
  return static_cast<std::size_t>(std::upper_bound(first, last, t) - first);
}

void Trajectory::evaluateJoints(double t, Eigen::Ref<Eigen::VectorXd> q,
                                Eigen::Ref<Eigen::VectorXd> qd,
                                Eigen::Ref<Eigen::VectorXd> qdd) const {
  const auto n = static_cast<Eigen::Index>(dof());
  if (q.size() != n || qd.size() != n || qdd.size() != n)
    throw std::invalid_argument("Trajectory::evaluate: joint buffers must have " +
                                std::to_string(n) + " entries");
  if (std::isnan(t)) throw std::invalid_argument("Trajectory::evaluate: t is NaN");
  t = std::min(std::max(t, 0.0), duration_);
  if (pieces_.empty()) {
    q = hold_;
    qd.setZero();
    qdd.setZero();
    return;
  }
  const Quintic* qs = quintics_.data() + pieceAt(t) * dof();
  for (Eigen::Index j = 0; j < n; ++j) qs[j].evaluate(t, q[j], qd[j], qdd[j]);
  for (Eigen::Index j = 1; j < n; j += 2) q[j] = wrapAngle(q[j]);
}

void Trajectory::cableState(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd,
                            Eigen::Ref<Eigen::VectorXd> dl, Eigen::Ref<Eigen::VectorXd> dlDot,
                            double* dlDdot) const {
  const auto m = static_cast<Eigen::Index>(numCables());
  if (dl.size() != m || dlDot.size() != m)
    throw std::invalid_argument("Trajectory::evaluate: cable buffers must have " +
                                std::to_string(m) + " entries");
  cableRates(cables_, q, qd, qdd, dl, dlDot, dlDdot);
}

void Trajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                          Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::VectorXd> dl,
                          Eigen::Ref<Eigen::VectorXd> dlDot) const {
  evaluateJoints(t, q, qd, qdd);
  cableState(q, qd, qdd, dl, dlDot, nullptr);
}

void Trajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                          Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::VectorXd> dl,
                          Eigen::Ref<Eigen::VectorXd> dlDot,
                          Eigen::Ref<Eigen::VectorXd> dlDdot) const {
  if (dlDdot.size() != static_cast<Eigen::Index>(numCables()))
    throw std::invalid_argument("Trajectory::evaluate: cable buffers must have " +
                                std::to_string(numCables()) + " entries");
  evaluateJoints(t, q, qd, qdd);
  cableState(q, qd, qdd, dl, dlDot, dlDdot.data());
}

TrajectoryState Trajectory::state(double t) const {
  TrajectoryState s;
  const auto n = static_cast<Eigen::Index>(dof()), m = static_cast<Eigen::Index>(numCables());
  s.position.resize(n);
  s.velocity.resize(n);
  s.acceleration.resize(n);
  s.cables.resize(m);
  s.cableVelocity.resize(m);
  s.cableAcceleration.resize(m);
  evaluate(t, s.position, s.velocity, s.acceleration, s.cables, s.cableVelocity, s.cableAcceleration);
  s.time = std::min(std::max(t, 0.0), duration_);
  return s;
}

}  // namespace ccplan
