// FclChecker: the body's spheres against FCL geometry (collision/fcl_checker.hpp documents the model).
#include "ccplan/collision/fcl_checker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <fcl/fcl.h>

#include "ccplan/collision/point_mesh_tree.hpp"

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
/** \brief Group size of clearance()'s cavity pass: the fastest in the default scene by
 *  bench_collision (larger groups bound too loosely, smaller ones prune too little; isValid's
 *  pass uses FclOptions::sphereGroup). */
constexpr std::size_t kClearanceGroup = 4;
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
  const fcl::CollisionObjectd* query = nullptr;   // the exact probe (radius rho) of the sphere
  const fcl::CollisionObjectd* window = nullptr;  // the window probe of candidateCallback
  double best = kInf;
  std::intptr_t object = -1;  // user data (index into names) of the object attaining best
  int sphere = -1;            // the sphere attaining best
  int current = -1;           // the sphere being measured
  /** \brief Per object (user data): its PointMeshTree, null for a primitive. */
  const PointMeshTree* const* meshes = nullptr;
};

/** \brief Minus the penetration depth of two overlapping objects: the deepest contact of a
 *  collision query with contacts (FCL's analytic sphere-primitive intersections, the deepest
 *  triangle contact for a mesh), at least a hair below 0; 0 if they do not collide. This is
 *  what FCL's own enable_signed_distance does, without its assert: FCL 0.7's distance() with
 *  enable_signed_distance asserts `index != static_cast<std::size_t>(-1)` (Debian's libfcl
 *  keeps asserts) when the distance query calls a pair overlapping but the collision query
 *  finds no contact, which happens for BVH models (their distance and collision tests use
 *  different tolerances: FCL issues #584 and #221). Here no contact just means 0. */
double penetration(const fcl::CollisionObjectd* o1, const fcl::CollisionObjectd* o2) {
  const fcl::CollisionRequestd request(1000, true);
  fcl::CollisionResultd result;
  if (fcl::collide(o1, o2, request, result) == 0) return 0.0;
  double depth = 0.0;
  // A mesh contact's depth is recomputed: FCL 0.7's sphere-triangle contact
  // (sphereTriangleIntersect) reports it negated, -(radius - distance), and off an edge it may
  // measure to the last edge within reach rather than the nearest. The depth is the radius
  // minus the centre's distance to the contact's triangle, by FCL's exact point-triangle
  // distance (sphereTriangleDistance with radius 0; -1 means on the triangle).
  const auto* mesh = dynamic_cast<const fcl::BVHModel<fcl::OBBRSSd>*>(o2->collisionGeometry().get());
  const fcl::Sphered point(0.0);
  fcl::Transform3d local = fcl::Transform3d::Identity();
  double radius = 0.0;
  if (mesh) {
    local.translation() = o2->getTransform().inverse() * o1->getTranslation();
    radius = static_cast<const fcl::Sphered&>(*o1->collisionGeometry()).radius;
  }
  for (std::size_t i = 0; i < result.numContacts(); ++i) {
    const fcl::Contactd& c = result.getContact(i);
    if (!mesh) {
      depth = std::max(depth, c.penetration_depth);
      continue;
    }
    const auto id = static_cast<std::size_t>(c.o1 == mesh ? c.b1 : c.b2);
    const fcl::Triangle& t = mesh->tri_indices[id];
    double d = 0.0;
    fcl::detail::sphereTriangleDistance<double>(point, local, mesh->vertices[t[0]], mesh->vertices[t[1]],
                                                mesh->vertices[t[2]], &d);
    depth = std::max(depth, radius - std::max(d, 0.0));
  }
  return -std::max(depth, 1e-12);
}

void measureMesh(DistanceData* data, const PointMeshTree& tree, std::intptr_t index);

