#pragma once
/** \file kinematics/pcc.hpp
 *  \brief FK2: piecewise-constant-curvature forward kinematics, q -> frames, backbone points,
 *  tool pose and its Jacobian (docs/method.md, "Spaces and maps"; the paper's Section 2). */

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ccplan/kinematics/robot.hpp"

namespace ccplan {

/** \brief (x, y, z, yaw, pitch, roll): position in mm, intrinsic Z-Y-X Euler angles in rad,
 *  R = Rz(yaw) Ry(pitch) Rx(roll), as in the paper's pose vectors (x, y, z, a, b, c). */
using Pose6 = Eigen::Matrix<double, 6, 1>;

/** \brief A point on the backbone and the unit tangent there. */
struct BackbonePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();
};

namespace detail {

/** Shape functions of a unit-length arc bent by theta:
 *  f = (1 - cos theta) / theta, g = sin theta / theta, and their theta-derivatives.
 *  Below kSeriesTheta the closed forms lose digits (g' cancels to -theta/3), so a Taylor
 *  series is used; its truncation error there is below 1e-20 relative. */
struct ArcShape {
  double f, g, df, dg;
};

constexpr double kSeriesTheta = 1e-2;

inline ArcShape arcShape(double t) {
  ArcShape a{};
  if (std::abs(t) < kSeriesTheta) {
    const double t2 = t * t;
    a.f = t * (0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 / 40320.0)));
    a.g = 1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 / 5040.0));
    a.df = 0.5 - t2 * (1.0 / 8.0 - t2 * (1.0 / 144.0 - t2 / 5760.0));
    a.dg = -t * (1.0 / 3.0 - t2 * (1.0 / 30.0 - t2 * (1.0 / 840.0 - t2 / 45360.0)));
  } else {
    const double s = std::sin(t), c = std::cos(t), h = std::sin(0.5 * t);
    const double v = 2.0 * h * h;  // 1 - cos t without cancellation
    a.f = v / t;
    a.g = s / t;
    a.df = (s - a.f) / t;          // d/dt (v/t) = (s t - v) / t^2
    a.dg = (c - a.g) / t;          // d/dt (s/t) = (c t - s) / t^2
  }
  return a;
}

/** The Taylor coefficients of sin and cos, (-1)^k / (2k+1)! and (-1)^k / (2k)!, folded at
 *  compile time; every series evaluation here reads them. */
namespace series {
constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880, s11 = -1.0 / 39916800,
                 s13 = 1.0 / 6227020800.0, s15 = -1.0 / 1307674368000.0, s17 = 1.0 / 355687428096000.0;
constexpr double c2 = -1.0 / 2, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320, c10 = -1.0 / 3628800,
                 c12 = 1.0 / 479001600, c14 = -1.0 / 87178291200.0, c16 = 1.0 / 20922789888000.0;
}  // namespace series

/** sin and cos of |x| <= kSmallAngle by their Taylor series (through x^17 and x^16:
 *  truncation below 3e-18, under half an ulp), inlined: the collision test's hot path needs
 *  two per segment, and a libm call per angle would not inline. */
constexpr double kSmallAngle = 0.8;  // > pi / 4, the reduced range of sinCos()

inline void sinCosSmall(double x, double& s, double& c) {
  // Horner in x^2.
  using namespace series;
  const double x2 = x * x;
  s = x + x * x2 * (s3 + x2 * (s5 + x2 * (s7 + x2 * (s9 + x2 * (s11 + x2 * (s13 + x2 * (s15 + x2 * s17)))))));
  c = 1.0 + x2 * (c2 + x2 * (c4 + x2 * (c6 + x2 * (c8 + x2 * (c10 + x2 * (c12 + x2 * (c14 + x2 * c16)))))));
}

/** sin and cos of any finite x: Cody-Waite reduction by pi/2 (fdlibm's two-part constant;
 *  error below 2e-16 for |x| <= 1e5) to |r| <= pi/4, then sinCosSmall and the quadrant.
 *  Larger |x| go to libm. */
