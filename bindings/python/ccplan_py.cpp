/** \file ccplan_py.cpp
 *  \brief The Python module ccplan._ccplan: thin pybind11 bindings of the C++ library.
 *
 *  Naming: C++ is camelCase (OMPL style), Python is snake_case (PEP 8); every docstring
 *  names the C++ function it wraps. numpy arrays go in and out through pybind11/eigen.h.
 *  Batches of configurations are (N, dof) arrays, one configuration per row; points are
 *  (M, 3) arrays, one point per row (the C++ buffers are 3 x M: transposed here).
 *  Errors: std::invalid_argument -> ValueError, SceneError -> ccplan.SceneError (a
 *  ValueError), other std::runtime_error -> RuntimeError, with the C++ message. */

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "ccplan/collision/annulus_checker.hpp"
#include "ccplan/collision/body_model.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/collision/checker.hpp"
#include "ccplan/kinematics/ik.hpp"
#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/kinematics/robot.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "ccplan/version.hpp"
#include "ccplan/collision/make_checker.hpp"
#include "interrupt_py.hpp"
#include "plan_args_py.hpp"

namespace py = pybind11;

void bindSdf(py::module_& m);
void bindStream(py::module_& m);  // stream_py.cpp
void bindBatch(py::module_& m);   // batch_py.cpp
using namespace pybind11::literals;

void bindViz(py::module_& m);  // viz_py.cpp
void bindPlanner(py::module_& m);  // planner_py.cpp

namespace ccplan {
namespace {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using BoolVector = Eigen::Matrix<bool, Eigen::Dynamic, 1>;
using Matrix4 = Eigen::Matrix4d;

/** The prototype robot, built once: the default of every `robot=None` argument. */
const Robot& prototypeRobot() {
  static const Robot robot = Robot::prototype();
  return robot;
}

const Robot& robotOr(const Robot* robot) { return robot ? *robot : prototypeRobot(); }

/** A list of configurations as an (N, dof) array (dof columns even when N = 0). */
RowMatrixXd rows(const std::vector<Eigen::VectorXd>& qs, Eigen::Index dof) {
  RowMatrixXd out(static_cast<Eigen::Index>(qs.size()), dof);
  for (std::size_t i = 0; i < qs.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = qs[i].transpose();
  return out;
}

/** An (M, 3) array from a 3 x M buffer. */
RowMatrixXd pointRows(const Eigen::Matrix3Xd& pts) { return pts.transpose(); }

Eigen::Isometry3d isometryFrom(const Eigen::Ref<const Matrix4>& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = T.topLeftCorner<3, 3>();
  out.translation() = T.topRightCorner<3, 1>();
  return out;
}

void checkColumns(const RowMatrixXd& qs, const Checker& checker) {
  if (static_cast<std::size_t>(qs.cols()) != checker.robot().dof())
    throw std::invalid_argument("configurations must be an (N, " + std::to_string(checker.robot().dof()) +
                                ") array, got " + std::to_string(qs.cols()) + " columns");
}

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

/** None -> the default scene; Scene; dict (the JSON schema); str or os.PathLike -> a file. */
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

std::shared_ptr<Checker> makeCheckerFor(const py::object& scene, const std::optional<std::string>& name,
                                        const Robot* robot, double sphereSpacing, double bodyMargin,
                                        bool ignoreObstacles) {
  const BodyModel body(robotOr(robot), sphereSpacing, bodyMargin);
  return std::const_pointer_cast<Checker>(makeChecker(name.value_or(""), toScene(scene), body, ignoreObstacles));
}

/** Rows of an (N, dof) array as a path. */
std::vector<Eigen::VectorXd> pathFrom(const RowMatrixXd& path) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(static_cast<std::size_t>(path.rows()));
  for (Eigen::Index i = 0; i < path.rows(); ++i) out.emplace_back(path.row(i).transpose());
  return out;
}

Trajectory trajectoryFromRows(const RowMatrixXd& path, const Robot* robot,
                          const TrajectoryLimits* limits, std::optional<double> duration, bool blend,
                          double period, const Checker* checker, bool enforceLimits) {
  const Robot& r = robotOr(robot);
  if (static_cast<std::size_t>(path.cols()) != r.dof())
    throw std::invalid_argument("path must be an (N, " + std::to_string(r.dof()) + ") array, got " +
                                std::to_string(path.cols()) + " columns");
  TrajectoryOptions o;
  o.duration = duration;
  o.blend = blend;
  o.period = period;
  o.enforceLimits = enforceLimits;
  const std::vector<Eigen::VectorXd> waypoints = pathFrom(path);
  const TrajectoryLimits l = limits ? *limits : TrajectoryLimits{};
  py::gil_scoped_release release;
  return Trajectory(r, waypoints, l, o, checker);
}

py::dict metricsDict(const PlanResult& r) {
  py::dict d;
  forEachResultField(r, [&d](const char* key, const auto& value) { d[key] = value; });
  return d;
}

std::string fmtVector(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(4);
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

}  // namespace

/** What to plan in, from ccplan.plan's and ccplan.Planner's arguments (plan_args_py.hpp). */
PlanProblem problemFor(const py::object& scene, const py::object& checker, const Robot* robot, bool ignoreObstacles) {
  PlanProblem problem;
  if (robot) problem.robot = *robot;
  // A ready checker carries its scene: a scene given beside it is a conflict plan() reports.
  if (!scene.is_none() || !py::isinstance<Checker>(checker)) problem.scene = toScene(scene);
  problem.ignoreObstacles = ignoreObstacles;
  if (checker.is_none()) {
    // the checker that sees the whole scene
  } else if (py::isinstance<py::str>(checker)) {
    problem.checkerName = checker.cast<std::string>();
  } else if (py::isinstance<Checker>(checker)) {
    problem.checker = checker.cast<std::shared_ptr<Checker>>();
  } else {
    throw py::type_error("checker must be None (the one that sees the whole scene), a name ('annulus', 'fcl', "
                         "'sdf', 'sdf:CELL_MM') or a ccplan.Checker");
  }
  return problem;
}

void setGoal(PlanProblem& problem, const Eigen::VectorXd& goal) {
  // The dof is even (2 per segment), so 3 values are never a configuration.
  if (goal.size() == 3)
    problem.goalPosition = Eigen::Vector3d(goal);
  else
    problem.goal = goal;
}

PlanOptions optionsFor(const PlanOptions* options, const std::string& planner, std::uint32_t seed, double timeLimit,
                       bool prune) {
  PlanOptions o = options ? *options : PlanOptions{};
  o.planner = planner;
  o.seed = seed;
  o.timeLimit = timeLimit;
  o.irrt.prune = prune;
  return o;
}

namespace {

/** ccplan.plan's arguments as a problem and options: the goal as q (dof values) or as a tool
 *  position (3 values). */
std::pair<PlanProblem, PlanOptions> planArgs(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                             const py::object& scene, const std::string& planner,
                                             const py::object& checker, std::uint32_t seed, double timeLimit,
                                             bool prune, const Robot* robot, const PlanOptions* options,
                                             bool ignoreObstacles) {
  PlanProblem problem = problemFor(scene, checker, robot, ignoreObstacles);
  problem.start = start;
  setGoal(problem, goal);
  return {std::move(problem), optionsFor(options, planner, seed, timeLimit, prune)};
}

/** ccplan.plan's core. */
PlanResult planFor(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const py::object& scene,
                   const std::string& planner, const py::object& checker, std::uint32_t seed, double timeLimit,
                   bool prune, const Robot* robot, const PlanOptions* options, bool ignoreObstacles) {
  auto [problem, o] = planArgs(start, goal, scene, planner, checker, seed, timeLimit, prune, robot, options,
                               ignoreObstacles);
  if (!o.interrupt) o.interrupt = pythonInterrupt();
  py::gil_scoped_release release;
  return plan(problem, o);
}

}  // namespace
}  // namespace ccplan

PYBIND11_MODULE(_ccplan, m) {
  using namespace ccplan;
  m.doc() =
      "ccplan: C-space motion planning for cable-driven continuum manipulators in GIS chambers\n"
      "(Lang et al., Sensors 2025, 25, 3081). Compiled core; import it as `ccplan`.";
  m.attr("__version__") = CCPLAN_VERSION;
  m.attr("PI") = kPi;

  // Errors. pybind11 maps std::invalid_argument to ValueError and std::runtime_error to
  // RuntimeError; SceneError (a runtime_error in C++) is a ValueError here: bad input.
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);