/** \brief The signed distance of the query sphere to one scene object, if it beats the best so
 *  far. The FCL distance query starts from the best so far: its traversals (a mesh's BVH above
 *  all) prune against the result's current minimum, so an object that cannot beat it costs
 *  little, and the result is either untouched (the object is no nearer) or the object's
 *  exact distance. Overlaps (FCL's unsigned distance says about 0) are measured by
 *  penetration(). */
void measure(DistanceData* data, const fcl::CollisionObjectd* scene) {
  const auto index = reinterpret_cast<std::intptr_t>(scene->getUserData());
  if (const PointMeshTree* tree = data->meshes[index]) {
    measureMesh(data, *tree, index);
    return;
  }
  const fcl::DistanceRequestd request;  // unsigned: overlaps are measured by penetration()
  fcl::DistanceResultd result;
  const double bound = std::min(result.min_distance, data->best);
  result.min_distance = bound;
  fcl::distance(data->query, scene, request, result);
  const bool nearer = result.min_distance < bound;
  // Not nearer than a clear best so far: nothing to do. With a best of about 0 or below, only
  // the penetration depth can tell whether this object is deeper.
  if (!nearer && bound >= kPruneFloor) return;
  double d = nearer ? result.min_distance : bound;
  // Overlapping pairs report -1 (primitives) or about 0 (meshes, even a denormal): measure
  // the depth. kPruneFloor is far below any separation that matters.
  if (d < kPruneFloor) {
    d = penetration(data->query, scene);
    if (d == 0.0 && !nearer) return;  // no contact, and no nearer than the best so far
  }
  if (d < data->best) {
    data->best = d;
    data->object = reinterpret_cast<std::intptr_t>(scene->getUserData());
    data->sphere = data->current;
  }
}

/** \brief Broadphase distance callback (used while there is no finite best so far). */
bool distanceCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist) {
  auto* data = static_cast<DistanceData*>(cdata);
  measure(data, o1 == data->query ? o2 : o1);
  dist = std::max(data->best, kPruneFloor);
  return false;
}

/** \brief Sphere centre to box distance minus the radius: a lower bound of the sphere's
 *  distance to anything inside the box. */
double boxBound(const fcl::AABBd& box, const Eigen::Vector3d& c, double rho) {
  return (box.min_ - c).cwiseMax(c - box.max_).cwiseMax(0.0).norm() - rho;
}

/** \brief Broadphase candidate callback of the pruned distance query: the query object is a
 *  window sphere of radius rho + max(best, 0) around the centre, so the tree hands over
 *  exactly the objects whose AABB overlaps the window's, a superset of those that can beat the
 *  best so far; each is measured with the exact probe (data->query). */
bool candidateCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* data = static_cast<DistanceData*>(cdata);
  const fcl::CollisionObjectd* scene = o1 == data->window ? o2 : o1;
  // The object lies in its AABB, so the sphere's distance to that box (cheap) bounds its
  // distance to the object from below: skip the FCL query when it cannot beat the best (the
  // window only tells that the AABB overlaps the window's cube).
  if (data->best > 0.0) {
    const double radius = static_cast<const fcl::Sphered&>(*data->query->collisionGeometry()).radius;
    if (boxBound(scene->getAABB(), data->query->getTranslation(), radius) >= data->best) return false;
  }
  measure(data, scene);
  return false;
}

/** \brief A (sphere, obstacle) pair of the best-first obstacle pass, with the lower bound of
 *  its distance from the obstacle's AABB. */
struct Candidate {
  double bound;
  int sphere;
  const fcl::CollisionObjectd* object;
};

/** \brief Candidate pairs of one query: one buffer per thread, allocation-free once grown. */
std::vector<Candidate>& candidateBuffer() {
  thread_local std::vector<Candidate> pairs;
  pairs.clear();
  return pairs;
}

struct GatherData {
  const fcl::CollisionObjectd* window = nullptr;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double rho = 0.0;
  double best = kInf;
  int sphere = -1;
  std::vector<Candidate>* pairs = nullptr;
};