inline void sinCos(double x, double& s, double& c) {
  if (!(std::abs(x) <= 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308, kPio2Hi = 1.57079632673412561417e+00,
                   kPio2Lo = 6.07710050650619224932e-11, kRound = 6755399441055744.0;  // 1.5 * 2^52
  const double n = (x * kTwoOverPi + kRound) - kRound;  // round to nearest, no libm call
  const double r = (x - n * kPio2Hi) - n * kPio2Lo;
  double sr, cr;
  sinCosSmall(r, sr, cr);
  // The quadrant k by table look-ups, not a switch: an angle is as likely in any quadrant, and
  // a mispredicted branch costs more than the reduction. s = +-sr or +-cr as k is even or odd,
  // negated for k = 2, 3 (mod 4); c is s's rule at k + 1. Exactly the switch's values.
  const auto k = static_cast<unsigned long long>(static_cast<long long>(n));
  const double v[2] = {sr, cr}, sign[2] = {1.0, -1.0};
  s = v[k & 1] * sign[(k >> 1) & 1];
  c = v[(k + 1) & 1] * sign[((k + 1) >> 1) & 1];
}

/** sinCosSmall's series for N angles in SIMD registers (N = 2, 4), evaluated by Estrin's
 *  scheme (x^2, x^4, x^8 and pairs of terms): the same truncation, equal to rounding, and a
 *  third of Horner's dependency chain, which is on the collision test's critical path. */
template <int N>
EIGEN_ALWAYS_INLINE void sinCosSmall(const Eigen::Array<double, N, 1>& x, Eigen::Array<double, N, 1>& s,
                                     Eigen::Array<double, N, 1>& c) {
  using namespace series;
  using A = Eigen::Array<double, N, 1>;
  // One small expression per statement, the same operations in the same order: a large one
  // stayed an out-of-line Eigen assignment in an 8-lane kernel even when inlined.
  const A x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
  const A s35 = s3 + x2 * s5, s79 = s7 + x2 * s9, s1113 = s11 + x2 * s13, s1517 = s15 + x2 * s17;
  const A c24 = c2 + x2 * c4, c68 = c6 + x2 * c8, c1012 = c10 + x2 * c12, c1416 = c14 + x2 * c16;
  const A sHi = s1113 + x4 * s1517, cHi = c1012 + x4 * c1416;
  const A sLo = s35 + x4 * s79, cLo = c24 + x4 * c68;
  const A ps = sLo + x8 * sHi, pc = cLo + x8 * cHi;
  s = x + (x * x2) * ps;
  c = 1.0 + x2 * pc;
}

/** The same for |x| <= kTinyAngle (a bend's half-angle step): the series through x^9 and x^10
 *  suffice there (truncation below 3e-18 relative, under half an ulp). */
constexpr double kTinyAngle = 0.1;

template <int N>
EIGEN_ALWAYS_INLINE void sinCosTiny(const Eigen::Array<double, N, 1>& x, Eigen::Array<double, N, 1>& s,
                                    Eigen::Array<double, N, 1>& c) {
  using namespace series;
  const Eigen::Array<double, N, 1> x2 = x * x;
  s = x + x * x2 * (s3 + x2 * (s5 + x2 * (s7 + x2 * s9)));
  c = 1.0 + x2 * (c2 + x2 * (c4 + x2 * (c6 + x2 * (c8 + x2 * c10))));
}

/** sinCos of N angles (N = 2, 4), lane by lane (equal to it to rounding): the reduction, the
 *  polynomials and the quadrant for all lanes in SIMD registers. Always inlined: its results
 *  feed the next frame, and a call would pass them through memory. */
template <int N>
EIGEN_ALWAYS_INLINE void sinCos(const Eigen::Array<double, N, 1>& x, Eigen::Array<double, N, 1>& s,
                                Eigen::Array<double, N, 1>& c) {
  using A = Eigen::Array<double, N, 1>;
  if (!(x.abs() <= 1e5).all()) {
    for (int l = 0; l < N; ++l) sinCos(x[l], s[l], c[l]);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308, kPio2Hi = 1.57079632673412561417e+00,
                   kPio2Lo = 6.07710050650619224932e-11, kRound = 6755399441055744.0;
  const A n = (x * kTwoOverPi + kRound) - kRound;
  const A r = (x - n * kPio2Hi) - n * kPio2Lo;
  A sr, cr;
  sinCosSmall<N>(r, sr, cr);
  // The quadrant k = n mod 4 as the scalar sinCos's table picks it, by exact arithmetic on the
  // integers in n instead (a lane-by-lane table look-up goes through memory): e = k mod 2,
  // h = (k div 2) mod 2; s = +-(sr or cr) with sign (-1)^h, c = +-(cr or sr) with sign
  // (-1)^(e xor h). v - 2 round(v / 2) is -1, 0 or 1 for an integer v (the same rounding trick
  // as n's: no floor, which baseline x86-64 lacks as an instruction), so its square is v mod 2.
  // Each product is by 0, 1 or -1 and each sum has a zero term: exactly the table's values.
  const A halfN = ((0.5 * n) + kRound) - kRound;
  const A dn = n - 2.0 * halfN;
  const A e = dn * dn;
  const A m = 0.5 * (n - e);
  const A halfM = ((0.5 * m) + kRound) - kRound;
  const A dm = m - 2.0 * halfM;
  const A h = dm * dm;
  const A sinOf = (1.0 - e) * sr + e * cr, cosOf = (1.0 - e) * cr + e * sr;
  s = sinOf * (1.0 - 2.0 * h);
  c = cosOf * (1.0 - 2.0 * (e + h - 2.0 * e * h));
}

}  // namespace detail

/** \brief Tarc(theta, phi, l): the frame at arc length l of a constant-curvature arc of total
 *  bending theta (over that length) in the plane at angle phi (docs/method.md):
 *  R = Rz(phi) Ry(theta) Rz(-phi), p = l ((1-cos theta)/theta cos phi, ... sin phi, sin theta/theta). */
inline Eigen::Isometry3d arcTransform(double theta, double phi, double length) {
  const double c = std::cos(phi), s = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta), h = std::sin(0.5 * theta);
  const double v = 2.0 * h * h;
  const detail::ArcShape a = detail::arcShape(theta);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d M;
  // Rodrigues about k = (-sin phi, cos phi, 0) by theta.
  M << 1.0 - v * c * c, -v * s * c, st * c,
       -v * s * c, 1.0 - v * s * s, st * s,
       -st * c, -st * s, ct;
  T.linear() = M;
  T.translation() = length * Eigen::Vector3d(c * a.f, s * a.f, a.g);
  return T;
}

/** \brief A pure translation along z (a rigid segment). */
inline Eigen::Isometry3d translateZ(double length) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = length;
  return T;
}

