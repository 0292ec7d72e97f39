#pragma once
/** \file kinematics/robot.hpp
 *  \brief The robot model: an ordered list of segments, each a constant-curvature bending
 *  section followed by a short rigid section (docs/method.md, "The robot"). */

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ccplan {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
/** \brief Most segments a Robot may have: the allocation-free hot paths keep per-joint values
 *  in fixed-capacity buffers of 2 * kMaxSegments. */
constexpr std::size_t kMaxSegments = 8;

/** \brief One bending ("continuous") section and the rigid ("translational") section after it. */
struct Segment {
  double bendingLength = 0.0;     ///< l_i, mm: arc length of the constant-curvature section
  double rigidLength = 0.0;       ///< L_i, mm: straight section after the bend (may be 0)
  double cableRadius = 7.25;      ///< r, mm: backbone axis to cable hole
  std::vector<double> holeAngles; ///< rad, angle psi of each cable that ends at this segment
  double thetaMin = 0.0;          ///< rad, lower bending limit (>= 0)
  double thetaMax = 2.0 * kPi / 3.0; ///< rad, upper bending limit

  friend bool operator==(const Segment& a, const Segment& b) {
    return a.bendingLength == b.bendingLength && a.rigidLength == b.rigidLength && a.cableRadius == b.cableRadius &&
           a.holeAngles == b.holeAngles && a.thetaMin == b.thetaMin && a.thetaMax == b.thetaMax;
  }
  friend bool operator!=(const Segment& a, const Segment& b) { return !(a == b); }
};

/** \brief Wraps an angle to [0, 2 pi), agreeing with sin and cos of the unwrapped angle for
 *  every finite double (NaN and infinity give NaN). */
inline double wrapAngle(double a) {
  if (a >= 0.0 && a < kTwoPi) return a;  // the common case on the planner's path: no fmod
  // fmod reduces exactly, but by the double nearest 2 pi, which is 2.4e-16 short: the error
  // grows with |a| / 2 pi (about 4 rad at 1e17). sin and cos reduce by the true 2 pi at every
  // magnitude, so far from 0 the angle is rebuilt from them.
  if (std::abs(a) > 1e4) {
    double w = std::atan2(std::sin(a), std::cos(a));
    if (w < 0.0) w += kTwoPi;
    return w >= kTwoPi ? 0.0 : w;
  }
  double w = std::fmod(a, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  // fmod of a value just below 0 can round to exactly 2 pi.
  if (w >= kTwoPi) w = 0.0;
  return w;
}

/** \brief Signed shortest angular difference b - a, in [-pi, pi). */
inline double angleDiff(double a, double b) {
  // Wrapped inputs differ by less than 2 pi: one conditional shift, no fmod (the planner's
  // distance and interpolation call this for every phi).
  double d = b - a;
  if (d >= kPi) d -= kTwoPi;
  else if (d < -kPi) d += kTwoPi;
  if (d >= -kPi && d < kPi) return d;
  // Unwrapped inputs: wrap each (exactly as FK sees it), then one shift.
  d = wrapAngle(b) - wrapAngle(a);
  if (d >= kPi) d -= kTwoPi;
  else if (d < -kPi) d += kTwoPi;
  return d;
}

/** \brief A validated continuum robot: N >= 1 segments. Configuration
 *  q = (theta_1, phi_1, ..., theta_N, phi_N). Constructing an invalid model throws
 *  std::invalid_argument naming the segment and the field. */
class Robot {
 public:
  explicit Robot(std::vector<Segment> segments, double bodyRadius = 10.0)
      : segments_(std::move(segments)), bodyRadius_(bodyRadius) {
    validate();
    for (const Segment& s : segments_) {
      totalLength_ += s.bendingLength + s.rigidLength;
      numCables_ += s.holeAngles.size();
    }
  }

  /** \brief The paper's prototype: l = (173, 101) mm, L = (18, 12) mm, r = 7.25 mm, three
   *  cables per segment in six holes at 60 deg intervals (segment 1 at 0/120/240 deg,
   *  segment 2 at 60/180/300 deg), 0 <= theta <= 2 pi / 3, body diameter 20 mm. */
  static Robot prototype() {
    const double d = kPi / 180.0;
    Segment s1{173.0, 18.0, 7.25, {0.0, 120.0 * d, 240.0 * d}, 0.0, 2.0 * kPi / 3.0};
    Segment s2{101.0, 12.0, 7.25, {60.0 * d, 180.0 * d, 300.0 * d}, 0.0, 2.0 * kPi / 3.0};
    return Robot({s1, s2}, 10.0);
  }

  std::size_t numSegments() const { return segments_.size(); }
  /** \brief Dimension of the virtual joint space: 2 per segment. */
  std::size_t dof() const { return 2 * segments_.size(); }
  std::size_t numCables() const { return numCables_; }
  const Segment& segment(std::size_t i) const { return segments_.at(i); }
  const std::vector<Segment>& segments() const { return segments_; }
  /** \brief Total backbone length (bending + rigid), mm. */
  double totalLength() const { return totalLength_; }
  /** \brief Outer radius of the body tube, mm. */
  double bodyRadius() const { return bodyRadius_; }

  /** \brief Same geometry and limits (what a checker, a trajectory and a plan must agree on). */
  friend bool operator==(const Robot& a, const Robot& b) {
    return a.bodyRadius_ == b.bodyRadius_ && a.segments_ == b.segments_;
  }
  friend bool operator!=(const Robot& a, const Robot& b) { return !(a == b); }

  /** \brief Throws std::invalid_argument when q has the wrong size, a non-finite entry or a
   *  theta outside its limits; the message names the joint. phi may be any finite angle. */
  void checkConfig(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    if (static_cast<std::size_t>(q.size()) != dof())
      throw std::invalid_argument("configuration has " + std::to_string(q.size()) +
                                  " values, the robot has " + std::to_string(dof()) + " joints");
    for (std::size_t i = 0; i < numSegments(); ++i) {
      const double t = q[2 * i], p = q[2 * i + 1];
      const Segment& s = segments_[i];
      if (std::isfinite(t) && std::isfinite(p) && t >= s.thetaMin - 1e-12 && t <= s.thetaMax + 1e-12)
        continue;  // the common case builds no message
      const std::string n = std::to_string(i + 1);
      if (!std::isfinite(t)) throw std::invalid_argument("theta" + n + " is not finite");
      if (!std::isfinite(p)) throw std::invalid_argument("phi" + n + " is not finite");
      throw std::invalid_argument("theta" + n + " = " + std::to_string(t) + " is outside [" +
                                    std::to_string(s.thetaMin) + ", " +
                                    std::to_string(s.thetaMax) + "]");
    }
  }

  /** \brief True when q has the right size, is finite and within the theta limits. */
  bool inBounds(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    if (static_cast<std::size_t>(q.size()) != dof()) return false;
    for (std::size_t i = 0; i < numSegments(); ++i) {
      const double t = q[2 * i], p = q[2 * i + 1];
      if (!std::isfinite(t) || !std::isfinite(p)) return false;
      if (t < segments_[i].thetaMin - 1e-12 || t > segments_[i].thetaMax + 1e-12) return false;
    }
    return true;
  }

 private:
  void validate() const {
    if (segments_.empty()) throw std::invalid_argument("robot model has no segments");
    if (segments_.size() > kMaxSegments)
      throw std::invalid_argument("robot model has " + std::to_string(segments_.size()) + " segments, at most " +
                                  std::to_string(kMaxSegments) + " are supported");
    if (!(bodyRadius_ > 0.0) || !std::isfinite(bodyRadius_))
      throw std::invalid_argument("body radius must be positive and finite");
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      const Segment& s = segments_[i];
      const std::string where = "segment " + std::to_string(i + 1) + ": ";
      auto finite = [&](double v, const char* name) {
        if (!std::isfinite(v)) throw std::invalid_argument(where + name + " is not finite");
      };
      finite(s.bendingLength, "bendingLength");
      finite(s.rigidLength, "rigidLength");
      finite(s.cableRadius, "cableRadius");
      finite(s.thetaMin, "thetaMin");
      finite(s.thetaMax, "thetaMax");
      if (!(s.bendingLength > 0.0))
        throw std::invalid_argument(where + "bendingLength must be > 0 (got " +
                                    std::to_string(s.bendingLength) + ")");
      if (s.rigidLength < 0.0)
        throw std::invalid_argument(where + "rigidLength must be >= 0 (got " +
                                    std::to_string(s.rigidLength) + ")");
      if (!(s.cableRadius > 0.0))
        throw std::invalid_argument(where + "cableRadius must be > 0");
      if (s.thetaMin < 0.0 || s.thetaMax < s.thetaMin || s.thetaMax > kPi)
        throw std::invalid_argument(where + "theta limits must satisfy 0 <= thetaMin <= thetaMax <= pi");
      if (s.holeAngles.size() < 3)
        throw std::invalid_argument(where + "needs at least 3 cables (got " +
                                    std::to_string(s.holeAngles.size()) + ")");
      for (double a : s.holeAngles) finite(a, "hole angle");
    }
    // Hole angles must be distinct across the whole robot: every cable needs its own hole.
    std::vector<double> all;
    for (const Segment& s : segments_)
      for (double a : s.holeAngles) all.push_back(wrapAngle(a));
    for (std::size_t a = 0; a < all.size(); ++a)
      for (std::size_t b = a + 1; b < all.size(); ++b)
        if (std::abs(angleDiff(all[a], all[b])) < 1e-9)
          throw std::invalid_argument("duplicate cable hole angle " +
                                      std::to_string(all[a] * 180.0 / kPi) + " deg");
  }

  std::vector<Segment> segments_;
  double bodyRadius_;
  double totalLength_ = 0.0;
  std::size_t numCables_ = 0;
};

}  // namespace ccplan