/** \brief Collects the pairs whose AABB bound beats the best so far (no narrowphase). */
bool gatherCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* g = static_cast<GatherData*>(cdata);
  const fcl::CollisionObjectd* scene = o1 == g->window ? o2 : o1;
  const double bound = boxBound(scene->getAABB(), g->centre, g->rho);
  if (bound < g->best) g->pairs->push_back({bound, g->sphere, scene});
  return false;
}

/** \brief A scene object with a tight world AABB. FCL bounds a rotated object by the cube
 *  around its bounding sphere, which for the long shell boxes (and any long rotated obstacle)
 *  is hundreds of mm too big and would make every sphere test most of the ring. The scene objects never move, so their AABB is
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

/** \brief Contact buffer of the direct sphere-primitive depth queries: one per thread, so it
 *  allocates once per thread and never again (clear() keeps the capacity). */
std::vector<fcl::ContactPointd>& contactBuffer() {
  thread_local std::vector<fcl::ContactPointd> contacts;
  contacts.clear();
  return contacts;
}

/** \brief Signed distance of a sphere to a box or cylinder with FCL's analytic narrowphase
 *  (the very routines fcl::distance and fcl::collide dispatch to for these pairs): the
 *  distance when separated, else minus the penetration depth (at least a hair below 0, as
 *  penetration() does). Touching counts as overlapping, as in fcl::collide. */
template <typename Shape>
double sphereShapeSignedDistance(const fcl::Sphered& sphere, const fcl::Transform3d& X_FS, const Shape& shape,
                                 const fcl::Transform3d& X_FB) {
  double d = 0.0;
  bool separated = false;
  if constexpr (std::is_same_v<Shape, fcl::Boxd>)
    separated = fcl::detail::sphereBoxDistance<double>(sphere, X_FS, shape, X_FB, &d, nullptr, nullptr);
  else
    separated = fcl::detail::sphereCylinderDistance<double>(sphere, X_FS, shape, X_FB, &d, nullptr, nullptr);
  if (separated) return d;
  std::vector<fcl::ContactPointd>& contacts = contactBuffer();
  if constexpr (std::is_same_v<Shape, fcl::Boxd>)
    fcl::detail::sphereBoxIntersect<double>(sphere, X_FS, shape, X_FB, &contacts);
  else
    fcl::detail::sphereCylinderIntersect<double>(sphere, X_FS, shape, X_FB, &contacts);
  double depth = 0.0;
  for (const fcl::ContactPointd& c : contacts) depth = std::max(depth, c.penetration_depth);
  return -std::max(depth, 1e-12);
}

/** \brief Whether a sphere overlaps (or touches) a box or cylinder: fcl::collide's answer for
 *  the pair, from the same analytic routine. */
template <typename Shape>
bool sphereShapeOverlap(const fcl::Sphered& sphere, const fcl::Transform3d& X_FS, const Shape& shape,
                        const fcl::Transform3d& X_FB) {
  if constexpr (std::is_same_v<Shape, fcl::Boxd>)
    return fcl::detail::sphereBoxIntersect<double>(sphere, X_FS, shape, X_FB, nullptr);
  else
    return fcl::detail::sphereCylinderIntersect<double>(sphere, X_FS, shape, X_FB, nullptr);
}


/** \brief measure() for a mesh: the probe centre's distance to the nearest triangle minus the
 *  probe radius, if below the best so far (the tree prunes against best + radius). */
void measureMesh(DistanceData* data, const PointMeshTree& tree, std::intptr_t index) {
  const double radius = static_cast<const fcl::Sphered&>(*data->query->collisionGeometry()).radius;
  double d = 0.0;
  if (!tree.distance(data->query->getTranslation(), data->best + radius, &d)) return;
  d -= radius;
  if (d < data->best) {
    data->best = d;
    data->object = index;
    data->sphere = data->current;
  }
}

}  // namespace

