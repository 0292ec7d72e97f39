#pragma once
/** \file bench_util.hpp
 *  \brief What the benchmarks share: the paper's examples, the checkers by name (FCL once
 *  ccplan/collision/make_checker.hpp exists, so this builds before it lands), seeded random
 *  configurations and motions, and the dense path re-check that is independent of the
 *  certified motion validator. Header-only: bench/CMakeLists.txt builds one executable per
 *  bench_*.cpp and nothing else. */

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/ompl/adapters.hpp"
#include "ccplan/planning/paper_examples.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/collision/make_checker.hpp"
#include "ccplan/collision/scene.hpp"

namespace ccplan::bench {

/** \brief This thread's CPU time, ms: what the benchmarks rank by on a shared machine (wall
 *  time also counts the other processes' preemption). */
inline double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/** \brief "a,b,,c" -> {"a", "b", "c"} (the benchmarks' comma-list options). */
inline std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/** \brief One start/goal pair of the paper's Table 2. */
struct Example {
  int id = 0;
  std::string name;
  Eigen::VectorXd start, goal;
};

/** \brief The paper's examples (planning/paper_examples.hpp) as the benchmarks name them. */
inline std::vector<Example> paperExamples() {
  std::vector<Example> out;
  for (const PaperExample& e : ccplan::paperExamples()) out.push_back({e.id, e.name, e.start, e.goal});
  return out;
}

/** \brief A checker by name ("" = the scene's default) over the prototype's
 *  default body model (10 mm sphere spacing), built once and shared by every plan: the
 *  checker is the scene's state, not per-plan work. Throws std::invalid_argument. */
inline CheckerPtr makeBenchChecker(const std::string& name, const Scene& scene,
                                   const Robot& robot = Robot::prototype()) {
  return ccplan::makeChecker(name, scene, BodyModel(robot));  // "" = the scene's default
}

/** \brief The scene file, or docs/method.md's default scene for an empty path. Relative paths
 *  are tried as given, then against the source tree (so the smoke test can pass
 *  "scenes/x.json" whatever its working directory). */
inline Scene loadBenchScene(const std::string& path) {
  if (path.empty() || path == "default") return Scene::defaultScene();
#ifdef CCPLAN_SOURCE_DIR
  if (path.front() != '/') {
    try {
      return loadScene(path);
    } catch (const SceneError&) {
      return loadScene(std::string(CCPLAN_SOURCE_DIR) + "/" + path);
    }
  }
#endif
  return loadScene(path);
}

/** \brief Uniform configurations within the joint limits from a fixed seed. */
inline std::vector<Eigen::VectorXd> randomConfigs(const Robot& robot, std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::VectorXd> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
    for (std::size_t i = 0; i < robot.numSegments(); ++i) {
      const Segment& s = robot.segment(i);
      q[static_cast<Eigen::Index>(2 * i)] = std::uniform_real_distribution<double>(s.thetaMin, s.thetaMax)(rng);
      q[static_cast<Eigen::Index>(2 * i + 1)] = std::uniform_real_distribution<double>(0.0, kTwoPi)(rng);
    }
    out.push_back(std::move(q));
  }
  return out;
}

/** \brief Configurations a plan may start or end at (isFree: clearance at least the certified
 *  motion check's default floor), by rejection sampling from a fixed seed. */
inline std::vector<Eigen::VectorXd> randomFreeConfigs(const Checker& checker, std::size_t n, std::uint32_t seed) {
  std::vector<Eigen::VectorXd> out;
  std::uint32_t s = seed;
  while (out.size() < n) {
    for (Eigen::VectorXd& q : randomConfigs(checker.robot(), 4 * n, s++))
      if (out.size() < n && isFree(checker, q)) out.push_back(std::move(q));
    if (s - seed > 1000) throw std::runtime_error("the scene has (almost) no free configurations");
  }
  return out;
}

