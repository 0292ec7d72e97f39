// ccplan_emulator: a motor controller speaking the streamer's protocol over a pseudo-terminal
// or UDP, for trying `ccplan stream` without the hardware. Prints the device to connect to on
// the first line of stdout, then serves until SIGINT/SIGTERM (or --exit-after-hold).
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "ccplan/stream/stream.hpp"
#include "ccplan/stream/emulator.hpp"

namespace {
volatile std::sig_atomic_t gStop = 0;
extern "C" void onSignal(int) { gStop = 1; }
double now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  using namespace ccplan::stream;
  CLI::App app{"ccplan_emulator: an emulated cable-motor controller (rate- and acceleration-limited first-order followers)"};
  bool pty = false;
  int udpPort = -1;
  std::size_t cables = 6;
  double exitAfterHold = -1.0;
  EmulatorOptions o;
  app.add_flag("--pty", pty, "serve on a new pseudo-terminal (its path is printed)");
  app.add_option("--udp", udpPort, "serve on UDP 127.0.0.1:PORT (0: any free port, printed)");
  app.add_option("--cables", cables, "number of motors")->capture_default_str();
  app.add_option("--tau", o.timeConstant, "first-order time constant, s")->capture_default_str();
  app.add_option("--max-velocity", o.maxVelocity, "mm/s")->capture_default_str();
  app.add_option("--max-acceleration", o.maxAcceleration, "mm/s^2")->capture_default_str();
  app.add_option("--delay", o.delay, "setpoint transport delay, s")->capture_default_str();
  app.add_option("--ack-delay", o.ackDelay, "receive-to-feedback delay, s")->capture_default_str();
  app.add_option("--noise", o.noise, "measurement noise standard deviation, mm")->capture_default_str();
  app.add_option("--seed", o.seed, "noise seed")->capture_default_str();
  app.add_option("--drop-every", o.dropEvery, "ignore every k-th command frame");
  app.add_option("--corrupt-command-every", o.corruptCommandEvery, "flip a byte in every k-th received chunk");
  app.add_option("--corrupt-feedback-every", o.corruptFeedbackEvery, "flip a byte in every k-th feedback frame");
  app.add_option("--stall-cable", o.stallCable, "motor (0-based) that stalls in [--stall-from, --stall-to) s");
  app.add_option("--stall-from", o.stallFrom);
  app.add_option("--stall-to", o.stallTo);
  app.add_option("--late-ack-from", o.lateAckFrom);
  app.add_option("--late-ack-to", o.lateAckTo);
  app.add_option("--late-ack-extra", o.lateAckExtra, "extra ack delay inside [--late-ack-from, --late-ack-to), s");
  app.add_option("--fault-at", o.faultAt, "set the fault status bit from this time on, s");
  app.add_option("--silent-after", o.silentAfter, "send no feedback from this time on, s");
  app.add_option("--exit-after-hold", exitAfterHold, "exit this many seconds after the first hold frame");
  app.add_option("--initial", o.initialPositions, "start positions, mm, one per cable (default: the first setpoint)")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  if (pty == (udpPort >= 0)) {
    std::cerr << "ccplan_emulator: give exactly one of --pty and --udp PORT\n";
    return 2;
  }
  if (cables == 0 || cables > kMaxCables || !(o.timeConstant > 0.0) || !(o.step > 0.0)) {
    std::cerr << "ccplan_emulator: --cables must be 1..8 and --tau > 0\n";
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::unique_ptr<ByteLink> link;
  int slave = -1;
  try {
    if (pty) {
      int master = -1;
      char name[256];
      if (openpty(&master, &slave, name, nullptr, nullptr) != 0) {
        std::perror("ccplan_emulator: openpty");
        return 2;
      }
      makeRaw(slave, 115200, "pty");  // the slave stays open: no hang-up before the host connects
      link = std::make_unique<FdLink>(master, master, true, "pty");
      std::cout << name << std::endl;
    } else {
      auto udp = UdpLink::listen("127.0.0.1", udpPort);
      std::cout << "127.0.0.1:" << udp->port() << std::endl;
      link = std::move(udp);
    }
  } catch (const LinkError& e) {
    std::cerr << "ccplan_emulator: " << e.what() << "\n";
    return 2;
  }
  ControllerEmulator emulator(cables, o);
  std::uint8_t buf[512], frame[kMaxFrameSize];
  double holdSeen = -1.0;
  while (!gStop) {
    pollfd p{link->fd(), POLLIN, 0};
    const timespec wait{0, 500000};
    ppoll(&p, 1, &wait, nullptr);
    const double t = now();
    for (long got; (got = link->read(buf, sizeof buf)) != 0;) {
      if (got < 0) break;
      emulator.receive(buf, static_cast<std::size_t>(got), t);
    }
    emulator.advance(t);
    for (std::size_t size; (size = emulator.takeFeedback(frame, now())) > 0;) link->write(frame, size);
    if (holdSeen < 0.0 && emulator.holdFrames() > 0) holdSeen = t;
    if (exitAfterHold >= 0.0 && holdSeen >= 0.0 && t - holdSeen >= exitAfterHold) break;
  }
  std::cerr << "ccplan_emulator: " << emulator.received().size() << " frames applied, " << emulator.rejected()
            << " rejected (CRC), " << emulator.dropped() << " dropped, " << emulator.holdFrames() << " hold, "
            << emulator.feedbackSent() << " feedback sent\n";
  if (slave >= 0) close(slave);
  return 0;
}
