#pragma once
/** \file collision/sdf_checker.hpp
 *  \brief The certified distance-field checker: the cavity (shell and conductor) exactly, as
 *  the annulus test does, and the scene's 3-D obstacles from a grid of exact distance samples
 *  (collision/distance_field.hpp), read by trilinear interpolation with its error bound subtracted.
 *
 *  Per sphere of centre x (r = sphere radius + danger threshold, t(x) = d(x) - r its exact
 *  obstacle clearance), with I(x) the trilinear interpolant of the samples, h the cell, e =
 *  h sqrt(3)/2 and o(x) = I(x) - e - r <= t(x) (docs/sdf.md proves every step):
 *      phi(I) = Psi(I) - Psi(e + r), Psi' = 1 / L(level), L(level) >= 1 the grid's own bound on
 *               |grad I| where I takes that level (DistanceGrid::levelSlope), so phi o I is
 *               1-Lipschitz and phi(I) <= o wherever o >= 0;
 *      G(x) = phi(I(x))                    if phi(I(x)) >= m (kExactMargin),
 *           = min(t(x), 2 m - phi(I(x)))   otherwise, by an exact query (within a few mm of contact).
 *  G = min(t, m + |phi(I) - m|) everywhere: a minimum of two 1-Lipschitz functions, never above
 *  t, and at least min(t, m); G >= 0 exactly when t >= 0 (isValid is exact, and decides most
 *  spheres without an exact query: o >= 0 proves t >= 0, I < r - e - ulp proves t < 0).
 *  clearance(q) is the minimum of G over the spheres and of the
 *  exact cavity terms. The grid covers every point a sphere centre can reach (the ball of the
 *  robot's length about the base); a centre outside it is measured exactly. */

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/collision/checker.hpp"
#include "ccplan/collision/distance_field.hpp"
#include "ccplan/collision/scene.hpp"

namespace ccplan {

class SdfChecker final : public Checker {
 public:
  /** \brief Builds or loads the grid (DistanceGrid::obtain). Throws SceneError for an invalid
   *  cavity and std::invalid_argument for bad obstacles or options. */
  SdfChecker(BodyModel body, const Scene& scene, SdfOptions options = {});

  /** \brief m: within m of contact a sphere's value is its exact clearance (G = min(t,
   *  2 m - phi)); G >= min(t, m) everywhere, so with m at least the motion floor (0.1 mm by
   *  default) no configuration the exact test calls free is refused. A larger m widens the
   *  zone of exact queries (about m + 2e from contact). */
  static constexpr double kExactMargin = 2.0;

  /** \brief Spheres whose centres clearance() and isValid() keep in stack buffers (the centres
   *  pass, four at a time); a body with more is checked sphere by sphere, to the same values. */
  static constexpr std::size_t kMaxCentres = 512;

