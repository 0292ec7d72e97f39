// FclChecker: the body's spheres against FCL geometry (fcl_checker.hpp documents the model).
#include "ccplan/fcl_checker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fcl/fcl.h>

namespace ccplan {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/** \brief Extra reach of the cavity geometry past anything a sphere can touch, mm. */
constexpr double kReachMargin = 10.0;
/** \brief Pruning floor of the distance traversal: an AABB-overlapping object (AABB distance 0)
 *  must still be visited when the best distance so far is negative (a deeper penetration). */
constexpr double kPruneFloor = 1e-9;
/** \brief Largest FclOptions::sphereGroup. */
constexpr std::size_t kMaxGroup = 16;
/** \brief Sphere centres of one clearance query live on the stack up to this many. */
constexpr Eigen::Index kMaxStackSpheres = 256;

/** \brief Boolean query of one scene object against the query sphere; stops the traversal at
 *  the first hit. */
struct CollideData {
  bool hit = false;
};

bool collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* data = static_cast<CollideData*>(cdata);
  const fcl::CollisionRequestd request;  // one contact, no contact data: a yes/no answer
  fcl::CollisionResultd result;
  if (fcl::collide(o1, o2, request, result) > 0) data->hit = true;
  return data->hit;
}

/** \brief Minimum signed distance over every sphere of one configuration. */
struct DistanceData {
  const fcl::CollisionObjectd* query = nullptr;
  double best = kInf;
  std::intptr_t object = -1;
};

/** \brief Minus the penetration depth of two overlapping objects: the deepest contact of a
 *  collision query with contacts (FCL's analytic sphere-primitive intersections, the deepest
 *  triangle contact for a mesh), at least a hair below 0. This is what FCL's own
 *  enable_signed_distance does, without its assert (Debian's libfcl keeps asserts, and that
 *  one fires for BVH models, which report no contact depth there). */
double penetration(const fcl::CollisionObjectd* o1, const fcl::CollisionObjectd* o2) {
  const fcl::CollisionRequestd request(1000, true);
  fcl::CollisionResultd result;
  if (fcl::collide(o1, o2, request, result) == 0) return 0.0;
  double depth = 0.0;
  for (std::size_t i = 0; i < result.numContacts(); ++i)
    depth = std::max(depth, result.getContact(i).penetration_depth);
  return -std::max(depth, 1e-12);
}

bool distanceCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist) {
  auto* data = static_cast<DistanceData*>(cdata);
  const fcl::DistanceRequestd request;  // unsigned: overlaps are measured by penetration()
  fcl::DistanceResultd result;
  fcl::distance(o1, o2, request, result);
  double d = result.min_distance;
  // Overlapping pairs report -1 (primitives) or about 0 (meshes, even a denormal): measure
  // the depth. kPruneFloor is far below any separation that matters.
  if (d < kPruneFloor) d = penetration(o1, o2);
  const fcl::CollisionObjectd* scene = o1 == data->query ? o2 : o1;
  if (d < data->best) {
    data->best = d;
    data->object = reinterpret_cast<std::intptr_t>(scene->getUserData());
  }
  dist = std::max(data->best, kPruneFloor);
  return false;
}

/** \brief A scene object with a tight world AABB. FCL bounds a rotated object by the cube
 *  around its bounding sphere, which for the long shell boxes (and any long rotated obstacle)
 *  is hundreds of mm too big and made every sphere test most of the ring (~80 narrowphase
 *  calls per sphere, 1 ms per configuration). The scene objects never move, so their AABB is
 *  set once here and never recomputed (only the probe sphere's is). */
class SceneObject final : public fcl::CollisionObjectd {
 public:
  SceneObject(const std::shared_ptr<fcl::CollisionGeometryd>& g, const Eigen::Isometry3d& pose,
              const Eigen::Vector3d& localMin, const Eigen::Vector3d& localMax)
      : fcl::CollisionObjectd(g, pose) {
    // The box [localMin, localMax] in the object frame, mapped to the world: centre + |R| half.
    const Eigen::Vector3d c = pose * (0.5 * (localMin + localMax));
    const Eigen::Vector3d h = pose.linear().cwiseAbs() * (0.5 * (localMax - localMin));
    aabb.min_ = c - h;
    aabb.max_ = c + h;
  }
};