/** \brief The frames at the end of every bending section and every rigid section, in order
 *  (size 2N: bend 1, rigid 1, bend 2, rigid 2, ...), in the base frame O0. */
inline std::vector<Eigen::Isometry3d> segmentFrames(const Robot& robot,
                                                   const Eigen::Ref<const Eigen::VectorXd>& q) {
  robot.checkConfig(q);
  std::vector<Eigen::Isometry3d> frames;
  frames.reserve(2 * robot.numSegments());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& s = robot.segment(i);
    T = T * arcTransform(q[2 * i], q[2 * i + 1], s.bendingLength);
    frames.push_back(T);
    T = T * translateZ(s.rigidLength);
    frames.push_back(T);
  }
  return frames;
}

/** \brief T_0^tool: the frame at the end of the last rigid section (O4 for the prototype). */
inline Eigen::Isometry3d toolPose(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  robot.checkConfig(q);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& s = robot.segment(i);
    T = T * arcTransform(q[2 * i], q[2 * i + 1], s.bendingLength) * translateZ(s.rigidLength);
  }
  return T;
}

/** \brief Intrinsic Z-Y-X Euler angles (yaw, pitch, roll) of R = Rz(yaw) Ry(pitch) Rx(roll).
 *  At the gimbal lock (|pitch| = pi/2) roll is set to 0 and yaw carries the whole rotation. */
inline Eigen::Vector3d eulerZYX(const Eigen::Matrix3d& R) {
  const double sp = -R(2, 0);
  const double pitch = std::asin(std::max(-1.0, std::min(1.0, sp)));
  const double cp = std::hypot(R(0, 0), R(1, 0));
  if (cp < 1e-12) return {std::atan2(-R(0, 1), R(1, 1)), pitch, 0.0};
  return {std::atan2(R(1, 0), R(0, 0)), pitch, std::atan2(R(2, 1), R(2, 2))};
}

/** \brief R = Rz(yaw) Ry(pitch) Rx(roll). */
inline Eigen::Matrix3d rotationZYX(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/** \brief A frame as the paper's pose vector (x, y, z, yaw, pitch, roll). */
inline Pose6 poseVector(const Eigen::Isometry3d& T) {
  Pose6 p;
  p.head<3>() = T.translation();
  p.tail<3>() = eulerZYX(T.linear());
  return p;
}

/** \brief The backbone point and tangent at arc length s in [0, robot.totalLength()], measured
 *  from the base through every bending and rigid section. Throws outside that range. */
inline BackbonePoint backbonePoint(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   double s) {
  robot.checkConfig(q);
  if (!std::isfinite(s) || s < -1e-9 || s > robot.totalLength() + 1e-9)
    throw std::invalid_argument("arc length " + std::to_string(s) + " is outside [0, " +
                                std::to_string(robot.totalLength()) + "]");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double rest = std::max(0.0, s);
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& seg = robot.segment(i);
    const double theta = q[2 * i], phi = q[2 * i + 1];
    const bool last = i + 1 == robot.numSegments();
    if (rest <= seg.bendingLength) {
      // A point at arc length u of a bending section: Tarc(theta u / l, phi, u) (docs/method.md).
      T = T * arcTransform(theta * rest / seg.bendingLength, phi, rest);
      return {T.translation(), T.linear().col(2)};
    }
    T = T * arcTransform(theta, phi, seg.bendingLength);
    rest -= seg.bendingLength;
    if (rest <= seg.rigidLength || last) {
      T = T * translateZ(std::min(rest, seg.rigidLength));
      return {T.translation(), T.linear().col(2)};
    }
    T = T * translateZ(seg.rigidLength);
    rest -= seg.rigidLength;
  }
  return {T.translation(), T.linear().col(2)};
}

/** \brief Geometric Jacobian of the tool frame, 6 x 2N: rows 0-2 the velocity of the tool
 *  origin (mm/rad), rows 3-5 the angular velocity (base frame), per unit change of each joint.
 *  Derived from Tarc: R(theta) = exp(theta [k]x) with k = (-sin phi, cos phi, 0), so
 *  d/dtheta turns about k; d/dphi turns by z - R z (from R = Rz(phi) Ry Rz(-phi)). */
inline Eigen::Matrix<double, 6, Eigen::Dynamic> toolJacobian(
    const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  robot.checkConfig(q);
  const std::size_t n = robot.numSegments();
  const Eigen::Vector3d tool = toolPose(robot, q).translation();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 2 * n);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // base of segment i
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& seg = robot.segment(i);
    const double theta = q[2 * i], phi = q[2 * i + 1], l = seg.bendingLength;
    const double c = std::cos(phi), s = std::sin(phi);
    const detail::ArcShape a = detail::arcShape(theta);
    const Eigen::Isometry3d A = arcTransform(theta, phi, l);
    const Eigen::Matrix3d& Rb = T.linear();
    const Eigen::Vector3d pEnd = T * A.translation();  // world position of the bend's end
    const Eigen::Vector3d r = tool - pEnd;
    // d/dtheta
    const Eigen::Vector3d wT = Rb * Eigen::Vector3d(-s, c, 0.0);
    const Eigen::Vector3d vT = Rb * (l * Eigen::Vector3d(c * a.df, s * a.df, a.dg)) + wT.cross(r);
    // d/dphi
    const Eigen::Vector3d wP = Rb * (Eigen::Vector3d::UnitZ() - A.linear().col(2));
    const Eigen::Vector3d vP = Rb * (l * Eigen::Vector3d(-s * a.f, c * a.f, 0.0)) + wP.cross(r);
    J.block<3, 1>(0, 2 * i) = vT;
    J.block<3, 1>(3, 2 * i) = wT;
    J.block<3, 1>(0, 2 * i + 1) = vP;
    J.block<3, 1>(3, 2 * i + 1) = wP;
    T = T * A * translateZ(seg.rigidLength);
  }
  return J;
}

