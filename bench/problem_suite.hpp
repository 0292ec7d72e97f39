#pragma once
/** \file problem_suite.hpp
 *  \brief The fixed problem suite on which IRRT-Connect's defaults are chosen (tools/tune_irrt)
 *  and on which ccplan is compared with its peers (bench/): the paper's Examples 1 and 2 in the
 *  default scene, random start/goal pairs in the default scene and random pairs in the 3-D
 *  insulator scene. Random pairs are free configurations whose straight motion collides (pairs
 *  that connect directly need no planner and say nothing about one) and that stock RRTConnect
 *  solves within a generous time limit (a pair in two disconnected free regions measures only
 *  the time limit). Every draw comes from a
 *  fixed seed, so the suite is the same problems in every executable and every run.
 *  Header-only, like bench_util.hpp. */

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bench_util.hpp"
#include "ccplan/motion/certified_motion.hpp"

namespace ccplan::bench {

/** \brief The suite's 3-D scene (relative to the source tree; loadBenchScene resolves it). */
inline constexpr const char* kInsulatorScene = "scenes/gis550_insulators.json";

/** \brief One problem of the suite. Problems of one part share scene and checker. */
struct SuiteProblem {
  std::string part;       ///< "example1", "example2", "random_default" or "random_3d"
  std::string name;       ///< unique: part, or part + "/" + index for random pairs
  std::string sceneName;  ///< "default" or the scene file, as loadBenchScene takes it
  std::shared_ptr<const Scene> scene;
  CheckerPtr checker;     ///< built once per scene (the scene's state, not per-plan work)
  Eigen::VectorXd start, goal;
};

/** \brief How many problems, from which seeds. */
struct SuiteOptions {
  std::size_t randomPairs = 20;        ///< N per random part
  std::uint32_t seed = 12345;          ///< of the random draws (fixed: the suite is data)
  bool include3d = true;               ///< the random_3d part (its checker takes a while to build)
  /** \brief Also Example 1 in the 3-D scene (part example1_3d): compared in bench_peers, not
   *  part of the suite the defaults are tuned on. Needs include3d. */
  bool example1In3d = false;
  std::string checker3d = "sdf";       ///< the 3-D scene's checker (its default)
  std::string checkerDefault = "annulus";  ///< the default scene's checker (its default)
};

/** \brief Stock RRTConnect (OMPL's default range) finds a path within 2 s. */
inline bool solvable(const CheckerPtr& checker, const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  PlanProblem p;
  p.robot = checker->robot();
  p.checker = checker;
  p.start = start;
  p.goal = goal;
  PlanOptions o;
  o.planner = "rrtconnect";
  o.range = 1.87;
  o.timeLimit = 2.0;
  return plan(p, o).solved();
}

/** \brief n free, solvable pairs whose straight motion collides under checker: consecutive
 *  draws of randomFreeConfigs, a fresh batch (next seed) until n are found. */
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> collidingPairs(const CheckerPtr& checkerPtr,
                                                                               std::size_t n, std::uint32_t seed) {
  const Checker& checker = *checkerPtr;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  for (std::uint32_t batch = 0; out.size() < n; ++batch) {
    if (batch > 1000) throw std::runtime_error("could not draw enough colliding start/goal pairs");
    std::vector<Eigen::VectorXd> q = randomFreeConfigs(checker, 8 * n, seed + 7919u * batch);
    for (std::size_t k = 0; k + 1 < q.size() && out.size() < n; k += 2)
      if (!certifiedMotionCheck(checker, q[k], q[k + 1]).valid && solvable(checkerPtr, q[k], q[k + 1]))
        out.emplace_back(std::move(q[k]), std::move(q[k + 1]));
  }
  return out;
}

/** \brief The suite, in part order example1, example2, random_default, random_3d. */
inline std::vector<SuiteProblem> problemSuite(const SuiteOptions& options = {}) {
  std::vector<SuiteProblem> out;
  auto addPart = [&](const std::string& sceneName, const std::string& checkerName, bool withExamples,
                     const std::string& randomPart, std::uint32_t seed) {
    auto scene = std::make_shared<const Scene>(loadBenchScene(sceneName));
    CheckerPtr checker = makeBenchChecker(checkerName, *scene);
    if (withExamples)
      for (const Example& e : paperExamples()) out.push_back({e.name, e.name, sceneName, scene, checker, e.start, e.goal});
    if (!withExamples && options.example1In3d) {
      const PaperExample e = ccplan::paperExample(1);
      out.push_back({"example1_3d", "example1_3d", sceneName, scene, checker, e.start, e.goal});
    }
    const auto pairs = collidingPairs(checker, options.randomPairs, seed);
    for (std::size_t i = 0; i < pairs.size(); ++i)
      out.push_back({randomPart, randomPart + "/" + std::to_string(i), sceneName, scene, checker, pairs[i].first,
                     pairs[i].second});
  };
  addPart("default", options.checkerDefault, true, "random_default", options.seed);
  // Another stream for the second scene, so its pairs are not the first scene's again.
  if (options.include3d) addPart(kInsulatorScene, options.checker3d, false, "random_3d", options.seed ^ 0x9e3779b9u);
  return out;
}

/** \brief The part names of a suite, in order of first appearance. */
inline std::vector<std::string> suiteParts(const std::vector<SuiteProblem>& suite) {
  std::vector<std::string> parts;
  for (const SuiteProblem& p : suite)
    if (parts.empty() || parts.back() != p.part) parts.push_back(p.part);
  return parts;
}

}  // namespace ccplan::bench
