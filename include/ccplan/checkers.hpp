#pragma once
/** \file checkers.hpp
 *  \brief Builds a collision checker by name ("annulus" | "fcl" | "sdf" | "sdf:CELL"), for the command line, the
 *  bindings and the planners. */

#include <memory>
#include <stdexcept>
#include <string>

#include "ccplan/annulus.hpp"
#include "ccplan/fcl_checker.hpp"
#include "ccplan/sdf_checker.hpp"

namespace ccplan {

/** \brief The checker that sees the whole scene at the least cost: "annulus" (exact and
 *  fastest) for a cavity without 3-D obstacles, "sdf" (certified distance field) with 3-D
 *  obstacles, "fcl" for a scene with neither. */
inline std::string defaultCheckerName(const Scene& scene) {
  if (scene.cavity && scene.obstacles.empty()) return "annulus";
  return scene.obstacles.empty() ? "fcl" : "sdf";
}

/** \brief "annulus": AnnulusChecker on the scene's cavity (it does not see 3-D obstacles: the
 *  paper's dimension-reduced test). "fcl": FclChecker on the whole scene. "sdf" or "sdf:CELL" (grid spacing in mm): SdfChecker
 *  on the whole scene (sdf_checker.hpp; its grid comes from the caches when it can). Throws
 *  std::invalid_argument for an unknown name, and for "annulus" on a scene without a cavity:
 *  the annulus test has nothing to test against there, and treating it as free space would let
 *  a scene file that forgot its cavity pass every check silently. */
inline CheckerPtr makeChecker(const std::string& name, const Scene& scene, const BodyModel& body) {
  if (name == "annulus") {
    if (!scene.cavity)
      throw std::invalid_argument("the annulus checker needs a scene with a cavity (scene '" + scene.source +
                                  "' has none; use the fcl checker)");
    return std::make_shared<AnnulusChecker>(body, *scene.cavity);
  }
  if (name == "fcl") return std::make_shared<FclChecker>(body, scene);
  if (name == "sdf" || name.rfind("sdf:", 0) == 0) return std::make_shared<SdfChecker>(body, scene, sdfOptionsFromName(name));
  throw std::invalid_argument("unknown checker '" + name + "' (expected annulus, fcl, sdf or sdf:CELL_MM)");
}

}  // namespace ccplan
