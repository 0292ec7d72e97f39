// Scene files: the shipped scenes, round trips, every class of bad file with
// the JSON path in the message, mesh loading (STL ASCII and binary, OBJ) and relative paths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ccplan/collision/scene.hpp"
#include "support/test_util.hpp"

using namespace ccplan;
namespace fs = std::filesystem;

namespace {

/** A fresh directory per test (CTest may run tests in parallel). */
fs::path testDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(CCPLAN_BINARY_DIR) / "test_scene_tmp" / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A unit tetrahedron: 4 vertices, 4 triangles.
const double kTet[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const int kTetFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

std::string asciiStl() {
  std::string s = "solid tet\n";
  for (const auto& f : kTetFaces) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int v : f)
      s += "   vertex " + std::to_string(kTet[v][0]) + " " + std::to_string(kTet[v][1]) + " " +
           std::to_string(kTet[v][2]) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid tet\n";
}

std::string binaryStl() {
  std::string s(80, '\0');
  s.replace(0, 9, "ccplan-bn");  // must not start with "solid"
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& f : kTetFaces) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = static_cast<float>(kTet[f[k]][c]);
    s.append(reinterpret_cast<const char*>(rec), sizeof rec);
    s.append(2, '\0');
  }
  return s;
}

std::string obj() {
  std::string s = "# tetrahedron\n";
  for (const auto& v : kTet)
    s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (const auto& f : kTetFaces)
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  return s;
}

/** Parses text expected to fail; returns the message. */
std::string errorOf(const std::string& text, const std::string& baseDir = ".") {
  try {
    parseScene(text, baseDir, "test.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no SceneError for: " << text;
  return {};
}

/** The message names the file and the JSON path, then what is wrong. */
#define EXPECT_SCENE_ERROR(text, path, what)                               \
  do {                                                                     \
    const std::string msg_ = errorOf(text);                                \
    EXPECT_EQ(msg_.rfind(std::string("test.json: ") + (path) + ": ", 0), 0u) << msg_; \
    EXPECT_NE(msg_.find(what), std::string::npos) << msg_;                 \
  } while (0)

const std::string kCavity =
    R"("cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10})";

void expectSameScene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.cavity.has_value(), b.cavity.has_value());
  if (a.cavity) {
    EXPECT_EQ(a.cavity->center, b.cavity->center);
    EXPECT_EQ(a.cavity->shellRadius, b.cavity->shellRadius);
    EXPECT_EQ(a.cavity->conductorRadius, b.cavity->conductorRadius);
    EXPECT_EQ(a.cavity->dangerThreshold, b.cavity->dangerThreshold);
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    const Obstacle &x = a.obstacles[i], &y = b.obstacles[i];
    EXPECT_EQ(x.type, y.type) << i;
    EXPECT_EQ(x.name, y.name) << i;
    EXPECT_EQ(x.size, y.size) << i;
    EXPECT_EQ(x.radius, y.radius) << i;
    EXPECT_EQ(x.length, y.length) << i;
    EXPECT_EQ(x.meshFile, y.meshFile) << i;
    EXPECT_EQ(x.scale, y.scale) << i;
    EXPECT_TRUE(x.pose.isApprox(y.pose, 1e-12)) << i << "\n" << x.pose.matrix() << "\n" << y.pose.matrix();
    EXPECT_EQ(x.mesh == nullptr, y.mesh == nullptr) << i;
    if (x.mesh && y.mesh) {
      EXPECT_EQ(x.mesh->triangles.size(), y.mesh->triangles.size()) << i;
    }
  }
}

}  // namespace

TEST(SceneFile, DefaultFileEqualsDefaultScene) {
  const Scene s = loadScene(test::sourcePath("scenes/gis550.json"));
  expectSameScene(s, Scene::defaultScene());
  EXPECT_EQ(s.source, test::sourcePath("scenes/gis550.json"));
}