/** \brief Equidistant sample points along the whole backbone (the paper's Fig. 6). Each
 *  bending and each rigid section is cut into equal intervals no longer than maxSpacing, so a
 *  point sits at every section joint and at the tool; consecutive points are at most
 *  maxSpacing apart along the arc. The layout is fixed at construction; compute() then writes
 *  the points for any q into a caller-owned buffer without heap allocation (the hot path). */
class BackboneGrid {
 public:
  BackboneGrid(const Robot& robot, double maxSpacing) : robot_(robot) {
    if (!(maxSpacing > 0.0) || !std::isfinite(maxSpacing))
      throw std::invalid_argument("backbone spacing must be positive and finite");
    // The point count is bounded before any double -> int conversion (which would overflow
    // for tiny spacings) and before the points are allocated.
    const double count = robot.totalLength() / maxSpacing + 2.0 * static_cast<double>(robot.numSegments());
    if (!(count <= static_cast<double>(kMaxPoints)))
      throw std::invalid_argument("backbone spacing " + std::to_string(maxSpacing) + " mm gives more than " +
                                  std::to_string(kMaxPoints) + " points along the " +
                                  std::to_string(robot.totalLength()) + " mm backbone");
    numPoints_ = 1;
    double s = 0.0;
    arcLengths_.push_back(0.0);
    for (const Segment& seg : robot.segments()) {
      const int nb = std::max(1, static_cast<int>(std::ceil(seg.bendingLength / maxSpacing - 1e-9)));
      const int nr = seg.rigidLength > 0.0
                         ? std::max(1, static_cast<int>(std::ceil(seg.rigidLength / maxSpacing - 1e-9)))
                         : 0;
      bendIntervals_.push_back(nb);
      longestBend_ = std::max(longestBend_, nb);
      rigidIntervals_.push_back(nr);
      spacing_ = std::max(spacing_, seg.bendingLength / nb);
      if (nr > 0) spacing_ = std::max(spacing_, seg.rigidLength / nr);
      for (int k = 1; k <= nb; ++k) arcLengths_.push_back(s + seg.bendingLength * k / nb);
      s += seg.bendingLength;
      for (int k = 1; k <= nr; ++k) arcLengths_.push_back(s + seg.rigidLength * k / nr);
      s += seg.rigidLength;
      numPoints_ += static_cast<std::size_t>(nb + nr);
    }
  }

  /** \brief The most points a grid may have (the spacing's lower bound for a given robot). */
  static constexpr std::size_t kMaxPoints = 1000000;

  const Robot& robot() const { return robot_; }
  std::size_t numPoints() const { return numPoints_; }
  /** \brief The largest arc-length gap between consecutive points, mm (<= maxSpacing). */
  double spacing() const { return spacing_; }
  /** \brief Arc length of every point from the base, mm. */
  const std::vector<double>& arcLengths() const { return arcLengths_; }

  /** \brief Writes the numPoints() backbone points for q into the columns of out (3 x
   *  numPoints(), sized by the caller). No allocation. q must be valid (Robot::checkConfig). */
  void compute(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::Matrix3Xd> out) const {
    forEachPoint(q, [&](std::size_t k, const Eigen::Vector3d& p) {
      out.col(static_cast<Eigen::Index>(k)) = p;
      return true;
    });
  }

