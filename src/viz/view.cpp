// The interactive HTML view (viz/view.hpp): the data as JSON, drawn by plotly.js in the browser.
#include "ccplan/viz/view.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "ccplan/kinematics/pcc.hpp"

namespace ccplan {
namespace {

using nlohmann::json;

// Two decimals (0.01 mm, 0.01 rad) are below what the eye resolves in the view and keep the
// file a few hundred kB.
double round2(double x) { return std::round(x * 100.0) / 100.0; }
double round4(double x) { return std::round(x * 1e4) / 1e4; }

constexpr int kTubeSides = 10;  // facets around the animated body

/** \brief A surface of revolution about the local z axis through (cx, cy): the profile
 *  (radius, z) swept with `sides` facets; a profile point of radius 0 is a pole. */
SurfaceMesh revolve(const std::vector<std::pair<double, double>>& profile, int sides) {
  SurfaceMesh m;
  const int n = std::max(3, sides);
  for (const auto& [r, z] : profile)
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  for (std::size_t ring = 0; ring + 1 < profile.size(); ++ring)
    for (int k = 0; k < n; ++k) {
      const int a = static_cast<int>(ring) * n + k, b = static_cast<int>(ring) * n + (k + 1) % n;
      m.triangles.push_back({a, b, b + n});
      m.triangles.push_back({a, b + n, a + n});
    }
  return m;
}

SurfaceMesh posed(SurfaceMesh m, const Eigen::Isometry3d& pose) {
  for (Eigen::Vector3d& v : m.vertices) v = pose * v;
  return m;
}

json meshJson(const SurfaceMesh& m, const std::string& name, const std::string& color, double opacity) {
  json x = json::array(), y = json::array(), z = json::array(), i = json::array(), j = json::array(),
       k = json::array();
  for (const Eigen::Vector3d& v : m.vertices) {
    x.push_back(round2(v.x()));
    y.push_back(round2(v.y()));
    z.push_back(round2(v.z()));
  }
  for (const auto& t : m.triangles) {
    i.push_back(t[0]);
    j.push_back(t[1]);
    k.push_back(t[2]);
  }
  return json{{"name", name}, {"color", color}, {"opacity", opacity}, {"x", x}, {"y", y}, {"z", z},
              {"i", i},       {"j", j},         {"k", k}};
}

json pointsJson(const Eigen::Matrix3Xd& p) {
  json x = json::array(), y = json::array(), z = json::array();
  for (Eigen::Index c = 0; c < p.cols(); ++c) {
    x.push_back(round2(p(0, c)));
    y.push_back(round2(p(1, c)));
    z.push_back(round2(p(2, c)));
  }
  return json{{"x", x}, {"y", y}, {"z", z}};
}

/** \brief The body as a tube of its real radius around the backbone points p: rings of
 *  `sides` vertices in parallel-transported frames, so the surface does not twist. */
Eigen::Matrix3Xd tubeVertices(const Eigen::Matrix3Xd& p, double radius, int sides) {
  const Eigen::Index n = p.cols();
  Eigen::Matrix3Xd out(3, n * sides);
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d t =
        (p.col(std::min<Eigen::Index>(k + 1, n - 1)) - p.col(std::max<Eigen::Index>(k - 1, 0))).normalized();
    normal = k == 0 ? Eigen::Vector3d(t.unitOrthogonal()) : Eigen::Vector3d((normal - normal.dot(t) * t).normalized());
    const Eigen::Vector3d binormal = t.cross(normal);
    for (int s = 0; s < sides; ++s) {
      const double a = 2.0 * M_PI * s / sides;
      out.col(k * sides + s) = p.col(k) + radius * (std::cos(a) * normal + std::sin(a) * binormal);
    }
  }
  return out;
}

json tubeFaces(Eigen::Index rings, int sides) {
  json i = json::array(), j = json::array(), k = json::array();
  for (Eigen::Index r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < sides; ++s) {
      const Eigen::Index a = r * sides + s, b = r * sides + (s + 1) % sides;
      for (const auto& t : {std::array<Eigen::Index, 3>{a, b, b + sides}, {a, b + sides, a + sides}}) {
        i.push_back(t[0]);
        j.push_back(t[1]);
        k.push_back(t[2]);
      }
    }
  return json{{"i", i}, {"j", j}, {"k", k}};
}

// The template: plotly.js and the data are pasted in at the two markers. Trace order: the
// scene meshes, start and goal arms, waypoints, tip path, then the animated arm and its tip.
const char* const kTemplate = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@</title>
<script type="text/javascript">@PLOTLY@</script>
<style>
body { font-family: sans-serif; margin: 0 12px; }
h2 { margin: 8px 0 2px 0; font-size: 18px; }
#subtitle, #status { font-size: 13px; color: #444; }
#scene { width: 100%; height: 68vh; }
.row { display: flex; }
.row > div { flex: 1; height: 30vh; min-width: 0; }
</style>
</head>
<body>
<h2 id="title"></h2>
<div id="subtitle"></div>
<div id="status"></div>
<div id="scene"></div>
<div class="row"><div id="joints"></div><div id="cables"></div></div>
<script type="application/json" id="ccplan-data">@DATA@</script>
<script type="text/javascript">
(function () {
  "use strict";
  const d = JSON.parse(document.getElementById("ccplan-data").textContent);
  document.getElementById("title").textContent = d.title;
  document.getElementById("subtitle").textContent = d.subtitle;
  const traces = [];
  for (const m of d.meshes) {
    traces.push({type: "mesh3d", name: m.name, x: m.x, y: m.y, z: m.z, i: m.i, j: m.j, k: m.k,
                 color: m.color, opacity: m.opacity, flatshading: true, showlegend: true,
                 hoverinfo: "name", lighting: {ambient: 0.6, diffuse: 0.7}});
  }
  const line3 = (p, name, color, width, dash) => ({type: "scatter3d", mode: "lines", name: name,
      x: p.x, y: p.y, z: p.z, line: {color: color, width: width, dash: dash || "solid"}});
  traces.push(line3(d.start_arm, "start", "#2ca02c", 6, "dash"));
  traces.push(line3(d.goal_arm, "goal", "#d62728", 6, "dash"));
  traces.push({type: "scatter3d", mode: "markers+text", name: "waypoints (tool)", x: d.waypoints.x,
               y: d.waypoints.y, z: d.waypoints.z, text: d.waypoints.x.map((_, i) => String(i)),
               marker: {size: 4, color: "#9467bd"}, textposition: "top center"});
  traces.push(line3(d.tip, "tip path", "#ff7f0e", 3));
  const arm = traces.length;
  const f0 = d.frames[0];
  traces.push({type: "mesh3d", name: "arm", showlegend: true, x: f0.tube.x, y: f0.tube.y, z: f0.tube.z,
               i: d.arm_faces.i, j: d.arm_faces.j, k: d.arm_faces.k, color: "#1f4e9c", flatshading: false,
               hoverinfo: "name"});
  traces.push({type: "scatter3d", mode: "markers", name: "tool", x: [f0.tool[0]], y: [f0.tool[1]],
               z: [f0.tool[2]], marker: {size: 4, color: "#000"}});
  const frames = d.frames.map((f, k) => ({name: String(k), traces: [arm, arm + 1],
      data: [{x: f.tube.x, y: f.tube.y, z: f.tube.z}, {x: [f.tool[0]], y: [f.tool[1]], z: [f.tool[2]]}]}));
  const step = (k) => ({label: d.frames[k].t.toFixed(2), method: "animate",
      args: [[String(k)], {mode: "immediate", frame: {duration: 0, redraw: true}, transition: {duration: 0}}]});
  const dt = d.frames.length > 1 ? 1000 * (d.frames[1].t - d.frames[0].t) : 50;
  const layout = {
    margin: {l: 0, r: 0, t: 10, b: 0}, legend: {x: 0, y: 1},
    scene: {aspectmode: "data", xaxis: {title: "x (mm)"}, yaxis: {title: "y (mm)"}, zaxis: {title: "z (mm)"},
            camera: {eye: {x: 1.2, y: -1.6, z: 0.9}}},
    sliders: [{active: 0, steps: d.frames.map((_, k) => step(k)), x: 0.1, len: 0.9, pad: {t: 10},
               currentvalue: {prefix: "t = ", suffix: " s"}}],
    updatemenus: [{type: "buttons", direction: "left", x: 0.0, y: 0, xanchor: "left", yanchor: "top",
                   pad: {t: 50}, showactive: false, buttons: [
      {label: "Play", method: "animate",
       args: [null, {fromcurrent: true, frame: {duration: Math.max(dt, 30), redraw: true}, transition: {duration: 0}}]},
      {label: "Pause", method: "animate",
       args: [[null], {mode: "immediate", frame: {duration: 0, redraw: false}, transition: {duration: 0}}]}]}]
  };
  const marker = (t) => [{type: "line", xref: "x", yref: "paper", x0: t, x1: t, y0: 0, y1: 1,
                          line: {color: "#888", width: 1, dash: "dot"}}];
  const plot2 = (id, series, title, unit) => Plotly.newPlot(id,
      series.names.map((n, c) => ({type: "scatter", mode: "lines", name: n, x: d.plots.t, y: series.values[c]})),
      {margin: {l: 50, r: 10, t: 30, b: 40}, title: {text: title, font: {size: 13}},
       xaxis: {title: "t (s)"}, yaxis: {title: unit}, shapes: marker(d.frames[0].t)},
      {displaylogo: false});
  const status = (k) => {
    const f = d.frames[k];
    document.getElementById("status").textContent = "frame " + k + " of " + (d.frames.length - 1) +
        ", t = " + f.t.toFixed(2) + " s" + (f.clearance === null ? "" : ", clearance " + f.clearance.toFixed(1) + " mm");
    for (const id of ["joints", "cables"]) Plotly.relayout(id, {shapes: marker(f.t)});
  };
  const gd = document.getElementById("scene");
  Plotly.newPlot(gd, traces, layout, {displaylogo: false}).then(() => Plotly.addFrames(gd, frames)).then(() => {
    gd.on("plotly_sliderchange", (e) => status(Number(e.step.args[0][0])));
    gd.on("plotly_animatingframe", (e) => status(Number(e.name)));
    status(0);
    document.body.setAttribute("data-ccplan-ready", "1");
  });
  plot2("joints", d.plots.joints, "joints q(t)", "rad");
  plot2("cables", d.plots.cables, "cable length changes dl(t)", "mm");
})();
</script>
</body>
</html>
)HTML";

