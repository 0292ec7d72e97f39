#pragma once
/** \file kinematics/cables.hpp
 *  \brief IK1 (q -> cable length changes) and FK1 (cable changes -> q), docs/method.md "Cables".
 *
 *  The frames are twist-free, so a hole at angle psi stays at psi in every segment; a cable
 *  that ends at the tip of segment j runs through segments 1..j and changes length by
 *      dl(psi, j) = - sum_{i <= j} r_i theta_i cos(psi - phi_i)
 *  (negative = shortened, on the inside of the bend). Cables are ordered segment by segment,
 *  and within a segment in the order of Segment::holeAngles (dl_1^1, dl_1^2, dl_1^3, dl_2^1...). */

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/QR>

#include "ccplan/kinematics/robot.hpp"

namespace ccplan {

/** \brief IK1 into a caller-owned vector of size robot.numCables(); no allocation. */
inline void cableChanges(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                         Eigen::Ref<Eigen::VectorXd> out) {
  std::size_t k = 0;
  for (std::size_t j = 0; j < robot.numSegments(); ++j) {
    for (double psi : robot.segment(j).holeAngles) {
      double dl = 0.0;
      for (std::size_t i = 0; i <= j; ++i)
        dl -= robot.segment(i).cableRadius * q[2 * i] * std::cos(psi - q[2 * i + 1]);
      out[static_cast<Eigen::Index>(k++)] = dl;
    }
  }
}

/** \brief IK1: the length change of every cable from its straight length, mm. */
inline Eigen::VectorXd cableChanges(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  robot.checkConfig(q);
  Eigen::VectorXd out(static_cast<Eigen::Index>(robot.numCables()));
  cableChanges(robot, q, out);
  return out;
}

/** \brief d(dl)/dq, numCables x 2N (mm/rad), with the proximal-segment coupling. */
inline Eigen::MatrixXd cableJacobian(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  robot.checkConfig(q);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(robot.numCables()),
                                            static_cast<Eigen::Index>(robot.dof()));
  Eigen::Index k = 0;
  for (std::size_t j = 0; j < robot.numSegments(); ++j) {
    for (double psi : robot.segment(j).holeAngles) {
      for (std::size_t i = 0; i <= j; ++i) {
        const double r = robot.segment(i).cableRadius, t = q[2 * i], d = psi - q[2 * i + 1];
        J(k, 2 * i) = -r * std::cos(d);
        J(k, 2 * i + 1) = -r * t * std::sin(d);
      }
      ++k;
    }
  }
  return J;
}

/** \brief Result of FK1. */
struct CableSolution {
  Eigen::VectorXd q;          ///< (theta_1, phi_1, ...), phi wrapped to [0, 2 pi); phi = 0 where theta = 0
  double residualMm = 0.0;    ///< || dl - IK1(q) ||, mm: 0 for consistent data
  bool withinLimits = true;   ///< false when some theta exceeds its limit (q is still returned)
  std::string message;        ///< which limit, when withinLimits is false
};

/** \brief FK1: q from measured cable changes. dl is linear in (a_i, b_i) = theta_i (cos phi_i,
 *  sin phi_i), so this is one linear least-squares solve: exact for consistent data, the
 *  least-squares q otherwise. Throws std::invalid_argument for a wrong count, NaN or a change
 *  beyond +-1e6 mm. */
inline CableSolution configFromCables(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& dl) {
  if (static_cast<std::size_t>(dl.size()) != robot.numCables())
    throw std::invalid_argument("expected " + std::to_string(robot.numCables()) +
                                " cable changes, got " + std::to_string(dl.size()));
  for (Eigen::Index k = 0; k < dl.size(); ++k)
    if (!std::isfinite(dl[k]))
      throw std::invalid_argument("cable change " + std::to_string(k + 1) + " is not finite");
    else if (std::abs(dl[k]) > 1e6)  // a kilometre: beyond it the residual's norm overflows
      throw std::invalid_argument("cable change " + std::to_string(k + 1) + " is beyond +-1e6 mm");
  const Eigen::Index n = static_cast<Eigen::Index>(robot.numSegments());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dl.size(), 2 * n);
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    for (double psi : robot.segment(static_cast<std::size_t>(j)).holeAngles) {
      for (Eigen::Index i = 0; i <= j; ++i) {
        const double r = robot.segment(static_cast<std::size_t>(i)).cableRadius;
        A(k, 2 * i) = -r * std::cos(psi);
        A(k, 2 * i + 1) = -r * std::sin(psi);
      }
      ++k;
    }
  const Eigen::VectorXd ab = A.colPivHouseholderQr().solve(dl);
  CableSolution out;
  out.q.resize(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = ab[2 * i], b = ab[2 * i + 1];
    const double theta = std::hypot(a, b);
    out.q[2 * i] = theta;
    out.q[2 * i + 1] = theta > 0.0 ? wrapAngle(std::atan2(b, a)) : 0.0;
    const Segment& s = robot.segment(static_cast<std::size_t>(i));
    if ((theta > s.thetaMax + 1e-12 || theta < s.thetaMin - 1e-12) && out.withinLimits) {
      out.withinLimits = false;
      out.message = "theta" + std::to_string(i + 1) + " = " + std::to_string(theta) +
                    " is outside [" + std::to_string(s.thetaMin) + ", " +
                    std::to_string(s.thetaMax) + "]";
    }
  }
  out.residualMm = (A * ab - dl).norm();
  return out;
}

}  // namespace ccplan
