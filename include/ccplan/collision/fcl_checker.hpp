#pragma once
/** \file collision/fcl_checker.hpp
 *  \brief The general 3-D collision test: the BodyModel's spheres against FCL geometry for the
 *  GIS cavity and the scene's obstacles. FCL stays behind a pimpl, so
 *  including this header does not pull in FCL. */

#include <memory>
#include <string>

#include "ccplan/collision/checker.hpp"
#include "ccplan/collision/scene.hpp"

namespace ccplan {

/** \brief Options of FclChecker. */
struct FclOptions {
  /** \brief M, the number of boxes in the shell ring. Their inner faces form a regular M-gon
   *  inscribed in the shell circle, so representationError() = R (1 - cos(pi / M)):
   *  0.075 mm for R = 250 mm and M = 128 (0.30 mm at M = 64). */
  int shellSides = 128;
  /** \brief isValid tests one ball enclosing this many consecutive body spheres and tests the
   *  members only when the ball touches something (1 = every sphere alone), against the cavity
   *  and against the obstacle tree. The answer is the same (the ball contains its members); it
   *  saves narrowphase calls and broadphase traversals in free space (measured in the default
   *  scene, ns per free configuration: 2990 alone, 1090 in groups of 4, 870 of 6 and of 8; with
   *  the cavity in the tree, instructions: 86 k alone, 31 k in groups of 4, 26 k of 6 and 8).
   *  In [1, 16]. (clearance() groups the cavity's spheres by 4 and bounds each group the same
   *  way, best group first.) */
  int sphereGroup = 6;
};

/** \brief Spheres against FCL 0.7 geometry (double precision), with a dynamic AABB tree as the
 *  broadphase for the scene's obstacles.
 *
 *  Geometry. The conductor is an FCL cylinder of radius r_c on the axis through O. FCL has no
 *  hollow cylinder, so the shell wall is a ring of M boxes whose inner faces form the regular
 *  M-gon inscribed in the shell circle: the polygon lies inside the circle, so the free space
 *  only shrinks (conservative) and the signed distance of a sphere inside the polygon is its
 *  exact distance to the polygon, at most R (1 - cos(pi/M)) less than to the circle. The boxes
 *  reach radially and along z beyond anything the robot can touch (its base-to-tool length
 *  plus the inflated sphere radius), and overlap their neighbours there, so no sphere can pass
 *  through or around the wall unseen. Scene obstacles: box, cylinder and capsule (along their
 *  local z, centred), sphere, and meshes as BVHModel<OBBRSS>.
 *
 *  Queries. The cavity is not searched: each sphere is tested with FCL's analytic narrowphase
 *  (sphere-cylinder, sphere-box) against the conductor and against the one shell box of its
 *  sector about O (box k's face is the nearest face of the polygon for every centre in
 *  sector k, and a centre past the wall in sector k lies inside box k), which gives, for every
 *  centre inside the polygon, exactly what a query against all M + 1 objects gives, in 2
 *  calls per sphere (the tests' oracle, tests/support/exhaustive_oracle.hpp, is that
 *  query). Groups of consecutive spheres are bounded first by one enclosing ball (its
 *  distance bounds its members' from below), so most spheres need no call at all. The
 *  obstacles are in the tree; clearance() asks it, per sphere, only for the objects whose AABB comes within the
 *  best distance so far (a window sphere), and starts each FCL distance query from that best.
 *  A sphere-mesh pair is not an FCL query there: the centre's exact distance to the nearest
 *  triangle (minus the radius) comes from an AABB tree over the mesh's triangles, pruned
 *  against the best so far (FCL's sphere-BVH distance fits a bounding volume to the sphere on
 *  every call, in a heap vector: most of the time in the insulator scene). The tests' oracle
 *  measures meshes with FCL's own point-triangle distance, triangle by triangle.
 *
 *  Spheres are inflated by the danger threshold d_thr (that of the cavity, 0 without one), so
 *  "in collision" means "closer than d_thr" and the signed FCL distance of an inflated sphere
 *  is the clearance directly (docs/method.md, "Collision model").
 *
 *  Accuracy of clearance(). A true signed distance, never above the exact clearance of the
 *  model: exact for primitives (FCL's analytic sphere-box, -cylinder, -capsule and -sphere
 *  routines, penetration depth when overlapping), within representationError() below the
 *  circle for the shell. Two limits, both documented in the tests: a sphere centre beyond
 *  the shell wall gets the depth of its sector's box (the nearest face of that box may be a
 *  side face once the centre is more than about (reach - R) tan(pi/M), 5 mm by default, past
 *  the wall): still negative, never a false "free". Meshes are surfaces: a penetrating sphere
 *  gets the depth of its deepest triangle contact, and a body wholly inside a closed mesh is
 *  not seen. FCL's own signed distance (DistanceRequest::enable_signed_distance) is not
 *  used: FCL 0.7 asserts in it for meshes (FCL issue #584); overlaps are measured with a
 *  collision query with contacts instead.
 *
 *  Thread safety. The geometry and the broadphase tree are built once and only read
 *  afterwards (FCL's collide/distance of one object against a manager are const traversals);
 *  each call uses its own local sphere objects, request and result, and a thread-local
 *  contact buffer. So concurrent const calls are safe without a lock, and none contend on one
 *  (test_fcl checks this against serial results). */
class FclChecker final : public Checker {
 public:
  /** \brief Throws SceneError for an invalid cavity and what validateObstacle
   *  (collision/scene.hpp) throws for an invalid obstacle (it also loads a mesh not yet
   *  loaded from meshFile). */
  FclChecker(BodyModel body, const Scene& scene, FclOptions options = {});
  ~FclChecker() override;
  FclChecker(const FclChecker&) = delete;
  FclChecker& operator=(const FclChecker&) = delete;

  std::string name() const override { return "fcl"; }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  Contact closest(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
  /** \brief R (1 - cos(pi / M)) with a cavity, else 0 (primitives and meshes are exact). */
  double representationError() const override;

  const Scene& scene() const;
  const FclOptions& options() const;
  /** \brief Number of FCL collision objects: conductor + M shell boxes (queried directly) +
   *  obstacles (in the broadphase tree). */
  std::size_t numObjects() const;

 private:
  struct Impl;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace ccplan
