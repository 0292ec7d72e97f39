#pragma once
/** \file checkers.hpp
 *  \brief Builds a collision checker by name ("annulus" | "fcl"), for the command line, the
 *  bindings and the planners. */

#include <memory>
#include <stdexcept>
#include <string>

#include "ccplan/annulus.hpp"
#include "ccplan/fcl_checker.hpp"

namespace ccplan {

/** \brief The checker that sees the whole scene at the least cost: "annulus" (exact and
 *  fastest) for a cavity without 3-D obstacles, otherwise "fcl". */
inline std::string defaultCheckerName(const Scene& scene) {
  return scene.cavity && scene.obstacles.empty() ? "annulus" : "fcl";
}

/** \brief "annulus": AnnulusChecker on the scene's cavity (the paper's dimension-reduced
 *  test). "fcl": FclChecker on the whole scene. "" (no name): defaultCheckerName(scene), the
 *  one that sees the whole scene.
 *
 *  Throws std::invalid_argument for an unknown name; for "annulus" on a scene without a
 *  cavity (a scene file that forgot its cavity must not pass every check); and for "annulus"
 *  on a scene with 3-D obstacles unless ignoreObstacles is set: the annulus test cannot see
 *  them, so a path it accepts may pass through them. */
inline CheckerPtr makeChecker(const std::string& name, const Scene& scene, const BodyModel& body,
                              bool ignoreObstacles = false) {
  const std::string chosen = name.empty() ? defaultCheckerName(scene) : name;
  if (chosen == "annulus") {
    if (!scene.cavity)
      throw std::invalid_argument("the annulus checker needs a scene with a cavity (scene '" + scene.source +
                                  "' has none; use the fcl checker)");
    if (!scene.obstacles.empty() && !ignoreObstacles)
      throw std::invalid_argument(
          "the annulus checker cannot see the " + std::to_string(scene.obstacles.size()) +
          " 3-D obstacle(s) of scene '" + scene.source +
          "': use the fcl checker (the default for this scene), or ask explicitly to ignore them "
          "(C++ ignoreObstacles, CLI --ignore-obstacles, Python ignore_obstacles=True)");
    return std::make_shared<AnnulusChecker>(body, *scene.cavity);
  }
  if (chosen == "fcl") return std::make_shared<FclChecker>(body, scene);
  throw std::invalid_argument("unknown checker '" + chosen + "' (expected annulus or fcl)");
}

/** \brief True when a checker of this name, on this scene, misses 3-D obstacles. */
inline bool checkerIgnoresObstacles(const std::string& name, const Scene& scene) {
  return name == "annulus" && !scene.obstacles.empty();
}

}  // namespace ccplan
