#pragma once
/** \file collision/point_mesh_tree.hpp
 *  \brief Exact point-to-triangle-mesh distance over an AABB tree of the triangles: the
 *  mesh term of FclChecker's clearance and of the distance field's build and exact
 *  fallback (collision/sdf_checker.hpp). */

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ccplan/collision/scene.hpp"

namespace ccplan {

/** \brief Exact point-to-triangle-mesh distance (FclChecker's sphere-mesh pairs, the distance
 *  field's samples and its exact fallback). A sphere's signed distance to a mesh (a surface) is the distance of its centre to the
 *  nearest triangle minus its radius: what FCL's sphere-triangle distance gives when apart
 *  and its deepest sphere-triangle contact gives when overlapping (radius minus the centre's
 *  distance to the triangle), so one query covers both. FCL's own sphere-BVH distance fits a
 *  bounding volume to the probe on every call (an icosahedron's 12 vertices in a heap vector
 *  and an eigen decomposition) before it traverses; this is an AABB tree over the triangles
 *  in the mesh frame, traversed nearest child first and pruned against the best so far. */
class PointMeshTree {
 public:
  PointMeshTree(const Mesh& mesh, const Eigen::Isometry3d& pose) : toLocal_(pose.inverse()) {
    const std::size_t n = mesh.triangles.size();
    std::vector<Triangle> tris;
    tris.reserve(n);
    for (const auto& t : mesh.triangles)
      tris.push_back({mesh.vertices[static_cast<std::size_t>(t[0])], mesh.vertices[static_cast<std::size_t>(t[1])],
                       mesh.vertices[static_cast<std::size_t>(t[2])]});
    std::vector<int> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
    nodes_.reserve(2 * n);
    build(tris, order, 0, static_cast<int>(n), 0);
    // A leaf's triangles become blocks of kLeaf lanes (one block unless the depth bound cut
    // the splits short); a block of fewer repeats its last triangle (the same distance), so a
    // block is one branch-free evaluation.
    for (Node& node : nodes_) {
      if (node.count == 0) continue;
      const int first = static_cast<int>(leaves_.size());
      for (int k = 0; k < node.count; k += kLeaf) {
        Leaf leaf;
        for (int l = 0; l < kLeaf; ++l)
          leaf.set(l, tris[static_cast<std::size_t>(order[static_cast<std::size_t>(node.first + std::min(k + l, node.count - 1))])]);
        leaves_.push_back(leaf);
      }
      node.first = first;
      node.count = static_cast<int>(leaves_.size()) - first;
    }
  }