TEST(SceneFile, InsulatorSceneHasEveryKindOfObstacle) {
  const Scene s = loadScene(test::sourcePath("scenes/gis550_insulators.json"));
  ASSERT_TRUE(s.cavity);
  ASSERT_EQ(s.obstacles.size(), 5u);
  EXPECT_EQ(s.obstacles[0].name, "basin_insulator");
  EXPECT_EQ(s.obstacles[0].type, Obstacle::Type::Mesh);
  EXPECT_EQ(s.obstacles[2].type, Obstacle::Type::Mesh);
  for (const Obstacle& o : s.obstacles) {
    if (o.type != Obstacle::Type::Mesh) continue;
    ASSERT_TRUE(o.mesh) << o.name;
    EXPECT_GT(o.mesh->triangles.size(), 100u) << o.name;
    EXPECT_TRUE(fs::path(o.meshFile).is_absolute()) << o.meshFile;
    EXPECT_TRUE(fs::exists(o.meshFile)) << o.meshFile;
  }
  // The post (binary STL, z from 0 to 300 mm) is stood 20 mm below the base plane.
  const Mesh& post = *s.obstacles[2].mesh;
  double zMax = -1e9;
  for (const auto& v : post.vertices) zMax = std::max(zMax, v.z());
  EXPECT_NEAR(zMax, 300.0, 1e-3);
}

TEST(SceneFile, RoundTripsThroughJson) {
  const fs::path d = testDir();
  writeFile(d / "tet.obj", obj());
  const std::string text = "{" + kCavity + R"(, "obstacles": [
      {"type": "box", "size": [40, 30, 20], "pose": {"xyz": [1, 2, 3], "rpy": [0.1, -0.2, 0.3]}},
      {"type": "cylinder", "radius": 10, "length": 100, "name": "post", "pose": {"rpy": [1.5707963267948966, 0, 0]}},
      {"type": "sphere", "radius": 15, "pose": {"xyz": [-50, 60, 70]}},
      {"type": "capsule", "radius": 5, "length": 60},
      {"type": "mesh", "file": "tet.obj", "scale": 25.0, "pose": {"xyz": [0, 0, 100], "rpy": [0, 0, 2.5]}}]})";
  const Scene a = parseScene(text, d.string(), "a.json");
  const Scene b = parseScene(sceneToJson(a), "/nonexistent", "b.json");  // mesh paths are absolute now
  expectSameScene(a, b);
  EXPECT_EQ(a.obstacles[0].name, "obstacles[0] (box)");
  EXPECT_EQ(a.obstacles[1].name, "post");
  EXPECT_TRUE(a.obstacles[3].pose.isApprox(Eigen::Isometry3d::Identity()));
  // rpy is URDF's: R = Rz(y) Ry(p) Rx(r).
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_TRUE(a.obstacles[0].pose.linear().isApprox(R, 1e-12));
  EXPECT_EQ(a.obstacles[0].pose.translation(), Eigen::Vector3d(1, 2, 3));
  // The shipped scenes round-trip too.
  for (const char* f : {"scenes/gis550.json", "scenes/gis550_insulators.json"}) {
    const Scene s = loadScene(test::sourcePath(f));
    expectSameScene(s, parseScene(sceneToJson(s)));
  }
  // Both top-level keys are optional: an empty object is empty space.
  const Scene e = parseScene("{}");
  EXPECT_FALSE(e.cavity);
  EXPECT_TRUE(e.obstacles.empty());
}

TEST(SceneFile, UnknownKeysAndTypesNameTheirPath) {
  EXPECT_SCENE_ERROR("{" + kCavity + R"(, "obstacle": []})", "obstacle", "unknown key (allowed: cavity, obstacles)");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": 250, "conductor_radius": 50,
                        "danger_threshold": 10, "radius": 3}})",
                     "cavity.radius", "unknown key");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 2, "size": [1, 1, 1]}]})",
                     "obstacles[1].size", "unknown key for a sphere obstacle");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, 1, 1], "pose": {"xyz": [0, 0, 0], "quat": [1, 0, 0, 0]}}]})",
                     "obstacles[0].pose.quat", "unknown key (allowed: xyz, rpy)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "cone", "radius": 1}]})", "obstacles[0].type",
                     "unknown obstacle type 'cone'");
}