/** \brief The query sphere of one call. Its geometry lives in the call too, held by a
 *  non-owning shared_ptr (no allocation): FCL's CollisionObject constructor writes the
 *  geometry's local AABB, so one geometry shared between threads would be a data race. */
struct ProbeBall {
  explicit ProbeBall(double radius) : ball(radius) {}
  fcl::Sphered ball;
};
class Probe final : private ProbeBall, public fcl::CollisionObjectd {
 public:
  // ProbeBall is a base listed first, so the sphere exists before CollisionObject sees it.
  explicit Probe(double radius)
      : ProbeBall(radius),
        fcl::CollisionObjectd(std::shared_ptr<fcl::CollisionGeometryd>(std::shared_ptr<void>(), &ball)) {}

  /** \brief Moves the probe to centre c with radius r (a group probe is larger). */
  void place(const Eigen::Vector3d& c, double r) {
    if (r != ball.radius) {
      ball.radius = r;
      ball.computeLocalAABB();
    }
    setTranslation(c);
    computeAABB();
  }
};

void requirePositive(double v, const std::string& what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(what + " must be > 0 and finite (got " + std::to_string(v) + ")");
}

}  // namespace

struct FclChecker::Impl {
  Scene scene;
  FclOptions options;
  double representationError = 0.0;
  double probeRadius = 0.0;  // rho + d_thr
  std::size_t group = 1;     // FclOptions::sphereGroup
  std::vector<std::unique_ptr<SceneObject>> objects;
  std::vector<std::string> names;  // indexed by an object's user data
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;

  /** \brief Adds an object whose geometry lies in the box [lo, hi] of its own frame. */
  void add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const Eigen::Isometry3d& pose,
           const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& name) {
    auto object = std::make_unique<SceneObject>(geometry, pose, lo, hi);
    const auto index = static_cast<std::intptr_t>(names.size());
    object->setUserData(reinterpret_cast<void*>(index));
    names.push_back(name);
    objects.push_back(std::move(object));
  }

  /** \brief The minimum signed distance of the inflated spheres (= clearance), the object and
   *  the sphere that attain it. Every sphere is a distance query against the tree, pruned by
   *  the best distance so far; the spheres go from the tool to the base because the distal
   *  ones, which sweep the widest, are usually the nearest to something, and a small bound
   *  early prunes the rest (measured: 69 instead of 221 narrowphase calls per free
   *  configuration of the default scene). Group probes as in isValid were tried here and cost
   *  more than they pruned: a group's bound is rarely above the best so far. */
  DistanceData query(const BodyModel& body, const Eigen::Ref<const Eigen::VectorXd>& q, int* sphereIndex) const {
    Probe probe(probeRadius);
    DistanceData data;
    data.query = &probe;
    if (objects.empty()) return data;
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxStackSpheres> onStack;
    Eigen::Matrix3Xd onHeap;
    const auto n = static_cast<Eigen::Index>(body.numSpheres());
    const bool small = n <= kMaxStackSpheres;
    if (small) onStack.resize(3, n); else onHeap.resize(3, n);
    Eigen::Ref<Eigen::Matrix3Xd> centres = small ? Eigen::Ref<Eigen::Matrix3Xd>(onStack) : Eigen::Ref<Eigen::Matrix3Xd>(onHeap);
    body.centres(q, centres);
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      probe.place(centres.col(i), probeRadius);
      const double before = data.best;
      manager->distance(&probe, &data, distanceCallback);
      if (data.best < before && sphereIndex) *sphereIndex = static_cast<int>(i);
    }
    return data;
  }
};

