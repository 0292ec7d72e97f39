// ccplan stream: send trajectory.csv's cable commands to the motor controller (serial device or
// UDP), with feedback, a live progress line, a CSV log and safe stops; --dry-run only checks.
#include <cstdio>
#include <iomanip>
#include <memory>
#include <unistd.h>

#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/stream/stream.hpp"
#include "cli_common.hpp"

namespace ccplan::cli {

namespace {

nlohmann::json statsJson(const stream::TimingStats& s) {
  return {{"count", s.count}, {"min_ms", s.min * 1e3}, {"median_ms", s.median * 1e3}, {"p99_ms", s.p99 * 1e3},
          {"max_ms", s.max * 1e3}};
}

std::string statsText(const stream::TimingStats& s) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << "min " << s.min * 1e3 << " / median " << s.median * 1e3 << " / p99 "
     << s.p99 * 1e3 << " / max " << s.max * 1e3 << " ms (" << s.count << ")";
  return os.str();
}

/// The first problem of the table, as bad input naming the file, the row and the cable.
void validateOrThrow(const CableCommands& c, const Robot& robot, const TrajectoryLimits& limits, const std::string& source) {
  if (const auto issue = validateCableCommands(c, robot, limits)) throw InputError(source + ": " + issue->message);
}

}  // namespace

int streamToDevice(const CableCommands& commands, const Robot& robot, const TrajectoryLimits& limits, double period,
                   const StreamCliArgs& args) {
  std::unique_ptr<stream::ByteLink> link;
  try {
    link = stream::openLink(args.device, args.baud);
  } catch (const stream::LinkError& e) {
    throw InputError(e.what());
  }
  stream::StreamOptions o;
  o.period = period;
  o.ackTimeoutPeriods = args.ackTimeout;
  o.logPath = args.log;
  o.robot = robot;
  o.limits = limits;
  o.realtimePriority = args.rtPriority;
  o.checkStart = args.checkStart;
  const bool tty = args.progress && isatty(STDERR_FILENO) == 1;
  if (tty) {
    // One line rewritten in place every 5 periods (snprintf + write: no stream state shared
    // with the summary printed afterwards).
    o.progress = [](const stream::StreamProgress& p) {
      if (p.row % 5 != 0 && p.row != p.rows) return;
      char line[160];
      const int n = std::snprintf(line, sizeof line, "\r  streaming row %zu/%zu  acked %zu  latency %.1f ms  error %.3f mm ",
                                  p.row, p.rows, p.acked, p.lastLatency * 1e3, p.maxError);
      if (n > 0) (void)!write(STDERR_FILENO, line, static_cast<std::size_t>(std::min<int>(n, sizeof line - 1)));
    };
  }
  stream::StreamReport r;
  try {
    r = stream::streamCommands(*link, commands, o);
  } catch (const stream::LinkError& e) {
    throw InputError(e.what());
  }
  if (tty) std::cerr << "\n";
  if (args.json) {
    nlohmann::json j{{"status", stream::toString(r.reason)},
                     {"message", r.message},
                     {"device", link->describe()},
                     {"rows", commands.rows()},
                     {"rows_sent", r.rowsSent},
                     {"frames_sent", r.framesSent},
                     {"acked", r.acked},
                     {"last_acked", r.anyAck ? nlohmann::json(r.lastAcked) : nlohmann::json(nullptr)},
                     {"rejected_feedback", r.rejectedFeedback},
                     {"controller_rejected", r.controllerRejected},
                     {"missed_deadlines", r.missedDeadlines},
                     {"realtime", r.realtime},
                     {"jitter", statsJson(r.jitter)},
                     {"latency", statsJson(r.latency)},
                     {"hold_position_mm", r.holdFrames > 0 ? toJson(r.lastTarget) : nlohmann::json(nullptr)}};
    if (!args.log.empty()) j["log"] = args.log;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "ccplan stream: " << stream::toString(r.reason) << ": " << r.message << " (" << link->describe() << ")\n"
              << "  rows sent " << r.rowsSent << "/" << commands.rows() << ", frames " << r.framesSent << " (hold "
              << r.holdFrames << "), acked " << r.acked << ", rejected feedback " << r.rejectedFeedback
              << ", rejected by the controller " << r.controllerRejected << ", missed deadlines " << r.missedDeadlines << "\n"
              << "  schedule jitter " << statsText(r.jitter)
              << (r.realtime ? ", SCHED_FIFO" : args.rtPriority > 0 ? ", normal scheduler (SCHED_FIFO not permitted)" : "")
              << "\n"
              << "  send-to-ack latency " << statsText(r.latency) << "\n"
              << (r.holdFrames > 0 ? "  holding at " + fmtVec(r.lastTarget, 3) + " mm\n"
                                   : std::string("  nothing commanded\n"));
    if (!args.log.empty()) std::cout << "  log " << args.log << "\n";
  }
  if (!r.completed()) std::cerr << "ccplan: stream stopped: " << stream::toString(r.reason) << ": " << r.message << "\n";
  return r.completed() ? kSuccess : kNoSolution;
}