/** \brief Straight motions between free configurations, at most maxLength apart in C-space
 *  (planner-sized edges: IRRT's greedy step reaches 2 eps = 4 Delta). If onlyValid, the
 *  motion itself is free (certified), else it is whatever the draw gives, as the planner
 *  sees it. Theta is clamped into the limits, so both ends are in bounds. */
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> randomMotions(const Checker& checker, std::size_t n,
                                                                              double maxLength, bool onlyValid,
                                                                              std::uint32_t seed) {
  const Robot& robot = checker.robot();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  const std::vector<Eigen::VectorXd> starts = randomFreeConfigs(checker, 4 * n, seed);
  for (std::size_t k = 0; out.size() < n; ++k) {
    if (k >= 1000 * n) throw std::runtime_error("could not draw enough random motions");
    const Eigen::VectorXd& a = starts[k % starts.size()];
    Eigen::VectorXd d(a.size());
    for (Eigen::Index i = 0; i < d.size(); ++i) d[i] = normal(rng);
    Eigen::VectorXd b = a + d.normalized() * (maxLength * unit(rng));
    for (std::size_t i = 0; i < robot.numSegments(); ++i) {
      const Segment& s = robot.segment(i);
      b[static_cast<Eigen::Index>(2 * i)] = std::clamp(b[static_cast<Eigen::Index>(2 * i)], s.thetaMin, s.thetaMax);
      b[static_cast<Eigen::Index>(2 * i + 1)] = wrapAngle(b[static_cast<Eigen::Index>(2 * i + 1)]);
    }
    if (!checker.isValid(b)) continue;
    if (onlyValid && !certifiedMotionCheck(checker, a, b).valid) continue;
    out.emplace_back(a, std::move(b));
  }
  return out;
}

/** \brief How a path moves between consecutive waypoints: ccplan's straight C-space motion
 *  (phi along the shorter arc, motion/certified_motion.hpp), or plain linear interpolation of the four numbers
 *  (what OMPL's RealVectorStateSpace does with phi as an ordinary bounded real). */
enum class Interpolation { ShorterArc, Linear };

/** \brief Dense re-check of a straight motion, independent of the motion validator: the
 *  C-space step is chosen from pointSpeedBound so that no backbone point moves more than
 *  maxPointStep (mm) between samples, and every sample is tested with isValid (not with
 *  clearance). Returns the first failing fraction, or -1 when every sample is free. */
inline double denseFirstCollision(const Checker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                  double maxPointStep = 0.1,
                                  Interpolation interpolation = Interpolation::ShorterArc) {
  Eigen::VectorXd d(a.size());
  if (interpolation == Interpolation::ShorterArc)
    motionDelta(a, b, d);
  else
    d = b - a;
  const double speed = pointSpeedBound(checker.robot(), a, d);  // mm per unit fraction
  const long n = std::max(1L, static_cast<long>(std::ceil(speed / maxPointStep)));
  Eigen::VectorXd q(a.size());
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n);
    q = a + t * d;
    for (Eigen::Index i = 1; i < q.size(); i += 2) q[i] = wrapAngle(q[i]);
    if (!checker.isValid(q)) return t;
  }
  return -1.0;
}

/** \brief A path is free when every waypoint and every straight motion between consecutive
 *  waypoints passes the dense re-check. */
inline bool densePathFree(const Checker& checker, const std::vector<Eigen::VectorXd>& path,
                          double maxPointStep = 0.1,
                          Interpolation interpolation = Interpolation::ShorterArc) {
  if (path.empty()) return false;
  for (std::size_t i = 1; i < path.size(); ++i)
    if (denseFirstCollision(checker, path[i - 1], path[i], maxPointStep, interpolation) >= 0.0) return false;
  return path.size() > 1 || checker.isValid(path.front());
}

/** \brief Per-unit-C-space-distance bound on every backbone point's speed, over the whole
 *  joint range: sum_j L_j |dq_j| <= ||L||_2 ||dq||_2 (Cauchy-Schwarz), with each joint's
 *  L_j = pointSpeedBound for a unit step of that joint alone, evaluated at the joint limits
 *  (theta = thetaMax; the bounds are non-decreasing in theta). mm per rad. */
inline double maxPointSpeedPerRadian(const Robot& robot) {
  Eigen::VectorXd a(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    a[static_cast<Eigen::Index>(2 * i)] = robot.segment(i).thetaMax;
    a[static_cast<Eigen::Index>(2 * i + 1)] = 0.0;
  }
  double sq = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(a.size());
    e[j] = 1.0;
    // A unit theta step from thetaMax would leave the limits; its bound does not depend on
    // theta, so step down instead.
    if (j % 2 == 0) e[j] = -1.0;
    const double l = pointSpeedBound(robot, a, e);
    sq += l * l;
  }
  return std::sqrt(sq);
}


/** \brief Median of a copy. */
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  if (v.size() % 2 == 1) return v[m];
  const double hi = v[m];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
}

inline double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace ccplan::bench