  /** \brief Calls visit(k, point) for the points in order, base to tool, until it returns
   *  false; returns false if it was stopped. This is the hot path of the collision test:
   *  no allocation and no trigonometry per point. Within a bend the points are equally
   *  spaced, so the half-angles a_j / 2 advance by a constant rotation: 2 sincos per segment.
   *  q must be valid (Robot::checkConfig). */
  template <typename Visit>
  bool forEachPoint(const Eigen::Ref<const Eigen::VectorXd>& q, Visit&& visit) const {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    std::size_t k = 0;
    if (!visit(k++, p)) return false;
    for (std::size_t i = 0; i < bendIntervals_.size(); ++i) {
      const Segment& seg = robot_.segments()[i];
      const double theta = q[2 * i], phi = q[2 * i + 1];
      const int nb = bendIntervals_[i];
      const double du = seg.bendingLength / nb;
      double sp, cp;
      detail::sinCos(phi, sp, cp);
      // Columns of R * Rz(phi): ex, ez span the bending plane, ey is its normal.
      const Eigen::Vector3d ex = R.col(0) * cp + R.col(1) * sp;
      const Eigen::Vector3d ey = R.col(1) * cp - R.col(0) * sp;
      const Eigen::Vector3d ez = R.col(2);
      // At point j the local bend is a_j = j theta / nb; track (c, s) = (cos a_j/2, sin a_j/2),
      // so 1 - cos a = 2 s^2 and sin a = 2 s c without cancellation. The point is then
      // p + (l / theta) (2 s^2 ex + 2 s c ez) (Eq. (1)'s arc) = p + s (A s + B c) with A, B
      // fixed per segment: one division per segment, five flops per coordinate per point.
      // Exact to rounding for any theta whose half-step sine does not underflow; below
      // kStraightTheta the bend is straight to within theta l / 2 < 1e-97 mm.
      const double half = 0.5 * theta / nb;
      double sh, ch;
      if (half <= detail::kSmallAngle) {
        detail::sinCosSmall(half, sh, ch);
      } else {
        sh = std::sin(half);
        ch = std::cos(half);
      }
      double c = 1.0, s = 0.0;
      Eigen::Vector3d end = p + ez * seg.bendingLength;
      if (theta < kStraightTheta) {
        for (int j = 1; j <= nb; ++j)
          if (!visit(k++, Eigen::Vector3d(p + ez * (du * j)))) return false;
      } else {
        const double twoRadius = 2.0 * seg.bendingLength / theta;
        const Eigen::Vector3d A = twoRadius * ex, B = twoRadius * ez;
        // Points j and j + 1 together, as 2-lane arrays (one SIMD register each): the
        // rotation by 2 * half advances both lanes, and each coordinate of both points is
        // five lane-wise flops. The loop is throughput-bound; this halves its arithmetic.
        const double c2 = 1.0 - 2.0 * sh * sh, s2 = 2.0 * sh * ch;
        Eigen::Array2d cj(ch, c2), sj(sh, s2);
        for (int j = 1; j <= nb; j += 2) {
          const Eigen::Array2d ss = sj * sj, sc = sj * cj;
          const Eigen::Array2d px = p.x() + A.x() * ss + B.x() * sc;
          const Eigen::Array2d py = p.y() + A.y() * ss + B.y() * sc;
          const Eigen::Array2d pz = p.z() + A.z() * ss + B.z() * sc;
          c = cj[0];
          s = sj[0];
          if (!visit(k++, Eigen::Vector3d(px[0], py[0], pz[0]))) return false;
          if (j + 1 <= nb) {
            c = cj[1];
            s = sj[1];
            if (!visit(k++, Eigen::Vector3d(px[1], py[1], pz[1]))) return false;
          }
          const Eigen::Array2d cn = cj * c2 - sj * s2;
          sj = sj * c2 + cj * s2;
          cj = cn;
        }
        end = p + s * (A * s + B * c);
      }
      // Frame at the end of the bend: R' = R Rz(phi) Ry(theta) Rz(-phi).
      const double ct = 1.0 - 2.0 * s * s, st = 2.0 * s * c;
      p = end;
      const Eigen::Vector3d newX = ex * ct - ez * st;
      const Eigen::Vector3d newZ = ex * st + ez * ct;
      R.col(0) = newX * cp - ey * sp;
      R.col(1) = newX * sp + ey * cp;
      R.col(2) = newZ;
      const int nr = rigidIntervals_[i];
      if (nr > 0) {
        const double dr = seg.rigidLength / nr;
        for (int j = 1; j <= nr; ++j)
          if (!visit(k++, p + newZ * (dr * j))) return false;
        p += newZ * seg.rigidLength;
      }
    }
    return true;
  }