  std::string name() const override { return "sdf"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override;

  /** \brief The per-sphere obstacle clearance G(x) above for a centre x (+inf without
   *  obstacles): what clearance() takes the minimum of. */
  double sphereObstacleClearance(const Eigen::Vector3d& x) const;

  /** \brief phi(I(x)), the field's rescaled, 1-Lipschitz value at a centre (NaN outside the
   *  grid or without obstacles): G(x) where it is at least kExactMargin, and G(x) = min(t(x),
   *  2 kExactMargin - phi(I(x))) below. For inspection and tests; clearance() does not call it. */
  double rescaledLevel(const Eigen::Vector3d& x) const;

  const Scene& scene() const { return scene_; }
  const SdfOptions& options() const { return options_; }
  /** \brief Null for a scene without obstacles. */
  const DistanceGrid* grid() const { return grid_.get(); }
  const GridInfo& gridInfo() const { return info_; }
  /** \brief h sqrt(3) / 2 (plus rounding): the bound on I - d. */
  double interpolationError() const { return error_; }
  /** \brief The largest L(level) of phi (1 <= it <= sqrt(3) for exact samples): the worst
   *  factor by which phi(I) falls below o. */
  double lipschitz() const { return maxLipschitz_; }

 private:
  /** \brief I(x), the band where x is outside the grid but far from every obstacle, or NaN
   *  when x is outside the grid (then measured exactly). */
  double level(const Eigen::Vector3d& x) const;
  /** \brief I at grid coordinates (u, v, w) = (x - origin) / h, each in [0, max] (kClamp), or
   *  each in [0, max) (the caller knows it). */
  template <bool kClamp>
  double interpolate(double u, double v, double w) const;
  /** \brief phi(I) (the class comment). */
  double phi(double level) const;
  /** \brief A lower bound of G at any centre whose I is at least this level. */
  double levelBound(double level) const;
  /** \brief The interpolation error bound at x (<= error_): h sqrt(sum_k t_k (1 - t_k)) with
   *  t the weights of level(x), plus rounding; error_ outside the grid. */
  double localError(const Eigen::Vector3d& x) const;
  /** \brief A lower bound of G over x's grid block: the block table (blockBounds_) at x's
   *  clamped block index, -inf outside the grid (the table's border) and without a grid. */
  double blockBound(const Eigen::Vector3d& x) const;
  /** \brief The exact cavity terms of the n centres with these coordinates, min(|P_xy - O| -
   *  R_min, R_max - |P_xy - O|) (+inf without a cavity), and, unless out is null, their
   *  blockBound into out (as float; -inf without a grid). The arrays hold n rounded up to 4
   *  entries; those past n are overwritten. */
  double centreBounds(double* x, double* y, double* z, std::size_t n, float* out) const;
  /** \brief isValid's test of one sphere against the obstacles (exact: the grid decides where
   *  its error allows, an exact query elsewhere): a lower bound >= 0 of G when the sphere is
   *  free, -inf when it collides. A value, not an out-parameter, so that isValid's running
   *  bound stays in a register (through a reference it went through memory on every sphere). */
  double sphereFree(const Eigen::Vector3d& p) const;

  Scene scene_;
  SdfOptions options_;
  std::optional<AnnulusChecker> cavity_;  // the exact cavity terms; none without a cavity
  bool hasCavity_ = false;
  double ox_ = 0.0, oy_ = 0.0, rMin_ = 0.0, rMax_ = 0.0;
  double inflate_ = 0.0;  // r: sphere radius + danger threshold
  std::shared_ptr<const ObstacleDistance> obstacles_;
  std::shared_ptr<const DistanceGrid> grid_;
  GridInfo info_;
  // Hot-path copies of the grid's geometry.
  const float* data_ = nullptr;
  double gx_ = 0.0, gy_ = 0.0, gz_ = 0.0, invCell_ = 0.0, invBlock_ = 0.0, maxU_ = 0.0, maxV_ = 0.0, maxW_ = 0.0;
  std::ptrdiff_t nx_ = 0, nxy_ = 0;
  int ix_ = 0, iy_ = 0, iz_ = 0;  // largest cell index per axis
  double error_ = 0.0, offset_ = 0.0, rejectLevel_ = 0.0, maxLipschitz_ = 1.0;
  double ulp_ = 0.0;  // u (one float ulp of the largest sample) plus rounding; inf when band <= r
  /** \brief phi on level bin b: base + level * invSlope. */
  struct LevelBin {
    double base, invSlope;
  };
  std::vector<LevelBin> levels_;
  std::size_t levelLast_ = 0;  // levels_.size() - 1
  std::vector<float> blockBounds_;  // levelBound of each block's smallest sample, a -inf border
  std::size_t bx_ = 0, bxy_ = 0;     // the table's strides
  Eigen::Array3d blockLast_ = Eigen::Array3d::Zero();  // its largest index per axis
  double levelLo_ = 0.0, levelWidth_ = 1.0, invLevelWidth_ = 1.0;
  Eigen::Vector3d boundsLo_ = Eigen::Vector3d::Zero(), boundsHi_ = Eigen::Vector3d::Zero();
  double farSq_ = 0.0, farLevel_ = 0.0;
};

/** \brief The options of a checker name "sdf" (defaults) or "sdf:CELL" (grid spacing CELL mm,
 *  e.g. "sdf:2.5"). Throws std::invalid_argument for anything else. */
SdfOptions sdfOptionsFromName(const std::string& name);

}  // namespace ccplan
