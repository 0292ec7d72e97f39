#pragma once
// The paper's examples and independent re-checks shared by the C++ tests.
#include <algorithm>
#include <cmath>

#include "ccplan/planning/paper_examples.hpp"
#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/plan.hpp"

namespace ccplan::test {

/** The paper's examples (planning/paper_examples.hpp). */
inline Eigen::VectorXd example1Start() { return paperExample(1).start; }
inline Eigen::VectorXd example1Goal() { return paperExample(1).goal; }
inline Eigen::VectorXd example2Start() { return paperExample(2).start; }
inline Eigen::VectorXd example2Goal() { return paperExample(2).goal; }

inline std::shared_ptr<AnnulusChecker> defaultAnnulus() {
  return std::make_shared<AnnulusChecker>(BodyModel(Robot::prototype()), *Scene::defaultScene().cavity);
}

/** Dense re-check of a straight motion, independent of the certified validator and its
 *  bound: the step along the motion is halved until no sphere centre moves more than maxMove
 *  (0.1 mm) between consecutive samples, measured on the actual positions, and every sample
 *  is tested with isValid. Returns the first failing fraction, or -1 when all are free. */
inline double denseFirstCollision(const Checker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                  double maxMove = 0.1) {
  Eigen::VectorXd d(a.size());
  motionDelta(a, b, d);
  const BackboneGrid& grid = checker.body().grid();
  Eigen::Matrix3Xd p0(3, static_cast<Eigen::Index>(grid.numPoints())), p1 = p0;
  if (!checker.isValid(a)) return 0.0;
  grid.compute(a, p0);
  double t = 0.0, dt = 1.0;
  Eigen::VectorXd q(a.size());
  while (t < 1.0) {
    const double next = std::min(1.0, t + dt);
    q = a + next * d;
    grid.compute(q, p1);
    if ((p1 - p0).colwise().norm().maxCoeff() > maxMove && dt > 1e-12) {
      dt *= 0.5;
      continue;
    }
    if (!checker.isValid(q)) return next;
    t = next;
    p0 = p1;
    dt *= 1.25;
  }
  return -1.0;
}

inline bool densePathFree(const Checker& checker, const std::vector<Eigen::VectorXd>& path) {
  for (std::size_t i = 1; i < path.size(); ++i)
    if (denseFirstCollision(checker, path[i - 1], path[i]) >= 0.0) return false;
  return true;
}

inline double pathLength(const std::vector<Eigen::VectorXd>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) s += configDistance(path[i - 1], path[i]);
  return s;
}

}  // namespace ccplan::test