  /** \brief The least and greatest squared distance |P_xy - O|^2 over the points, from
   *  O = (ox, oy) in the base xy plane: what the annulus test needs (the paper's Fig. 7;
   *  docs/method.md, "Collision model"). The points of forEachPoint, equal to rounding, at a
   *  fraction of its cost:
   *  - the xy projection of p' = p + R v and of R' = R M needs only the first two rows of R,
   *    so z is never formed, and each frame column and the position are one 2-lane register;
   *  - the frame at a bend's end comes from sin and cos of theta / 2 (Eq. (1)), so the next
   *    segment does not wait for this one's points; phi and theta / 2 of two segments take one
   *    4-lane sinCos, their steps h one 2-lane call;
   *  - within a bend, the xy projection of the points is x_j = C + U cos(2 j h) + V sin(2 j h)
   *    (h = theta / (2 nb)), so x_{j+4} = 2 cos(8 h) x_j - x_{j-4} + (1 - cos(8 h)) 2 C: three
   *    flops per coordinate and point, in four independent chains (two 2-lane registers).
   *    The chains start from forEachPoint's half-angle form at j = 1..4 and its mirror at
   *    j = -3..0. A rounding error made at one step grows at most linearly along the chain
   *    (|sin(m a) / sin a| <= m), so after m steps the drift is at most about m^2 roundings
   *    of the coordinates: below 1e-10 mm at kMaxChainGroups steps (tests/test_kinematics.cpp).
   *    Bends with more points take forEachPoint.
   *  No allocation. q must be valid (Robot::checkConfig). */
  void planarDistanceRange(const Eigen::Ref<const Eigen::VectorXd>& q, double ox, double oy, double& lo2,
                           double& hi2) const {
    using Eigen::Array2d;
    if (longestBend_ > 4 * kMaxChainGroups) {
      double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
      forEachPoint(q, [&](std::size_t, const Eigen::Vector3d& pt) {
        const double dx = pt.x() - ox, dy = pt.y() - oy, d2 = dx * dx + dy * dy;
        lo = std::min(lo, d2);
        hi = std::max(hi, d2);
        return true;
      });
      lo2 = lo;
      hi2 = hi;
      return;
    }
    const std::size_t n = bendIntervals_.size();
    SegmentTrig g;
    segmentTrig(q, g);
    const double *sinH = g.sinH, *cosH = g.cosH, *sinPhi = g.sinPhi, *cosPhi = g.cosPhi, *sinHalf = g.sinHalf,
                 *cosHalf = g.cosHalf;
    // Rows x and y of the frame's columns; the position relative to O.
    Array2d r0(1.0, 0.0), r1(0.0, 1.0), r2(0.0, 0.0), p(-ox, -oy);
    // One pair of accumulators for all points: min and max take one cycle, so a pair per chain
    // would gain no parallelism and cost two of the 16 vector registers, which the chains need
    // (with them the kernel spilled: 957 instead of 870 instructions per call of the prototype,
    // together with the next frame computed after the chains; docs/benchmarks.md).
    Array2d lo = Array2d::Constant(ox * ox + oy * oy), hi = lo;
    // Two points, their x in one pair of lanes and y in another.
    const auto add = [&lo, &hi](const Array2d& x, const Array2d& y) {
      const Array2d d2 = x * x + y * y;
      lo = lo.min(d2);
      hi = hi.max(d2);
    };
    // Lane 0 only (the other lane lies past the end of the bend).
    const auto addFirst = [&lo, &hi](const Array2d& x, const Array2d& y) {
      const Array2d d2 = Array2d::Constant(x[0] * x[0] + y[0] * y[0]);
      lo = lo.min(d2);
      hi = hi.max(d2);
    };
    // The m points a + e (t j), j = 1..m, of a straight piece, two at a time; an odd m repeats
    // the last point, which leaves the extremes as they are.
    const auto addLine = [&add](const Array2d& a, const Array2d& e, double t, int m) {
      for (int j = 1; j <= m; j += 2) {
        const Array2d tj(t * j, t * std::min(j + 1, m));
        add(a.x() + e.x() * tj, a.y() + e.y() * tj);
      }
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Segment& seg = robot_.segments()[i];
      const double theta = q[2 * i];
      const int nb = bendIntervals_[i];
      const double sp = sinPhi[i], cp = cosPhi[i];
      // The next frame first (rows x and y), so that only it and the bend's start stay live
      // across the chains.
      const bool straight = theta < kStraightTheta;
      const double s = straight ? 0.0 : sinHalf[i], c = straight ? 1.0 : cosHalf[i];
      Array2d ex, ez;
      bendFrame(r0, r1, r2, sp, cp, s, c, ex, ez);
      const Array2d& newZ = r2;
      const Array2d start = p;
      if (straight) {
        addLine(start, ez, seg.bendingLength / nb, nb);
        p = start + ez * seg.bendingLength;
      } else {
        const double twoRadius = 2.0 * seg.bendingLength / theta;
        const Array2d A = twoRadius * ex, B = twoRadius * ez;
        p = start + s * (A * s + B * c);
        // forEachPoint's half-angle form: point j is p + A u_j + B w_j with u_j = sin^2(j h),
        // w_j = sin(j h) cos(j h); point -j, its mirror on the circle, is p + A u_j - B w_j.
        // (The same as chainStart, written out: through the helper this kernel took 15 more
        // instructions per call, 962 against 947, by callgrind.)
        const double s1 = sinH[i], c1 = cosH[i];
        const double c2 = 1.0 - 2.0 * s1 * s1, s2 = 2.0 * s1 * c1;
        const double c3 = c2 * c1 - s2 * s1, s3 = s2 * c1 + c2 * s1;
        const double c4 = 1.0 - 2.0 * s2 * s2, s4 = 2.0 * s2 * c2;
        const double u1 = s1 * s1, w1 = s1 * c1, u2 = s2 * s2, w2 = s2 * c2, u3 = s3 * s3, w3 = s3 * c3;
        const Array2d uA(u1, u2), wA(w1, w2), uB(u3, s4 * s4), wB(w3, s4 * c4);  // j = 1, 2 | 3, 4
        const Array2d uA0(u3, u2), wA0(-w3, -w2), uB0(u1, 0.0), wB0(-w1, 0.0);  // j = -3, -2 | -1, 0
        Array2d xa = start.x() + A.x() * uA + B.x() * wA, ya = start.y() + A.y() * uA + B.y() * wA;
        Array2d xb = start.x() + A.x() * uB + B.x() * wB, yb = start.y() + A.y() * uB + B.y() * wB;
        Array2d xa0 = start.x() + A.x() * uA0 + B.x() * wA0, ya0 = start.y() + A.y() * uA0 + B.y() * wA0;
        Array2d xb0 = start.x() + A.x() * uB0 + B.x() * wB0, yb0 = start.y() + A.y() * uB0 + B.y() * wB0;
        // 1 - cos(8 h) = 2 sin^2(4 h) without cancellation; 2 C = 2 p + A.
        const double v = 2.0 * s4 * s4, twoCos = 2.0 * (1.0 - v);
        const Array2d k = v * (2.0 * start + A);
        int j = 1;  // the first point of the group in (xa, ya), (xb, yb)
        for (; nb - j >= 4; j += 4) {
          add(xa, ya);
          add(xb, yb);
          // k - x_{j-4} is ready a step early: one multiply and one add on each chain.
          const Array2d xa1 = twoCos * xa + (k.x() - xa0), ya1 = twoCos * ya + (k.y() - ya0);
          const Array2d xb1 = twoCos * xb + (k.x() - xb0), yb1 = twoCos * yb + (k.y() - yb0);
          xa0 = xa;
          ya0 = ya;
          xb0 = xb;
          yb0 = yb;
          xa = xa1;
          ya = ya1;
          xb = xb1;
          yb = yb1;
        }
        // The last one to four points.
        const int rest = nb - j + 1;
        if (rest == 1) {
          addFirst(xa, ya);
        } else {
          add(xa, ya);
        }
        if (rest == 3) {
          addFirst(xb, yb);
        } else if (rest == 4) {
          add(xb, yb);
        }
      }
      const int nr = rigidIntervals_[i];
      if (nr > 0) {
        addLine(p, newZ, seg.rigidLength / nr, nr);
        p += newZ * seg.rigidLength;
      }
    }
    lo2 = std::min(lo[0], lo[1]);
    hi2 = std::max(hi[0], hi[1]);
  }

