#pragma once
/** \file planning/paper_examples.hpp
 *  \brief The paper's planning problems (Table 2, Section 5), in one place for the CLI's
 *  default problem, the benchmarks, the tests and Python (ccplan.paper_example). */

#include <array>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace ccplan {

/** \brief One start/goal pair of the paper's Table 2, in rad (theta1, phi1, theta2, phi2). */
struct PaperExample {
  int id = 0;
  const char* name = "";
  Eigen::Vector4d start, goal;
};

/** \brief Example 1 (large change: both phi swap, the straight motion passes through the
 *  conductor), the paper's rounded values; Example 2 (small change): the paper gives no
 *  numbers, so a nearby goal whose straight motion is free in the default scene. */
inline std::array<PaperExample, 2> paperExamples() {
  return {PaperExample{1, "example1", Eigen::Vector4d(1.57, 2.36, 1.10, 3.93), Eigen::Vector4d(1.57, 3.93, 1.10, 2.36)},
          PaperExample{2, "example2", Eigen::Vector4d(1.57, 2.36, 1.10, 3.93), Eigen::Vector4d(1.40, 2.20, 1.00, 3.80)}};
}

/** \brief Example `id` (1 or 2); throws std::invalid_argument for another id. */
inline PaperExample paperExample(int id) {
  for (const PaperExample& e : paperExamples())
    if (e.id == id) return e;
  throw std::invalid_argument("paper example " + std::to_string(id) + " does not exist (1 or 2)");
}

}  // namespace ccplan