TEST(SceneFile, WrongJsonTypesNameTheirPath) {
  EXPECT_SCENE_ERROR("[1, 2]", "(top level)", "must be an object (got array)");
  EXPECT_SCENE_ERROR(R"({"cavity": [1, 2]})", "cavity", "must be an object (got array)");
  EXPECT_SCENE_ERROR(R"({"obstacles": {"type": "box"}})", "obstacles", "must be an array (got object)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [7]})", "obstacles[0]", "must be an object (got number)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": "10"}]})", "obstacles[0].radius",
                     "must be a number (got string)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": 3}]})", "obstacles[0].type", "must be a string (got number)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, 2]}]})", "obstacles[0].size",
                     "must be an array of 3 numbers (got an array of 2)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, true, 2]}]})", "obstacles[0].size[1]",
                     "must be a number (got boolean)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": 1, "pose": {"xyz": "origin"}}]})",
                     "obstacles[0].pose.xyz", "must be an array of 3 numbers (got string)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": 1, "name": 5}]})", "obstacles[0].name",
                     "must be a non-empty string");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "mesh", "file": 5}]})", "obstacles[0].file",
                     "must be a non-empty string");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, null], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10}})",
                     "cavity.center[1]", "must be a number (got null)");
}

TEST(SceneFile, MissingKeysNameTheirPath) {
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"radius": 1}]})", "obstacles[0].type", "missing");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "cylinder", "radius": 1}]})", "obstacles[0].length", "missing");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": 250, "conductor_radius": 50}})",
                     "cavity.danger_threshold", "missing");
}

TEST(SceneFile, NonPositiveSizesNameTheirPath) {
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 2},
                         {"type": "sphere", "radius": -1}]})",
                     "obstacles[2].radius", "must be > 0 (got -1)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, 2, 0]}]})", "obstacles[0].size[2]",
                     "must be > 0 (got 0)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "capsule", "radius": 1, "length": -0.5}]})",
                     "obstacles[0].length", "must be > 0 (got -0.5)");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "mesh", "file": "a.stl", "scale": 0}]})", "obstacles[0].scale",
                     "must be > 0 (got 0)");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": -250, "conductor_radius": 50, "danger_threshold": 10}})",
                     "cavity.shell_radius", "must be > 0 (got -250)");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": -1}})",
                     "cavity.danger_threshold", "must be >= 0 (got -1)");
}

TEST(SceneFile, NonFiniteNumbersNameTheirPath) {
  // JSON has no NaN or infinity literal; a number too large for a double is the one way in.
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": 1e999}]})", "obstacles[0].radius",
                     "not a finite number");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, 1, 1], "pose": {"xyz": [0, -1e400, 0]}}]})",
                     "obstacles[0].pose.xyz[1]", "not a finite number");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "sphere", "radius": NaN}]})", "obstacles[0].radius", "invalid JSON");
}

TEST(SceneFile, ConductorMustBeInsideTheShell) {
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": 100, "conductor_radius": 120, "danger_threshold": 0}})",
                     "cavity.conductor_radius", "must fit inside the shell (got 120 + 2 * 0 >= 100)");
  EXPECT_SCENE_ERROR(R"({"cavity": {"center": [0, 0], "shell_radius": 100, "conductor_radius": 60, "danger_threshold": 20}})",
                     "cavity.conductor_radius", "must fit inside the shell");
}

TEST(SceneFile, SyntaxErrorsNameWhereTheParserStopped) {
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box", "size": [1, 1, 1]},)", "obstacles[1]", "invalid JSON: parse error");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "box",]})", "obstacles[0]", "invalid JSON: parse error at line 1");
  EXPECT_SCENE_ERROR("", "(top level)", "invalid JSON");
  EXPECT_SCENE_ERROR("{\"cavity\": }", "cavity", "invalid JSON");
}

TEST(SceneFile, MissingFilesNameTheirPath) {
  const fs::path d = testDir();
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "mesh", "file": "nope.stl"}]})", "obstacles[0].file",
                     "mesh file 'nope.stl' not found");
  EXPECT_SCENE_ERROR(R"({"obstacles": [{"type": "mesh", "file": "part.ply"}]})", "obstacles[0].file",
                     "unsupported mesh format");
  writeFile(d / "junk.stl", "this is not an STL file at all, just text\n");
  const std::string msg = errorOf(R"({"obstacles": [{"type": "mesh", "file": "junk.stl"}]})", d.string());
  EXPECT_EQ(msg.rfind("test.json: obstacles[0].file: ", 0), 0u) << msg;
  // A missing scene file and an error inside a file both start with the path as given.
  try {
    loadScene((d / "missing.json").string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((d / "missing.json").string() + ": cannot open", 0), 0u) << e.what();
  }
  writeFile(d / "gis.json", R"({"obstacles": [{"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 1},
                                 {"type": "sphere", "radius": -1}]})");
  try {
    loadScene((d / "gis.json").string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "gis.json").string() + ": obstacles[2].radius: must be > 0 (got -1)");
  }
}

