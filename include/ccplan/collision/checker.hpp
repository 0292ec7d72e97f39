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
  /** \brief The closest sphere and obstacle, for messages. */
  virtual Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  /** \brief How far, in mm, this checker's geometry may lie inside the true free space
   *  (0 for the exact annulus; the FCL shell polygon's sagitta). Always conservative. */
  virtual double representationError() const { return 0.0; }

 private:
  BodyModel body_;
};

using CheckerPtr = std::shared_ptr<const Checker>;

}  // namespace ccplan
