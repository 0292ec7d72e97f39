#pragma once
/** \file sdf_checker.hpp
 *  \brief The certified distance-field checker: the cavity (shell and conductor) exactly, as
 *  the annulus test does, and the scene's 3-D obstacles from a grid of exact distance samples
 *  (distance_field.hpp), read by trilinear interpolation with its error bound subtracted.
 *
 *  Per sphere of centre x (r = sphere radius + danger threshold), with I(x) the trilinear
 *  interpolant of the samples, h the cell and L the interpolant's Lipschitz bound
 *  (sqrt(3) plus the float rounding of the samples; docs/sdf.md proves both):
 *      o(x) = I(x) - h sqrt(3)/2 - r              (o(x) <= t(x) = d(x) - r, d the exact distance)
 *      G(x) = o(x) / L                  if o(x) >= 0
 *           = min(0, t(x)) by an exact query  otherwise (within about 2 h of contact).
 *  G = min(max(o, 0) / L, t) everywhere, a minimum of two 1-Lipschitz functions that are both
 *  <= t: so G is 1-Lipschitz and never above the exact clearance, and G >= 0 exactly when
 *  t >= 0 (isValid is exact). clearance(q) is the minimum of G over the spheres and of the
 *  exact cavity terms. The grid covers every point a sphere centre can reach (the ball of the
 *  robot's length about the base); a centre outside it is measured exactly. */

#include <memory>
#include <string>

#include "ccplan/checker.hpp"
#include "ccplan/distance_field.hpp"
#include "ccplan/scene.hpp"

namespace ccplan {

class SdfChecker final : public Checker {
 public:
  /** \brief Builds or loads the grid (DistanceGrid::obtain). Throws SceneError for an invalid
   *  cavity and std::invalid_argument for bad obstacles or options. */
  SdfChecker(BodyModel body, const Scene& scene, SdfOptions options = {});

  std::string name() const override { return "sdf"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override;

  /** \brief clearance() of every column of a dof x N matrix into out (size N), split over
   *  `threads` threads (0 = hardware concurrency) when N is large enough to pay for them. */
  void clearanceBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Ref<Eigen::VectorXd> out,
                      int threads = 0) const;
  /** \brief isValid() of every column, as clearanceBatch. */
  void isValidBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Ref<Eigen::Matrix<bool, Eigen::Dynamic, 1>> out,
                    int threads = 0) const;

  /** \brief The per-sphere obstacle clearance G(x) above for a centre x (+inf without
   *  obstacles): what clearance() takes the minimum of. */
  double sphereObstacleClearance(const Eigen::Vector3d& x) const;

  const Scene& scene() const { return scene_; }
  const SdfOptions& options() const { return options_; }
  /** \brief Null for a scene without obstacles. */
  const DistanceGrid* grid() const { return grid_.get(); }
  const GridInfo& gridInfo() const { return info_; }
  /** \brief h sqrt(3) / 2 (plus rounding): the bound on I - d. */
  double interpolationError() const { return error_; }
  /** \brief L, the Lipschitz bound of I that positive values are divided by. */
  double lipschitz() const { return 1.0 / invLipschitz_; }

 private:
  /** \brief o(x) = I(x) - error - r, or NaN when x is outside the grid. */
  double gridTerm(const Eigen::Vector3d& x) const;
  /** \brief min(0, t(x)) by an exact query. */
  double exactNegative(const Eigen::Vector3d& x) const;

  Scene scene_;
  SdfOptions options_;
  bool hasCavity_ = false;
  double ox_ = 0.0, oy_ = 0.0, rMin_ = 0.0, rMax_ = 0.0;
  double inflate_ = 0.0;  // r: sphere radius + danger threshold
  std::shared_ptr<const ObstacleDistance> obstacles_;
  std::shared_ptr<const DistanceGrid> grid_;
  GridInfo info_;
  // Hot-path copies of the grid's geometry.
  const float* data_ = nullptr;
  double gx_ = 0.0, gy_ = 0.0, gz_ = 0.0, invCell_ = 0.0, maxU_ = 0.0, maxV_ = 0.0, maxW_ = 0.0;
  std::ptrdiff_t nx_ = 0, nxy_ = 0;
  int ix_ = 0, iy_ = 0, iz_ = 0;  // largest cell index per axis
  double error_ = 0.0, offset_ = 0.0, invLipschitz_ = 1.0;
  Eigen::Vector3d boundsLo_ = Eigen::Vector3d::Zero(), boundsHi_ = Eigen::Vector3d::Zero();
  double farSq_ = 0.0, farTerm_ = 0.0;
};

/** \brief The options of a checker name "sdf" (defaults) or "sdf:CELL" (grid spacing CELL mm,
 *  e.g. "sdf:2.5"). Throws std::invalid_argument for anything else. */
SdfOptions sdfOptionsFromName(const std::string& name);

}  // namespace ccplan
