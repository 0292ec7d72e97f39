// The HTML view (viz/view.hpp): obstacle surfaces against their analytic shapes, and the view's data
// against the kinematics and the checker it was built from.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ccplan/collision/fcl_checker.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/viz/view.hpp"
#include "support/test_util.hpp"

using namespace ccplan;
using ccplan::test::sourcePath;

namespace {

Eigen::Isometry3d somePose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotationZYX(0.3, -0.5, 1.1);
  T.translation() = Eigen::Vector3d(-40.0, 25.0, 120.0);
  return T;
}

// Enclosed volume by the divergence theorem (consistently oriented, closed surface).
double volume(const SurfaceMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<std::size_t>(t[0])].dot(
             m.vertices[static_cast<std::size_t>(t[1])].cross(m.vertices[static_cast<std::size_t>(t[2])])) / 6.0;
  return std::abs(v);
}

nlohmann::json viewData(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"ccplan-data\">";
  const std::size_t a = html.find(open) + open.size(), b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a, b - a));
}

}  // namespace

TEST(ObstacleSurface, SphereVerticesLieOnItsRadiusAndEncloseItsVolume) {
  Obstacle o;
  o.type = Obstacle::Type::Sphere;
  o.radius = 12.0;
  o.pose = somePose();
  const SurfaceMesh m = obstacleSurface(o, 64);
  for (const Eigen::Vector3d& v : m.vertices) EXPECT_NEAR((v - o.pose.translation()).norm(), 12.0, 1e-9);
  EXPECT_NEAR(volume(m), 4.0 / 3.0 * M_PI * std::pow(12.0, 3), 0.02 * 4.0 / 3.0 * M_PI * std::pow(12.0, 3));
}

TEST(ObstacleSurface, CylinderAndCapsuleRunAlongTheirLocalZAxis) {
  for (const auto type : {Obstacle::Type::Cylinder, Obstacle::Type::Capsule}) {
    Obstacle o;
    o.type = type;
    o.radius = 8.0;
    o.length = 60.0;
    o.pose = somePose();
    const SurfaceMesh m = obstacleSurface(o, 64);
    const Eigen::Vector3d axis = o.pose.linear().col(2), c = o.pose.translation();
    for (const Eigen::Vector3d& v : m.vertices) {
      const double along = (v - c).dot(axis), off = ((v - c) - along * axis).norm();
      if (type == Obstacle::Type::Cylinder) {
        EXPECT_LE(std::abs(along), 30.0 + 1e-9);
        EXPECT_LE(off, 8.0 + 1e-9);
      } else {  // every vertex at distance r from the axis segment
        const double clamped = std::max(-30.0, std::min(30.0, along));
        EXPECT_NEAR((v - (c + clamped * axis)).norm(), 8.0, 1e-9);
      }
    }
    const double exact = M_PI * 64.0 * 60.0 + (type == Obstacle::Type::Capsule ? 4.0 / 3.0 * M_PI * 512.0 : 0.0);
    EXPECT_NEAR(volume(m), exact, 0.02 * exact) << obstacleTypeName(type);
  }
}

TEST(ObstacleSurface, BoxCornersAndMeshVerticesArePosed) {
  Obstacle box;
  box.type = Obstacle::Type::Box;
  box.size = Eigen::Vector3d(30.0, 40.0, 50.0);
  box.pose = somePose();
  const SurfaceMesh m = obstacleSurface(box);
  ASSERT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 12u);
  for (const Eigen::Vector3d& v : m.vertices) {
    const Eigen::Vector3d local = box.pose.inverse() * v;
    EXPECT_NEAR(std::abs(local.x()), 15.0, 1e-9);
    EXPECT_NEAR(std::abs(local.y()), 20.0, 1e-9);
    EXPECT_NEAR(std::abs(local.z()), 25.0, 1e-9);
  }
  const Scene scene = loadScene(sourcePath("scenes/gis550_insulators.json"));
  for (const Obstacle& o : scene.obstacles) {
    if (o.type != Obstacle::Type::Mesh) continue;
    const SurfaceMesh s = obstacleSurface(o);
    ASSERT_EQ(s.vertices.size(), o.mesh->vertices.size());
    EXPECT_EQ(s.triangles, o.mesh->triangles);
    for (std::size_t i = 0; i < s.vertices.size(); i += 17)
      EXPECT_LT((s.vertices[i] - o.pose * o.mesh->vertices[i]).norm(), 1e-9);
  }
}

