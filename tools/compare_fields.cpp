// The measurement behind the sdf checker's choice of how to build its distance field
// (docs/sdf.md, "Why exact queries"): ccplan's grid of exact point-to-mesh distances against
// OpenVDB's mesh-to-volume conversion and octomap's DynamicEDT3D (a Euclidean distance
// transform of an occupancy grid), on the same meshes, cell and band. For each: the build's
// wall time, its memory, and the error of its trilinear read against the exact distance at
// random points near the surfaces. The certified checker needs a field whose read never exceeds
// the exact distance by more than a stated bound (h sqrt(3) / 2 for exact samples); the
// "over" column is the largest excess seen, in units of that bound.
//
// The meshes are the scene's mesh obstacles (the primitives have closed forms and need no
// field). Built only with -DCCPLAN_BUILD_FIELD_COMPARISON=ON (needs libopenvdb-dev and
// libdynamicedt3d-dev):
//   build/tools/compare_fields                       # the insulator scene, 3 mm cells
//   build/tools/compare_fields --cell 2 --band 40 --samples 50000
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <dynamicEDT3D/dynamicEDT3D.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>

#include "ccplan/collision/distance_field.hpp"
#include "ccplan/collision/scene.hpp"

using namespace ccplan;

namespace {

double seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/** The error of one field's read r(x) against the exact distance d(x) over the samples. */
struct Errors {
  double over = 0.0, under = 0.0, sumSq = 0.0;  // max(r - d), max(d - r)
  std::size_t n = 0;
  void add(double read, double exact) {
    over = std::max(over, read - exact);
    under = std::max(under, exact - read);
    sumSq += (read - exact) * (read - exact);
    ++n;
  }
};

/** Trilinear read of node values value(i, j, k) at origin + cell (i, j, k), clamped to the grid. */
template <class Value>
double trilinear(const Eigen::Vector3d& x, const Eigen::Vector3d& origin, double cell, const int n[3], Value value) {
  const Eigen::Vector3d u = (x - origin) / cell;
  int i[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    i[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, n[a] - 2);
    t[a] = std::clamp(u[a] - i[a], 0.0, 1.0);
  }
  double c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const double a = value(i[0], i[1] + dy, i[2] + dz), b = value(i[0] + 1, i[1] + dy, i[2] + dz);
      c[dy][dz] = a + t[0] * (b - a);
    }
  const double c0 = c[0][0] + t[1] * (c[1][0] - c[0][0]), c1 = c[0][1] + t[1] * (c[1][1] - c[0][1]);
  return c0 + t[2] * (c1 - c0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ccplan's exact-sample distance grid against OpenVDB and DynamicEDT3D on a scene's meshes"};
  std::string scenePath = std::string(CCPLAN_SOURCE_DIR) + "/scenes/gis550_insulators.json";
  double cell = 3.0, band = 40.0, near = 20.0;
  std::size_t samples = 20000;
  app.add_option("--scene", scenePath, "scene file");
  app.add_option("--cell", cell, "grid spacing h, mm")->check(CLI::Range(0.5, 20.0));
  app.add_option("--band", band, "distances kept up to this, mm (OpenVDB: its band width)")->check(CLI::Range(5.0, 200.0));
  app.add_option("--near", near, "error measured at points within this of a surface, mm")->check(CLI::Range(0.5, 200.0));
  app.add_option("--samples", samples, "random points near the surfaces")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  Scene meshes;
  try {
    const Scene scene = loadScene(scenePath);
    for (const Obstacle& o : scene.obstacles)
      if (o.type == Obstacle::Type::Mesh) meshes.obstacles.push_back(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_fields: %s\n", e.what());
    return 2;
  }
  if (meshes.obstacles.empty()) {
    std::fprintf(stderr, "compare_fields: the scene has no mesh obstacles\n");
    return 2;
  }
  meshes.source = "compare_fields";
  const ObstacleDistance exact(meshes);
  const Eigen::Vector3d lo = exact.bounds().min().array() - (band + 2.0 * cell);
  const Eigen::Vector3d hi = exact.bounds().max().array() + (band + 2.0 * cell);
  std::size_t triangles = 0;
  for (const Obstacle& o : meshes.obstacles) triangles += o.mesh->triangles.size();
  std::printf("%zu meshes, %zu triangles; cell %.3g mm, band %.3g mm, box %.0f x %.0f x %.0f mm\n",
              meshes.obstacles.size(), triangles, cell, band, hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z());

  // The sample points: uniform in the box, kept within `near` of a surface.
  std::mt19937 rng(20251219);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  std::vector<double> truth;
  while (points.size() < samples) {
    const Eigen::Vector3d x(lo.x() + (hi.x() - lo.x()) * u(rng), lo.y() + (hi.y() - lo.y()) * u(rng),
                            lo.z() + (hi.z() - lo.z()) * u(rng));
    const double d = exact.distance(x, near);
    if (d < near) {
      points.push_back(x);
      truth.push_back(d);
    }
  }
  const double bound = 0.5 * std::sqrt(3.0) * cell;

  std::printf("\n| field | build, wall s | memory MB | max over exact, mm | over / (h sqrt(3)/2) | max under exact, mm | RMS error, mm |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  const auto row = [&](const char* name, double buildS, double mb, const Errors& e) {
    std::printf("| %s | %.2f | %.1f | %.3f | %.2f | %.3f | %.3f |\n", name, buildS, mb, e.over, e.over / bound, e.under,
                std::sqrt(e.sumSq / static_cast<double>(e.n)));
  };

  // ccplan: exact samples on every node of the box (both cores), read by trilinear interpolation.
  {
    SdfOptions o;
    o.cell = cell;
    o.band = std::max(band, 4.0 * cell);
    o.diskCache = false;
    std::shared_ptr<const DistanceGrid> grid;
    const double t = seconds([&] { grid = DistanceGrid::obtain(meshes, exact, lo, hi, o); });
    const int n[3] = {grid->nx(), grid->ny(), grid->nz()};
    Errors e;
    for (std::size_t k = 0; k < points.size(); ++k)
      e.add(trilinear(points[k], grid->origin(), grid->cell(), n, [&](int i, int j, int l) { return grid->at(i, j, l); }),
            truth[k]);
    row("ccplan: exact samples (PointMeshTree)", t, static_cast<double>(grid->bytes()) / 1e6, e);
  }

  // OpenVDB: unsigned distance within a narrow band of band / cell voxels (the meshes are
  // surfaces, not closed solids), node-centred like ccplan's grid.
  {
    openvdb::initialize();
    std::vector<openvdb::Vec3s> vertices;
    std::vector<openvdb::Vec3I> faces;
    for (const Obstacle& o : meshes.obstacles) {
      const auto base = static_cast<unsigned>(vertices.size());
      for (const Eigen::Vector3d& v : o.mesh->vertices) {
        const Eigen::Vector3d w = o.pose * v;
        vertices.emplace_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
      }
      for (const auto& f : o.mesh->triangles)
        faces.emplace_back(base + static_cast<unsigned>(f[0]), base + static_cast<unsigned>(f[1]),
                           base + static_cast<unsigned>(f[2]));
    }
    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(cell);
    openvdb::FloatGrid::Ptr grid;
    const double t = seconds([&] {
      grid = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(
          *xform, vertices, faces, std::vector<openvdb::Vec4I>(), static_cast<float>(band / cell));
    });
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
    Errors e;
    for (std::size_t k = 0; k < points.size(); ++k)
      e.add(sampler.wsSample(openvdb::Vec3R(points[k].x(), points[k].y(), points[k].z())), truth[k]);
    row("OpenVDB 10: meshToUnsignedDistanceField", t, static_cast<double>(grid->memUsage()) / 1e6, e);
  }

  // DynamicEDT3D: the voxels the surfaces pass through are occupied (each triangle sampled at
  // a quarter cell), then the distance transform gives each voxel centre its distance to the
  // nearest occupied centre.
  {
    int n[3];
    for (int a = 0; a < 3; ++a) n[a] = static_cast<int>(std::ceil((hi[a] - lo[a]) / cell)) + 1;
    const int maxCells = static_cast<int>(std::ceil(band / cell)) + 1;
    DynamicEDT3D edt(maxCells * maxCells);
    const double t = seconds([&] {
      edt.initializeEmpty(n[0], n[1], n[2], true);
      for (const Obstacle& o : meshes.obstacles)
        for (const auto& f : o.mesh->triangles) {
          const Eigen::Vector3d a = o.pose * o.mesh->vertices[static_cast<std::size_t>(f[0])];
          const Eigen::Vector3d b = o.pose * o.mesh->vertices[static_cast<std::size_t>(f[1])];
          const Eigen::Vector3d c = o.pose * o.mesh->vertices[static_cast<std::size_t>(f[2])];
          const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
          const int steps = std::max(1, static_cast<int>(std::ceil(4.0 * longest / cell)));
          for (int i = 0; i <= steps; ++i)
            for (int j = 0; i + j <= steps; ++j) {
              const Eigen::Vector3d p = a + (b - a) * (double(i) / steps) + (c - a) * (double(j) / steps);
              const Eigen::Vector3d v = (p - lo) / cell;
              edt.occupyCell(static_cast<int>(std::lround(v.x())), static_cast<int>(std::lround(v.y())),
                             static_cast<int>(std::lround(v.z())));
            }
        }
      edt.update();
    });
    Errors e;
    for (std::size_t k = 0; k < points.size(); ++k)
      e.add(trilinear(points[k], lo, cell, n, [&](int i, int j, int l) { return edt.getDistance(i, j, l) * cell; }),
            truth[k]);
    // DynamicEDT3D stores per cell its distance, its nearest obstacle, a queue flag and more.
    const double mb = static_cast<double>(n[0]) * n[1] * n[2] * 28.0 / 1e6;
    row("DynamicEDT3D (octomap 1.9): occupancy EDT", t, mb, e);
  }
  std::printf("\n%zu points within %.3g mm of a surface; h sqrt(3)/2 = %.3f mm\n", points.size(), near, bound);
  return 0;
}