  // ---------------------------------------------------------------- kinematics/robot.hpp
  py::class_<Segment>(m, "Segment",
                      "One bending (constant-curvature) section and the rigid section after it "
                      "(C++ ccplan::Segment). Lengths in mm, angles in rad. Read-only: a Robot "
                      "validates its segments when it is built, so they cannot change afterwards.")
      .def(py::init([](double bendingLength, double rigidLength, std::vector<double> holeAngles, double cableRadius,
                       double thetaMin, double thetaMax) {
             return Segment{bendingLength, rigidLength, cableRadius, std::move(holeAngles), thetaMin, thetaMax};
           }),
           "bending_length"_a, "rigid_length"_a = 0.0,
           "hole_angles"_a = std::vector<double>{0.0, 2.0 * kPi / 3.0, 4.0 * kPi / 3.0}, "cable_radius"_a = 7.25,
           "theta_min"_a = 0.0, "theta_max"_a = 2.0 * kPi / 3.0,
           "A segment; hole_angles are the angles psi of the cables that end at this segment.")
      .def_readonly("bending_length", &Segment::bendingLength, "l_i, mm (C++ bendingLength)")
      .def_readonly("rigid_length", &Segment::rigidLength, "L_i, mm (C++ rigidLength)")
      .def_readonly("cable_radius", &Segment::cableRadius, "r, mm: backbone axis to cable hole")
      .def_readonly("hole_angles", &Segment::holeAngles, "rad, one per cable ending at this segment")
      .def_readonly("theta_min", &Segment::thetaMin, "rad, lower bending limit (>= 0)")
      .def_readonly("theta_max", &Segment::thetaMax, "rad, upper bending limit")
      .def("__repr__", [](const Segment& s) {
        std::ostringstream os;
        os << "Segment(bending_length=" << s.bendingLength << ", rigid_length=" << s.rigidLength
           << ", cables=" << s.holeAngles.size() << ", theta_max=" << s.thetaMax << ")";
        return os.str();
      });