/** Found while writing fuzz_scene (which now checks for it): "\u0000" in a mesh path cut it short
 *  for the OS, so the .stl/.obj check passed while the loader opened whatever came before the NUL
 *  (tests/fuzz/corpus/bad_nul_path.json). */
TEST(SceneFile, MeshPathsWithANulAreRejected) {
  const fs::path d = testDir();
  writeFile(d / "meshes" / "tet.stl", binaryStl());
  writeFile(d / "notamesh", "any file\n");
  for (const std::string file : {"notamesh\\u0000.stl", "meshes/tet.stl\\u0000.obj", "\\u0000.stl"}) {
    const std::string msg = errorOf(R"({"obstacles": [{"type": "mesh", "file": ")" + file + R"("}]})", d.string());
    EXPECT_EQ(msg, "test.json: obstacles[0].file: must not contain a NUL character (\\u0000)") << file;
  }
}

TEST(SceneMesh, LoadsAsciiStlBinaryStlAndObj) {
  const fs::path d = testDir();
  writeFile(d / "ascii.stl", asciiStl());
  writeFile(d / "binary.stl", binaryStl());
  writeFile(d / "tet.obj", obj());
  for (const char* f : {"ascii.stl", "binary.stl", "tet.obj"}) {
    const auto m = loadMesh((d / f).string(), 10.0);
    ASSERT_EQ(m->triangles.size(), 4u) << f;
    Eigen::Vector3d lo = m->vertices.front(), hi = lo;
    for (const auto& v : m->vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    EXPECT_TRUE(lo.isZero(1e-5)) << f << ": " << lo.transpose();
    EXPECT_TRUE(hi.isApprox(Eigen::Vector3d(10, 10, 10), 1e-5)) << f << ": " << hi.transpose();  // scale applied
    for (const auto& t : m->triangles)
      for (int i : t) {
        EXPECT_GE(i, 0);
        EXPECT_LT(i, static_cast<int>(m->vertices.size()));
      }
  }
  EXPECT_THROW(loadMesh((d / "tet.obj").string(), 0.0), SceneError);
  EXPECT_THROW(loadMesh((d / "absent.obj").string()), SceneError);
}

TEST(SceneMesh, RelativePathsAreRelativeToTheSceneFile) {
  const fs::path d = testDir();
  writeFile(d / "scenes" / "meshes" / "tet.stl", binaryStl());
  writeFile(d / "scenes" / "s.json", R"({"obstacles": [{"type": "mesh", "file": "meshes/tet.stl"}]})");
  // Loaded from another working directory: the path is resolved against the file's folder.
  const Scene s = loadScene((d / "scenes" / "s.json").string());
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(fs::path(s.obstacles[0].meshFile), (d / "scenes" / "meshes" / "tet.stl").lexically_normal());
  EXPECT_EQ(s.obstacles[0].mesh->triangles.size(), 4u);
  // parseScene resolves against baseDir; an absolute path ignores it.
  const std::string abs = (d / "scenes" / "meshes" / "tet.stl").string();
  EXPECT_NO_THROW(parseScene(R"({"obstacles": [{"type": "mesh", "file": ")" + abs + R"("}]})", "/nonexistent"));
  EXPECT_THROW(parseScene(R"({"obstacles": [{"type": "mesh", "file": "meshes/tet.stl"}]})", d.string()), SceneError);
}

/** The fuzzer's seed corpus and the shipped scenes through the parser in the normal (gcc)
 *  build: each input either parses or throws SceneError, never anything else. */
TEST(SceneFuzzCorpus, EveryInputParsesOrThrowsSceneError) {
  std::vector<fs::path> files;
  for (const char* dir : {"tests/fuzz/corpus", "scenes"})
    for (const auto& e : fs::directory_iterator(test::sourcePath(dir)))
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  ASSERT_GE(files.size(), 10u);
  int parsed = 0, rejected = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      parseScene(text, test::sourcePath("scenes"), f.filename().string());
      ++parsed;
    } catch (const SceneError& e) {
      ++rejected;
      EXPECT_EQ(std::string(e.what()).rfind(f.filename().string() + ": ", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": not a SceneError: " << e.what();
    }
  }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(rejected, 0);
}
