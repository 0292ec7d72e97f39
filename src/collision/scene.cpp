// Scene files (the JSON schema documented at parseScene in collision/scene.hpp) and mesh loading.
#include "ccplan/collision/scene.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <utility>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include "ccplan/kinematics/pcc.hpp"
#include "io/read_file.hpp"
#include "io/format.hpp"

namespace ccplan {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/** \brief Every obstacle type with its JSON name, in the order error messages list them. */
constexpr std::array<std::pair<Obstacle::Type, const char*>, 5> kObstacleTypes{{{Obstacle::Type::Box, "box"},
                                                                              {Obstacle::Type::Cylinder, "cylinder"},
                                                                              {Obstacle::Type::Sphere, "sphere"},
                                                                              {Obstacle::Type::Capsule, "capsule"},
                                                                              {Obstacle::Type::Mesh, "mesh"}}};

/** \brief "a.b[2].c" from a parent path and a key ("" is the top level). */
std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string element(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }
std::string shown(const std::string& path) { return path.empty() ? "(top level)" : path; }

/** \brief Finds the JSON path at which nlohmann's parser fails, by re-running it as a SAX parse
 *  that only tracks where it is. Used for error messages only (syntax errors and number
 *  overflow, the one way JSON text can hold a non-finite number). */
class PathTracker final : public nlohmann::json_sax<json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    stack_.push_back({false, false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    stack_.back().key = k;
    stack_.back().inValue = true;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override {
    stack_.push_back({true, false, 0, {}});
    return true;
  }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

  /** \brief The path of the value being parsed when the parser stopped. */
  std::string path() const {
    std::string p;
    for (const Frame& f : stack_) {
      if (f.array) p = element(p, f.index);
      else if (f.inValue) p = child(p, f.key);
    }
    return p;
  }

 private:
  struct Frame {
    bool array;
    bool inValue;  // object: between a key and the end of its value
    std::size_t index;
    std::string key;
  };
  bool value() {
    if (stack_.empty()) return true;
    if (stack_.back().array) ++stack_.back().index;
    else stack_.back().inValue = false;
    return true;
  }
  bool close() {
    stack_.pop_back();
    return value();
  }
  std::vector<Frame> stack_;
};

/** \brief The deepest nesting of arrays and objects, by a scan that skips strings; stops as
 *  soon as it passes limit. Run before the parser: nlohmann's parser recurses per level, and
 *  its error path re-scans per level (quadratic), so a deep document must not reach it. */
std::size_t nestingDepth(const std::string& text, std::size_t limit) {
  std::size_t depth = 0, deepest = 0;
  bool inString = false, escaped = false;
  for (const char c : text) {
    if (inString) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

/** \brief At most n characters of s, "..." marking a cut (error messages stay one short line). */
std::string clip(const std::string& s, std::size_t n = 200) { return s.size() <= n ? s : s.substr(0, n) + "..."; }

/** \brief Reads one parsed document against the schema; every failure names the JSON path. */
class Reader {
 public:
  Reader(std::string source, std::string baseDir) : source_(std::move(source)), baseDir_(std::move(baseDir)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw SceneError(source_ + ": " + shown(path) + ": " + what);
  }

  Scene scene(const json& j) const {
    requireObject(j, "");
    allowKeys(j, "", {"cavity", "obstacles"});
    Scene s;
    s.source = source_;
    if (j.contains("cavity")) s.cavity = cavity(j.at("cavity"), "cavity");
    if (j.contains("obstacles")) {
      const json& a = j.at("obstacles");
      if (!a.is_array()) fail("obstacles", "must be an array (got " + std::string(a.type_name()) + ")");
      for (std::size_t i = 0; i < a.size(); ++i) s.obstacles.push_back(obstacle(a[i], i));
    }
    return s;
  }

 private:
  void requireObject(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "must be an object (got " + std::string(j.type_name()) + ")");
  }

  void allowKeys(const json& j, const std::string& path, std::initializer_list<const char*> keys,
                 const std::string& what = "") const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) != keys.end())
        continue;
      std::string allowed;
      for (const char* k : keys) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
      fail(child(path, it.key()), "unknown key" + what + " (allowed: " + allowed + ")");
    }
  }

  const json& require(const json& j, const std::string& path, const char* key) const {
    if (!j.contains(key)) fail(child(path, key), "missing");
    return j.at(key);
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "must be a number (got " + std::string(j.type_name()) + ")");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite (got " + detail::formatNumber(v) + ")");
    if (std::abs(v) > kMaxSceneCoordinate)
      fail(path, "must be within +-" + detail::formatNumber(kMaxSceneCoordinate) + " (got " + detail::formatNumber(v) + ")");
    return v;
  }

  double positive(const json& j, const std::string& path) const {
    const double v = number(j, path);
    if (!(v > 0.0)) fail(path, "must be > 0 (got " + detail::formatNumber(v) + ")");
    return v;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const json& j, const std::string& path, bool positiveOnly = false) const {
    if (!j.is_array() || j.size() != static_cast<std::size_t>(N))
      fail(path, "must be an array of " + std::to_string(N) + " numbers (got " +
                     (j.is_array() ? "an array of " + std::to_string(j.size()) : std::string(j.type_name())) + ")");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      const std::string p = element(path, static_cast<std::size_t>(i));
      v[i] = positiveOnly ? positive(j[static_cast<std::size_t>(i)], p) : number(j[static_cast<std::size_t>(i)], p);
    }
    return v;
  }

  Cavity cavity(const json& j, const std::string& path) const {
    requireObject(j, path);
    allowKeys(j, path, {"center", "shell_radius", "conductor_radius", "danger_threshold"});
    Cavity c;
    c.center = vector<2>(require(j, path, "center"), child(path, "center"));
    c.shellRadius = positive(require(j, path, "shell_radius"), child(path, "shell_radius"));
    c.conductorRadius = positive(require(j, path, "conductor_radius"), child(path, "conductor_radius"));
    const std::string dp = child(path, "danger_threshold");
    c.dangerThreshold = number(require(j, path, "danger_threshold"), dp);
    if (c.dangerThreshold < 0.0) fail(dp, "must be >= 0 (got " + detail::formatNumber(c.dangerThreshold) + ")");
    try {
      validateCavity(c, path);
    } catch (const SceneError& e) {
      throw SceneError(source_ + ": " + e.what());
    }
    return c;
  }

  Eigen::Isometry3d pose(const json& j, const std::string& path) const {
    requireObject(j, path);
    allowKeys(j, path, {"xyz", "rpy"});
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
    if (j.contains("xyz")) xyz = vector<3>(j.at("xyz"), child(path, "xyz"));
    if (j.contains("rpy")) rpy = vector<3>(j.at("rpy"), child(path, "rpy"));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotationZYX(rpy.z(), rpy.y(), rpy.x());  // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    T.translation() = xyz;
    return T;
  }

  Obstacle obstacle(const json& j, std::size_t i) const {
    const std::string path = element("obstacles", i);
    requireObject(j, path);
    const json& t = require(j, path, "type");
    const std::string tp = child(path, "type");
    if (!t.is_string()) fail(tp, "must be a string (got " + std::string(t.type_name()) + ")");
    const std::string type = t.get<std::string>();
    Obstacle o;
    try {
      o.type = obstacleTypeFromName(type);
    } catch (const std::invalid_argument& e) {
      fail(tp, e.what());
    }
    const std::string forType = " for a " + type + " obstacle";
    switch (o.type) {
      case Obstacle::Type::Box:
        allowKeys(j, path, {"type", "name", "pose", "size"}, forType);
        o.size = vector<3>(require(j, path, "size"), child(path, "size"), true);
        break;
      case Obstacle::Type::Cylinder:
      case Obstacle::Type::Capsule:
        allowKeys(j, path, {"type", "name", "pose", "radius", "length"}, forType);
        o.radius = positive(require(j, path, "radius"), child(path, "radius"));
        o.length = positive(require(j, path, "length"), child(path, "length"));
        break;
      case Obstacle::Type::Sphere:
        allowKeys(j, path, {"type", "name", "pose", "radius"}, forType);
        o.radius = positive(require(j, path, "radius"), child(path, "radius"));
        break;
      case Obstacle::Type::Mesh:
        allowKeys(j, path, {"type", "name", "pose", "file", "scale"}, forType);
        if (j.contains("scale")) o.scale = positive(j.at("scale"), child(path, "scale"));
        o.meshFile = meshPath(require(j, path, "file"), child(path, "file"));
        try {
          o.mesh = loadMesh(o.meshFile, o.scale);
        } catch (const SceneError& e) {
          fail(child(path, "file"), e.what());
        }
        break;
    }
    o.name = defaultObstacleName(o.type, i);
    if (j.contains("name")) {
      const json& n = j.at("name");
      if (!n.is_string() || n.get<std::string>().empty())
        fail(child(path, "name"), "must be a non-empty string (got " + std::string(n.type_name()) + ")");
      o.name = n.get<std::string>();
    }
    if (j.contains("pose")) o.pose = pose(j.at("pose"), child(path, "pose"));
    return o;
  }

  /** \brief The absolute path of a mesh; only regular .stl/.obj files, so a scene cannot make
   *  the loader read a device or an arbitrary file. */
  std::string meshPath(const json& j, const std::string& path) const {
    if (!j.is_string() || j.get<std::string>().empty())
      fail(path, "must be a non-empty string (got " + std::string(j.type_name()) + ")");
    const std::string given = j.get<std::string>();
    // JSON's "\u0000" puts a NUL in the string: the OS would see only the part before it, so
    // "/etc/passwd\u0000.stl" passed the extension check but opened /etc/passwd.
    if (given.find('\0') != std::string::npos) fail(path, "must not contain a NUL character (\\u0000)");
    std::string ext = fs::path(given).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".stl" && ext != ".obj")
      fail(path, "unsupported mesh format '" + given + "' (expected a .stl or .obj file)");
    fs::path p(given);
    if (p.is_relative()) p = fs::path(baseDir_) / p;
    std::error_code ec;
    fs::path abs = fs::absolute(p, ec).lexically_normal();
    if (ec) abs = p;
    if (!fs::is_regular_file(abs, ec))
      fail(path, "mesh file '" + given + "' not found (looked for " + abs.string() + ")");
    return abs.string();
  }

  std::string source_;
  std::string baseDir_;
};