  /** \brief planarDistanceRange of N = 4 configurations at once (compiled in
   *  src/kinematics/pcc_lanes.cpp): configuration l is lane l of every register, and each lane goes through
   *  planarDistanceRange's operations in its order. The results are the single call's to
   *  rounding: equal bit for bit unless the compiler fuses a multiply and an add (FMA) in one
   *  and not in the other, and within 1e-9 mm of the closed-form points either way
   *  (tests/test_kinematics.cpp). A single call is one long dependency chain (q -> frames ->
   *  points) that leaves most of the core idle; N chains share its instructions, so N
   *  configurations cost a fraction of N calls (Checker::clearanceBatch). q[l] points to
   *  configuration l (dof() values, valid as for planarDistanceRange). Returns false, with
   *  nothing written, where the lanes would take different paths: a straight bend (theta <
   *  kStraightTheta) or |phi| > 1e5 in any lane, or bends longer than the recurrence's; the
   *  caller then makes single calls. No allocation. */
  template <int N>
  bool planarDistanceRangeLanes(const double* const* q, double ox, double oy, double* lo2, double* hi2) const;

  /** \brief Entries past numPoints() that points() may write as scratch. */
  static constexpr std::size_t kPointsSlack = 4;

  /** \brief The points of forEachPoint, to rounding, into three coordinate arrays (x[k], y[k],
   *  z[k] point k), at a fraction of its cost (compiled in src/kinematics/pcc_lanes.cpp): the
   *  frames and the trigonometry as planarDistanceRange takes them, z carried beside x and y,
   *  and within a bend the four chains x_{j+4} = 2 cos(8 h) x_j - x_{j-4} + k of each coordinate
   *  (every coordinate of equally spaced points on a circle is C + U cos(2 j h) + V sin(2 j h)),
   *  points j..j+3 in one 4-lane register. The drift is planarDistanceRange's (below 1e-10 mm,
   *  tests/test_kinematics.cpp). Each array holds numPoints() + kPointsSlack doubles; the
   *  slack's values are meaningless. Bends longer than the recurrence's take forEachPoint.
   *  No allocation. q must be valid (Robot::checkConfig). What the sdf checker reads the
   *  obstacle field at. */
  void points(const Eigen::Ref<const Eigen::VectorXd>& q, double* x, double* y, double* z) const;

 private:
  /** One bend's frame step, for columns c0, c1, c2 of R as any vector type (all three rows,
   *  or rows x and y alone): ex, ez (out) span the bending plane, R Rz(phi)'s first and last
   *  columns, and R becomes R' = R Rz(phi) Ry(theta) Rz(-phi), from (s, c) = sin and cos of
   *  theta / 2 (Eq. (1)). */
  template <class V>
  EIGEN_ALWAYS_INLINE static void bendFrame(V& c0, V& c1, V& c2, double sp, double cp, double s, double c, V& ex,
                                            V& ez) {
    ex = c0 * cp + c1 * sp;
    const V ey = c1 * cp - c0 * sp;
    ez = c2;
    const double ct = 1.0 - 2.0 * s * s, st = 2.0 * s * c;
    const V newX = ex * ct - ez * st, newZ = ex * st + ez * ct;
    c0 = newX * cp - ey * sp;
    c1 = newX * sp + ey * cp;
    c2 = newZ;
  }

  /** The recurrences' start along a bend of half-angle step h: u_j = sin^2(j h), w_j = sin(j h)
   *  cos(j h) for j = 1..4 (point j is start + A u_j + B w_j, point -j its mirror
   *  start + A u_j - B w_j), and v = 1 - cos(8 h) = 2 sin^2(4 h), without cancellation. */
  struct ChainStart {
    double u1, u2, u3, u4, w1, w2, w3, w4, v;
  };
  EIGEN_ALWAYS_INLINE static ChainStart chainStart(double s1, double c1) {
    const double c2 = 1.0 - 2.0 * s1 * s1, s2 = 2.0 * s1 * c1;
    const double c3 = c2 * c1 - s2 * s1, s3 = s2 * c1 + c2 * s1;
    const double c4 = 1.0 - 2.0 * s2 * s2, s4 = 2.0 * s2 * c2;
    return {s1 * s1, s2 * s2, s3 * s3, s4 * s4, s1 * c1, s2 * c2, s3 * c3, s4 * c4, 2.0 * s4 * s4};
  }

