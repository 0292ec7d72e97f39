#pragma once
/** \file collision/distance_field.hpp
 *  \brief The scene's 3-D obstacles as a distance field: exact point queries (ObstacleDistance)
 *  and a regular grid of their samples (DistanceGrid), built in parallel and cached on disk.
 *  SdfChecker (collision/sdf_checker.hpp) reads spheres' clearances from it. */

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ccplan/collision/point_mesh_tree.hpp"
#include "ccplan/collision/scene.hpp"

namespace ccplan {

/** \brief Exact distance of a point to the scene's obstacles, mm: the minimum over obstacles
 *  of the signed distance to a primitive (box, cylinder, capsule, sphere: negative inside)
 *  and the unsigned distance to a mesh's triangles (a mesh is a surface, as in FclChecker).
 *  Both are 1-Lipschitz, so their minimum is. The cavity is not included. */
class ObstacleDistance {
 public:
  /** \brief Checks every obstacle with validateObstacle (collision/scene.hpp), which also
   *  loads a mesh not yet loaded, and throws what it throws. */
  explicit ObstacleDistance(const Scene& scene);

  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  /** \brief The obstacle's name as FclChecker names it ("obstacles[2] (box)" unless named). */
  const std::string& name(std::size_t i) const { return names_[i]; }
  /** \brief World AABB of every obstacle together (lo > hi when there are none). */
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  /** \brief min(limit, distance to the nearest obstacle); *which = its index, or -1 if none
   *  is nearer than limit. Obstacles whose bounding box is at least limit away are skipped. */
  double distance(const Eigen::Vector3d& p, double limit, int* which = nullptr) const;

 private:
  struct Item {
    Obstacle::Type type = Obstacle::Type::Box;
    Eigen::Isometry3d toLocal = Eigen::Isometry3d::Identity();
    Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half sizes; cylinder/capsule (r, r, half length)
    double radius = 0.0;
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // world AABB
    std::shared_ptr<const PointMeshTree> mesh;
  };
  double itemDistance(const Item& item, const Eigen::Vector3d& p, double limit) const;

  std::vector<Item> items_;
  std::vector<std::string> names_;
  Eigen::AlignedBox3d bounds_;
};

/** \brief Options of the distance grid (and of SdfChecker). */
struct SdfOptions {
  /** \brief Grid spacing h, mm. The interpolation error bound is h sqrt(3) / 2 (docs/sdf.md). */
  double cell = 3.0;
  /** \brief Samples are min(distance, band), mm: beyond the band only the fact that an obstacle
   *  is at least that far is kept (the cavity's own clearance is at most about 80 mm, so a
   *  larger band changes nothing a planner sees). In [4 cell, 10000]. */
  double band = 160.0;
  /** \brief Directory of the on-disk cache; empty: $CCPLAN_CACHE_DIR, else
   *  $XDG_CACHE_HOME/ccplan, else $HOME/.cache/ccplan. */
  std::string cacheDir;
  /** \brief Read and write the on-disk cache (the in-process cache is always used). */
  bool diskCache = true;
  /** \brief Build threads; 0 = std::thread::hardware_concurrency(). */
  int threads = 0;
};

/** \brief Where a grid came from and what it cost. */
struct GridInfo {
  std::string source;   ///< "built", "disk" (cache file) or "memory" (shared in this process)
  double seconds = 0.0; ///< build or load time
  std::string file;     ///< cache file path ("" without disk cache)
  std::string cacheNote;  ///< why a cache file was not used or not written ("" if it was)
};

/** \brief Samples of min(ObstacleDistance, band) on a regular grid, each rounded down to a
 *  float (so every sample is a lower bound of the distance at its node). */
class DistanceGrid {
 public:
  /** \brief The grid for these obstacles over the axis-aligned box [lo, hi] (enlarged to whole
   *  blocks: the cells per axis, n - 1, are a multiple of kBlock): from the in-process cache,
   *  else from the disk cache if its header, key and checksum match, else built by exact
   *  queries on options.threads threads (then written to the cache atomically). The key
   *  hashes the obstacles' types, sizes, poses and mesh triangles, the box and the settings. */
  static std::shared_ptr<const DistanceGrid> obtain(const Scene& scene, const ObstacleDistance& obstacles,
                                                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                                    const SdfOptions& options, GridInfo* info = nullptr);

  /** \brief The default cache directory (SdfOptions::cacheDir). */
  static std::string defaultCacheDir();

  const Eigen::Vector3d& origin() const { return origin_; }
  double cell() const { return cell_; }
  double band() const { return band_; }
  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  const float* data() const { return values_.data(); }
  std::size_t numNodes() const { return values_.size(); }
  std::size_t bytes() const { return values_.size() * sizeof(float); }
  /** \brief Largest |sample|, mm (bounds the float rounding of the samples). */
  double maxAbs() const { return maxAbs_; }
  /** \brief Slope bound of the trilinear interpolant I of the samples by level: wherever
   *  I(x) lies in level bin b = [levelLo() + b levelWidth(), levelLo() + (b + 1) levelWidth()],
   *  |grad I(x)| <= levelSlope()[b]. Computed from the samples (docs/sdf.md, "Lipschitz
   *  constant by level"): for each cell, each partial derivative of I is a bilinear blend of
   *  the cell's four edge slopes along that axis, so |grad I| <= sqrt(a_x^2 + a_y^2 + a_z^2)
   *  with a_k the largest |edge slope| along axis k, and the cell's values lie between its
   *  smallest and largest corner; that cell bound is entered in every bin the range meets. */
  const std::vector<double>& levelSlope() const { return levelSlope_; }
  double levelLo() const { return levelLo_; }
  double levelWidth() const { return levelWidth_; }
  /** \brief Cells per block edge of blockMin(). */
  static constexpr int kBlock = 4;
  /** \brief Blocks per axis: block (a, b, c) holds the cells (i, j, k) with i / kBlock = a, ... */
  const std::array<int, 3>& blocks() const { return blocks_; }
  /** \brief The smallest sample at the corners of each block's cells (x fastest): a lower
   *  bound of I over the block, since I is a convex combination of its cell's corners. */
  const std::vector<float>& blockMin() const { return blockMin_; }

  /** \brief The 128-bit key (hex) the caches use. */
  const std::string& key() const { return key_; }
  float at(int i, int j, int k) const {
    return values_[(static_cast<std::size_t>(k) * static_cast<std::size_t>(n_[1]) + static_cast<std::size_t>(j)) *
                       static_cast<std::size_t>(n_[0]) +
                   static_cast<std::size_t>(i)];
  }

  /** \brief Writes the grid to a cache file (temporary file + rename). Throws
   *  std::runtime_error on an I/O error. */
  void save(const std::string& path) const;
  /** \brief Reads a cache file; null (and *why) unless its magic, version, key, sizes and
   *  payload checksum all match. */
  static std::shared_ptr<DistanceGrid> load(const std::string& path, const std::string& key, std::string* why);

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 0.0, band_ = 0.0, maxAbs_ = 0.0;
  std::array<int, 3> n_{{0, 0, 0}};
  /** \brief Fills levelSlope_ and blockMin_ from the samples on `threads` threads. */
  void computeLevelSlopes(int threads);

  std::vector<float> values_;
  std::vector<double> levelSlope_;
  std::vector<float> blockMin_;
  std::array<int, 3> blocks_{{0, 0, 0}};
  double levelLo_ = 0.0, levelWidth_ = 1.0;
  std::string key_;
};

}  // namespace ccplan