void addStreamCommands(CLI::App& app, int& exitCode) {
  struct Args {
    std::string file, robot, udp;
    double period = 0.0;
    bool dryRun = false;
    bool noProgress = false;
    std::map<std::string, double> limitOptions;
    StreamCliArgs stream;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "stream", "Send trajectory.csv's cable commands to the motor controller every period, with feedback and safe stops "
                "(exit 0 all sent, 1 safe stop, 2 bad input)");
  c->add_option("trajectory", a->file, "trajectory.csv (as `ccplan plan --out` writes it)")->required();
  c->add_option("--device", a->stream.device, "serial device, e.g. /dev/ttyUSB0");
  c->add_option("--udp", a->udp, "send over UDP to HOST:PORT instead (localhost)");
  c->add_option("--baud", a->stream.baud, "serial baud rate (8N1, raw)")->capture_default_str();
  c->add_option("--period", a->period, "send period, s (default: the file's row times)");
  c->add_option("--ack-timeout", a->stream.ackTimeout, "stop when a frame is unacknowledged for this many periods (0: never)")
      ->capture_default_str();
  c->add_option("--rt-priority", a->stream.rtPriority,
                 "SCHED_FIFO priority of the send loop, when permitted (0: normal scheduler)")
      ->capture_default_str();
  c->add_option("--log", a->stream.log, "CSV log of target vs measured per cable");
  c->add_flag("--dry-run", a->dryRun, "only check the whole file against the robot's limits; send nothing");
  c->add_flag("--no-progress", a->noProgress, "no live progress line");
  c->add_flag("--check-start", a->stream.checkStart,
              "first ask the controller where the cables are; refuse a first row farther than one period's travel");
  c->add_flag("--json", a->stream.json, "one JSON object instead of text");
  addRobotOption(c, a->robot);
  addLimitOptions(c, a->limitOptions);
  c->callback([a, &exitCode] {
    const RobotDescription d = robotFromArg(a->robot);
    const TrajectoryLimits limits = limitsWithOptions(d.limits, a->limitOptions, d.robot.dof());
    if (a->period < 0.0 || !std::isfinite(a->period)) throw InputError("--period must be > 0 and finite");
    CableCommands commands;
    try {
      commands = loadCableCommands(a->file, &d.robot);
    } catch (const CableCommandsError& e) {
      throw InputError(e.what());
    }
    // With --period the rows go out at that period, so the jump check uses it too.
    CableCommands checked = commands;
    if (a->period > 0.0)
      checked.times = Eigen::VectorXd::LinSpaced(commands.times.size(), 0.0, a->period * static_cast<double>(commands.rows() - 1));
    validateOrThrow(checked, d.robot, limits, a->file);
    if (a->dryRun) {
      const double duration = checked.times[checked.times.size() - 1];
      if (a->stream.json)
        std::cout << nlohmann::json{{"status", "valid"}, {"rows", commands.rows()}, {"cables", commands.cables()},
                                    {"duration_s", duration}}
                         .dump()
                  << "\n";
      else
        std::cout << "ccplan stream --dry-run: " << a->file << ": " << commands.rows() << " rows, " << commands.cables()
                  << " cables, " << duration << " s: every setpoint finite, within its cable's range and the cable "
                  << "velocity limit " << limits.cableVelocity << " mm/s between rows\n";
      exitCode = kSuccess;
      return;
    }
    if (a->stream.device.empty() == a->udp.empty()) throw InputError("give exactly one of --device DEV and --udp HOST:PORT");
    if (!a->udp.empty()) a->stream.device = "udp:" + a->udp;
    a->stream.progress = !a->noProgress && !a->stream.json;
    exitCode = streamToDevice(commands, d.robot, limits, a->period, a->stream);
  });
}

}  // namespace ccplan::cli