  /** sin and cos of every segment's phi, theta / 2 and half-angle step h (the trigonometry of
   *  planarDistanceRange and points). */
  struct SegmentTrig {
    double sinH[kMaxSegments], cosH[kMaxSegments], sinPhi[kMaxSegments], cosPhi[kMaxSegments],
        sinHalf[kMaxSegments], cosHalf[kMaxSegments];
  };
  EIGEN_ALWAYS_INLINE void segmentTrig(const Eigen::Ref<const Eigen::VectorXd>& q, SegmentTrig& g) const {
    using Eigen::Array2d;
    const std::size_t n = bendIntervals_.size();
    // sin and cos of every segment's phi, theta / 2 and half-angle step h, two segments per
    // call (phi and theta / 2 of both in one 4-lane call).
    for (std::size_t i = 0; i < n; i += 2) {
      const std::size_t k = std::min(i + 1, n - 1);
      {
        const Eigen::Array4d a(q[2 * i + 1], 0.5 * q[2 * i], q[2 * k + 1], 0.5 * q[2 * k]);
        Eigen::Array4d sa, ca;
        detail::sinCos(a, sa, ca);
        g.sinPhi[i] = sa[0];
        g.cosPhi[i] = ca[0];
        g.sinHalf[i] = sa[1];
        g.cosHalf[i] = ca[1];
        g.sinPhi[k] = sa[2];
        g.cosPhi[k] = ca[2];
        g.sinHalf[k] = sa[3];
        g.cosHalf[k] = ca[3];
      }
      const Array2d h(0.5 * q[2 * i] / bendIntervals_[i], 0.5 * q[2 * k] / bendIntervals_[k]);
      Array2d sv, cv;
      if (h[0] <= detail::kTinyAngle && h[1] <= detail::kTinyAngle) {
        detail::sinCosTiny<2>(h, sv, cv);
      } else {
        detail::sinCos(h, sv, cv);
      }
      g.sinH[i] = sv[0];
      g.cosH[i] = cv[0];
      g.sinH[k] = sv[1];
      g.cosH[k] = cv[1];
    }
  }

  /** One segment's angles for planarDistanceRangeLanes, configuration l in lane l. */
  template <int N>
  struct LaneTrig {
    Eigen::Array<double, N, 1> theta, sinPhi, cosPhi, sinHalf, cosHalf, sinH, cosH;
  };

  /** The trigonometry of segments i and k (k = i for the last of an odd count) as
   *  planarDistanceRange computes it: sinCos of phi and theta / 2, and of the step h, by the
   *  series wherever that configuration's call takes it (both steps <= kTinyAngle). */
  template <int N>
  EIGEN_ALWAYS_INLINE void laneTrig(const double* const* q, std::size_t i, std::size_t k, LaneTrig<N>* out) const {
    using L = Eigen::Array<double, N, 1>;
    // N lanes per call (one AVX register for N = 4), not 2 N: wider arrays leave
    // Eigen's unrolling budget and run as loops.
    const std::size_t seg[2] = {i, k};
    L h[2];
    for (int m = 0; m < 2; ++m) {
      L phi;
      for (int l = 0; l < N; ++l) {
        out[m].theta[l] = q[l][2 * seg[m]];
        phi[l] = q[l][2 * seg[m] + 1];
      }
      detail::sinCos<N>(phi, out[m].sinPhi, out[m].cosPhi);
      detail::sinCos<N>(L(0.5 * out[m].theta), out[m].sinHalf, out[m].cosHalf);
      h[m] = 0.5 * out[m].theta / static_cast<double>(bendIntervals_[seg[m]]);
    }
    const auto tiny = (h[0] <= detail::kTinyAngle) && (h[1] <= detail::kTinyAngle);
    for (int m = 0; m < 2; ++m) {
      if (tiny.all()) {
        detail::sinCosTiny<N>(h[m], out[m].sinH, out[m].cosH);
      } else {
        detail::sinCos<N>(h[m], out[m].sinH, out[m].cosH);
        if (tiny.any()) {
          L st, ct;
          detail::sinCosTiny<N>(h[m], st, ct);
          for (int l = 0; l < N; ++l)
            if (tiny[l]) {
              out[m].sinH[l] = st[l];
              out[m].cosH[l] = ct[l];
            }
        }
      }
    }
  }

  template <int N>
  EIGEN_ALWAYS_INLINE static void addLanes(const Eigen::Array<double, N, 1>& x, const Eigen::Array<double, N, 1>& y,
                                           Eigen::Array<double, N, 1>& lo, Eigen::Array<double, N, 1>& hi) {
    const Eigen::Array<double, N, 1> d2 = x * x + y * y;
    lo = lo.min(d2);
    hi = hi.max(d2);
  }

  /** x_{j+4} = 2 cos(8 h) x_j - x_{j-4} + k, as planarDistanceRange's chains. */
  template <int N>
  EIGEN_ALWAYS_INLINE static void stepChain(const Eigen::Array<double, N, 1>& twoCos, const Eigen::Array<double, N, 1>& k,
                                            Eigen::Array<double, N, 1>& x, Eigen::Array<double, N, 1>& x0) {
    const Eigen::Array<double, N, 1> next = twoCos * x + (k - x0);
    x0 = x;
    x = next;
  }

  static constexpr double kStraightTheta = 1e-100;
  /** Most 4-point groups along one bend for planarDistanceRange's recurrence. */
  static constexpr int kMaxChainGroups = 64;
  Robot robot_;
  std::vector<int> bendIntervals_;
  std::vector<int> rigidIntervals_;
  std::vector<double> arcLengths_;
  std::size_t numPoints_ = 0;
  double spacing_ = 0.0;
  int longestBend_ = 0;
};

}  // namespace ccplan
