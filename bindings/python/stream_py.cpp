/** \file stream_py.cpp
 *  \brief Python bindings of robot files (kinematics/robot_file.hpp), the cable-command table
 *  (trajectory/cable_commands.hpp), the streamer (stream/stream.hpp) and the controller emulator
 *  (stream/emulator.hpp). Errors: RobotFileError and CableCommandsError are ValueErrors,
 *  LinkError is an OSError. */
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <pty.h>
#include <unistd.h>

#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/kinematics/robot_file.hpp"
#include "ccplan/stream/stream.hpp"
#include "ccplan/stream/emulator.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace ccplan;

namespace {

/** JSON text of a dict (through Python's json module) or the text itself. */
std::string jsonText(const py::object& textOrDict) {
  if (py::isinstance<py::str>(textOrDict)) return textOrDict.cast<std::string>();
  if (py::isinstance<py::dict>(textOrDict)) return py::module_::import("json").attr("dumps")(textOrDict).cast<std::string>();
  throw py::type_error("expected JSON text (str) or a dict");
}

py::dict statsDict(const stream::TimingStats& s) {
  return py::dict("count"_a = s.count, "min"_a = s.min, "median"_a = s.median, "p99"_a = s.p99, "max"_a = s.max,
                  "mean"_a = s.mean);
}

/** The emulator serving a UDP port on localhost or a new pseudo-terminal on its own thread. */
class EmulatorServer {
 public:
  EmulatorServer(std::size_t cables, const stream::EmulatorOptions& o, bool pty) : emulator_(cables, o) {
    if (pty) {
      int master = -1, slave = -1;
      char name[256];
      if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw stream::LinkError("openpty failed");
      stream::makeRaw(slave, 115200, "pty");
      slave_ = slave;
      address_ = name;
      link_ = std::make_unique<stream::FdLink>(master, master, true, "pty");
    } else {
      auto udp = stream::UdpLink::listen("127.0.0.1", 0);
      address_ = "udp:127.0.0.1:" + std::to_string(udp->port());
      link_ = std::move(udp);
    }
    thread_ = std::thread([this] { stream::runEmulator(*link_, emulator_, &stop_); });
  }
  ~EmulatorServer() { stop(); }
  void stop() {
    if (thread_.joinable()) {
      stop_ = 1;
      thread_.join();
    }
    if (slave_ >= 0) {
      close(slave_);
      slave_ = -1;
    }
  }
  const std::string& address() const { return address_; }
  const stream::ControllerEmulator& emulator() const { return emulator_; }

 private:
  stream::ControllerEmulator emulator_;
  std::unique_ptr<stream::ByteLink> link_;
  std::string address_;
  int slave_ = -1;
  volatile std::sig_atomic_t stop_ = 0;
  std::thread thread_;
};

}  // namespace

