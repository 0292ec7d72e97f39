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

  bool validityGivesClearance() const override { return true; }
  /** Quarters: the chamber's only obstacles are the shell and the conductor, which a blocked
   *  motion meets over a long stretch. Measured on the tuning suite (IRRT-Connect, clearance
   *  evaluations per plan): Example 1 109.9 against 119.1 for eighths and 163 for the middle
   *  alone, random pairs 75.5 against 78.7 and 98 (docs/planning.md, "Certified motions"). */
  int motionProbeParts() const override { return 4; }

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

 protected:
  /** kLanes configurations per kernel pass (BackboneGrid::planarDistanceRangeLanes: the
   *  single calls' extremes to rounding); a group with a configuration outside the limits or
   *  a straight bend, and the last columns, take single calls. */
  void clearanceColumns(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Index begin, Eigen::Index end,
                        double* out) const override {
    forColumns(qs, begin, end, out, [this](double lo, double hi) { return clearanceOf(lo, hi); },
               [this](const auto& q) { return clearance(q); });
  }
  void isValidColumns(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Index begin, Eigen::Index end,
                      bool* out) const override {
    forColumns(qs, begin, end, out, [this](double lo, double hi) { return lo >= rMin2_ && hi <= rMax2_; },
               [this](const auto& q) { return isValid(q); });
  }

 private:
  /** Configurations per kernel pass: one AVX register per value (the kernel is compiled for
   *  4 in src/kinematics/pcc_lanes.cpp). 8 (AVX-512) measured 0.8x as fast per configuration:
   *  its 16 point chains no longer fit the registers. */
  static constexpr int kLanes = 4;

  template <class T, class FromRange, class Single>
  void forColumns(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Index begin, Eigen::Index end, T* out,
                  FromRange fromRange, Single single) const {
    constexpr int N = kLanes;
    const double ox = cavity_.center.x(), oy = cavity_.center.y();
    Eigen::Index i = begin;
    for (; i + N <= end; i += N) {
      const double* q[N];
      bool inside = true;
      for (int l = 0; l < N; ++l) {
        inside = inside && robot().inBounds(qs.col(i + l));
        q[l] = qs.col(i + l).data();
      }
      double lo[N], hi[N];
      if (inside && body().grid().planarDistanceRangeLanes<N>(q, ox, oy, lo, hi)) {
        for (int l = 0; l < N; ++l) out[i - begin + l] = fromRange(lo[l], hi[l]);
      } else {
        for (int l = 0; l < N; ++l) out[i - begin + l] = single(qs.col(i + l));
      }
    }
    for (; i < end; ++i) out[i - begin] = single(qs.col(i));
  }

  double clearanceOf(double lo2, double hi2) const { return std::min(std::sqrt(lo2) - rMin_, rMax_ - std::sqrt(hi2)); }

  Cavity cavity_;
  double rMin_ = 0.0, rMax_ = 0.0, rMin2_ = 0.0, rMax2_ = 0.0;
};

}  // namespace ccplan