  /** \brief The world point p's distance to the mesh, if below `limit` (then true and *d is
   *  it); false when no triangle comes nearer than limit. */
  bool distance(const Eigen::Vector3d& world, double limit, double* d) const {
    if (!(limit > 0.0)) return false;
    const Eigen::Vector3d p = toLocal_ * world;
    double bestSq = limit * limit;  // inf stays inf
    bool found = false;
    std::array<int, kMaxDepth> stack;
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
      if (boxSq(node, p) >= bestSq) continue;
      if (node.count > 0) {
        for (int k = node.first; k < node.first + node.count; ++k) {
          const double sq = leaves_[static_cast<std::size_t>(k)].distanceSq(p);
          if (sq < bestSq) {
            bestSq = sq;
            found = true;
          }
        }
        continue;
      }
      const int a = node.first, b = node.first + 1;  // children are adjacent
      const double da = boxSq(nodes_[static_cast<std::size_t>(a)], p);
      const double db = boxSq(nodes_[static_cast<std::size_t>(b)], p);
      // Nearer child on top of the stack.
      if (da <= db) {
        if (db < bestSq) stack[top++] = b;
        if (da < bestSq) stack[top++] = a;
      } else {
        if (da < bestSq) stack[top++] = a;
        if (db < bestSq) stack[top++] = b;
      }
    }
    if (found) *d = std::sqrt(bestSq);
    return found;
  }

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
  };
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0;  // leaf: first block of leaves_ (first triangle while building); inner: first of its two adjacent children
    int count = 0;  // leaf: blocks (triangles while building, > 0); inner: 0
  };
  /** \brief Stack bound: the tree splits at the median, so its depth is about log2(n / kLeaf),
   *  and the stack holds at most one pending sibling per level. */
  static constexpr std::size_t kMaxDepth = 128;
  static constexpr int kLeaf = 4;

  static double boxSq(const Node& n, const Eigen::Vector3d& p) {
    return (n.lo - p).cwiseMax(p - n.hi).cwiseMax(0.0).squaredNorm();
  }

  /** \brief kLeaf triangles, lane by lane, with what their point distance needs precomputed.
   *  The squared distance of p to a triangle (a, b, c) is the least of its squared distances
   *  to the three edges as segments (clamped projections) and, where p's projection onto the
   *  plane falls inside (barycentric s, t >= 0, s + t <= 1, from the dual basis g0, g1 of the
   *  edges e0 = b - a, e1 = c - a), to that projection a + s e0 + t e1. Every lane computes
   *  both, no branch: the branches of the case-by-case form (Ericson, Real-Time Collision
   *  Detection, 5.1.5) are unpredictable in a query's walk. The face term is measured to the
   *  point a + s e0 + t e1 itself, not as the distance to the plane: a point of the triangle,
   *  so a projection rounded to "inside" (a sliver's ill-conditioned s, t) can only give more
   *  than the true distance, which the edges' terms then undercut. A triangle of no area has
   *  g0 = g1 = 0 (its face term is its corner a); an edge of no length gives its end point. */
  struct Leaf {
    using A = Eigen::Array<double, kLeaf, 1>;
    A ax, ay, az, e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z, g0x, g0y, g0z, g1x, g1y, g1z, inv0, inv1, inv2;

    void set(int l, const Triangle& t) {
      const Eigen::Vector3d e0 = t.b - t.a, e1 = t.c - t.a, e2 = t.c - t.b;
      const double g00 = e0.squaredNorm(), g01 = e0.dot(e1), g11 = e1.squaredNorm(), det = g00 * g11 - g01 * g01;
      const bool flat = !(det > 0.0);
      const Eigen::Vector3d g0 = flat ? Eigen::Vector3d::Zero() : Eigen::Vector3d((g11 * e0 - g01 * e1) / det);
      const Eigen::Vector3d g1 = flat ? Eigen::Vector3d::Zero() : Eigen::Vector3d((g00 * e1 - g01 * e0) / det);
      const auto put = [l](A& x, A& y, A& z, const Eigen::Vector3d& v) {
        x[l] = v.x();
        y[l] = v.y();
        z[l] = v.z();
      };
      put(ax, ay, az, t.a);
      put(e0x, e0y, e0z, e0);
      put(e1x, e1y, e1z, e1);
      put(e2x, e2y, e2z, e2);
      put(g0x, g0y, g0z, g0);
      put(g1x, g1y, g1z, g1);
      // An edge shorter than sqrt of the least normal double (1e-154 mm) counts as its end
      // point: its inverse would overflow, and inf times a zero dot product is NaN.
      const auto inverse = [](double sq) { return sq >= std::numeric_limits<double>::min() ? 1.0 / sq : 0.0; };
      inv0[l] = inverse(g00);
      inv1[l] = inverse(g11);
      inv2[l] = inverse(e2.squaredNorm());
    }

    /** \brief The least squared distance of p to the kLeaf triangles. */
    double distanceSq(const Eigen::Vector3d& p) const {
      const A vx = p.x() - ax, vy = p.y() - ay, vz = p.z() - az;
      // Every helper returns an evaluated A: an Eigen expression returned by `auto` would
      // refer to the helper's temporaries after it returns.
      const auto dot = [](const A& x, const A& y, const A& z, const A& u, const A& v, const A& w) -> A {
        return x * u + y * v + z * w;
      };
      // p - (the point at u along the edge e from the corner p - corner = (x, y, z)), squared.
      const auto rest = [](const A& x, const A& y, const A& z, const A& u, const A& ex, const A& ey, const A& ez) -> A {
        return (x - u * ex).square() + (y - u * ey).square() + (z - u * ez).square();
      };
      const auto segment = [&](const A& x, const A& y, const A& z, const A& ex, const A& ey, const A& ez,
                               const A& inv) -> A {
        return rest(x, y, z, (dot(x, y, z, ex, ey, ez) * inv).max(0.0).min(1.0), ex, ey, ez);
      };
      const A bx = vx - e0x, by = vy - e0y, bz = vz - e0z;  // p - b
      const A edges = segment(vx, vy, vz, e0x, e0y, e0z, inv0)
                          .min(segment(vx, vy, vz, e1x, e1y, e1z, inv1))
                          .min(segment(bx, by, bz, e2x, e2y, e2z, inv2));
      const A s = dot(vx, vy, vz, g0x, g0y, g0z), t = dot(vx, vy, vz, g1x, g1y, g1z);
      const A fx = vx - s * e0x - t * e1x, fy = vy - s * e0y - t * e1y, fz = vz - s * e0z - t * e1z;
      const A face = fx.square() + fy.square() + fz.square();
      const auto in = (s >= 0.0) && (t >= 0.0) && (s + t <= 1.0);
      return in.select(face.min(edges), edges).minCoeff();
    }
  };

  /** \brief Builds the node of tris[order[first, last)] at nodes_[index] (index == nodes_.size()
   *  for the root; children are appended in pairs). */
  void build(const std::vector<Triangle>& tris, std::vector<int>& order, int first, int last, int depth) {
    if (nodes_.empty()) nodes_.emplace_back();
    buildAt(tris, order, 0, first, last, depth);
  }
  void buildAt(const std::vector<Triangle>& tris, std::vector<int>& order, std::size_t index, int first, int last,
               int depth) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
    Eigen::Vector3d clo = lo, chi = hi;
    for (int i = first; i < last; ++i) {
      const Triangle& t = tris[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
      lo = lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
      hi = hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
      const Eigen::Vector3d m = (t.a + t.b + t.c) / 3.0;
      clo = clo.cwiseMin(m);
      chi = chi.cwiseMax(m);
    }
    nodes_[index].lo = lo;
    nodes_[index].hi = hi;
    if (last - first <= kLeaf || depth + 2 >= static_cast<int>(kMaxDepth)) {
      nodes_[index].first = first;
      nodes_[index].count = last - first;
      return;
    }
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int mid = first + (last - first) / 2;
    std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + last, [&](int x, int y) {
      const Triangle& s = tris[static_cast<std::size_t>(x)];
      const Triangle& t = tris[static_cast<std::size_t>(y)];
      return s.a[axis] + s.b[axis] + s.c[axis] < t.a[axis] + t.b[axis] + t.c[axis];
    });
    const std::size_t child = nodes_.size();
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[index].first = static_cast<int>(child);
    nodes_[index].count = 0;
    buildAt(tris, order, child, first, mid, depth + 1);
    buildAt(tris, order, child + 1, mid, last, depth + 1);
  }

  Eigen::Isometry3d toLocal_;
  std::vector<Node> nodes_;
  std::vector<Leaf, Eigen::aligned_allocator<Leaf>> leaves_;
};

}  // namespace ccplan