TEST(ViewHtml, FramesFollowTheTrajectoryAndCarryTheCheckersClearance) {
  const Scene scene = loadScene(sourcePath("scenes/gis550_insulators.json"));
  const Robot robot = Robot::prototype();
  const auto checker = std::make_shared<FclChecker>(BodyModel(robot), scene);
  std::vector<Eigen::VectorXd> path{Eigen::Vector4d(1.57, 2.36, 1.10, 3.93), Eigen::Vector4d(1.40, 2.20, 1.00, 3.80)};
  const Trajectory traj(robot, path);
  ViewOptions options;
  options.maxFrames = 7;
  options.title = "a </script> title";  // must not end the data element
  const std::string js = "/* stand-in for plotly.js */";
  const std::string html = viewHtml(scene, path, traj, js, checker.get(), options);
  EXPECT_NE(html.find(js), std::string::npos);
  const nlohmann::json d = viewData(html);
  EXPECT_EQ(d["title"], "a </script> title");
  ASSERT_EQ(d["frames"].size(), 7u);
  for (const auto& [k, q] : {std::pair<int, Eigen::VectorXd>{0, path.front()}, {6, path.back()}}) {
    const nlohmann::json& f = d["frames"][static_cast<std::size_t>(k)];
    const Eigen::Vector3d tool = toolPose(robot, q).translation();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f["tool"][static_cast<std::size_t>(c)].get<double>(), tool[c], 0.006);
    // The body tube: every vertex at the body radius from the backbone (sampled every 0.25 mm).
    const BackboneGrid grid(robot, 0.25);
    Eigen::Matrix3Xd bb(3, static_cast<Eigen::Index>(grid.numPoints()));
    grid.compute(q, bb);
    for (std::size_t v = 0; v < f["tube"]["x"].size(); v += 7) {
      const Eigen::Vector3d p(f["tube"]["x"][v].get<double>(), f["tube"]["y"][v].get<double>(),
                              f["tube"]["z"][v].get<double>());
      EXPECT_NEAR((bb.colwise() - p).colwise().norm().minCoeff(), robot.bodyRadius(), 0.1);
    }
    EXPECT_NEAR(f["clearance"].get<double>(), checker->clearance(q), 0.006);
  }
  EXPECT_NEAR(d["frames"][6]["t"].get<double>(), traj.duration(), 1e-4);
  std::size_t obstacles = 0;
  for (const auto& m : d["meshes"]) obstacles += m["color"] == "#c9a227";
  EXPECT_EQ(obstacles, scene.obstacles.size());
  EXPECT_EQ(d["plots"]["cables"]["values"].size(), robot.numCables());
}

TEST(ViewHtml, BadInputIsRefusedWithAMessage) {
  const Robot robot = Robot::prototype();
  std::vector<Eigen::VectorXd> path{Eigen::Vector4d(1.57, 2.36, 1.10, 3.93), Eigen::Vector4d(1.40, 2.20, 1.00, 3.80)};
  const Trajectory traj(robot, path);
  const Scene scene = Scene::defaultScene();
  EXPECT_THROW(viewHtml(scene, path, traj, ""), std::invalid_argument);
  EXPECT_THROW(viewHtml(scene, {}, traj, "js"), std::invalid_argument);
  EXPECT_THROW(viewHtml(scene, {Eigen::Vector2d(1.0, 2.0)}, traj, "js"), std::invalid_argument);
  EXPECT_THROW(writeViewHtml("/nonexistent-dir/view.html", scene, path, traj, "js"), std::runtime_error);
}
