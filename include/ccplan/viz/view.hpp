/** \file
 *  \brief The interactive 3-D view of a plan: one self-contained HTML file (plotly.js inline,
 *  no server, opens offline) with the chamber, the obstacles, the arm animated along the
 *  trajectory (time slider, play button), the tool-tip path and the joint and cable plots.
 *
 *  The HTML template and the data it is filled with are built here only: the CLI
 *  (`ccplan plan --out DIR`) and Python (`ccplan.viz.write_view`) both call viewHtml. plotly.js
 *  itself is not part of ccplan; the caller passes its text (the plotly Python package's
 *  plotly.min.js). */
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "ccplan/collision/checker.hpp"
#include "ccplan/kinematics/robot.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan {

/** \brief A triangle mesh in the robot base frame, mm. */
struct SurfaceMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/** \brief The surface of an obstacle in the base frame: the primitives tessellated with
 *  `sides` facets around (cylinders and capsules along their local z axis, centred), a mesh
 *  obstacle's own triangles posed. */
SurfaceMesh obstacleSurface(const Obstacle& obstacle, int sides = 32);

/** \brief What viewHtml draws besides the trajectory. */
struct ViewOptions {
  std::string title = "ccplan plan";
  std::string subtitle;          ///< one line under the title (planner, checker, metrics)
  int maxFrames = 120;           ///< animation frames, evenly spaced in time (>= 2)
  double backboneSpacing = 5.0;  ///< mm between drawn backbone points
};

/** \brief The HTML text of the view: the scene, the waypoints of `path` and the arm along
 *  `trajectory` (its robot), each frame labelled with its time and, when `checker` is given,
 *  its clearance. plotlyJs is the text of plotly.min.js, embedded inline.
 *  Throws std::invalid_argument for an empty plotlyJs or path, or a path of the wrong size. */
std::string viewHtml(const Scene& scene, const std::vector<Eigen::VectorXd>& path, const Trajectory& trajectory,
                     const std::string& plotlyJs, const Checker* checker = nullptr,
                     const ViewOptions& options = {});

/** \brief Writes viewHtml(...) to file; std::runtime_error naming the file if it cannot. */
void writeViewHtml(const std::string& file, const Scene& scene, const std::vector<Eigen::VectorXd>& path,
                   const Trajectory& trajectory, const std::string& plotlyJs, const Checker* checker = nullptr,
                   const ViewOptions& options = {});

}  // namespace ccplan
