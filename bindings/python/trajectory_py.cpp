/** \file trajectory_py.cpp
 *  \brief Python bindings of timed paths (trajectory/trajectory.hpp): TrajectoryLimits,
 *  Trajectory and ccplan.trajectory(path). */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ccplan/trajectory/trajectory.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ccplan {
namespace {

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

}  // namespace
}  // namespace ccplan

void bindTrajectory(py::module_& m) {
  using namespace ccplan;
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

  py::class_<TrajectoryPiece>(m, "TrajectoryPiece", "One timed piece of a trajectory.")
      .def_readonly("from_waypoint", &TrajectoryPiece::fromWaypoint)
      .def_readonly("to_waypoint", &TrajectoryPiece::toWaypoint)
      .def_readonly("start_time", &TrajectoryPiece::startTime, "s")
      .def_readonly("duration", &TrajectoryPiece::duration, "s")
      .def_readonly("blended", &TrajectoryPiece::blended)
      .def("__repr__", [](const TrajectoryPiece& s) {
        std::ostringstream os;
        os << "TrajectoryPiece(" << s.fromWaypoint << " -> " << s.toWaypoint << ", start_time=" << s.startTime
           << ", duration=" << s.duration << (s.blended ? ", blended" : "") << ")";
        return os.str();
      });

  py::class_<Trajectory>(m, "Trajectory",
                         "A timed path: quintic time scaling per straight C-space leg (the paper's Eq. "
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
      .def_property_readonly("pieces", &Trajectory::pieces)
      .def_property_readonly("num_blended_pieces", &Trajectory::numBlendedPieces)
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
           "period"_a = py::none(), "JSON text: duration, limits, pieces, waypoints, columns, samples (C++ toJson).")
      .def("__repr__", [](const Trajectory& t) {
        std::ostringstream os;
        os << "Trajectory(duration=" << t.duration() << ", pieces=" << t.pieces().size() << ")";
        return os.str();
      });

  m.def("trajectory", &trajectoryFromRows, "path"_a, "robot"_a = nullptr, "limits"_a = nullptr, "duration"_a = py::none(),
        "blend"_a = false, "period"_a = 0.05, "checker"_a = nullptr, "enforce_limits"_a = true,
        "Times an (N, dof) path (C++ Trajectory(robot, path, limits, options, checker)): rest-to-rest quintics "
        "along the straight legs, each as short as the limits allow, or stretched to duration (s). blend "
        "passes waypoints without stopping and needs a checker to re-certify the curves. ValueError for bad "
        "input.");
}
