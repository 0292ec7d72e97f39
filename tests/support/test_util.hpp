#pragma once
// Shared helpers for the GoogleTest suite.
#include <cstdlib>
#include <initializer_list>
#include <random>
#include <string>

#include <Eigen/Core>

#include "ccplan/kinematics/robot.hpp"

namespace ccplan::test {

/** A configuration (or any vector) written inline: vec({1.57, 2.36, 1.10, 3.93}). */
inline Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

/** A configuration drawn uniformly within the joint limits (theta in its range, phi in
 *  [0, 2 pi)), per segment theta then phi. */
inline Eigen::VectorXd randomConfig(const Robot& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    const Segment& s = robot.segment(i);
    q[static_cast<Eigen::Index>(2 * i)] = s.thetaMin + (s.thetaMax - s.thetaMin) * u(rng);
    q[static_cast<Eigen::Index>(2 * i + 1)] = kTwoPi * u(rng);
  }
  return q;
}

/** Size of a randomised test: the default unless CCPLAN_TEST_SCALE (a factor, e.g. 100 for a
 *  developer's long run, 0.1 for a quick one) is set. Seeds are fixed, so runs repeat. */
inline int randomCount(int defaultCount) {
  const char* s = std::getenv("CCPLAN_TEST_SCALE");
  if (!s) return defaultCount;
  const double f = std::atof(s);
  if (!(f > 0.0)) return defaultCount;
  const double n = defaultCount * f;
  return n < 1.0 ? 1 : static_cast<int>(n);
}

inline std::string sourcePath(const std::string& rel) { return std::string(CCPLAN_SOURCE_DIR) + "/" + rel; }

}  // namespace ccplan::test
