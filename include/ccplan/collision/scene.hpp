#pragma once
/** \file collision/scene.hpp
 *  \brief GIS scenes: the cavity of the paper's Fig. 7 (a metal shell around a coaxial
 *  conductor, axes parallel to the base z axis) and optional 3-D obstacles. */

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ccplan {

/** \brief The annular cavity between conductor and shell (docs/method.md, "Collision model"). */
struct Cavity {
  Eigen::Vector2d center{-150.0, 0.0};  ///< O = (Ox, Oy) in the base xy plane, mm
  double shellRadius = 250.0;           ///< R, inner radius of the metal shell, mm
  double conductorRadius = 50.0;        ///< r_c, mm
  double dangerThreshold = 10.0;        ///< d_thr, mm: required gap to either surface

  friend bool operator==(const Cavity& a, const Cavity& b) {
    return a.center == b.center && a.shellRadius == b.shellRadius && a.conductorRadius == b.conductorRadius &&
           a.dangerThreshold == b.dangerThreshold;
  }
  friend bool operator!=(const Cavity& a, const Cavity& b) { return !(a == b); }
};

/** \brief A triangle mesh in its obstacle's frame, mm (the file's scale already applied).
 *  Loaded once by parseScene (assimp) and shared between copies of the scene; FclChecker
 *  builds its bounding-volume hierarchy from it. */
struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  ///< indices into vertices

  friend bool operator==(const Mesh& a, const Mesh& b) { return a.vertices == b.vertices && a.triangles == b.triangles; }
  friend bool operator!=(const Mesh& a, const Mesh& b) { return !(a == b); }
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
  std::shared_ptr<const Mesh> mesh;      ///< mesh: the loaded triangles (null for primitives)

  /** \brief Same shape, pose and name; meshes compare by their triangles, not their address. */
  friend bool operator==(const Obstacle& a, const Obstacle& b) {
    const bool sameMesh = a.mesh == b.mesh || (a.mesh && b.mesh && *a.mesh == *b.mesh);
    return a.type == b.type && a.name == b.name && a.size == b.size && a.radius == b.radius &&
           a.length == b.length && a.meshFile == b.meshFile && a.scale == b.scale &&
           a.pose.matrix() == b.pose.matrix() && sameMesh;
  }
  friend bool operator!=(const Obstacle& a, const Obstacle& b) { return !(a == b); }
};

/** \brief "box", "cylinder", "sphere", "capsule" or "mesh": the JSON "type" of an obstacle. */
const char* obstacleTypeName(Obstacle::Type type);

/** \brief The type whose obstacleTypeName is name. Throws std::invalid_argument
 *  "unknown obstacle type 'NAME' (allowed: box, cylinder, sphere, capsule, mesh)". */
Obstacle::Type obstacleTypeFromName(const std::string& name);

/** \brief "obstacles[INDEX] (TYPE)": the name of an obstacle that was given none. */
std::string defaultObstacleName(Obstacle::Type type, std::size_t index);

/** \brief The name contacts and messages give obstacles[index]: o.name, or
 *  defaultObstacleName when it has none. */
std::string obstacleDisplayName(const Obstacle& o, std::size_t index);

/** \brief The obstacle's bounds in its own frame (before o.pose): the half sizes of a
 *  primitive about its centre (a capsule's caps included), the vertex bounds of a mesh. mesh
 *  is the obstacle's mesh as validateObstacle returns it (read only for Type::Mesh). */
Eigen::AlignedBox3d obstacleLocalBounds(const Obstacle& o, const Mesh* mesh);

/** \brief A scene: cavity and obstacles are each optional. */
struct Scene {
  std::optional<Cavity> cavity;
  std::vector<Obstacle> obstacles;
  std::string source;  ///< file it came from, or "default"

  /** \brief Same cavity and obstacles (what a checker sees); source, a label, is not compared. */
  friend bool operator==(const Scene& a, const Scene& b) { return a.cavity == b.cavity && a.obstacles == b.obstacles; }
  friend bool operator!=(const Scene& a, const Scene& b) { return !(a == b); }