FclChecker::FclChecker(BodyModel body, const Scene& scene, FclOptions options) : Checker(std::move(body)) {
  auto impl = std::make_unique<Impl>();
  impl->scene = scene;
  impl->options = options;
  const double dThr = scene.cavity ? scene.cavity->dangerThreshold : 0.0;
  const double rho = this->body().sphereRadius() + dThr;
  impl->probeRadius = rho;
  if (options.sphereGroup < 1 || options.sphereGroup > static_cast<int>(kMaxGroup))
    throw std::invalid_argument("FclOptions::sphereGroup must be in [1, " + std::to_string(kMaxGroup) + "] (got " +
                                std::to_string(options.sphereGroup) + ")");
  impl->group = static_cast<std::size_t>(options.sphereGroup);
  // Everything a sphere can touch lies within `reach` of the base origin (a backbone point is
  // never farther from the base than its arc length).
  const double reach = robot().totalLength() + rho + kReachMargin;

  if (scene.cavity) {
    const Cavity& c = *scene.cavity;
    validateCavity(c);
    const int m = options.shellSides;
    if (m < 8 || m > 100000)
      throw std::invalid_argument("FclOptions::shellSides must be in [8, 100000] (got " + std::to_string(m) + ")");
    const double half = kPi / m;
    impl->representationError = c.shellRadius * (1.0 - std::cos(half));
    const Eigen::Vector3d axis(c.center.x(), c.center.y(), 0.0);
    const double zLength = 2.0 * reach;  // centred on the base plane: covers z in [-reach, reach]

    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = axis;
    const Eigen::Vector3d conductorHalf(c.conductorRadius, c.conductorRadius, 0.5 * zLength);
    impl->add(std::make_shared<fcl::Cylinderd>(c.conductorRadius, zLength), T, -conductorHalf, conductorHalf,
              "conductor");

    // Shell ring (fcl_checker.hpp): inner faces on the inscribed M-gon (apothem a), radially out
    // past the farthest reachable point, each wide enough to cover its sector out there.
    const double a = c.shellRadius * std::cos(half);
    const double outer = c.center.norm() + reach;
    const double thickness = std::max(outer - a, 0.1 * c.shellRadius) + kReachMargin;
    const double width = 2.0 * ((a + thickness) * std::tan(half) + 1.0);
    const auto box = std::make_shared<fcl::Boxd>(thickness, width, zLength);
    const Eigen::Vector3d boxHalf(0.5 * thickness, 0.5 * width, 0.5 * zLength);
    for (int i = 0; i < m; ++i) {
      const double angle = 2.0 * half * i;
      const Eigen::Vector3d n(std::cos(angle), std::sin(angle), 0.0);
      T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = axis + (a + 0.5 * thickness) * n;
      impl->add(box, T, -boxHalf, boxHalf, "shell");
    }
  }

  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& o = scene.obstacles[i];
    const std::string where = "obstacle " + (o.name.empty() ? std::to_string(i) : "'" + o.name + "'") + ": ";
    if (!o.pose.matrix().allFinite()) throw std::invalid_argument(where + "pose is not finite");
    std::shared_ptr<fcl::CollisionGeometryd> g;
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();  // local bounds of the geometry, lo = -hi ...
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();  // ... except for meshes
    switch (o.type) {
      case Obstacle::Type::Box:
        for (int k = 0; k < 3; ++k) requirePositive(o.size[k], where + "size");
        g = std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
        hi = 0.5 * o.size;
        break;
      case Obstacle::Type::Cylinder:
        requirePositive(o.radius, where + "radius");
        requirePositive(o.length, where + "length");
        g = std::make_shared<fcl::Cylinderd>(o.radius, o.length);
        hi = Eigen::Vector3d(o.radius, o.radius, 0.5 * o.length);
        break;
      case Obstacle::Type::Sphere:
        requirePositive(o.radius, where + "radius");
        g = std::make_shared<fcl::Sphered>(o.radius);
        hi = Eigen::Vector3d::Constant(o.radius);
        break;
      case Obstacle::Type::Capsule:
        requirePositive(o.radius, where + "radius");
        requirePositive(o.length, where + "length");
        g = std::make_shared<fcl::Capsuled>(o.radius, o.length);
        hi = Eigen::Vector3d(o.radius, o.radius, 0.5 * o.length + o.radius);
        break;
      case Obstacle::Type::Mesh: {
        std::shared_ptr<const Mesh> mesh = o.mesh;
        if (!mesh) {
          if (o.meshFile.empty()) throw std::invalid_argument(where + "mesh obstacle without a mesh or a file");
          mesh = loadMesh(o.meshFile, o.scale);
        }
        if (mesh->triangles.empty()) throw std::invalid_argument(where + "mesh has no triangles");
        std::vector<fcl::Triangle> tris;
        tris.reserve(mesh->triangles.size());
        const auto nv = static_cast<int>(mesh->vertices.size());
        for (const auto& t : mesh->triangles) {
          for (int v : t)
            if (v < 0 || v >= nv) throw std::invalid_argument(where + "mesh triangle index out of range");
          tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                            static_cast<std::size_t>(t[2]));
        }
        lo = hi = mesh->vertices.front();
        for (const Eigen::Vector3d& v : mesh->vertices) {
          lo = lo.cwiseMin(v);
          hi = hi.cwiseMax(v);
        }
        auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        model->beginModel(static_cast<int>(tris.size()), nv);
        model->addSubModel(mesh->vertices, tris);
        model->endModel();
        g = model;
        break;
      }
    }
    if (o.type != Obstacle::Type::Mesh) lo = -hi;
    impl->add(g, o.pose, lo, hi, o.name.empty() ? "obstacles[" + std::to_string(i) + "] (" + obstacleTypeName(o.type) + ")"
                                        : o.name);
  }

  impl->manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  std::vector<fcl::CollisionObjectd*> raw;
  for (auto& o : impl->objects) raw.push_back(o.get());
  impl->manager->registerObjects(raw);
  impl->manager->setup();
  impl_ = std::move(impl);
}

