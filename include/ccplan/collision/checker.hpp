#pragma once
/** \file collision/checker.hpp
 *  \brief The collision-checker interface: one virtual call per configuration, never per
 *  sphere. Implementations: AnnulusChecker (the paper's Fig. 7 test, collision/annulus_checker.hpp) and
 *  FclChecker (general 3-D, collision/fcl_checker.hpp) and SdfChecker (distance field, collision/sdf_checker.hpp). */

#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "ccplan/collision/body_model.hpp"

namespace ccplan {

/** \brief The closest approach of the body to the scene. */
struct Contact {
  double clearance = std::numeric_limits<double>::infinity();  ///< signed mm, < 0 in the danger zone
  int sphere = -1;            ///< index of the closest sphere (base = 0), -1 if nothing is near
  double arcLength = 0.0;     ///< arc length of that sphere's centre, mm
  std::string obstacle;       ///< "conductor", "shell", "obstacles[2] (box)", ...
};

/** \brief Collision checker over the sphere body model. Thread-safe for concurrent const calls.
 *
 *  clearance(q) is the signed distance, in mm, from the spheres to the nearest obstacle surface
 *  minus the scene's danger threshold; it is 1-Lipschitz in the sphere centres (moving every
 *  centre by at most d changes it by at most d), which the certified motion validator relies on. */
class Checker {
 public:
  explicit Checker(BodyModel body) : body_(std::move(body)) {}
  virtual ~Checker() = default;

  const BodyModel& body() const { return body_; }
  const Robot& robot() const { return body_.robot(); }

  /** \brief "annulus", "fcl" or "sdf". */
  virtual std::string name() const = 0;
  /** \brief True iff q is within the joint limits and clearance(q) >= 0; false for NaN. */
  virtual bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  /** \brief Signed clearance, mm (-inf for a q outside the limits or not finite). */
  virtual double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  /** \brief isValid(q), and clearance(q) into clearanceOut when this checker gets it at no
   *  extra cost from the same evaluation (bit for bit what clearance(q) returns), else NaN.
   *  The planner caches what it gets so that a motion leaving q need not evaluate q again. */
  virtual bool isValidWithClearance(const Eigen::Ref<const Eigen::VectorXd>& q, double& clearanceOut) const {
    clearanceOut = std::numeric_limits<double>::quiet_NaN();
    return isValid(q);
  }
  /** \brief Whether isValidWithClearance gives the clearance (the validity test then costs
   *  what a clearance does); false where the validity test is the cheaper one (it may stop
   *  at the first sphere it proves free or colliding), which a lazy planner probes with. */
  virtual bool validityGivesClearance() const { return false; }
  /** \brief How finely the certified motion check (motion/certified_motion.hpp) probes a long
   *  motion before it marches: at the multiples of 1 / motionProbeParts() (2, 4 or 8), in
   *  bisection order. Finer probes find an obstacle that crosses the motion over a short
   *  stretch in fewer evaluations; coarser ones cost fewer on the motions that are free or
   *  blocked over a long stretch. Eighths unless a checker has measured better. */
  virtual int motionProbeParts() const { return 8; }
  /** \brief The closest sphere and obstacle, for messages. */
  virtual Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  /** \brief How far, in mm, this checker's geometry may lie inside the true free space
   *  (0 for the exact annulus; the FCL shell polygon's sagitta). Always conservative. */
  virtual double representationError() const { return 0.0; }

  /** \brief clearance() of every column of a dof x N matrix into out (size N), split over
   *  `threads` threads (0 = hardware concurrency) when N is at least kMinParallelBatch; with
   *  one thread it runs in the calling thread and allocates nothing. A checker that evaluates
   *  several configurations in one pass (annulus: 4) does so here; its
   *  values are then the single calls' to rounding (annulus: within 1e-9 mm, as accurate and
   *  as certified as they are), else bit for bit. Throws std::invalid_argument when out's
   *  size is not N. */
  void clearanceBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Ref<Eigen::VectorXd> out,
                      int threads = 0) const;
  /** \brief isValid() of every column, as clearanceBatch. */
  void isValidBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Ref<Eigen::Matrix<bool, Eigen::Dynamic, 1>> out,
                    int threads = 0) const;
  /** \brief The least batch that clearanceBatch splits over threads. */
  static constexpr Eigen::Index kMinParallelBatch = 512;

 protected:
  /** \brief clearance() of columns [begin, end) of qs into out[0 .. end - begin): what a
   *  checker overrides to evaluate configurations together (default: one call each). */
  virtual void clearanceColumns(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Index begin, Eigen::Index end,
                                double* out) const {
    for (Eigen::Index i = begin; i < end; ++i) out[i - begin] = clearance(qs.col(i));
  }
  /** \brief isValid() of columns [begin, end), as clearanceColumns. */
  virtual void isValidColumns(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Index begin, Eigen::Index end,
                              bool* out) const {
    for (Eigen::Index i = begin; i < end; ++i) out[i - begin] = isValid(qs.col(i));
  }

 private:
  BodyModel body_;
};

using CheckerPtr = std::shared_ptr<const Checker>;

}  // namespace ccplan
