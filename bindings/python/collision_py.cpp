/** \file collision_py.cpp
 *  \brief Python bindings of scenes and collision checking (collision/scene.hpp, body_model.hpp,
 *  checker.hpp, annulus_checker.hpp, make_checker.hpp) and of the C-space motion
 *  (motion/certified_motion.hpp). SceneError (a runtime_error in C++) is a ValueError here:
 *  bad input. */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/collision/body_model.hpp"
#include "ccplan/collision/checker.hpp"
#include "ccplan/collision/make_checker.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ccplan {
namespace {

/** JSON text of a Python dict; numpy arrays and scalars become lists and numbers. */
std::string dictToJson(const py::dict& d) {
  py::module_ json = py::module_::import("json");
  py::cpp_function toBuiltin([](py::object o) -> py::object {
    if (py::hasattr(o, "tolist")) return o.attr("tolist")();
    throw py::type_error("scene value of type " + std::string(py::str(py::type::of(o).attr("__name__"))) +
                         " is not JSON serialisable");
  });
  return json.attr("dumps")(d, "default"_a = toBuiltin, "allow_nan"_a = false).cast<std::string>();
}

Scene sceneFromDict(const py::dict& d, const std::string& baseDir) { return parseScene(dictToJson(d), baseDir, "dict"); }

std::shared_ptr<Checker> makeCheckerFor(const py::object& scene, const std::optional<std::string>& name,
                                        const Robot* robot, double sphereSpacing, double bodyMargin,
                                        bool ignoreObstacles) {
  const BodyModel body(robotOr(robot), sphereSpacing, bodyMargin);
  return std::const_pointer_cast<Checker>(makeChecker(name.value_or(""), toScene(scene), body, ignoreObstacles));
}

}  // namespace

Scene toScene(const py::object& o) {
  if (o.is_none()) return Scene::defaultScene();
  if (py::isinstance<Scene>(o)) return o.cast<Scene>();
  if (py::isinstance<py::dict>(o)) return sceneFromDict(o.cast<py::dict>(), ".");
  py::module_ os = py::module_::import("os");
  if (py::isinstance<py::str>(o) || py::isinstance(o, os.attr("PathLike")))
    return loadScene(os.attr("fspath")(o).cast<std::string>());
  throw py::type_error("scene must be None, a ccplan.Scene, a dict or a path, not " +
                       std::string(py::str(py::type::of(o).attr("__name__"))));
}

}  // namespace ccplan

