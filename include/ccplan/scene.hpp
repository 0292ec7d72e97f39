#pragma once
/** \file scene.hpp
 *  \brief GIS scenes: the cavity of the paper's Fig. 7 (a metal shell around a coaxial
 *  conductor, axes parallel to the base z axis) and optional 3-D obstacles. */

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ccplan {

/** \brief The annular cavity between conductor and shell (METHOD.md, "Collision model"). */
struct Cavity {
  Eigen::Vector2d center{-150.0, 0.0};  ///< O = (Ox, Oy) in the base xy plane, mm
  double shellRadius = 250.0;           ///< R, inner radius of the metal shell, mm
  double conductorRadius = 50.0;        ///< r_c, mm
  double dangerThreshold = 10.0;        ///< d_thr, mm: required gap to either surface
};

/** \brief One 3-D obstacle. Sizes in mm; pose in the robot base frame (rpy: R = Rz Ry Rx of
 *  (r, p, y) = rotations about x, then y, then z, as in URDF). */
struct Obstacle {
  enum class Type { Box, Cylinder, Sphere, Capsule, Mesh };
  Type type = Type::Box;
  std::string name;                      ///< "obstacles[i] (box)" unless given
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box edge lengths
  double radius = 0.0;                   ///< cylinder, sphere, capsule
  double length = 0.0;                   ///< cylinder, capsule (along the local z axis)
  std::string meshFile;                  ///< mesh: absolute path after loading
  double scale = 1.0;                    ///< mesh
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

/** \brief A scene: cavity and obstacles are each optional. */
struct Scene {
  std::optional<Cavity> cavity;
  std::vector<Obstacle> obstacles;
  std::string source;  ///< file it came from, or "default"

  /** \brief METHOD.md's default: the prototype's 550 kV chamber, O = (-150, 0), R = 250,
   *  r_c = 50, d_thr = 10 mm, no obstacles. */
  static Scene defaultScene() {
    Scene s;
    s.cavity = Cavity{};
    s.source = "default";
    return s;
  }
};

/** \brief Error in a scene description; what() names the JSON path, e.g.
 *  "scene.json: obstacles[2].radius: must be > 0 (got -1)". */
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief Parses a scene from JSON text (schema in the README). Relative mesh paths are
 *  resolved against baseDir. Throws SceneError. */
Scene parseScene(const std::string& jsonText, const std::string& baseDir = ".",
                 const std::string& sourceName = "scene");

/** \brief Loads a scene file. Throws SceneError (also for a missing or unreadable file). */
Scene loadScene(const std::string& path);

/** \brief Checks a cavity's numbers (finite, positive, conductor inside the shell with room
 *  for the danger threshold). Throws SceneError naming the field under prefix. */
void validateCavity(const Cavity& cavity, const std::string& prefix = "cavity");

}  // namespace ccplan