FclChecker::~FclChecker() = default;

bool FclChecker::isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return false;
  if (impl_->objects.empty()) return true;
  // A local probe per call: the shared tree is only read, so concurrent calls need no lock.
  const double rho = impl_->probeRadius;
  const std::size_t group = impl_->group;
  const fcl::DynamicAABBTreeCollisionManagerd& manager = *impl_->manager;
  Probe probe(rho);
  auto hits = [&](const Eigen::Vector3d& c, double r) {
    probe.place(c, r);
    CollideData data;
    manager.collide(&probe, &data, collideCallback);
    return data.hit;
  };
  // Two-level test: one probe enclosing `group` consecutive spheres; only if it touches
  // something are its members tested one by one (FclOptions::sphereGroup).
  std::array<Eigen::Vector3d, kMaxGroup> members;
  std::size_t n = 0;
  auto groupFree = [&]() {
    if (n > 1) {
      const Eigen::Vector3d c = 0.5 * (members[0] + members[n - 1]);
      double r = 0.0;
      for (std::size_t i = 0; i < n; ++i) r = std::max(r, (members[i] - c).norm());
      if (!hits(c, r + rho)) {
        n = 0;
        return true;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (hits(members[i], rho)) return false;
    n = 0;
    return true;
  };
  const bool free = body().grid().forEachPoint(q, [&](std::size_t, const Eigen::Vector3d& p) {
    members[n++] = p;
    return n < group || groupFree();  // early exit at the first group in collision
  });
  return free && groupFree();
}

double FclChecker::clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return -kInf;
  return impl_->query(body(), q, nullptr).best;
}

Contact FclChecker::closest(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Contact c;
  if (!robot().inBounds(q)) {
    c.clearance = -kInf;
    c.obstacle = "joint limits";
    return c;
  }
  int sphere = -1;
  const DistanceData d = impl_->query(body(), q, &sphere);
  c.clearance = d.best;
  if (d.object >= 0) {
    c.sphere = sphere;
    c.obstacle = impl_->names[static_cast<std::size_t>(d.object)];
    c.arcLength = body().grid().arcLengths()[static_cast<std::size_t>(sphere)];
  }
  return c;
}

double FclChecker::representationError() const { return impl_->representationError; }
const Scene& FclChecker::scene() const { return impl_->scene; }
const FclOptions& FclChecker::options() const { return impl_->options; }
std::size_t FclChecker::numObjects() const { return impl_->objects.size(); }

}  // namespace ccplan