struct FclChecker::Impl {
  Scene scene;
  FclOptions options;
  double representationError = 0.0;
  double probeRadius = 0.0;  // rho + d_thr
  std::size_t group = 1;     // FclOptions::sphereGroup
  std::vector<std::unique_ptr<SceneObject>> objects;  // conductor, M shell boxes, obstacles
  std::vector<std::string> names;  // indexed by an object's user data (= its index in objects)

  // The cavity (objects 0 .. M): queried directly, one FCL narrowphase call per sphere and
  // cavity part (the conductor, and the shell box of the sphere's sector), never through a tree.
  bool hasCavity = false;
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();  // O
  int sides = 0;                                   // M
  double sector = 0.0;                             // 2 pi / M
  double apothem = 0.0;                            // a: the polygon's inner face lines n_k . (x - O) = a
  double halfEdge = 0.0;                           // a tan(pi / M)
  std::shared_ptr<fcl::Cylinderd> conductor;
  std::shared_ptr<fcl::Boxd> shellBox;
  std::size_t firstObstacle = 0;  // objects[firstObstacle ..] are the scene's obstacles

  // The obstacles (objects firstObstacle ..): a dynamic AABB tree, null without obstacles.
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  // Per object (index = user data): the point-mesh tree of a mesh obstacle, null otherwise;
  // the trees themselves in meshTrees.
  std::vector<const PointMeshTree*> meshOf;
  std::vector<std::unique_ptr<PointMeshTree>> meshTrees;

