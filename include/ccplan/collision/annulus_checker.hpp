#pragma once
/** \file collision/annulus_checker.hpp
 *  \brief The paper's dimension-reduced collision test (Fig. 7): the chamber's shell and
 *  conductor are coaxial cylinders parallel to the base z axis, so a sphere of radius rho at
 *  P is free iff R_min <= || P_xy - O || <= R_max with R_min = r_c + d_thr + rho and
 *  R_max = R - d_thr - rho. 3-D obstacles of the scene are not seen by this test (FclChecker). */

#include <algorithm>
#include <cmath>

#include "ccplan/collision/checker.hpp"
#include "ccplan/collision/scene.hpp"

namespace ccplan {

class AnnulusChecker final : public Checker {
 public:
  AnnulusChecker(BodyModel body, const Cavity& cavity) : Checker(std::move(body)), cavity_(cavity) {
    validateCavity(cavity);
    const double rho = this->body().sphereRadius();
    rMin_ = cavity.conductorRadius + cavity.dangerThreshold + rho;
    rMax_ = cavity.shellRadius - cavity.dangerThreshold - rho;
    rMin2_ = rMin_ * rMin_;
    rMax2_ = rMax_ > 0.0 ? rMax_ * rMax_ : -1.0;
  }

  std::string name() const override { return "annulus"; }
  const Cavity& cavity() const { return cavity_; }
  double minRadius() const { return rMin_; }
  double maxRadius() const { return rMax_; }

  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    if (!robot().inBounds(q)) return false;
    // No sqrt; the extremes of |P_xy - O|^2 are compared once at the end. A branch-free
    // loop beats an exit at the first bad sphere: most queries of a planner are free ones.
    double lo, hi;
    body().grid().planarDistanceRange(q, cavity_.center.x(), cavity_.center.y(), lo, hi);
    return lo >= rMin2_ && hi <= rMax2_;
  }

  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    if (!robot().inBounds(q)) return -std::numeric_limits<double>::infinity();
    double lo, hi;
    body().grid().planarDistanceRange(q, cavity_.center.x(), cavity_.center.y(), lo, hi);
    return clearanceOf(lo, hi);
  }

  /** The one kernel call gives both (the extremes of |P_xy - O|^2). */
  bool isValidWithClearance(const Eigen::Ref<const Eigen::VectorXd>& q, double& clearanceOut) const override {
    if (!robot().inBounds(q)) {
      clearanceOut = -std::numeric_limits<double>::infinity();
      return false;
    }
    double lo, hi;
    body().grid().planarDistanceRange(q, cavity_.center.x(), cavity_.center.y(), lo, hi);
    clearanceOut = clearanceOf(lo, hi);
    return lo >= rMin2_ && hi <= rMax2_;
  }

  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    Contact c;
    if (!robot().inBounds(q)) {
      c.clearance = -std::numeric_limits<double>::infinity();
      c.obstacle = "joint limits";
      return c;
    }
    const double ox = cavity_.center.x(), oy = cavity_.center.y();
    body().grid().forEachPoint(q, [&](std::size_t k, const Eigen::Vector3d& p) {
      const double d = std::hypot(p.x() - ox, p.y() - oy);
      const double toConductor = d - rMin_, toShell = rMax_ - d;
      if (toConductor < c.clearance) {
        c.clearance = toConductor;
        c.sphere = static_cast<int>(k);
        c.obstacle = "conductor";
      }
      if (toShell < c.clearance) {
        c.clearance = toShell;
        c.sphere = static_cast<int>(k);
        c.obstacle = "shell";
      }
      return true;
    });
    if (c.sphere >= 0) c.arcLength = body().grid().arcLengths()[static_cast<std::size_t>(c.sphere)];
    return c;
  }

 private:
  double clearanceOf(double lo2, double hi2) const { return std::min(std::sqrt(lo2) - rMin_, rMax_ - std::sqrt(hi2)); }

  Cavity cavity_;
  double rMin_ = 0.0, rMax_ = 0.0, rMin2_ = 0.0, rMax2_ = 0.0;
};

}  // namespace ccplan
