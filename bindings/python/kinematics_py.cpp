/** \file kinematics_py.cpp
 *  \brief Python bindings of the robot model and its kinematics (kinematics/robot.hpp, pcc.hpp,
 *  cables.hpp, ik.hpp): Robot, Segment, forward kinematics, the backbone, cables and IK. */
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/ik.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/kinematics/robot.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ccplan {
namespace {

using Matrix4 = Eigen::Matrix4d;

Eigen::Isometry3d isometryFrom(const Eigen::Ref<const Matrix4>& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = T.topLeftCorner<3, 3>();
  out.translation() = T.topRightCorner<3, 1>();
  return out;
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
}  // namespace ccplan

void bindKinematics(py::module_& m) {
  using namespace ccplan;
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
      "tool_pose", [](const Eigen::VectorXd& q, const Robot* robot) { return Matrix4(toolPose(robotOr(robot), q).matrix()); },
      "q"_a, "robot"_a = nullptr, "T_0^tool as a 4x4 homogeneous matrix (C++ toolPose).");
  m.def(
      "pose_vector", [](const Eigen::Ref<const Matrix4>& T) { return Eigen::VectorXd(poseVector(isometryFrom(T))); },
      "T"_a,
      "A 4x4 frame as (x, y, z, yaw, pitch, roll) in mm and rad, intrinsic Z-Y-X Euler R = Rz(yaw) Ry(pitch) "
      "Rx(roll), as in the paper (C++ poseVector). FK2 is pose_vector(tool_pose(q)), as in C++.");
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
        r.checkConfig(q);  // a bad q is reported before a bad spacing
        const BackboneGrid grid(r, spacing);
        return pointsFor(r, q, grid.numPoints(), [&](Eigen::Matrix3Xd& pts) { grid.compute(q, pts); });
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
            return pointsFor(g.robot(), q, g.numPoints(), [&](Eigen::Matrix3Xd& pts) { g.compute(q, pts); });
          },
          "q"_a, "(num_points, 3) points for q, base to tool (C++ compute, transposed).");

  // ---------------------------------------------------------------- kinematics/cables.hpp
  m.def(
      "cable_changes", [](const Eigen::VectorXd& q, const Robot* robot) { return cableChanges(robotOr(robot), q); },
      "q"_a, "robot"_a = nullptr,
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
      "config_from_cables",
      [](const Eigen::VectorXd& dl, const Robot* robot) { return configFromCables(robotOr(robot), dl); },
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
      "solve_ik",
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
}
