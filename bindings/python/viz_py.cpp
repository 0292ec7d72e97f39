/** \file
 *  \brief Bindings behind ccplan.viz (python/ccplan/viz.py): the obstacle surfaces it draws and
 *  the HTML view, so Python and the CLI share one implementation (ccplan/viz/view.hpp). Private
 *  names (a leading underscore): the public API is ccplan.viz. */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

#include "ccplan/viz/view.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

void bindViz(py::module_& m) {
  using namespace ccplan;
  m.def(
      "_obstacle_surface",
      [](const Obstacle& o, int sides) {
        const SurfaceMesh s = obstacleSurface(o, sides);
        Eigen::MatrixX3d v(static_cast<Eigen::Index>(s.vertices.size()), 3);
        Eigen::MatrixX3i f(static_cast<Eigen::Index>(s.triangles.size()), 3);
        for (std::size_t i = 0; i < s.vertices.size(); ++i) v.row(static_cast<Eigen::Index>(i)) = s.vertices[i];
        for (std::size_t i = 0; i < s.triangles.size(); ++i)
          for (int c = 0; c < 3; ++c) f(static_cast<Eigen::Index>(i), c) = s.triangles[i][static_cast<std::size_t>(c)];
        return std::make_pair(v, f);
      },
      "obstacle"_a, "sides"_a = 32,
      "(vertices (V, 3) mm in the base frame, triangles (F, 3) int) of an obstacle's surface (C++ obstacleSurface).");
  m.def(
      "_view_html",
      [](const Scene& scene, const Eigen::MatrixXd& path, const Trajectory& trajectory, const std::string& plotlyJs,
         const Checker* checker, const std::string& title, const std::string& subtitle, int maxFrames) {
        std::vector<Eigen::VectorXd> p;
        for (Eigen::Index r = 0; r < path.rows(); ++r) p.push_back(path.row(r).transpose());
        ViewOptions o;
        o.title = title;
        o.subtitle = subtitle;
        o.maxFrames = maxFrames;
        py::gil_scoped_release release;
        return viewHtml(scene, p, trajectory, plotlyJs, checker, o);
      },
      "scene"_a, "path"_a, "trajectory"_a, "plotly_js"_a, "checker"_a = nullptr, "title"_a = "ccplan plan",
      "subtitle"_a = "", "max_frames"_a = 120, "The HTML text of the interactive view (C++ viewHtml).");
}