void bindStream(py::module_& m) {
  // ------------------------------------------------------------------------------ robot files
  py::register_exception<RobotFileError>(m, "RobotFileError", PyExc_ValueError);
  py::register_exception<CableCommandsError>(m, "CableCommandsError", PyExc_ValueError);
  py::register_exception<stream::LinkError>(m, "LinkError", PyExc_OSError);

  py::class_<RobotDescription>(m, "RobotDescription", "What a robot file describes (C++ RobotDescription).")
      .def_readonly("name", &RobotDescription::name)
      .def_readonly("robot", &RobotDescription::robot)
      .def_readonly("limits", &RobotDescription::limits)
      .def("to_json", [](const RobotDescription& d) { return robotToJson(d); }, "The robot file text (C++ robotToJson).")
      .def("__repr__", [](const RobotDescription& d) {
        return "RobotDescription(name='" + d.name + "', segments=" + std::to_string(d.robot.numSegments()) +
               ", cables=" + std::to_string(d.robot.numCables()) + ")";
      });
  m.def("load_robot", &loadRobot, "path"_a,
        "Reads a robot description file (JSON; docs/robot-file.md) (C++ loadRobot). Raises RobotFileError naming the "
        "JSON path.");
  m.def(
      "parse_robot", [](const py::object& textOrDict, const std::string& source) { return parseRobot(jsonText(textOrDict), source); },
      "text_or_dict"_a, "source"_a = "robot",
      "Parses a robot description from JSON text or a dict (C++ parseRobot). Raises RobotFileError.");

  // --------------------------------------------------------------------------- command table
  py::class_<CableCommands>(m, "CableCommands", "Rows of (time, cable setpoints): trajectory.csv (C++ CableCommands).")
      .def_readonly("cable_names", &CableCommands::cableNames)
      .def_readonly("times", &CableCommands::times, "s")
      .def_readonly("setpoints", &CableCommands::setpoints, "mm, (rows, cables)")
      .def_property_readonly("rows", &CableCommands::rows)
      .def_property_readonly("cables", &CableCommands::cables);
  m.def(
      "load_cable_commands", [](const std::string& path, const Robot* robot) { return loadCableCommands(path, robot); },
      "path"_a, "robot"_a = nullptr,
      "Reads trajectory.csv (as Trajectory.to_csv writes it) (C++ loadCableCommands). Raises CableCommandsError.");
  m.def("cable_commands", &cableCommands, "trajectory"_a, "period"_a,
        "The commands of a trajectory sampled every period (C++ cableCommands).");
  m.def(
      "validate_cable_commands",
      [](const CableCommands& c, const Robot& robot, const TrajectoryLimits* limits) -> std::optional<std::string> {
        const auto issue = validateCableCommands(c, robot, limits ? *limits : TrajectoryLimits{});
        if (!issue) return std::nullopt;
        return issue->message;
      },
      "commands"_a, "robot"_a, "limits"_a = nullptr,
      "None when every row is finite, within its cable's range and the one-period velocity limit, else the first "
      "problem naming the row and the cable (C++ validateCableCommands).");

  // -------------------------------------------------------------------------------- streamer
  py::class_<stream::StreamReport>(m, "StreamReport", "Outcome of ccplan.stream (C++ stream::StreamReport).")
      .def_property_readonly("status", [](const stream::StreamReport& r) { return std::string(stream::toString(r.reason)); },
                             "'completed', 'ack_timeout', 'invalid_setpoint', 'setpoint_jump', 'interrupted', "
                             "'controller_fault', 'link_error' or 'invalid_input'")
      .def_property_readonly("completed", &stream::StreamReport::completed)
      .def_readonly("message", &stream::StreamReport::message)
      .def_readonly("rows_sent", &stream::StreamReport::rowsSent)
      .def_readonly("frames_sent", &stream::StreamReport::framesSent)
      .def_readonly("hold_frames", &stream::StreamReport::holdFrames)
      .def_readonly("acked", &stream::StreamReport::acked)
      .def_readonly("rejected_feedback", &stream::StreamReport::rejectedFeedback)
      .def_readonly("controller_rejected", &stream::StreamReport::controllerRejected)
      .def_readonly("missed_deadlines", &stream::StreamReport::missedDeadlines)
      .def_readonly("realtime", &stream::StreamReport::realtime)
      .def_property_readonly("jitter", [](const stream::StreamReport& r) { return statsDict(r.jitter); }, "s")
      .def_property_readonly("latency", [](const stream::StreamReport& r) { return statsDict(r.latency); }, "s")
      .def_readonly("latencies", &stream::StreamReport::latencies, "every send-to-ack latency, s")
      .def_readonly("last_target", &stream::StreamReport::lastTarget, "mm: the held position")
      .def_readonly("last_measured", &stream::StreamReport::lastMeasured, "mm: the newest feedback")
      .def("__repr__", [](const stream::StreamReport& r) {
        return "StreamReport(status='" + std::string(stream::toString(r.reason)) + "', rows_sent=" +
               std::to_string(r.rowsSent) + ", acked=" + std::to_string(r.acked) + ")";
      });

  m.def(
      "stream",
      [](const py::object& trajectory, const std::string& device, const std::string& udp, int baud,
         std::optional<double> period, const Robot* robot, const TrajectoryLimits* limits, std::size_t ackTimeout,
         const std::string& log, int rtPriority, std::size_t drainPeriods, bool handleSignals, bool checkStart,
         bool dryRun) {
        const Robot r = robot ? *robot : (py::isinstance<Trajectory>(trajectory) ? trajectory.cast<const Trajectory&>().robot()
                                                                                  : Robot::prototype());
        TrajectoryLimits l = limits ? *limits
                                    : (py::isinstance<Trajectory>(trajectory) ? trajectory.cast<const Trajectory&>().limits()
                                                                              : TrajectoryLimits{});
        CableCommands c;
        if (py::isinstance<Trajectory>(trajectory)) {
          const Trajectory& t = trajectory.cast<const Trajectory&>();
          c = cableCommands(t, period.value_or(t.options().period));
        } else if (py::isinstance<CableCommands>(trajectory)) {
          c = trajectory.cast<CableCommands>();
        } else {
          c = loadCableCommands(py::str(trajectory).cast<std::string>(), &r);
        }
        if (period && !(*period > 0.0)) throw std::invalid_argument("period must be > 0");
        CableCommands checked = c;
        if (period)
          checked.times = Eigen::VectorXd::LinSpaced(c.times.size(), 0.0, *period * static_cast<double>(c.rows() - 1));
        if (const auto issue = validateCableCommands(checked, r, l)) throw std::invalid_argument(issue->message);
        if (dryRun) return py::object(py::none());
        if (device.empty() == udp.empty()) throw std::invalid_argument("give exactly one of device= and udp=");
        std::unique_ptr<stream::ByteLink> link = stream::openLink(udp.empty() ? device : "udp:" + udp, baud);
        stream::StreamOptions o;
        o.period = period.value_or(0.0);
        o.ackTimeoutPeriods = ackTimeout;
        o.drainPeriods = drainPeriods;
        o.logPath = log;
        o.handleSignals = handleSignals;
        o.realtimePriority = rtPriority;
        o.checkStart = checkStart;
        o.robot = r;
        o.limits = l;
        stream::StreamReport report;
        {
          py::gil_scoped_release release;
          report = stream::streamCommands(*link, c, o);
        }
        return py::cast(report);
      },
      "trajectory"_a, py::kw_only(), "device"_a = "", "udp"_a = "", "baud"_a = 115200, "period"_a = py::none(),
      "robot"_a = nullptr, "limits"_a = nullptr, "ack_timeout"_a = 5, "log"_a = "", "rt_priority"_a = 0,
      "drain_periods"_a = 4, "handle_signals"_a = true, "check_start"_a = false, "dry_run"_a = false,
      R"doc(Streams cable commands to the motor controller (C++ stream::streamCommands), as `ccplan stream`.

trajectory: a Trajectory (sampled every period, default its own), a CableCommands, or the path
of a trajectory.csv. device: a serial device (raw 8N1 at baud), or udp: 'HOST:PORT'. period:
send period, s (default: the rows' own times). robot / limits: what every setpoint is checked
against (default: the trajectory's, else the prototype's). ack_timeout: periods without an
acknowledgement before a safe stop (0: never). log: CSV of target vs measured per cable.
rt_priority: SCHED_FIFO priority of the send loop when permitted (0: off). check_start: first
query the controller's positions and refuse a first row farther than one period's travel.
dry_run: only validate, send nothing (returns None).

The whole table is validated first: a NaN, a setpoint outside its cable's range or a jump
beyond the cable velocity limit in one period raises ValueError naming the row and the cable.
A device that cannot be opened raises LinkError (an OSError). Everything that happens while
streaming is in the returned StreamReport. SIGINT/SIGTERM stop the stream safely (handle_signals).
Releases the GIL.)doc");

  // -------------------------------------------------------------------------------- emulator
  py::class_<EmulatorServer>(m, "Emulator",
                             "The controller emulator (C++ stream::ControllerEmulator) serving localhost UDP or a new "
                             "pseudo-terminal on its own thread until stop(); see docs/streaming.md.")
      .def(py::init([](std::size_t cables, bool pty, double tau, double maxVelocity, double maxAcceleration, double delay,
                       double ackDelay, double noise, std::uint32_t seed, std::size_t dropEvery,
                       std::size_t corruptCommandEvery, std::size_t corruptFeedbackEvery, int stallCable,
                       double stallFrom, double stallTo, double lateAckFrom, double lateAckTo, double lateAckExtra,
                       double faultAt, double silentAfter, const std::vector<double>& initialPositions) {
             if (cables == 0 || cables > stream::kMaxCables) throw std::invalid_argument("cables must be 1..8");
             if (!(tau > 0.0)) throw std::invalid_argument("tau must be > 0");
             stream::EmulatorOptions o;
             o.timeConstant = tau;
             o.maxVelocity = maxVelocity;
             o.maxAcceleration = maxAcceleration;
             o.delay = delay;
             o.ackDelay = ackDelay;
             o.noise = noise;
             o.seed = seed;
             o.dropEvery = dropEvery;
             o.corruptCommandEvery = corruptCommandEvery;
             o.corruptFeedbackEvery = corruptFeedbackEvery;
             o.stallCable = stallCable;
             o.stallFrom = stallFrom;
             o.stallTo = stallTo;
             o.lateAckFrom = lateAckFrom;
             o.lateAckTo = lateAckTo;
             o.lateAckExtra = lateAckExtra;
             o.faultAt = faultAt;
             o.silentAfter = silentAfter;
             o.initialPositions = initialPositions;
             return std::make_unique<EmulatorServer>(cables, o, pty);
           }),
           "cables"_a = 6, py::kw_only(), "pty"_a = false, "tau"_a = 0.03, "max_velocity"_a = 30.0,
           "max_acceleration"_a = 300.0, "delay"_a = 0.0, "ack_delay"_a = 0.001, "noise"_a = 0.0, "seed"_a = 1u,
           "drop_every"_a = 0, "corrupt_command_every"_a = 0, "corrupt_feedback_every"_a = 0, "stall_cable"_a = -1,
           "stall_from"_a = 0.0, "stall_to"_a = 0.0, "late_ack_from"_a = 0.0, "late_ack_to"_a = 0.0,
           "late_ack_extra"_a = 0.0, "fault_at"_a = -1.0, "silent_after"_a = -1.0,
           "initial_positions"_a = std::vector<double>{})
      .def_property_readonly("address", &EmulatorServer::address,
                             "'udp:127.0.0.1:PORT' or the pty's device path (pass as udp= without the 'udp:' or as device=)")
      .def_property_readonly("udp", [](const EmulatorServer& e) {
        return e.address().rfind("udp:", 0) == 0 ? e.address().substr(4) : std::string();
      }, "HOST:PORT for ccplan.stream(udp=...), or '' for a pty")
      .def("stop", &EmulatorServer::stop, py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("frames_applied", [](const EmulatorServer& e) { return e.emulator().received().size(); })
      .def_property_readonly("rejected", [](const EmulatorServer& e) { return e.emulator().rejected(); })
      .def_property_readonly("dropped", [](const EmulatorServer& e) { return e.emulator().dropped(); })
      .def("__enter__", [](EmulatorServer& e) -> EmulatorServer& { return e; }, py::return_value_policy::reference)
      .def("__exit__", [](EmulatorServer& e, py::args) { e.stop(); });
}