json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

const char* obstacleTypeName(Obstacle::Type type) {
  for (const auto& [t, name] : kObstacleTypes)
    if (t == type) return name;
  return "unknown";
}

Obstacle::Type obstacleTypeFromName(const std::string& name) {
  std::string allowed;
  for (const auto& [t, n] : kObstacleTypes) {
    if (name == n) return t;
    allowed += (allowed.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("unknown obstacle type '" + name + "' (allowed: " + allowed + ")");
}

std::string defaultObstacleName(Obstacle::Type type, std::size_t index) {
  return "obstacles[" + std::to_string(index) + "] (" + obstacleTypeName(type) + ")";
}

std::string obstacleDisplayName(const Obstacle& o, std::size_t index) {
  return o.name.empty() ? defaultObstacleName(o.type, index) : o.name;
}

Eigen::AlignedBox3d obstacleLocalBounds(const Obstacle& o, const Mesh* mesh) {
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  switch (o.type) {
    case Obstacle::Type::Box:
      half = 0.5 * o.size;
      break;
    case Obstacle::Type::Cylinder:
      half = Eigen::Vector3d(o.radius, o.radius, 0.5 * o.length);
      break;
    case Obstacle::Type::Capsule:
      half = Eigen::Vector3d(o.radius, o.radius, 0.5 * o.length + o.radius);
      break;
    case Obstacle::Type::Sphere:
      half = Eigen::Vector3d::Constant(o.radius);
      break;
    case Obstacle::Type::Mesh: {
      Eigen::AlignedBox3d box;
      if (mesh)
        for (const Eigen::Vector3d& v : mesh->vertices) box.extend(v);
      return box;
    }
  }
  return Eigen::AlignedBox3d(-half, half);
}

std::shared_ptr<const Mesh> loadMesh(const std::string& path, double scale) {
  if (!(scale >= kMinMeshScale && scale <= kMaxMeshScale))
    throw SceneError("mesh scale must be between " + detail::formatNumber(kMinMeshScale) + " and " +
                     detail::formatNumber(kMaxMeshScale) + " (got " + detail::formatNumber(scale) + ")");
  Assimp::Importer importer;
  // Points and lines carry no volume: drop them rather than fail on a mixed file.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* sc = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                aiProcess_SortByPType);
  if (!sc) throw SceneError("cannot read mesh '" + path + "': " + importer.GetErrorString());
  auto mesh = std::make_shared<Mesh>();
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* am = sc->mMeshes[m];
    const int offset = static_cast<int>(mesh->vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      const Eigen::Vector3d x = scale * Eigen::Vector3d(p.x, p.y, p.z);
      if (!x.allFinite()) throw SceneError("mesh '" + path + "' has a non-finite vertex");
      if (x.cwiseAbs().maxCoeff() > kMaxSceneCoordinate)
        throw SceneError("mesh '" + path + "' has a vertex farther than " + detail::formatNumber(kMaxSceneCoordinate) +
                         " mm from its origin after scaling (got " + detail::formatNumber(x.cwiseAbs().maxCoeff()) + ")");
      mesh->vertices.push_back(x);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh->triangles.push_back({offset + static_cast<int>(face.mIndices[0]),
                                 offset + static_cast<int>(face.mIndices[1]),
                                 offset + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh->triangles.empty()) throw SceneError("mesh '" + path + "' has no triangles");
  return mesh;
}

std::shared_ptr<const Mesh> validateObstacle(const Obstacle& o, std::size_t index) {
  const std::string where = "obstacle " + (o.name.empty() ? std::to_string(index) : "'" + o.name + "'") + ": ";
  if (!o.pose.matrix().allFinite()) throw std::invalid_argument(where + "pose is not finite");
  switch (o.type) {
    case Obstacle::Type::Box:
      for (int k = 0; k < 3; ++k) detail::requirePositive(o.size[k], where + "size");
      return nullptr;
    case Obstacle::Type::Cylinder:
    case Obstacle::Type::Capsule:
      detail::requirePositive(o.radius, where + "radius");
      detail::requirePositive(o.length, where + "length");
      return nullptr;
    case Obstacle::Type::Sphere:
      detail::requirePositive(o.radius, where + "radius");
      return nullptr;
    case Obstacle::Type::Mesh:
      break;
  }
  std::shared_ptr<const Mesh> mesh = o.mesh;
  if (!mesh) {
    if (o.meshFile.empty()) throw std::invalid_argument(where + "mesh obstacle without a mesh or a file");
    mesh = loadMesh(o.meshFile, o.scale);
  }
  if (mesh->triangles.empty()) throw std::invalid_argument(where + "mesh has no triangles");
  const auto nv = static_cast<int>(mesh->vertices.size());
  for (const auto& t : mesh->triangles)
    for (int v : t)
      if (v < 0 || v >= nv) throw std::invalid_argument(where + "mesh triangle index out of range");
  return mesh;
}

Scene parseScene(const std::string& jsonText, const std::string& baseDir, const std::string& sourceName) {
  if (jsonText.size() > kMaxSceneBytes)
    throw SceneError(sourceName + ": scene text is " + std::to_string(jsonText.size()) + " bytes, more than the " +
                     std::to_string(kMaxSceneBytes) + " allowed");
  if (nestingDepth(jsonText, kMaxSceneDepth) > kMaxSceneDepth)
    throw SceneError(sourceName + ": arrays and objects nested deeper than " + std::to_string(kMaxSceneDepth) +
                     " levels");
  json j;
  try {
    j = json::parse(jsonText);
  } catch (const json::exception& e) {
    PathTracker tracker;
    json::sax_parse(jsonText, &tracker);
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at ...": keep the part a user can act on.
    const auto close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    if (e.id == 406) what += " (not a finite number)";
    throw SceneError(sourceName + ": " + clip(shown(tracker.path())) + ": invalid JSON: " + clip(what));
  }
  try {
    return Reader(sourceName, baseDir).scene(j);
  } catch (const json::exception& e) {
    // Not expected (every access is type-checked first); still a SceneError, never a crash.
    throw SceneError(sourceName + ": " + e.what());
  }
}

Scene loadScene(const std::string& path) {
  if (path.empty()) throw SceneError("scene file: empty path");
  if (path == "-") throw SceneError("-: reading a scene from standard input is not supported; give a file path");
  std::string text;
  try {
    text = detail::readRegularFile(path, kMaxSceneBytes, "scene file");
  } catch (const std::runtime_error& e) {
    throw SceneError(e.what());
  }
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  return parseScene(text, dir.string(), path);
}

std::string sceneToJson(const Scene& scene) {
  json j = json::object();
  if (scene.cavity) {
    const Cavity& c = *scene.cavity;
    j["cavity"] = {{"center", vec(c.center)},
                   {"shell_radius", c.shellRadius},
                   {"conductor_radius", c.conductorRadius},
                   {"danger_threshold", c.dangerThreshold}};
  }
  if (!scene.obstacles.empty()) {
    json a = json::array();
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
      const Obstacle& o = scene.obstacles[i];
      json e = {{"type", obstacleTypeName(o.type)}};
      if (o.name != defaultObstacleName(o.type, i)) e["name"] = o.name;
      switch (o.type) {
        case Obstacle::Type::Box: e["size"] = vec(o.size); break;
        case Obstacle::Type::Cylinder:
        case Obstacle::Type::Capsule:
          e["radius"] = o.radius;
          e["length"] = o.length;
          break;
        case Obstacle::Type::Sphere: e["radius"] = o.radius; break;
        case Obstacle::Type::Mesh:
          e["file"] = o.meshFile;
          e["scale"] = o.scale;
          break;
      }
      const Eigen::Vector3d ypr = eulerZYX(o.pose.linear());
      e["pose"] = {{"xyz", vec(o.pose.translation())}, {"rpy", vec(Eigen::Vector3d(ypr.z(), ypr.y(), ypr.x()))}};
      a.push_back(e);
    }
    j["obstacles"] = a;
  }
  return j.dump(2) + "\n";
}

void validateCavity(const Cavity& c, const std::string& prefix) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw SceneError(prefix + "." + field + ": " + what);
  };
  if (!c.center.allFinite()) fail("center", "not finite");
  if (!std::isfinite(c.shellRadius) || !(c.shellRadius > 0.0)) fail("shell_radius", "must be > 0 and finite");
  if (!std::isfinite(c.conductorRadius) || !(c.conductorRadius > 0.0))
    fail("conductor_radius", "must be > 0 and finite");
  if (!std::isfinite(c.dangerThreshold) || c.dangerThreshold < 0.0)
    fail("danger_threshold", "must be >= 0 and finite");
  if (c.conductorRadius + 2.0 * c.dangerThreshold >= c.shellRadius)
    fail("conductor_radius", "the conductor plus twice the danger threshold must fit inside the shell (got " +
                                 detail::formatNumber(c.conductorRadius) + " + 2 * " + detail::formatNumber(c.dangerThreshold) +
                                 " >= " + detail::formatNumber(c.shellRadius) + ")");
}

}  // namespace ccplan