  /** \brief docs/method.md's default: the prototype's 550 kV chamber, O = (-150, 0), R = 250,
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

/** \brief Parses a scene from JSON text (mm and rad):
 *
 *      {"cavity": {"center": [x, y], "shell_radius": R, "conductor_radius": rc,
 *                  "danger_threshold": d},
 *       "obstacles": [{"type": "box", "size": [a, b, c], "pose": {"xyz": [..], "rpy": [..]}},
 *                     {"type": "cylinder" | "capsule", "radius": r, "length": l, ...},
 *                     {"type": "sphere", "radius": r, ...},
 *                     {"type": "mesh", "file": "post.stl", "scale": 1.0, ...}]}
 *
 *  "cavity" and "obstacles" are optional; inside "cavity" all four keys are required (a
 *  physical chamber has no sensible default). Per obstacle "pose" (default identity), its
 *  "xyz" and "rpy" (default zeros), "name" (default "obstacles[i] (type)") and a mesh's
 *  "scale" (default 1) are optional. Cylinders and capsules are centred on their frame and
 *  run along its z axis. Unknown keys, wrong JSON types, sizes <= 0, non-finite numbers, a
 *  missing or unreadable mesh file (.stl/.obj only) and a conductor that is not inside the
 *  shell all throw SceneError "source: json.path: what is wrong (got value)", as do texts beyond
 *  the limits above. A relative mesh
 *  path is resolved against baseDir and the mesh is loaded (loadMesh). */
Scene parseScene(const std::string& jsonText, const std::string& baseDir = ".",
                 const std::string& sourceName = "scene");

/** \brief Limits of what a scene may hold, so every load ends quickly with a short message:
 *  the size of the JSON text (and of a scene file), the nesting depth of its arrays and
 *  objects, the magnitude of every length or coordinate (mm; a kilometre-sized chamber is
 *  already absurd, and beyond it FCL's distance computations lose every digit of a
 *  millimetre), and a mesh's scale factor. */
constexpr std::size_t kMaxSceneBytes = 16u << 20;
constexpr std::size_t kMaxSceneDepth = 64;
constexpr double kMaxSceneCoordinate = 1e7;
constexpr double kMinMeshScale = 1e-6;
constexpr double kMaxMeshScale = 1e6;

/** \brief Loads a scene file: parseScene with baseDir = the file's directory and the path as
 *  given in every message. Only regular files of at most kMaxSceneBytes; "-" (standard input)
 *  is refused. Throws SceneError (also for a missing or unreadable file). */
Scene loadScene(const std::string& path);

/** \brief Loads a triangle mesh (STL binary or ASCII, OBJ) with assimp and multiplies its
 *  vertices by scale (kMinMeshScale..kMaxMeshScale). Throws SceneError (unreadable file, no
 *  triangles, a vertex non-finite or beyond kMaxSceneCoordinate). */
std::shared_ptr<const Mesh> loadMesh(const std::string& path, double scale = 1.0);

/** \brief Checks one obstacle as a checker needs it and returns its mesh (null for a
 *  primitive). parseScene guarantees all of this already; a Scene built in code has had no
 *  check, so every checker calls this for each obstacle. Checks a finite pose and sizes > 0
 *  and finite for the type; a mesh obstacle's mesh is o.mesh or, when that is null, loaded
 *  from o.meshFile at o.scale (loadMesh), and must have triangles whose vertex indices are in
 *  range. Throws std::invalid_argument "obstacle 'NAME': what" ("obstacle INDEX: what" when
 *  unnamed), SceneError when meshFile cannot be loaded. */
std::shared_ptr<const Mesh> validateObstacle(const Obstacle& o, std::size_t index);

/** \brief The scene as JSON text in the schema parseScene reads (mesh files as absolute
 *  paths, default names left out), so parseScene(sceneToJson(s)) reproduces s. */
std::string sceneToJson(const Scene& scene);

/** \brief Checks a cavity's numbers (finite, positive, conductor inside the shell with room
 *  for the danger threshold). Throws SceneError naming the field under prefix. */
void validateCavity(const Cavity& cavity, const std::string& prefix = "cavity");

}  // namespace ccplan