void replaceOnce(std::string& text, const std::string& marker, const std::string& value) {
  const std::size_t at = text.find(marker);
  if (at != std::string::npos) text.replace(at, marker.size(), value);
}

std::string escapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

SurfaceMesh obstacleSurface(const Obstacle& o, int sides) {
  const int n = std::max(3, sides);
  std::vector<std::pair<double, double>> profile;
  switch (o.type) {
    case Obstacle::Type::Box: {
      SurfaceMesh m;
      const Eigen::Vector3d h = o.size / 2.0;
      for (int c = 0; c < 8; ++c)
        m.vertices.emplace_back((c & 1) ? h.x() : -h.x(), (c & 2) ? h.y() : -h.y(), (c & 4) ? h.z() : -h.z());
      // Two triangles per face, corners indexed by their (x, y, z) sign bits.
      const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
      }
      return posed(std::move(m), o.pose);
    }
    case Obstacle::Type::Cylinder:
      profile = {{0.0, -o.length / 2}, {o.radius, -o.length / 2}, {o.radius, o.length / 2}, {0.0, o.length / 2}};
      break;
    case Obstacle::Type::Sphere:
    case Obstacle::Type::Capsule: {
      // Two hemispheres, pulled apart by the capsule's length (0 for a sphere).
      const double half = o.type == Obstacle::Type::Capsule ? o.length / 2 : 0.0;
      const int rings = std::max(2, n / 4);
      for (int k = 0; k <= rings; ++k) {
        const double a = M_PI / 2 * k / rings;
        profile.emplace_back(o.radius * std::sin(a), -half - o.radius * std::cos(a));
      }
      for (int k = 0; k <= rings; ++k) {
        const double a = M_PI / 2 + M_PI / 2 * k / rings;
        profile.emplace_back(o.radius * std::sin(a), half - o.radius * std::cos(a));
      }
      break;
    }
    case Obstacle::Type::Mesh: {
      SurfaceMesh m;
      if (o.mesh) {
        m.vertices = o.mesh->vertices;
        m.triangles = o.mesh->triangles;
      }
      return posed(std::move(m), o.pose);
    }
  }
  return posed(revolve(profile, n), o.pose);
}