void bindCollision(py::module_& m) {
  using namespace ccplan;
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);

  // ---------------------------------------------------------------- collision/scene.hpp
  py::class_<Cavity>(m, "Cavity",
                     "The annular GIS cavity between conductor and shell, axes parallel to the base z axis "
                     "(C++ Cavity; the paper's Fig. 7). mm.")
      .def(py::init([](const Eigen::Vector2d& center, double shell, double conductor, double danger) {
             return Cavity{center, shell, conductor, danger};
           }),
           "center"_a = Eigen::Vector2d(-150.0, 0.0), "shell_radius"_a = 250.0, "conductor_radius"_a = 50.0,
           "danger_threshold"_a = 10.0)
      .def_property_readonly(
          "center", [](const Cavity& c) { return Eigen::Vector2d(c.center); }, "O = (Ox, Oy), mm")
      .def_readonly("shell_radius", &Cavity::shellRadius, "R, mm")
      .def_readonly("conductor_radius", &Cavity::conductorRadius, "r_c, mm")
      .def_readonly("danger_threshold", &Cavity::dangerThreshold, "d_thr, mm")
      .def("validate", [](const Cavity& c) { validateCavity(c); }, "Raises SceneError for bad numbers.")
      .def("__repr__", [](const Cavity& c) {
        std::ostringstream os;
        os << "Cavity(center=[" << c.center.x() << ", " << c.center.y() << "], shell_radius=" << c.shellRadius
           << ", conductor_radius=" << c.conductorRadius << ", danger_threshold=" << c.dangerThreshold << ")";
        return os.str();
      });

  py::class_<Obstacle>(m, "Obstacle",
                       "A 3-D obstacle of a scene (C++ Obstacle). mm; pose in the base frame. Read-only: "
                       "scenes are built from their JSON schema (Scene.from_dict / from_json / from_file), "
                       "which validates every obstacle.")
      .def_property_readonly("type", [](const Obstacle& o) { return std::string(obstacleTypeName(o.type)); },
                             "'box', 'cylinder', 'sphere', 'capsule' or 'mesh'")
      .def_readonly("name", &Obstacle::name)
      .def_property_readonly("size", [](const Obstacle& o) { return Eigen::Vector3d(o.size); }, "box edge lengths")
      .def_readonly("radius", &Obstacle::radius)
      .def_readonly("length", &Obstacle::length)
      .def_readonly("mesh_file", &Obstacle::meshFile)
      .def_readonly("scale", &Obstacle::scale)
      .def_property_readonly("pose", [](const Obstacle& o) { return Eigen::Matrix4d(o.pose.matrix()); }, "4x4 frame")
      .def("__repr__", [](const Obstacle& o) { return "Obstacle(type='" + std::string(obstacleTypeName(o.type)) + "', name='" + o.name + "')"; });

  py::class_<Scene>(m, "Scene",
                    "A GIS scene: an optional cavity and 3-D obstacles (C++ Scene). Build with "
                    "Scene.default_scene(), Scene.from_file(path), Scene.from_json(text) or Scene.from_dict(d).")
      .def(py::init<>(), "An empty scene (no cavity, no obstacles).")
      .def_static("default_scene", &Scene::defaultScene,
                  "docs/method.md's default: O = (-150, 0), R = 250, r_c = 50, d_thr = 10 mm (C++ defaultScene).")
      .def_static("from_file", &loadScene, "path"_a, "Loads a JSON scene file (C++ loadScene). Raises SceneError.")
      .def_static("from_json", &parseScene, "text"_a, "base_dir"_a = ".", "source_name"_a = "scene",
                  "Parses JSON text; relative mesh paths against base_dir (C++ parseScene). Raises SceneError.")
      .def_static("from_dict", &sceneFromDict, "d"_a, "base_dir"_a = ".",
                  "A scene from a dict with the JSON file's schema (json.dumps, then C++ parseScene); numpy "
                  "arrays are allowed as values. Raises SceneError.")
      .def_readonly("cavity", &Scene::cavity, "Cavity or None")
      .def_property_readonly(
          "obstacles", [](const Scene& sc) { return py::tuple(py::cast(sc.obstacles)); },
          "tuple of Obstacle (a Scene is immutable: build a new one from a dict to change it)")
      .def_readonly("source", &Scene::source, "the file it came from, or 'default'")
      .def("__repr__", [](const Scene& s) {
        return "Scene(source='" + s.source + "', cavity=" + (s.cavity ? "yes" : "None") +
               ", obstacles=" + std::to_string(s.obstacles.size()) + ")";
      });
  m.def("default_scene", &Scene::defaultScene, "Same as Scene.default_scene().");
  m.def("load_scene", &loadScene, "path"_a, "Same as Scene.from_file(path) (C++ loadScene).");
  m.def("parse_scene", &parseScene, "text"_a, "base_dir"_a = ".", "source_name"_a = "scene",
        "Same as Scene.from_json (C++ parseScene).");
  m.def("to_scene", &toScene, "scene"_a,
        "None -> default scene; a Scene; a dict (the JSON schema); a str / os.PathLike path to a JSON file.");

  // ---------------------------------------------------------------- collision/body_model.hpp, collision/checker.hpp
  py::class_<BodyModel>(m, "BodyModel",
                        "Equidistant bounding spheres along the backbone (C++ BodyModel; the paper's Fig. 6).")
      .def(py::init([](const Robot* robot, double spacing, double margin) { return BodyModel(robotOr(robot), spacing, margin); }),
           "robot"_a = nullptr, "spacing"_a = 10.0, "margin"_a = 0.0)
      .def_property_readonly("robot", &BodyModel::robot)
      .def_property_readonly("num_spheres", &BodyModel::numSpheres)
      .def_property_readonly("sphere_radius", &BodyModel::sphereRadius, "mm, includes the margin")
      .def_property_readonly("spacing", &BodyModel::spacing, "largest arc-length gap between centres, mm")
      .def_property_readonly("margin", &BodyModel::margin)
      .def_property_readonly(
          "arc_lengths",
          [](const BodyModel& b) {
            const auto& a = b.grid().arcLengths();
            return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(a.data(), static_cast<Eigen::Index>(a.size())));
          })
      .def(
          "centres",
          [](const BodyModel& b, const Eigen::VectorXd& q) {
            return pointsFor(b.robot(), q, b.numSpheres(), [&](Eigen::Matrix3Xd& pts) { b.centres(q, pts); });
          },
          "q"_a, "(num_spheres, 3) sphere centres (C++ centres, transposed).");

  py::class_<Contact>(m, "Contact", "The closest approach of the body to the scene (C++ Contact).")
      .def_readonly("clearance", &Contact::clearance, "signed mm, < 0 inside the danger zone")
      .def_readonly("sphere", &Contact::sphere, "closest sphere (base = 0), -1 if none")
      .def_readonly("arc_length", &Contact::arcLength, "of that sphere's centre, mm")
      .def_readonly("obstacle", &Contact::obstacle, "'conductor', 'shell', 'obstacles[2] (box)', ...")
      .def("__repr__", [](const Contact& c) {
        std::ostringstream os;
        os << "Contact(clearance=" << c.clearance << ", sphere=" << c.sphere << ", obstacle='" << c.obstacle << "')";
        return os.str();
      });

  py::class_<MotionCheck>(m, "MotionCheck", "Outcome of a certified motion check (C++ MotionCheck).")
      .def_readonly("valid", &MotionCheck::valid)
      .def_readonly("last_valid_fraction", &MotionCheck::lastValidFraction)
      .def_readonly("evaluations", &MotionCheck::evaluations)
      .def("__bool__", [](const MotionCheck& c) { return c.valid; })
      .def("__repr__", [](const MotionCheck& c) {
        std::ostringstream os;
        os << "MotionCheck(valid=" << (c.valid ? "True" : "False") << ", last_valid_fraction=" << c.lastValidFraction
           << ", evaluations=" << c.evaluations << ")";
        return os.str();
      });
  py::class_<Checker, std::shared_ptr<Checker>>(
      m, "Checker",
      "Collision checker over the sphere body model (C++ Checker). Build with make_checker(). "
      "Thread-safe; the batch methods release the GIL.")
      .def_property_readonly("name", &Checker::name, "'annulus', 'fcl' or 'sdf'")
      .def_property_readonly("body", &Checker::body)
      .def_property_readonly("robot", &Checker::robot)
      .def_property_readonly("representation_error", &Checker::representationError,
                             "mm this checker's geometry may lie inside the true free space")
      .def("is_valid", &Checker::isValid, "q"_a, "True iff q is within the limits and clearance(q) >= 0 (C++ isValid).")
      .def("clearance", &Checker::clearance, "q"_a, "Signed clearance, mm; -inf outside the limits (C++ clearance).")
      .def("closest", &Checker::closest, "q"_a, "The closest sphere and obstacle (C++ closest).")
      .def(
          "is_valid_batch",
          [](const Checker& c, const RowMatrixXd& qs, int threads) {
            return configurationBatch<bool>(c, qs, [&](BoolVector& out) { c.isValidBatch(qs.transpose(), out, threads); });
          },
          "qs"_a, "threads"_a = 0,
          "(N,) bool: is_valid of every row of an (N, dof) array (C++ isValidBatch), on `threads` threads "
          "(0 = all cores) from 512 rows; releases the GIL.")
      .def(
          "clearance_batch",
          [](const Checker& c, const RowMatrixXd& qs, int threads) {
            return configurationBatch<double>(
                c, qs, [&](Eigen::VectorXd& out) { c.clearanceBatch(qs.transpose(), out, threads); });
          },
          "qs"_a, "threads"_a = 0,
          "(N,) float: clearance of every row of an (N, dof) array (C++ clearanceBatch: the annulus test takes "
          "several rows per pass, equal to clearance to 1e-9 mm), on `threads` threads (0 = all cores) from 512 "
          "rows; releases the GIL.")
      .def(
          "check_motion",
          [](const Checker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double floor) {
            c.robot().checkConfig(a);
            c.robot().checkConfig(b);
            py::gil_scoped_release release;
            return certifiedMotionCheck(c, a, b, floor);
          },
          "a"_a, "b"_a, "floor"_a = 0.1,
          "Certified check of the straight C-space motion a -> b (C++ certifiedMotionCheck).")
      .def("__repr__", [](const Checker& c) {
        std::ostringstream os;
        os << "Checker(name='" << c.name() << "', spheres=" << c.body().numSpheres()
           << ", sphere_radius=" << c.body().sphereRadius() << ")";
        return os.str();
      });

  py::class_<AnnulusChecker, Checker, std::shared_ptr<AnnulusChecker>>(
      m, "AnnulusChecker", "The paper's dimension-reduced test (Fig. 7) (C++ AnnulusChecker).")
      .def(py::init<BodyModel, const Cavity&>(), "body"_a, "cavity"_a)
      .def_property_readonly("cavity", &AnnulusChecker::cavity)
      .def_property_readonly("min_radius", &AnnulusChecker::minRadius, "R_min = r_c + d_thr + rho, mm")
      .def_property_readonly("max_radius", &AnnulusChecker::maxRadius, "R_max = R - d_thr - rho, mm");

  m.def("make_checker", &makeCheckerFor, "scene"_a = py::none(), "name"_a = py::none(), "robot"_a = nullptr,
        "sphere_spacing"_a = BodyModel::kDefaultSpacing, "body_margin"_a = 0.0, py::kw_only(),
        "ignore_obstacles"_a = false,
        "A checker for a scene (None = the default scene, Scene, dict or path) and robot (None = prototype) "
        "(C++ makeChecker). name None: the one that sees the whole scene ('annulus' for a cavity alone, "
        "'sdf' with 3-D obstacles); 'annulus', 'fcl', 'sdf' or 'sdf:CELL_MM' to choose. ValueError for an "
        "unknown name, and for 'annulus' on a scene with 3-D obstacles unless ignore_obstacles=True (it cannot "
        "see them).");

  // ---------------------------------------------------------------- motion/certified_motion.hpp
  m.def(
      "interpolate_motion",
      [](const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t) {
        if (a.size() != b.size() || a.size() % 2) throw std::invalid_argument("a and b must have the same even size");
        return interpolateMotion(a, b, t);
      },
      "a"_a, "b"_a, "t"_a,
      "The configuration a fraction t along the straight motion a -> b: theta linear, phi along the "
      "shorter arc, wrapped to [0, 2 pi) (C++ interpolateMotion).");
  m.def(
      "config_distance",
      [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        if (a.size() != b.size() || a.size() % 2) throw std::invalid_argument("a and b must have the same even size");
        return configDistance(a, b);
      },
      "a"_a, "b"_a, "C-space distance of the planners: Euclidean, phi along the shorter arc (C++ configDistance).");

}
