// Real-time figures of the cable-command streamer: schedule jitter (send start - deadline) at
// the prototype's 50 ms period and send-to-ack latency through a pseudo-terminal pair to the
// controller emulator, beside the paper's "serial delay under 35 ms" (Section 6). The stream
// is Example 1's trajectory repeated (rest-to-rest there and back) for --rows periods; the
// emulator runs on its own thread with a 1 ms acknowledgement delay, so the latency is that
// delay plus the pty and the two processes' wake-ups.
//
//   build/bench/bench_stream                          # 400 periods of 50 ms (20 s)
//   build/bench/bench_stream --rows 1200 --rt-priority 50 --json stream.json
//   build/bench/bench_stream --udp                    # localhost UDP instead of the pty
//
// smoke-args: --rows 40 --period 0.005
#include <cstdio>
#include <iostream>
#include <pty.h>
#include <thread>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "ccplan/planning/paper_examples.hpp"
#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/stream/stream.hpp"
#include "ccplan/stream/emulator.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace {

using namespace ccplan;
using namespace ccplan::stream;

nlohmann::ordered_json msJson(const TimingStats& s) {
  return {{"count", s.count}, {"min_ms", s.min * 1e3}, {"median_ms", s.median * 1e3},
          {"p99_ms", s.p99 * 1e3}, {"max_ms", s.max * 1e3}};
}

void print(const char* what, const TimingStats& s) {
  std::printf("%-22s min %8.3f  median %8.3f  p99 %8.3f  max %8.3f ms  (%zu)\n", what, s.min * 1e3, s.median * 1e3,
              s.p99 * 1e3, s.max * 1e3, s.count);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Streamer jitter and send-to-ack latency through a pty (or UDP) to the emulator"};
  std::size_t rows = 400;
  double period = 0.05;
  int rtPriority = 0;
  bool udp = false;
  std::string jsonOut;
  app.add_option("--rows", rows, "periods to stream")->capture_default_str();
  app.add_option("--period", period, "s")->capture_default_str();
  app.add_option("--rt-priority", rtPriority, "SCHED_FIFO priority of the send loop (0: normal scheduler)")
      ->capture_default_str();
  app.add_flag("--udp", udp, "localhost UDP instead of the pty");
  app.add_option("--json", jsonOut, "also write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  if (rows < 2 || !(period > 0.0)) {
    std::cerr << "bench_stream: --rows >= 2 and --period > 0\n";
    return 2;
  }

  // Example 1's start and goal, there and back, sampled at the period; repeated to --rows.
  const Robot robot = Robot::prototype();
  const Eigen::Vector4d a = paperExample(1).start, b = paperExample(1).goal;
  TrajectoryOptions to;
  to.period = period;
  const CableCommands one = cableCommands(Trajectory(robot, {a, b, a}, TrajectoryLimits{}, to), period);
  CableCommands c;
  c.cableNames = one.cableNames;
  c.times.resize(static_cast<Eigen::Index>(rows));
  c.setpoints.resize(static_cast<Eigen::Index>(rows), 6);
  for (std::size_t k = 0; k < rows; ++k) {
    c.times[static_cast<Eigen::Index>(k)] = static_cast<double>(k) * period;
    c.setpoints.row(static_cast<Eigen::Index>(k)) = one.setpoints.row(static_cast<Eigen::Index>(k % (one.rows() - 1)));
  }

  std::unique_ptr<ByteLink> controller, host;
  int slave = -1;
  if (udp) {
    auto listen = UdpLink::listen("127.0.0.1", 0);
    host = UdpLink::connect("127.0.0.1:" + std::to_string(listen->port()));
    controller = std::move(listen);
  } else {
    int master = -1;
    char name[256];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) {
      std::perror("openpty");
      return 1;
    }
    makeRaw(slave, 115200, "pty");
    controller = std::make_unique<FdLink>(master, master, true, "pty master");
    host = openSerial(name, 115200);
  }
  EmulatorOptions eo;
  eo.ackDelay = 0.001;
  ControllerEmulator emulator(6, eo);
  volatile std::sig_atomic_t stop = 0;
  std::thread server([&] { runEmulator(*controller, emulator, &stop); });

  StreamOptions so;
  so.period = period;
  so.handleSignals = true;
  so.realtimePriority = rtPriority;
  so.ackTimeoutPeriods = 5;
  const StreamReport r = streamCommands(*host, c, so);
  stop = 1;
  server.join();
  if (slave >= 0) close(slave);

  std::printf("%s, %zu periods of %.1f ms, %s scheduler: %s (%s)\n", udp ? "localhost UDP" : "pty pair", rows,
              period * 1e3, r.realtime ? "SCHED_FIFO" : "normal", toString(r.reason), r.message.c_str());
  print("schedule jitter", r.jitter);
  print("send-to-ack latency", r.latency);
  std::printf("paper: serial delay under 35 ms; missed deadlines %zu; last send %.3f ms after its deadline\n",
              r.missedDeadlines, (r.lastSendOffset - r.lastDeadlineOffset) * 1e3);
  if (!jsonOut.empty()) {
    nlohmann::ordered_json j{{"link", udp ? "udp" : "pty"}, {"rows", rows},          {"period_s", period},
                             {"realtime", r.realtime},      {"status", toString(r.reason)},
                             {"jitter", msJson(r.jitter)},  {"latency", msJson(r.latency)}};
    std::FILE* f = std::fopen(jsonOut.c_str(), "w");
    if (f) {
      std::fputs(j.dump(2).c_str(), f);
      std::fclose(f);
    }
  }
  return r.completed() ? 0 : 1;
}