  py::class_<Robot>(m, "Robot",
                    "A validated continuum robot of N >= 1 segments (C++ ccplan::Robot). Configuration "
                    "q = (theta_1, phi_1, ..., theta_N, phi_N). An invalid model raises ValueError.")
      .def(py::init<std::vector<Segment>, double>(), "segments"_a, "body_radius"_a = 10.0)
      .def_static("prototype", &Robot::prototype,
                  "The paper's prototype: l = (173, 101) mm, L = (18, 12) mm, r = 7.25 mm, 3 cables per "
                  "segment (0/120/240 and 60/180/300 deg), 0 <= theta <= 2 pi/3, body diameter 20 mm.")
      .def_property_readonly("num_segments", &Robot::numSegments)
      .def_property_readonly("dof", &Robot::dof, "2 per segment")
      .def_property_readonly("num_cables", &Robot::numCables)
      .def_property_readonly(
          "segments", [](const Robot& r) { return py::tuple(py::cast(r.segments())); },
          "the segments, a tuple of read-only copies (a Robot is immutable: build a new one to change it)")
      .def_property_readonly("total_length", &Robot::totalLength, "backbone length (bending + rigid), mm")
      .def_property_readonly("body_radius", &Robot::bodyRadius, "outer radius of the body tube, mm")
      .def("check_config", &Robot::checkConfig, "q"_a,
           "Raises ValueError naming the joint when q has the wrong size, a non-finite entry or a theta "
           "outside its limits (C++ checkConfig).")
      .def("in_bounds", &Robot::inBounds, "q"_a, "True when q has the right size, is finite and within the limits.")
      .def("__repr__", [](const Robot& r) {
        std::ostringstream os;
        os << "Robot(segments=" << r.numSegments() << ", dof=" << r.dof() << ", cables=" << r.numCables()
           << ", total_length=" << r.totalLength() << ")";
        return os.str();
      });

  m.def("wrap_angle", &wrapAngle, "a"_a, "Wraps an angle to [0, 2 pi) (C++ wrapAngle).");
  m.def("angle_diff", &angleDiff, "a"_a, "b"_a, "Signed shortest difference b - a in [-pi, pi) (C++ angleDiff).");

  // ---------------------------------------------------------------- kinematics/pcc.hpp
  py::class_<BackbonePoint>(m, "BackbonePoint", "A backbone point and the unit tangent there (mm).")
      .def_readonly("position", &BackbonePoint::position)
      .def_readonly("tangent", &BackbonePoint::tangent)
      .def("__repr__", [](const BackbonePoint& b) {
        return "BackbonePoint(position=" + fmtVector(b.position) + ", tangent=" + fmtVector(b.tangent) + ")";
      });

