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
    tris_.reserve(n);
    for (const auto& t : mesh.triangles)
      tris_.push_back({mesh.vertices[static_cast<std::size_t>(t[0])], mesh.vertices[static_cast<std::size_t>(t[1])],
                       mesh.vertices[static_cast<std::size_t>(t[2])]});
    std::vector<int> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
    nodes_.reserve(2 * n);
    build(order, 0, static_cast<int>(n), 0);
    std::vector<Triangle> sorted;
    sorted.reserve(n);
    for (int i : order) sorted.push_back(tris_[static_cast<std::size_t>(i)]);
    tris_ = std::move(sorted);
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
        for (int i = node.first; i < node.first + node.count; ++i) {
          const double sq = triangleSq(tris_[static_cast<std::size_t>(i)], p);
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
    int first = 0;  // leaf: first triangle; inner: first of its two adjacent children
    int count = 0;  // leaf: triangles (> 0); inner: 0
  };
  /** \brief Stack bound: the tree splits at the median, so its depth is about log2(n / kLeaf),
   *  and the stack holds at most one pending sibling per level. */
  static constexpr std::size_t kMaxDepth = 128;
  static constexpr int kLeaf = 4;

  static double boxSq(const Node& n, const Eigen::Vector3d& p) {
    return (n.lo - p).cwiseMax(p - n.hi).cwiseMax(0.0).squaredNorm();
  }

  /** \brief Squared distance of p to the triangle (Ericson, Real-Time Collision Detection,
   *  5.1.5, ClosestPtPointTriangle). */
  static double triangleSq(const Triangle& t, const Eigen::Vector3d& p) {
    const Eigen::Vector3d ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
    const Eigen::Vector3d bp = p - t.b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
      const double v = d1 / (d1 - d3);
      return (ap - v * ab).squaredNorm();
    }
    const Eigen::Vector3d cp = p - t.c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
      const double w = d2 / (d2 - d6);
      return (ap - w * ac).squaredNorm();
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
      const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      return (bp - w * (t.c - t.b)).squaredNorm();
    }
    const double denom = 1.0 / (va + vb + vc);
    const double v = vb * denom, w = vc * denom;
    return (ap - ab * v - ac * w).squaredNorm();
  }

  /** \brief Builds the node of order[first, last) at nodes_[index] (index == nodes_.size()
   *  for the root; children are appended in pairs). */
  void build(std::vector<int>& order, int first, int last, int depth) {
    if (nodes_.empty()) nodes_.emplace_back();
    buildAt(order, 0, first, last, depth);
  }
  void buildAt(std::vector<int>& order, std::size_t index, int first, int last, int depth) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
    Eigen::Vector3d clo = lo, chi = hi;
    for (int i = first; i < last; ++i) {
      const Triangle& t = tris_[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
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
      const Triangle& s = tris_[static_cast<std::size_t>(x)];
      const Triangle& t = tris_[static_cast<std::size_t>(y)];
      return s.a[axis] + s.b[axis] + s.c[axis] < t.a[axis] + t.b[axis] + t.c[axis];
    });
    const std::size_t child = nodes_.size();
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[index].first = static_cast<int>(child);
    nodes_[index].count = 0;
    buildAt(order, child, first, mid, depth + 1);
    buildAt(order, child + 1, mid, last, depth + 1);
  }

  Eigen::Isometry3d toLocal_;
  std::vector<Triangle> tris_;
  std::vector<Node> nodes_;
};

}  // namespace ccplan
