#pragma once
/** \file collision/make_checker.hpp
 *  \brief Builds a collision checker by name ("annulus" | "fcl" | "sdf" | "sdf:CELL"), for the command line, the
 *  bindings and the planners. */

#include <memory>
#include <stdexcept>
#include <string>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/collision/fcl_checker.hpp"
#include "ccplan/collision/sdf_checker.hpp"

namespace ccplan {

/** \brief The checker that sees the whole scene at the least cost: "annulus" (exact and
 *  fastest) for a cavity without 3-D obstacles, "sdf" (certified distance field) with 3-D
 *  obstacles, "fcl" for a scene with neither. */
inline std::string defaultCheckerName(const Scene& scene) {
  if (scene.cavity && scene.obstacles.empty()) return "annulus";
  return scene.obstacles.empty() ? "fcl" : "sdf";
}

/** \brief "annulus": AnnulusChecker on the scene's cavity (the paper's dimension-reduced
 *  test). "fcl": FclChecker on the whole scene. "sdf" or "sdf:CELL" (grid spacing in mm):
 *  SdfChecker on the whole scene (collision/sdf_checker.hpp; its grid comes from the caches when it can).
 *  "" (no name): defaultCheckerName(scene), the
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
          "': use a 3-D checker (sdf, the default for this scene, or fcl), or ask explicitly to ignore them "
          "(C++ ignoreObstacles, CLI --ignore-obstacles, Python ignore_obstacles=True)");
    return std::make_shared<AnnulusChecker>(body, *scene.cavity);
  }
  if (chosen == "fcl") return std::make_shared<FclChecker>(body, scene);
  if (chosen == "sdf" || chosen.rfind("sdf:", 0) == 0)
    return std::make_shared<SdfChecker>(body, scene, sdfOptionsFromName(chosen));
  throw std::invalid_argument("unknown checker '" + chosen + "' (expected annulus, fcl, sdf or sdf:CELL_MM)");
}

/** \brief True when a checker of this name, on this scene, misses 3-D obstacles. */
inline bool checkerIgnoresObstacles(const std::string& name, const Scene& scene) {
  return name == "annulus" && !scene.obstacles.empty();
}

}  // namespace ccplan