  m.def(
      "fk",
      [](const Eigen::VectorXd& q, const Robot* robot) { return Eigen::VectorXd(poseVector(toolPose(robotOr(robot), q))); },
      "q"_a, "robot"_a = nullptr,
      "FK2: the tool pose vector (x, y, z, yaw, pitch, roll) in mm and rad, intrinsic Z-Y-X Euler "
      "R = Rz(yaw) Ry(pitch) Rx(roll), as in the paper (C++ poseVector(toolPose(robot, q))). "
      "robot=None is the prototype.");
  m.def(
      "tool_pose", [](const Eigen::VectorXd& q, const Robot* robot) { return Matrix4(toolPose(robotOr(robot), q).matrix()); },
      "q"_a, "robot"_a = nullptr, "T_0^tool as a 4x4 homogeneous matrix (C++ toolPose).");
  m.def(
      "pose_vector", [](const Eigen::Ref<const Matrix4>& T) { return Eigen::VectorXd(poseVector(isometryFrom(T))); },
      "T"_a, "A 4x4 frame as (x, y, z, yaw, pitch, roll) (C++ poseVector).");
  m.def("euler_zyx", &eulerZYX, "R"_a, "(yaw, pitch, roll) of R = Rz(yaw) Ry(pitch) Rx(roll) (C++ eulerZYX).");
  m.def("rotation_zyx", &rotationZYX, "yaw"_a, "pitch"_a, "roll"_a, "R = Rz(yaw) Ry(pitch) Rx(roll) (C++ rotationZYX).");
  m.def(
      "segment_frames",
      [](const Eigen::VectorXd& q, const Robot* robot) {
        const std::vector<Eigen::Isometry3d> frames = segmentFrames(robotOr(robot), q);
        py::array_t<double> out({static_cast<py::ssize_t>(frames.size()), py::ssize_t{4}, py::ssize_t{4}});
        auto v = out.mutable_unchecked<3>();
        for (std::size_t k = 0; k < frames.size(); ++k)
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) v(static_cast<py::ssize_t>(k), i, j) = frames[k].matrix()(i, j);
        return out;
      },
      "q"_a, "robot"_a = nullptr,
      "(2N, 4, 4): the frames at the end of bend 1, rigid 1, bend 2, rigid 2, ... (C++ segmentFrames).");
  m.def(
      "backbone_point",
      [](const Eigen::VectorXd& q, double s, const Robot* robot) { return backbonePoint(robotOr(robot), q, s); },
      "q"_a, "s"_a, "robot"_a = nullptr,
      "The backbone point and tangent at arc length s in [0, total_length] mm (C++ backbonePoint).");
  m.def(
      "backbone",
      [](const Eigen::VectorXd& q, double spacing, const Robot* robot) {
        const Robot& r = robotOr(robot);
        r.checkConfig(q);
        const BackboneGrid grid(r, spacing);
        Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(grid.numPoints()));
        grid.compute(q, pts);
        return pointRows(pts);
      },
      "q"_a, "spacing"_a = 5.0, "robot"_a = nullptr,
      "(M, 3): equidistant points along the whole PCC backbone, base to tool, at most spacing mm "
      "apart (C++ BackboneGrid(robot, spacing).compute(q)). For drawing the arm.");
  m.def(
      "tool_jacobian", [](const Eigen::VectorXd& q, const Robot* robot) { return Eigen::MatrixXd(toolJacobian(robotOr(robot), q)); },
      "q"_a, "robot"_a = nullptr,
      "(6, dof) geometric Jacobian of the tool: rows 0-2 linear (mm/rad), rows 3-5 angular, base frame "
      "(C++ toolJacobian).");

  py::class_<BackboneGrid>(m, "BackboneGrid",
                           "Equidistant backbone sample points with a fixed layout (C++ BackboneGrid; the "
                           "paper's Fig. 6).")
      .def(py::init<const Robot&, double>(), "robot"_a, "max_spacing"_a)
      .def_property_readonly("num_points", &BackboneGrid::numPoints)
      .def_property_readonly("spacing", &BackboneGrid::spacing, "largest arc-length gap between points, mm")
      .def_property_readonly(
          "arc_lengths", [](const BackboneGrid& g) { return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(g.arcLengths().data(), static_cast<Eigen::Index>(g.arcLengths().size()))); },
          "arc length of every point from the base, mm")
      .def_property_readonly("robot", &BackboneGrid::robot)
      .def(
          "compute",
          [](const BackboneGrid& g, const Eigen::VectorXd& q) {
            g.robot().checkConfig(q);
            Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(g.numPoints()));
            g.compute(q, pts);
            return pointRows(pts);
          },
          "q"_a, "(num_points, 3) points for q, base to tool (C++ compute, transposed).");

  // ---------------------------------------------------------------- kinematics/cables.hpp
  m.def(
      "cables", [](const Eigen::VectorXd& q, const Robot* robot) { return cableChanges(robotOr(robot), q); }, "q"_a,
      "robot"_a = nullptr,
      "IK1: the length change of every cable from its straight length, mm, ordered segment by segment "
      "(dl1_1, dl1_2, dl1_3, dl2_1, ...); negative = shortened (C++ cableChanges).");
  m.def(
      "cable_jacobian", [](const Eigen::VectorXd& q, const Robot* robot) { return cableJacobian(robotOr(robot), q); },
      "q"_a, "robot"_a = nullptr, "(num_cables, dof): d(dl)/dq, mm/rad (C++ cableJacobian).");

  py::class_<CableSolution>(m, "CableSolution", "Result of FK1 (C++ CableSolution).")
      .def_readonly("q", &CableSolution::q, "phi wrapped to [0, 2 pi); phi = 0 where theta = 0")
      .def_readonly("residual_mm", &CableSolution::residualMm, "|| dl - IK1(q) ||, mm (0 for consistent data)")
      .def_readonly("within_limits", &CableSolution::withinLimits)
      .def_readonly("message", &CableSolution::message, "which limit, when within_limits is False")
      .def("__repr__", [](const CableSolution& s) {
        std::ostringstream os;
        os << "CableSolution(q=" << fmtVector(s.q) << ", residual_mm=" << s.residualMm
           << ", within_limits=" << (s.withinLimits ? "True" : "False") << ")";
        return os.str();
      });
  m.def(
      "cables_to_q", [](const Eigen::VectorXd& dl, const Robot* robot) { return configFromCables(robotOr(robot), dl); },
      "dl"_a, "robot"_a = nullptr,
      "FK1: q from cable length changes (exact for consistent data, least squares otherwise) "
      "(C++ configFromCables).");

  // ---------------------------------------------------------------- kinematics/ik.hpp
  py::class_<IkOptions>(m, "IkOptions", "IK2 solver settings (C++ IkOptions).")
      .def(py::init<>())
      .def_readwrite("max_iterations", &IkOptions::maxIterations)
      .def_readwrite("tolerance", &IkOptions::tolerance, "mm")
      .def_readwrite("axis_weight", &IkOptions::axisWeight, "mm per rad")
      .def_readwrite("damping", &IkOptions::damping, "mm")
      .def_readwrite("max_step", &IkOptions::maxStep, "rad")
      .def_readwrite("null_space_gain", &IkOptions::nullSpaceGain)
      .def_readwrite("distinct_tolerance", &IkOptions::distinctTolerance, "rad")
      .def_readwrite("random_seeds", &IkOptions::randomSeeds)
      .def_readwrite("rng_seed", &IkOptions::rngSeed);

  py::class_<IkSolution>(m, "IkSolution", "One IK2 solution (C++ IkSolution).")
      .def_readonly("q", &IkSolution::q)
      .def_readonly("position_error_mm", &IkSolution::positionErrorMm)
      .def_readonly("axis_error_rad", &IkSolution::axisErrorRad)
      .def_readonly("residual", &IkSolution::residual)
      .def("__repr__", [](const IkSolution& s) {
        std::ostringstream os;
        os << "IkSolution(q=" << fmtVector(s.q) << ", position_error_mm=" << s.positionErrorMm << ")";
        return os.str();
      });

  py::class_<IkResult>(m, "IkResult", "Every distinct IK2 solution found, best first (C++ IkResult).")
      .def_readonly("found", &IkResult::found)
      .def_readonly("solutions", &IkResult::solutions)
      .def_readonly("best", &IkResult::best)
      .def_readonly("best_residual", &IkResult::bestResidual)
      .def_readonly("message", &IkResult::message)
      .def_property_readonly(
          "configurations",
          [](const IkResult& r) {
            std::vector<Eigen::VectorXd> qs;
            for (const IkSolution& s : r.solutions) qs.push_back(s.q);
            return rows(qs, r.best.q.size() ? r.best.q.size() : 0);
          },
          "(K, dof): the solutions' q, best first")
      .def("__len__", [](const IkResult& r) { return r.solutions.size(); })
      .def("__repr__", [](const IkResult& r) {
        return "IkResult(found=" + std::string(r.found ? "True" : "False") +
               ", solutions=" + std::to_string(r.solutions.size()) + ")";
      });

  m.def(
      "ik",
      [](const Eigen::Vector3d& position, std::optional<Eigen::Vector3d> axis, const Robot* robot,
         const IkOptions* options) {
        IkTarget target;
        target.position = position;
        target.axis = axis;
        const Robot& r = robotOr(robot);
        const IkOptions o = options ? *options : IkOptions{};
        py::gil_scoped_release release;
        return solveIk(r, target, o);
      },
      "position"_a, "axis"_a = py::none(), "robot"_a = nullptr, "options"_a = nullptr,
      "IK2: every distinct q whose tool reaches position (mm), and whose tool z axis points along axis "
      "when given (C++ solveIk). found=False (not an error) for an unreachable target.");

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
      .def_property_readonly("type", [](const Obstacle& o) { return obstacleTypeName(o.type); },
                             "'box', 'cylinder', 'sphere', 'capsule' or 'mesh'")
      .def_readonly("name", &Obstacle::name)
      .def_property_readonly("size", [](const Obstacle& o) { return Eigen::Vector3d(o.size); }, "box edge lengths")
      .def_readonly("radius", &Obstacle::radius)
      .def_readonly("length", &Obstacle::length)
      .def_readonly("mesh_file", &Obstacle::meshFile)
      .def_readonly("scale", &Obstacle::scale)
      .def_property_readonly("pose", [](const Obstacle& o) { return Matrix4(o.pose.matrix()); }, "4x4 frame")
      .def("__repr__", [](const Obstacle& o) { return "Obstacle(type='" + std::string(obstacleTypeName(o.type)) + "', name='" + o.name + "')"; });

  py::class_<Scene>(m, "Scene",
                    "A GIS scene: an optional cavity and 3-D obstacles (C++ Scene). Build with "
                    "Scene.default(), Scene.from_file(path), Scene.from_json(text) or Scene.from_dict(d).")
      .def(py::init<>(), "An empty scene (no cavity, no obstacles).")
      .def_static("default", &Scene::defaultScene,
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
  m.def("default_scene", &Scene::defaultScene, "Same as Scene.default().");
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
            b.robot().checkConfig(q);
            Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(b.numSpheres()));
            b.centres(q, pts);
            return pointRows(pts);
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
          [](const Checker& c, const RowMatrixXd& q) {
            checkColumns(q, c);
            BoolVector out(q.rows());
            py::gil_scoped_release release;
            for (Eigen::Index i = 0; i < q.rows(); ++i) out[i] = c.isValid(q.row(i).transpose());
            return out;
          },
          "qs"_a, "(N,) bool: is_valid for every row of an (N, dof) array; releases the GIL.")
      .def(
          "clearance_batch",
          [](const Checker& c, const RowMatrixXd& q) {
            checkColumns(q, c);
            Eigen::VectorXd out(q.rows());
            py::gil_scoped_release release;
            for (Eigen::Index i = 0; i < q.rows(); ++i) out[i] = c.clearance(q.row(i).transpose());
            return out;
          },
          "qs"_a, "(N,) float: clearance for every row of an (N, dof) array; releases the GIL.")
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
      "interpolate",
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


  // ---------------------------------------------------------------- trajectory/trajectory.hpp
  py::class_<TrajectoryLimits>(m, "TrajectoryLimits",
                               "Joint and cable velocity / acceleration limits (C++ TrajectoryLimits; the "
                               "defaults suit the prototype's micro DC motors).")
      .def(py::init<>())
      .def_readwrite("theta_velocity", &TrajectoryLimits::thetaVelocity, "rad/s")
      .def_readwrite("theta_acceleration", &TrajectoryLimits::thetaAcceleration, "rad/s^2")
      .def_readwrite("phi_velocity", &TrajectoryLimits::phiVelocity, "rad/s")
      .def_readwrite("phi_acceleration", &TrajectoryLimits::phiAcceleration, "rad/s^2")
      .def_readwrite("cable_velocity", &TrajectoryLimits::cableVelocity, "mm/s")
      .def_readwrite("cable_acceleration", &TrajectoryLimits::cableAcceleration, "mm/s^2")
      .def_readwrite("joint_velocity", &TrajectoryLimits::jointVelocity, "per-joint override (size dof or empty)")
      .def_readwrite("joint_acceleration", &TrajectoryLimits::jointAcceleration,
                     "per-joint override (size dof or empty)");

  py::class_<TrajectorySegmentInfo>(m, "TrajectorySegmentInfo", "One timed piece of a trajectory.")
      .def_readonly("from_waypoint", &TrajectorySegmentInfo::fromWaypoint)
      .def_readonly("to_waypoint", &TrajectorySegmentInfo::toWaypoint)
      .def_readonly("start_time", &TrajectorySegmentInfo::startTime, "s")
      .def_readonly("duration", &TrajectorySegmentInfo::duration, "s")
      .def_readonly("blended", &TrajectorySegmentInfo::blended)
      .def("__repr__", [](const TrajectorySegmentInfo& s) {
        std::ostringstream os;
        os << "TrajectorySegmentInfo(" << s.fromWaypoint << " -> " << s.toWaypoint << ", start_time=" << s.startTime
           << ", duration=" << s.duration << (s.blended ? ", blended" : "") << ")";
        return os.str();
      });

  py::class_<Trajectory>(m, "Trajectory",
                         "A timed path: quintic time scaling per straight C-space segment (the paper's Eq. "
                         "7-8) and the cable-length trajectories through IK1 (C++ Trajectory). Build with "
                         "ccplan.trajectory(path) or PlanResult.trajectory().")
      .def(py::init(&trajectoryFromRows), "path"_a, "robot"_a = nullptr, "limits"_a = nullptr,
           "duration"_a = py::none(), "blend"_a = false, "period"_a = 0.05, "checker"_a = nullptr,
           "enforce_limits"_a = true)
      .def_property_readonly("duration", &Trajectory::duration, "s")
      .def_property_readonly("minimum_duration", &Trajectory::minimumDuration, "s: the shortest the limits allow")
      .def_property_readonly("period", [](const Trajectory& t) { return t.options().period; }, "default sampling period, s")
      .def_property_readonly("dof", &Trajectory::dof)
      .def_property_readonly("num_cables", &Trajectory::numCables)
      .def_property_readonly("robot", &Trajectory::robot)
      .def_property_readonly("limits", &Trajectory::limits)
      .def_property_readonly("segments", &Trajectory::segments)
      .def_property_readonly("num_blended_segments", &Trajectory::numBlendedSegments)
      .def_property_readonly("num_blend_fallbacks", &Trajectory::numBlendFallbacks)
      .def_property_readonly("column_names", &Trajectory::columnNames,
                             "t, theta1, phi1, ..., dl1_1, ...: the columns of sample()")
      .def_property_readonly("csv_header", &Trajectory::csvHeader)
      .def(
          "sample_times",
          [](const Trajectory& t, std::optional<double> period) {
            const std::vector<double> v = t.sampleTimes(period.value_or(t.options().period));
            return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
          },
          "period"_a = py::none(), "k * period up to duration, plus duration itself (None = the trajectory's period).")
      .def(
          "sample",
          [](const Trajectory& t, std::optional<double> period) {
            const double p = period.value_or(t.options().period);
            py::gil_scoped_release release;
            return RowMatrixXd(t.sample(p));
          },
          "period"_a = py::none(),
          "(K, 1 + dof + num_cables) table, columns column_names: t (s), q (rad, phi wrapped), cable changes "
          "(mm), sampled at period (default: the motor period 0.05 s) (C++ sample).")
      .def(
          "evaluate",
          [](const Trajectory& t, const Eigen::Ref<const Eigen::VectorXd>& times) {
            const auto k = times.size();
            const auto n = static_cast<Eigen::Index>(t.dof()), c = static_cast<Eigen::Index>(t.numCables());
            RowMatrixXd q(k, n), qd(k, n), qdd(k, n), dl(k, c), dld(k, c), dldd(k, c);
            {
              py::gil_scoped_release release;
              Eigen::VectorXd bq(n), bqd(n), bqdd(n), bdl(c), bdld(c), bdldd(c);
              for (Eigen::Index i = 0; i < k; ++i) {
                t.evaluate(times[i], bq, bqd, bqdd, bdl, bdld, bdldd);
                q.row(i) = bq.transpose();
                qd.row(i) = bqd.transpose();
                qdd.row(i) = bqdd.transpose();
                dl.row(i) = bdl.transpose();
                dld.row(i) = bdld.transpose();
                dldd.row(i) = bdldd.transpose();
              }
            }
            py::dict d;
            d["t"] = Eigen::VectorXd(times);
            d["q"] = q;
            d["qd"] = qd;
            d["qdd"] = qdd;
            d["cables"] = dl;
            d["cable_velocity"] = dld;
            d["cable_acceleration"] = dldd;
            return d;
          },
          "times"_a,
          "The state at every time of a 1-D array (clamped to [0, duration]): a dict of arrays t (K,), q, qd, "
          "qdd (K, dof; rad, rad/s, rad/s^2), cables, cable_velocity, cable_acceleration (K, num_cables; mm, "
          "mm/s, mm/s^2) (C++ evaluate).")
      .def(
          "state",
          [](const Trajectory& t, double time) {
            const TrajectoryState s = t.state(time);
            py::dict d;
            d["t"] = s.time;
            d["q"] = s.position;
            d["qd"] = s.velocity;
            d["qdd"] = s.acceleration;
            d["cables"] = s.cables;
            d["cable_velocity"] = s.cableVelocity;
            d["cable_acceleration"] = s.cableAcceleration;
            return d;
          },
          "t"_a, "The state at one time, as evaluate() for a single time (1-D arrays) (C++ state).")
      .def("to_csv", [](const Trajectory& t, std::optional<double> p) { return t.toCsv(p.value_or(t.options().period)); },
           "period"_a = py::none(), "CSV text with csv_header (C++ toCsv).")
      .def("write_csv",
           [](const Trajectory& t, const py::object& path, std::optional<double> p) {
             t.writeCsv(py::module_::import("os").attr("fspath")(path).cast<std::string>(), p.value_or(t.options().period));
           },
           "path"_a, "period"_a = py::none(), "Writes to_csv() to a file; RuntimeError if it cannot (C++ writeCsv).")
      .def("to_json", [](const Trajectory& t, std::optional<double> p) { return t.toJson(p.value_or(t.options().period)); },
           "period"_a = py::none(), "JSON text: duration, limits, segments, waypoints, columns, samples (C++ toJson).")
      .def("__repr__", [](const Trajectory& t) {
        std::ostringstream os;
        os << "Trajectory(duration=" << t.duration() << ", segments=" << t.segments().size() << ")";
        return os.str();
      });

  m.def("trajectory", &trajectoryFromRows, "path"_a, "robot"_a = nullptr, "limits"_a = nullptr, "duration"_a = py::none(),
        "blend"_a = false, "period"_a = 0.05, "checker"_a = nullptr, "enforce_limits"_a = true,
        "Times an (N, dof) path (C++ Trajectory(robot, path, limits, options, checker)): rest-to-rest quintics "
        "along the straight segments, each as short as the limits allow, or stretched to duration (s). blend "
        "passes waypoints without stopping and needs a checker to re-certify the curves. ValueError for bad "
        "input.");

  // ---------------------------------------------------------------- planning/ompl/irrt_connect.hpp, planning/plan.hpp
  py::class_<IRRTSettings>(m, "IRRTSettings", "IRRT-Connect's settings, field by field (C++ IRRTSettings).")
      .def(py::init<>())
      .def_readwrite("delta", &IRRTSettings::delta, "Delta, rad: base step")
      .def_readwrite("t1", &IRRTSettings::t1, "T1, rad: D_q >= T1 gives eps = 2 Delta")
      .def_readwrite("t2", &IRRTSettings::t2, "T2, rad: D_q < T2 gives eps = Delta")
      .def_readwrite("multipliers", &IRRTSettings::multipliers, "greedy step multiples of eps, increasing")
      .def_readwrite("step_prior", &IRRTSettings::stepPrior)
      .def_readwrite("greedy_step", &IRRTSettings::greedyStep)
      .def_readwrite("greedy_connect", &IRRTSettings::greedyConnect,
                     "greedy step in the connect step too (the paper); False: steps of the largest multiple")
      .def_readwrite("largest_first", &IRRTSettings::largestFirst,
                     "greedy candidates largest first, keep the first free (False: the paper's increasing order)")
      .def_readwrite("try_direct", &IRRTSettings::tryDirect,
                     "test the straight motion start -> goal first and return it when free (not in the paper)")
      .def_readwrite("balance", &IRRTSettings::balance)
      .def_readwrite("prune", &IRRTSettings::prune, "change 4: pruning (plan's and Planner's prune= write it)")
      .def_static("paper", &IRRTSettings::paper,
                  "The paper's IRRT-Connect, all four changes as its Table 1 states them (options.irrt = "
                  "IRRTSettings.paper() reproduces Table 2; the defaults are tuned, docs/planning.md).");

  py::class_<PlanOptions>(m, "PlanOptions", "How to plan (C++ PlanOptions).")
      .def(py::init<>())
      .def_readwrite("planner", &PlanOptions::planner, "'irrt', 'rrtconnect' or an OMPL planner name ('RRT', 'PRM', ...)")
      .def_readwrite("seed", &PlanOptions::seed)
      .def_readwrite("time_limit", &PlanOptions::timeLimit, "s")
      .def_readwrite("simplify", &PlanOptions::simplify, "OMPL's PathSimplifier afterwards")
      .def_readwrite("irrt", &PlanOptions::irrt)
      .def_readwrite("range", &PlanOptions::range,
                     "rad, > 0: step of rrtconnect and the other planners with a range; None: irrt.delta")
      .def_readwrite("sphere_spacing", &PlanOptions::sphereSpacing,
                     "mm, or None (10 mm); only for a checker built from the scene")
      .def_readwrite("body_margin", &PlanOptions::bodyMargin, "mm, or None (0); only for a checker built from the scene")
      .def_readwrite("clearance_floor", &PlanOptions::clearanceFloor, "mm");

  py::class_<PlanProblem>(m, "PlanProblem", "What to plan (C++ PlanProblem).")
      .def(py::init<>())
      .def_readwrite("robot", &PlanProblem::robot, "Robot or None (the checker's, else the prototype)")
      .def_readwrite("scene", &PlanProblem::scene, "Scene or None (the default scene); not with a checker")
      .def_readwrite("checker_name", &PlanProblem::checkerName, "'' (the one that sees the whole scene), 'annulus', 'fcl'")
      .def_readwrite("ignore_obstacles", &PlanProblem::ignoreObstacles,
                     "allow checker_name 'annulus' on a scene with 3-D obstacles (they are then not checked)")
      .def_property(
          "checker", [](const PlanProblem& p) { return std::const_pointer_cast<Checker>(p.checker); },
          [](PlanProblem& p, std::shared_ptr<Checker> c) { p.checker = std::move(c); },
          "a ready Checker instead of scene + checker_name (then those must stay unset)")
      .def_readwrite("start", &PlanProblem::start)
      .def_readwrite("goal", &PlanProblem::goal, "q_goal or None")
      .def_readwrite("goal_position", &PlanProblem::goalPosition, "tool position (mm) or None");

  py::class_<PlanResult>(m, "PlanResult", "The outcome of a plan (C++ PlanResult).")
      .def_property_readonly("status", [](const PlanResult& r) { return toString(r.status); },
                             "'solved', 'invalid_start', 'invalid_goal', 'out_of_bounds', "
                             "'unreachable_target', 'timeout', 'invalid_input' or 'interrupted'")
      .def_readonly("message", &PlanResult::message)
      .def_readonly("reproducible", &PlanResult::reproducible,
                    "False when the planner draws from a random source the seed does not fix")
      .def_readonly("planner", &PlanResult::planner)
      .def_readonly("seed", &PlanResult::seed)
      .def_readonly("checker", &PlanResult::checker, "the collision checker's name ('annulus', 'fcl')")
      .def_readonly("obstacles_ignored", &PlanResult::obstaclesIgnored,
                    "True when the checker could not see the scene's 3-D obstacles (asked for with ignore_obstacles)")
      .def_readonly("robot", &PlanResult::robot, "the Robot planned for (None if the input was rejected early)")
      .def_property_readonly(
          "collision_checker",
          [](const PlanResult& r) { return std::const_pointer_cast<Checker>(r.collisionChecker); },
          "the Checker that certified the path (None if the input was rejected early)")
      .def_property_readonly(
          "path", [](const PlanResult& r) { return rows(r.path, static_cast<Eigen::Index>(r.path.empty() ? 4 : r.path.front().size())); },
          "(N, dof) waypoints, first = start, last = the goal reached; (0, dof) unless solved")
      .def_property_readonly(
          "raw_path",
          [](const PlanResult& r) { return rows(r.rawPath, static_cast<Eigen::Index>(r.rawPath.empty() ? 4 : r.rawPath.front().size())); },
          "(N, dof) waypoints before pruning / simplification")
      .def_readonly("goal", &PlanResult::goal, "the goal configuration reached (the IK branch, for a position goal)")
      .def_property_readonly("metrics", &metricsDict,
                             "dict with the CLI's JSON keys but the paths: status, message, planner, seed, checker, iterations, tree_nodes, leaf_nodes, "
                             "path_nodes_raw, path_nodes, validity_checks, motion_checks, clearance_evaluations, "
                             "plan_time_s, path_length, step_eps")
      .def_property_readonly("solved", &PlanResult::solved)
      .def(
          "trajectory",
          [](const PlanResult& r, const TrajectoryLimits* limits, std::optional<double> duration, bool blend,
             double period, bool enforceLimits) {
            TrajectoryOptions o;
            o.duration = duration;
            o.blend = blend;
            o.period = period;
            o.enforceLimits = enforceLimits;
            const TrajectoryLimits l = limits ? *limits : TrajectoryLimits{};
            py::gil_scoped_release release;
            return makeTrajectory(r, l, o);
          },
          "limits"_a = nullptr, "duration"_a = py::none(), "blend"_a = false, "period"_a = 0.05,
          "enforce_limits"_a = true,
          "The timed path with the plan's own robot and checker (C++ makeTrajectory(result, ...)): cable "
          "columns of the robot that was planned for, blends certified by the checker that certified the path.")
      .def("__bool__", &PlanResult::solved)
      .def("__repr__", [](const PlanResult& r) {
        return "PlanResult(status='" + toString(r.status) + "', path_nodes=" + std::to_string(r.path.size()) +
               ", message='" + r.message + "')";
      });

  m.def(
      "plan_problem",
      [](const PlanProblem& problem, PlanOptions options) {
        if (!options.interrupt) options.interrupt = pythonInterrupt();
        py::gil_scoped_release release;
        return plan(problem, options);
      },
      "problem"_a, py::arg_v("options", PlanOptions{}, "PlanOptions()"),
      "Plans a PlanProblem (C++ ccplan::plan). Never raises for bad input: see .status. Releases the GIL.");

  // ccplan.plan's arguments, named once for plan and for the batches' problem dicts.
  auto planArg = [&m](const char* name, auto function, const char* doc) {
    m.def(name, function, "start"_a, "goal"_a, "scene"_a = py::none(), "planner"_a = "irrt",
          "checker"_a = py::none(), "seed"_a = 0u, "time_limit"_a = 1.0, "prune"_a = true, py::kw_only(),
          "robot"_a = nullptr, "options"_a = nullptr, "ignore_obstacles"_a = false, doc);
  };
  planArg("_plan_args", &planArgs,
          "ccplan.plan's arguments as (PlanProblem, PlanOptions), without planning (ccplan.plan_many's dicts).");
  planArg("plan", &planFor,
        R"doc(Plans a collision-free C-space path from start to goal (C++ ccplan::plan).

start: q_init (dof values). goal: q_goal (dof values) or a tool position (3 values, mm; every
IK branch is tried). scene: None (the default scene), a Scene, a dict (the JSON schema) or a
path to a JSON file. planner: 'irrt' (IRRT-Connect), 'rrtconnect', or an OMPL planner name.
checker: None (the one that sees the whole scene: 'annulus' for a cavity alone, 'sdf' with
3-D obstacles), 'annulus', 'fcl', 'sdf', 'sdf:CELL_MM', or a ready Checker (then scene must be
None: the checker carries its scene). 'annulus' on a scene with 3-D obstacles is refused
('invalid_input') unless ignore_obstacles=True. seed: same seed, same path. time_limit: s.
prune: IRRT-Connect's pruning. robot: None = the checker's robot, else the prototype. options:
a PlanOptions for the other settings (the named arguments above override its fields). The
result carries its robot and checker: result.trajectory() uses them.

Bad input is a status, not an exception ('invalid_input', 'out_of_bounds', 'invalid_start',
...), except a scene that cannot be loaded (SceneError) or a wrong argument type (TypeError).
Releases the GIL while planning.)doc");
  bindSdf(m);
  bindBatch(m);
  bindStream(m);
  bindViz(m);
  bindPlanner(m);
}