  /** \brief Adds an object whose geometry lies in the box [lo, hi] of its own frame. */
  void add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const Eigen::Isometry3d& pose,
           const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& name) {
    auto object = std::make_unique<SceneObject>(geometry, pose, lo, hi);
    const auto index = static_cast<std::intptr_t>(names.size());
    object->setUserData(reinterpret_cast<void*>(index));
    names.push_back(name);
    objects.push_back(std::move(object));
  }

  /** \brief The shell box nearest to a centre p: box k's inner face lies on the line
   *  n_k . (x - O) = a with n_k at angle k 2 pi / M, so for p inside the polygon the nearest
   *  face is the one of largest n_k . (p - O), the sector of p's polar angle about O; the
   *  distance to the union of the boxes is the distance to that box (every other box lies
   *  beyond its own face line, which is farther from p). A p past the wall in sector k lies
   *  inside box k (the box covers its whole sector radially out to the reach). */
  std::size_t shellObject(const Eigen::Vector3d& p) const {
    const double angle = std::atan2(p.y() - axis.y(), p.x() - axis.x());  // [-pi, pi]
    long k = std::lround(angle / sector) % sides;
    if (k < 0) k += sides;
    return 1 + static_cast<std::size_t>(k);  // objects[0] is the conductor
  }

  /** \brief Sphere centres of q into a stack buffer (heap only past kMaxStackSpheres). */
  struct Centres {
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxStackSpheres> onStack;
    Eigen::Matrix3Xd onHeap;
    Eigen::Index n = 0;
    Centres(const BodyModel& body, const Eigen::Ref<const Eigen::VectorXd>& q) {
      n = static_cast<Eigen::Index>(body.numSpheres());
      if (n <= kMaxStackSpheres) {
        onStack.resize(3, n);
        body.centres(q, onStack);
      } else {
        onHeap.resize(3, n);
        body.centres(q, onHeap);
      }
    }
    Eigen::Vector3d operator[](Eigen::Index i) const {
      if (n <= kMaxStackSpheres) return onStack.col(i);
      return onHeap.col(i);
    }
  };

  /** \brief Centre and radius of a ball enclosing centres first .. last (the midpoint of the
   *  two ends, out to the farthest member). */
  static Eigen::Vector3d enclosing(const Centres& centres, Eigen::Index first, Eigen::Index last, double* radius) {
    const Eigen::Vector3d c = 0.5 * (centres[first] + centres[last]);
    double r = 0.0;
    for (Eigen::Index i = first; i <= last; ++i) r = std::max(r, (centres[i] - c).norm());
    *radius = r;
    return c;
  }

  /** \brief Signed distance of a sphere to the conductor: FCL's sphere-cylinder distance while
   *  they are apart; once they overlap, the depth of the centre in the cylinder (its caps lie
   *  beyond reach) plus the radius. FCL's penetration depth is the nearest-face depth of its
   *  contact routine, which is not a signed distance that keeps growing with the overlap. */
  double conductorDistance(const fcl::Sphered& s, const fcl::Transform3d& X, const fcl::Transform3d& pose) const {
    const double d = sphereShapeSignedDistance(s, X, *conductor, pose);
    if (d > 0.0) return d;
    const Eigen::Vector3d p = X.translation();
    return std::hypot(p.x() - axis.x(), p.y() - axis.y()) - conductor->radius - s.radius;
  }

  /** \brief Signed distance of a sphere to the shell (the inscribed M-gon's outside): FCL's
   *  sphere-box distance to the box of the centre's sector while apart; once they overlap, the
   *  signed distance of the centre to the polygon minus the radius: a - n_k . (p - O) inside
   *  (the nearest face of a convex polygon is its nearest face line), and minus the distance to
   *  edge k (its face line, or its nearer end vertex) past the wall. The shell boxes are only a
   *  sector wide, so FCL's depth would stop growing at about half a box width. */
  double shellDistance(const fcl::Sphered& s, const fcl::Transform3d& X) const {
    const std::size_t box = shellObject(X.translation());
    const double d = sphereShapeSignedDistance(s, X, *shellBox, objects[box]->getTransform());
    if (d > 0.0) return d;
    const Eigen::Vector3d p = X.translation();
    const double angle = sector * static_cast<double>(box - 1);
    const double dx = p.x() - axis.x(), dy = p.y() - axis.y();
    const double normal = std::cos(angle) * dx + std::sin(angle) * dy;    // along n_k
    const double along = -std::sin(angle) * dx + std::cos(angle) * dy;    // along edge k
    const double beyond = normal - apothem;
    if (beyond <= 0.0) return -beyond - s.radius;  // centre inside the polygon
    const double pastEnd = std::max(std::abs(along) - halfEdge, 0.0);
    return -std::hypot(beyond, pastEnd) - s.radius;
  }

  /** \brief Signed distance of a sphere to the cavity (conductor and shell). */
  double cavityDistance(const fcl::Sphered& s, const fcl::Transform3d& X, const fcl::Transform3d& conductorPose) const {
    return std::min(conductorDistance(s, X, conductorPose), shellDistance(s, X));
  }
  bool cavityOverlap(const fcl::Sphered& s, const fcl::Transform3d& X, const fcl::Transform3d& conductorPose) const {
    return sphereShapeOverlap(s, X, *conductor, conductorPose) ||
           sphereShapeOverlap(s, X, *shellBox, objects[shellObject(X.translation())]->getTransform());
  }

  /** \brief The minimum signed distance of the inflated spheres (= clearance), the object and
   *  the sphere that attain it.
   *
   *  Cavity first: per sphere one FCL sphere-cylinder and one sphere-box narrowphase call
   *  (shellObject picks the box), so the whole cavity costs 2 n analytic FCL calls, exact as a
   *  broadphase query over all M + 1 objects and without traversing the ring's tree.
   *
   *  Then the obstacles, through the broadphase tree, pruned by the best so far: each sphere
   *  asks the tree only for the objects whose AABB overlaps a window sphere of radius
   *  rho + max(best, 0) (any object nearer than best has such an AABB), and each of those
   *  gets an FCL distance query that starts from the best (so a mesh BVH prunes against it).
   *  The spheres go from the tool to the base: the distal ones, which sweep the widest, are
   *  usually the nearest to something. */
  DistanceData query(const BodyModel& body, const Eigen::Ref<const Eigen::VectorXd>& q) const {
    DistanceData data;
    if (objects.empty()) return data;
    const Centres centres(body, q);
    const double rho = probeRadius;
    if (hasCavity) {
      // Best first over groups of kClearanceGroup consecutive spheres: a ball enclosing each group
      // (radius + rho) is measured first; its distance bounds every member's from below (it
      // contains them). The groups are then measured sphere by sphere in increasing bound,
      // until the bound reaches the best so far.
      const fcl::Sphered ball(rho);
      fcl::Transform3d X = fcl::Transform3d::Identity();
      const fcl::Transform3d& conductorPose = objects[0]->getTransform();
      const auto g = static_cast<Eigen::Index>(kClearanceGroup);
      const Eigen::Index groups = (centres.n + g - 1) / g;
      struct GroupBound {
        double first;        // the enclosing ball's signed distance
        Eigen::Index second; // the group
      };
      constexpr std::size_t kMaxGroups = kMaxStackSpheres / kClearanceGroup;
      std::array<GroupBound, kMaxGroups> order;  // trivial: not zeroed per call
      const bool sorted = groups <= static_cast<Eigen::Index>(kMaxGroups) && g > 1;
      if (sorted) {
        for (Eigen::Index k = 0; k < groups; ++k) {
          const Eigen::Index first = k * g, last = std::min(centres.n, first + g) - 1;
          double r = 0.0;
          X.translation() = enclosing(centres, first, last, &r);
          order[static_cast<std::size_t>(k)] = GroupBound{cavityDistance(fcl::Sphered(rho + r), X, conductorPose), k};
        }
        // Ties (and the unsorted case) go from the tool to the base.
        std::sort(order.begin(), order.begin() + groups, [](const auto& a, const auto& b) {
          return a.first < b.first || (a.first == b.first && a.second > b.second);
        });
      }
      for (Eigen::Index j = 0; j < groups; ++j) {
        Eigen::Index k = groups - 1 - j;
        if (sorted) {
          if (order[static_cast<std::size_t>(j)].first >= data.best) break;
          k = order[static_cast<std::size_t>(j)].second;
        }
        const Eigen::Index first = k * g, last = std::min(centres.n, first + g) - 1;
        for (Eigen::Index i = last; i >= first; --i) {
          X.translation() = centres[i];
          const double dc = conductorDistance(ball, X, conductorPose);
          if (dc < data.best) {
            data.best = dc;
            data.object = 0;
            data.sphere = static_cast<int>(i);
          }
          const std::size_t box = shellObject(X.translation());
          const double ds = shellDistance(ball, X);
          if (ds < data.best) {
            data.best = ds;
            data.object = static_cast<std::intptr_t>(box);
            data.sphere = static_cast<int>(i);
          }
        }
      }
    }
    if (manager) {
      Probe exact(rho), window(rho);
      data.query = &exact;
      data.window = &window;
      data.meshes = meshOf.data();
      if (data.best > 0.0 && data.best < kInf) {
        // Best first: gather every (sphere, object) pair whose AABB lower bound beats the
        // cavity's clearance, then measure them in increasing bound until the bound reaches
        // the best so far (the nearest pairs come first and shrink it for the rest).
        GatherData gather;
        gather.window = &window;
        gather.rho = rho;
        gather.best = data.best;
        gather.pairs = &candidateBuffer();
        for (Eigen::Index i = centres.n - 1; i >= 0; --i) {
          gather.centre = centres[i];
          gather.sphere = static_cast<int>(i);
          window.place(gather.centre, rho + data.best + kPruneFloor);
          manager->collide(&window, &gather, gatherCallback);
        }
        std::vector<Candidate>& pairs = *gather.pairs;
        std::sort(pairs.begin(), pairs.end(),
                  [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; });
        for (const Candidate& p : pairs) {
          if (p.bound >= data.best) break;
          exact.place(centres[p.sphere], rho);
          data.current = p.sphere;
          measure(&data, p.object);
        }
      } else {
        for (Eigen::Index i = centres.n - 1; i >= 0; --i) {
          const Eigen::Vector3d c = centres[i];
          exact.place(c, rho);
          data.current = static_cast<int>(i);
          if (data.best == kInf) {
            manager->distance(&exact, &data, distanceCallback);
          } else {
            window.place(c, rho + std::max(data.best, 0.0) + kPruneFloor);
            manager->collide(&window, &data, candidateCallback);
          }
        }
      }
    }
    return data;
  }

  /** \brief Whether every sphere is free (clearance >= 0 up to touching, as fcl::collide). */
  bool free(const BodyModel& body, const Eigen::Ref<const Eigen::VectorXd>& q) const {
    if (objects.empty()) return true;
    const Centres centres(body, q);
    const double rho = probeRadius;
    if (hasCavity) {
      // The same pairs as query(), with fcl::collide's analytic overlap tests; tool first, in
      // groups whose enclosing ball, when free, frees its members.
      const fcl::Sphered ball(rho);
      fcl::Transform3d X = fcl::Transform3d::Identity();
      const fcl::Transform3d& conductorPose = objects[0]->getTransform();
      const auto g = static_cast<Eigen::Index>(group);
      for (Eigen::Index last = centres.n - 1; last >= 0; last -= g) {
        const Eigen::Index first = std::max<Eigen::Index>(0, last - g + 1);
        if (last > first) {
          double r = 0.0;
          X.translation() = enclosing(centres, first, last, &r);
          if (!cavityOverlap(fcl::Sphered(rho + r), X, conductorPose)) continue;
        }
        for (Eigen::Index i = last; i >= first; --i) {
          X.translation() = centres[i];
          if (cavityOverlap(ball, X, conductorPose)) return false;
        }
      }
    }
    if (!manager) return true;
    // Two-level test: one probe enclosing `group` consecutive spheres; only if it touches
    // something are its members tested one by one (FclOptions::sphereGroup).
    Probe probe(rho);
    auto hits = [&](const Eigen::Vector3d& c, double r) {
      probe.place(c, r);
      CollideData cd;
      manager->collide(&probe, &cd, collideCallback);
      return cd.hit;
    };
    for (Eigen::Index first = 0; first < centres.n; first += static_cast<Eigen::Index>(group)) {
      const Eigen::Index last = std::min(centres.n, first + static_cast<Eigen::Index>(group)) - 1;
      if (last > first) {
        const Eigen::Vector3d c = 0.5 * (centres[first] + centres[last]);
        double r = 0.0;
        for (Eigen::Index i = first; i <= last; ++i) r = std::max(r, (centres[i] - c).norm());
        if (!hits(c, r + rho)) continue;
      }
      for (Eigen::Index i = first; i <= last; ++i)
        if (hits(centres[i], rho)) return false;
    }
    return true;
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
    impl->conductor = std::make_shared<fcl::Cylinderd>(c.conductorRadius, zLength);
    impl->add(impl->conductor, T, -conductorHalf, conductorHalf, "conductor");

    // Shell ring (collision/fcl_checker.hpp): inner faces on the inscribed M-gon (apothem a), radially out
    // past the farthest reachable point, each wide enough to cover its sector out there.
    const double a = c.shellRadius * std::cos(half);
    const double outer = c.center.norm() + reach;
    const double thickness = std::max(outer - a, 0.1 * c.shellRadius) + kReachMargin;
    const double width = 2.0 * ((a + thickness) * std::tan(half) + 1.0);
    const auto box = std::make_shared<fcl::Boxd>(thickness, width, zLength);
    impl->shellBox = box;
    const Eigen::Vector3d boxHalf(0.5 * thickness, 0.5 * width, 0.5 * zLength);
    for (int i = 0; i < m; ++i) {
      const double angle = 2.0 * half * i;
      const Eigen::Vector3d n(std::cos(angle), std::sin(angle), 0.0);
      T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = axis + (a + 0.5 * thickness) * n;
      impl->add(box, T, -boxHalf, boxHalf, "shell");  // objects[1 + i], at angle i 2 pi / M
    }
    impl->hasCavity = true;
    impl->apothem = a;
    impl->halfEdge = a * std::tan(half);
    impl->axis = c.center;
    impl->sides = m;
    impl->sector = 2.0 * half;
  }
  impl->firstObstacle = impl->objects.size();

  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& o = scene.obstacles[i];
    const std::shared_ptr<const Mesh> mesh = validateObstacle(o, i);
    std::shared_ptr<fcl::CollisionGeometryd> g;
    switch (o.type) {
      case Obstacle::Type::Box:
        g = std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
        break;
      case Obstacle::Type::Cylinder:
        g = std::make_shared<fcl::Cylinderd>(o.radius, o.length);
        break;
      case Obstacle::Type::Sphere:
        g = std::make_shared<fcl::Sphered>(o.radius);
        break;
      case Obstacle::Type::Capsule:
        g = std::make_shared<fcl::Capsuled>(o.radius, o.length);
        break;
      case Obstacle::Type::Mesh: {
        std::vector<fcl::Triangle> tris;
        tris.reserve(mesh->triangles.size());
        for (const auto& t : mesh->triangles)
          tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                            static_cast<std::size_t>(t[2]));
        const auto nv = static_cast<int>(mesh->vertices.size());
        auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        model->beginModel(static_cast<int>(tris.size()), nv);
        model->addSubModel(mesh->vertices, tris);
        model->endModel();
        g = model;
        impl->meshTrees.push_back(std::make_unique<PointMeshTree>(*mesh, o.pose));
        impl->meshOf.resize(impl->objects.size() + 1, nullptr);
        impl->meshOf.back() = impl->meshTrees.back().get();
        break;
      }
    }
    const Eigen::AlignedBox3d local = obstacleLocalBounds(o, mesh.get());
    impl->add(g, o.pose, local.min(), local.max(), obstacleDisplayName(o, i));
  }

  impl->meshOf.resize(impl->objects.size(), nullptr);
  if (impl->objects.size() > impl->firstObstacle) {
    impl->manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    std::vector<fcl::CollisionObjectd*> raw;
    for (std::size_t i = impl->firstObstacle; i < impl->objects.size(); ++i) raw.push_back(impl->objects[i].get());
    impl->manager->registerObjects(raw);
    impl->manager->setup();
  }
  impl_ = std::move(impl);
}

FclChecker::~FclChecker() = default;

bool FclChecker::isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return false;
  // Local probes per call: the shared geometry and tree are only read, so concurrent calls
  // need no lock.
  return impl_->free(body(), q);
}

double FclChecker::clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return -kInf;
  return impl_->query(body(), q).best;
}

Contact FclChecker::closest(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Contact c;
  if (!robot().inBounds(q)) {
    c.clearance = -kInf;
    c.obstacle = "joint limits";
    return c;
  }
  const DistanceData d = impl_->query(body(), q);
  c.clearance = d.best;
  if (d.object >= 0 && d.sphere >= 0) {
    c.sphere = d.sphere;
    c.obstacle = impl_->names[static_cast<std::size_t>(d.object)];
    c.arcLength = body().grid().arcLengths()[static_cast<std::size_t>(d.sphere)];
  }
  return c;
}

double FclChecker::representationError() const { return impl_->representationError; }
const Scene& FclChecker::scene() const { return impl_->scene; }
const FclOptions& FclChecker::options() const { return impl_->options; }
std::size_t FclChecker::numObjects() const { return impl_->objects.size(); }

}  // namespace ccplan
