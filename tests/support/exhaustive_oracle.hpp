#pragma once
// The brute-force reference of FclChecker's queries: every body sphere against every object
// of the same model (the conductor cylinder, each box of the shell ring, each obstacle) with
// FCL's pair queries, without the sector shortcut, the broadphase tree, sphere groups or any
// pruning. It lives with the tests because only they need an answer computed the slow way.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fcl/fcl.h>

#include "ccplan/collision/fcl_checker.hpp"

namespace ccplan::test {

class ExhaustiveOracle {
 public:
  /** The model FclChecker(body, scene, options) builds; the ring's boxes reach past anything
   *  the robot can touch, so their outer extent does not change an answer for a centre
   *  inside the shell. */
  ExhaustiveOracle(const BodyModel& body, const Scene& scene, FclOptions options = {}) : body_(body) {
    const double dThr = scene.cavity ? scene.cavity->dangerThreshold : 0.0;
    rho_ = body_.sphereRadius() + dThr;
    const double margin = 10.0;
    const double reach = body_.robot().totalLength() + rho_ + margin;
    if (scene.cavity) {
      const Cavity& c = *scene.cavity;
      const Eigen::Vector3d axis(c.center.x(), c.center.y(), 0.0);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = axis;
      add(std::make_shared<fcl::Cylinderd>(c.conductorRadius, 2.0 * reach), T, "conductor", nullptr);
      // Box k's inner face is edge k of the M-gon inscribed in the shell circle (apothem a).
      const int m = options.shellSides;
      const double half = kPi / m, a = c.shellRadius * std::cos(half);
      const double thickness = c.center.norm() + reach - a + margin;
      const double width = 2.0 * (a + thickness) * std::tan(half) + 2.0 * margin;
      const auto box = std::make_shared<fcl::Boxd>(thickness, width, 2.0 * reach);
      for (int k = 0; k < m; ++k) {
        const double angle = 2.0 * half * k;
        T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        T.translation() = axis + (a + 0.5 * thickness) * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
        add(box, T, "shell", nullptr);
      }
    }
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
      const Obstacle& o = scene.obstacles[i];
      const std::shared_ptr<const Mesh> mesh = validateObstacle(o, i);
      add(geometry(o, mesh.get()), o.pose, obstacleDisplayName(o, i), mesh);
    }
  }

  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    if (!body_.robot().inBounds(q)) return false;
    fcl::CollisionObjectd probe(std::make_shared<fcl::Sphered>(rho_));
    const Eigen::Matrix3Xd centres = sphereCentres(q);
    for (Eigen::Index i = 0; i < centres.cols(); ++i) {
      probe.setTranslation(centres.col(i));
      for (const Object& o : objects_) {
        fcl::CollisionResultd result;
        if (fcl::collide(&probe, o.object.get(), fcl::CollisionRequestd(), result) > 0) return false;
      }
    }
    return true;
  }

  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const { return closest(q).clearance; }

  /** The smallest signed distance over every (sphere, object) pair; spheres from the tool to
   *  the base, the first pair attaining it named, as FclChecker names ties. */
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    Contact c;
    if (!body_.robot().inBounds(q)) {
      c.clearance = -std::numeric_limits<double>::infinity();
      c.obstacle = "joint limits";
      return c;
    }
    fcl::CollisionObjectd probe(std::make_shared<fcl::Sphered>(rho_));
    const Eigen::Matrix3Xd centres = sphereCentres(q);
    for (Eigen::Index i = centres.cols() - 1; i >= 0; --i) {
      probe.setTranslation(centres.col(i));
      for (const Object& o : objects_) {
        const double d = o.mesh ? meshDistance(centres.col(i), o) : primitiveDistance(probe, o);
        if (d < c.clearance) {
          c.clearance = d;
          c.sphere = static_cast<int>(i);
          c.obstacle = o.name;
        }
      }
    }
    if (c.sphere >= 0) c.arcLength = body_.grid().arcLengths()[static_cast<std::size_t>(c.sphere)];
    return c;
  }

 private:
  struct Object {
    std::unique_ptr<fcl::CollisionObjectd> object;
    std::string name;
    std::shared_ptr<const Mesh> mesh;  // null for a primitive
    Eigen::Isometry3d toLocal;
  };

  static std::shared_ptr<fcl::CollisionGeometryd> geometry(const Obstacle& o, const Mesh* mesh) {
    switch (o.type) {
      case Obstacle::Type::Box: return std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
      case Obstacle::Type::Cylinder: return std::make_shared<fcl::Cylinderd>(o.radius, o.length);
      case Obstacle::Type::Sphere: return std::make_shared<fcl::Sphered>(o.radius);
      case Obstacle::Type::Capsule: return std::make_shared<fcl::Capsuled>(o.radius, o.length);
      case Obstacle::Type::Mesh: break;
    }
    std::vector<fcl::Triangle> tris;
    for (const auto& t : mesh->triangles)
      tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]), static_cast<std::size_t>(t[2]));
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    model->beginModel(static_cast<int>(tris.size()), static_cast<int>(mesh->vertices.size()));
    model->addSubModel(mesh->vertices, tris);
    model->endModel();
    return model;
  }

  void add(std::shared_ptr<fcl::CollisionGeometryd> g, const Eigen::Isometry3d& pose, const std::string& name,
           std::shared_ptr<const Mesh> mesh) {
    objects_.push_back({std::make_unique<fcl::CollisionObjectd>(std::move(g), pose), name, std::move(mesh),
                        pose.inverse()});
  }

  Eigen::Matrix3Xd sphereCentres(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    Eigen::Matrix3Xd centres(3, static_cast<Eigen::Index>(body_.numSpheres()));
    body_.centres(q, centres);
    return centres;
  }

  /** FCL's distance while apart; once they overlap (FCL reports about 0 or -1), minus the
   *  deepest contact of a collision query, a hair below 0 at least, or 0 without a contact. */
  static double primitiveDistance(const fcl::CollisionObjectd& probe, const Object& o) {
    fcl::DistanceResultd distance;
    fcl::distance(&probe, o.object.get(), fcl::DistanceRequestd(), distance);
    if (distance.min_distance >= 1e-9) return distance.min_distance;
    fcl::CollisionResultd result;
    if (fcl::collide(&probe, o.object.get(), fcl::CollisionRequestd(1000, true), result) == 0) return 0.0;
    double depth = 0.0;
    for (std::size_t k = 0; k < result.numContacts(); ++k) depth = std::max(depth, result.getContact(k).penetration_depth);
    return -std::max(depth, 1e-12);
  }

  /** A mesh is a surface: the centre's distance to its nearest triangle, by FCL's exact
   *  point-triangle distance over every triangle, minus the radius. */
  double meshDistance(const Eigen::Vector3d& centre, const Object& o) const {
    const fcl::Sphered point(0.0);
    fcl::Transform3d local = fcl::Transform3d::Identity();
    local.translation() = o.toLocal * centre;
    const std::vector<Eigen::Vector3d>& v = o.mesh->vertices;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : o.mesh->triangles) {
      double d = 0.0;
      fcl::detail::sphereTriangleDistance<double>(point, local, v[static_cast<std::size_t>(t[0])],
                                                  v[static_cast<std::size_t>(t[1])], v[static_cast<std::size_t>(t[2])], &d);
      nearest = std::min(nearest, std::max(d, 0.0));  // -1: the centre is on the triangle
    }
    return nearest - rho_;
  }

  BodyModel body_;
  double rho_ = 0.0;  // sphere radius inflated by the danger threshold
  std::vector<Object> objects_;
};

}  // namespace ccplan::test
