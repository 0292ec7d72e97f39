#pragma once
/** \file collision/body_model.hpp
 *  \brief The bounding-sphere body model (the paper's Fig. 6; docs/method.md, "Collision model"). */

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ccplan/kinematics/pcc.hpp"

namespace ccplan {

/** \brief Equidistant spheres of one radius along the whole backbone (bending and rigid
 *  sections).
 *
 *  Radius. For centres s apart on a straight tube of radius R_b, docs/method.md's rule
 *  rho >= sqrt(R_b^2 + (s/2)^2) covers the tube. On a bend of curvature kappa a cross-section
 *  disc at arc distance u <= s/2 from the nearest centre c(0) is tilted: its point X = c(u) +
 *  R_b n (n normal to the tangent) has n . (c(u) - c(0)) <= kappa u^2 / 2, so
 *  |X - c(0)|^2 <= u^2 + R_b^2 + R_b kappa u^2. Hence
 *      rho = sqrt(R_b^2 + (1 + R_b kappa_max) (s/2)^2) + margin,
 *  kappa_max = max_i thetaMax_i / l_i (0.0207 /mm for the prototype: rho = 11.41 mm at
 *  s = 10 mm, against 11.18 mm for a straight tube). */
class BodyModel {
 public:
  /** \brief Default largest arc-length gap between sphere centres, mm. */
  static constexpr double kDefaultSpacing = 10.0;

  explicit BodyModel(const Robot& robot, double spacing = kDefaultSpacing, double margin = 0.0)
      : grid_(robot, spacing), margin_(margin) {
    if (!(margin >= 0.0) || !std::isfinite(margin))
      throw std::invalid_argument("body margin must be >= 0 and finite");
    double kappa = 0.0;
    for (const Segment& s : robot.segments()) kappa = std::max(kappa, s.thetaMax / s.bendingLength);
    const double rb = robot.bodyRadius(), h = 0.5 * grid_.spacing();
    radius_ = std::sqrt(rb * rb + (1.0 + rb * kappa) * h * h) + margin;
  }

  const Robot& robot() const { return grid_.robot(); }
  const BackboneGrid& grid() const { return grid_; }
  std::size_t numSpheres() const { return grid_.numPoints(); }
  /** \brief Radius of every sphere, mm (includes the margin). */
  double sphereRadius() const { return radius_; }
  double margin() const { return margin_; }
  /** \brief The largest arc-length gap between sphere centres, mm. */
  double spacing() const { return grid_.spacing(); }

  /** \brief Sphere centres for q into a caller-owned 3 x numSpheres() buffer; no allocation. */
  void centres(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::Matrix3Xd> out) const {
    grid_.compute(q, out);
  }

 private:
  BackboneGrid grid_;
  double margin_;
  double radius_ = 0.0;
};

}  // namespace ccplan