std::string viewHtml(const Scene& scene, const std::vector<Eigen::VectorXd>& path, const Trajectory& trajectory,
                     const std::string& plotlyJs, const Checker* checker, const ViewOptions& options) {
  if (plotlyJs.empty()) throw std::invalid_argument("view: the plotly.js text is empty");
  const Robot& robot = trajectory.robot();
  if (path.empty()) throw std::invalid_argument("view: the path is empty");
  for (std::size_t i = 0; i < path.size(); ++i)
    if (static_cast<std::size_t>(path[i].size()) != robot.dof())
      throw std::invalid_argument("view: path[" + std::to_string(i) + "] has " + std::to_string(path[i].size()) +
                                  " values, the robot has " + std::to_string(robot.dof()) + " joints");
  const BackboneGrid grid(robot, options.backboneSpacing);
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(grid.numPoints()));
  double zMin = -20.0, zMax = robot.totalLength();
  auto backboneOf = [&](const Eigen::VectorXd& q) {
    grid.compute(q, points);
    zMin = std::min(zMin, points.row(2).minCoeff());
    zMax = std::max(zMax, points.row(2).maxCoeff());
    return pointsJson(points);
  };

  json frames = json::array();
  const int nFrames = std::max(2, options.maxFrames);
  for (int k = 0; k < nFrames; ++k) {
    const double t = trajectory.duration() * k / (nFrames - 1);
    const TrajectoryState s = trajectory.state(t);
    backboneOf(s.position);
    json f{{"tube", pointsJson(tubeVertices(points, robot.bodyRadius(), kTubeSides))}};
    const Eigen::Vector3d tool = points.col(points.cols() - 1);
    f["tool"] = {round2(tool.x()), round2(tool.y()), round2(tool.z())};
    f["t"] = round4(s.time);
    if (checker) {
      const double c = checker->clearance(s.position);
      f["clearance"] = std::isfinite(c) ? json(round2(c)) : json(nullptr);
    } else {
      f["clearance"] = nullptr;
    }
    frames.push_back(std::move(f));
  }

  // The tip path and the 2-D plots at the trajectory's own period, at most 2000 samples.
  const double period = std::max(trajectory.options().period, trajectory.duration() / 2000.0);
  const Eigen::MatrixXd table = trajectory.sample(period);
  const std::size_t dof = robot.dof(), cables = robot.numCables();
  Eigen::Matrix3Xd tip(3, table.rows());
  for (Eigen::Index r = 0; r < table.rows(); ++r)
    tip.col(r) = toolPose(robot, table.row(r).segment(1, static_cast<Eigen::Index>(dof)).transpose()).translation();
  json t = json::array();
  for (Eigen::Index r = 0; r < table.rows(); ++r) t.push_back(round4(table(r, 0)));
  auto columns = [&](std::size_t first, std::size_t count, bool angles) {
    json values = json::array();
    for (std::size_t c = 0; c < count; ++c) {
      json v = json::array();
      const bool phi = angles && c % 2 == 1;
      for (Eigen::Index r = 0; r < table.rows(); ++r) {
        const double x = table(r, static_cast<Eigen::Index>(first + c));
        // phi is wrapped to [0, 2 pi): a gap where it crosses 0 / 2 pi, not a vertical line.
        if (phi && r > 0 && std::abs(x - table(r - 1, static_cast<Eigen::Index>(first + c))) > M_PI)
          v.push_back(nullptr);
        else
          v.push_back(angles ? round4(x) : round2(x));
      }
      values.push_back(std::move(v));
    }
    return values;
  };
  json jointNames = json::array(), cableNames = json::array();
  const std::vector<std::string> names = trajectory.columnNames();
  for (std::size_t c = 0; c < dof; ++c) jointNames.push_back(names[1 + c]);
  for (std::size_t c = 0; c < cables; ++c) cableNames.push_back(names[1 + dof + c]);

  Eigen::Matrix3Xd tools(3, static_cast<Eigen::Index>(path.size()));
  for (std::size_t i = 0; i < path.size(); ++i)
    tools.col(static_cast<Eigen::Index>(i)) = toolPose(robot, path[i]).translation();
  json startArm = backboneOf(path.front()), goalArm = backboneOf(path.back());

  json meshes = json::array();
  for (const Obstacle& o : scene.obstacles) {
    const SurfaceMesh m = obstacleSurface(o);
    for (const Eigen::Vector3d& v : m.vertices) {
      zMin = std::min(zMin, v.z());
      zMax = std::max(zMax, v.z());
    }
    meshes.push_back(meshJson(m, o.name, "#c9a227", 0.85));
  }
  if (scene.cavity) {
    const Cavity& c = *scene.cavity;
    const Eigen::Isometry3d axis(Eigen::Translation3d(c.center.x(), c.center.y(), 0.0));
    const double z0 = zMin - 20.0, z1 = zMax + 20.0;
    auto tube = [&](double r, bool solid) {
      return solid ? revolve({{0.0, z0}, {r, z0}, {r, z1}, {0.0, z1}}, 64) : revolve({{r, z0}, {r, z1}}, 96);
    };
    meshes.push_back(meshJson(posed(tube(c.shellRadius, false), axis), "shell", "#7f7f7f", 0.12));
    meshes.push_back(meshJson(posed(tube(c.shellRadius - c.dangerThreshold, false), axis), "danger band (shell)",
                              "#e45756", 0.08));
    meshes.push_back(meshJson(posed(tube(c.conductorRadius, true), axis), "conductor", "#5a5a5a", 0.6));
    meshes.push_back(meshJson(posed(tube(c.conductorRadius + c.dangerThreshold, false), axis),
                              "danger band (conductor)", "#e45756", 0.15));
  }

  const json data{{"title", options.title},
                  {"subtitle", options.subtitle},
                  {"meshes", meshes},
                  {"start_arm", startArm},
                  {"goal_arm", goalArm},
                  {"waypoints", pointsJson(tools)},
                  {"tip", pointsJson(tip)},
                  {"frames", frames},
                  {"arm_faces", tubeFaces(points.cols(), kTubeSides)},
                  {"plots",
                   {{"t", t},
                    {"joints", {{"names", jointNames}, {"values", columns(1, dof, true)}}},
                    {"cables", {{"names", cableNames}, {"values", columns(1 + dof, cables, false)}}}}}};
  // "</" inside a <script> element would end it; "<\/" is the same JSON string.
  std::string text = data.dump();
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  std::string html = kTemplate;
  replaceOnce(html, "@TITLE@", escapeHtml(options.title));
  replaceOnce(html, "@DATA@", text);
  replaceOnce(html, "@PLOTLY@", plotlyJs);  // last: plotly.js is not searched for markers
  return html;
}

void writeViewHtml(const std::string& file, const Scene& scene, const std::vector<Eigen::VectorXd>& path,
                   const Trajectory& trajectory, const std::string& plotlyJs, const Checker* checker,
                   const ViewOptions& options) {
  const std::string html = viewHtml(scene, path, trajectory, plotlyJs, checker, options);
  std::ofstream out(file, std::ios::binary);
  out << html;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + file);
}

}  // namespace ccplan
