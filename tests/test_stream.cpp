// The cable-command streamer end to end against the controller emulator (through a
// pseudo-terminal pair and localhost UDP), the wire format, robot files, the trajectory.csv
// reader and its checks, the safe stops, and the allocation-free send loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <pty.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "support/alloc_counter.hpp"
#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/robot_file.hpp"
#include "ccplan/stream/stream.hpp"
#include "ccplan/stream/emulator.hpp"
#include "ccplan/stream/protocol.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "support/test_util.hpp"

namespace {

using namespace ccplan;
using namespace ccplan::stream;

/** A rest-to-rest move from q0 to q1 of the given duration, sampled every period. */
CableCommands moveCommands(double duration, double period, const Robot& robot = Robot::prototype()) {
  Eigen::VectorXd q0(robot.dof()), q1(robot.dof());
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    q0.segment(2 * i, 2) << 0.4, 0.5 + i;
    q1.segment(2 * i, 2) << 0.45, 0.6 + i;
  }
  TrajectoryOptions o;
  o.duration = duration;
  o.period = period;
  const Trajectory t(robot, {q0, q1}, TrajectoryLimits{}, o);
  return cableCommands(t, period);
}

/** The emulator serving a link on its own thread for the lifetime of the object. */
class EmulatorThread {
 public:
  EmulatorThread(ByteLink& link, std::size_t cables, EmulatorOptions o = {}) : emulator_(cables, o) {
    thread_ = std::thread([this, &link] {
      tNotCounted = true;  // the controller's allocations are not the streamer's
      runEmulator(link, emulator_, &stop_);
    });
  }
  ~EmulatorThread() { join(); }
  void join() {
    if (!thread_.joinable()) return;
    // Let the last feedback leave before stopping.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop_ = 1;
    thread_.join();
  }
  ControllerEmulator& emulator() { return emulator_; }

 private:
  ControllerEmulator emulator_;
  volatile std::sig_atomic_t stop_ = 0;
  std::thread thread_;
};

/** A localhost UDP pair: the emulator listens, the streamer connects. */
struct UdpPair {
  std::unique_ptr<UdpLink> controller = UdpLink::listen("127.0.0.1", 0);
  std::unique_ptr<UdpLink> host = UdpLink::connect("127.0.0.1:" + std::to_string(controller->port()));
};

StreamOptions fastOptions(double period, const std::string& log = "") {
  StreamOptions o;
  o.period = period;
  o.logPath = log;
  o.handleSignals = false;
  o.drainPeriods = 4;
  // 25 periods (0.1 s at the tests' 4 ms): a loaded machine may hold the emulator's thread back
  // for tens of milliseconds, which is not the fault under test.
  o.ackTimeoutPeriods = 25;
  return o;
}

std::string tempPath(const std::string& name) {
  return std::string(CCPLAN_BINARY_DIR) + "/test_stream_" + name + "_" + std::to_string(getpid());
}

struct LogRow {
  std::string kind;
  unsigned seq = 0;
  double t = 0.0;
  std::vector<double> target, measured;
};
struct Log {
  std::vector<std::string> header;
  std::vector<LogRow> rows;
  std::string trailer;
};

Log readLog(const std::string& path, std::size_t cables) {
  Log log;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) log.header.push_back(c);
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      log.trailer = line;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    LogRow r;
    r.kind = cells.at(0);
    r.seq = static_cast<unsigned>(std::stoul(cells.at(1)));
    r.t = std::stod(cells.at(2));
    for (std::size_t j = 0; j < cables; ++j) r.target.push_back(std::stod(cells.at(4 + j)));
    for (std::size_t j = 0; j < cables; ++j) {
      const std::string& m = cells.at(4 + cables + j);
      r.measured.push_back(m.empty() ? std::nan("") : std::stod(m));
    }
    log.rows.push_back(r);
  }
  return log;
}

// ------------------------------------------------------------------------------- wire format

TEST(StreamProtocol, Crc16CcittFalseCheckValue) {
  // The catalogued check value of CRC-16/CCITT-FALSE over the ASCII digits "123456789".
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16(digits, sizeof digits), 0x29B1);
}

TEST(StreamProtocol, EncodeDecodeRoundTripAndLayout) {
  Frame f;
  f.type = kTypeSetpoint;
  f.sequence = 0x01020304;
  f.timeUs = 50000;
  f.count = 6;
  for (int i = 0; i < 6; ++i) f.values[i] = (i - 3) * 123456;
  std::uint8_t buf[kMaxFrameSize];
  const std::size_t n = encode(f, buf);
  ASSERT_EQ(n, 42u);
  EXPECT_EQ(buf[0], 0x43);
  EXPECT_EQ(buf[1], 0x43);
  EXPECT_EQ(buf[2], kProtocolVersion);
  EXPECT_EQ(buf[4], 0x04);  // little-endian sequence
  EXPECT_EQ(buf[7], 0x01);
  EXPECT_EQ(buf[12], 6);
  // setpoint 0 = -370368 um, little-endian two's complement at offset 16
  EXPECT_EQ(getU32(buf + 16), static_cast<std::uint32_t>(-370368));
  FrameParser p;
  p.push(buf, n);
  Frame g;
  ASSERT_TRUE(p.next(g));
  EXPECT_EQ(g.sequence, f.sequence);
  EXPECT_EQ(g.timeUs, f.timeUs);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(g.values[i], f.values[i]);
  EXPECT_FALSE(p.next(g));
}

TEST(StreamProtocol, ParserResynchronisesAndRejectsEveryCorruptedByte) {
  Frame f;
  f.type = kTypeFeedback;
  f.count = 6;
  std::uint8_t good[kMaxFrameSize];
  const std::size_t n = encode(f, good);
  // Any single flipped byte of a frame is rejected (CRC-16 detects every 1-byte error), and the
  // next good frame is found after it.
  for (std::size_t i = 0; i < n; ++i) {
    FrameParser p;
    std::uint8_t bad[kMaxFrameSize];
    std::copy(good, good + n, bad);
    bad[i] ^= 0x10;
    const std::uint8_t junk[] = {0x00, 0x43, 0x07};
    p.push(junk, sizeof junk);
    p.push(bad, n);
    f.sequence = 7;
    std::uint8_t next[kMaxFrameSize];
    encode(f, next);
    p.push(next, n);
    Frame g;
    ASSERT_TRUE(p.next(g)) << "byte " << i;
    EXPECT_EQ(g.sequence, 7u) << "byte " << i;
    EXPECT_FALSE(p.next(g));
    EXPECT_GE(p.rejected() + p.skippedBytes(), 1u);
    f.sequence = 0;
  }
}

// -------------------------------------------------------------------------------- robot files

TEST(RobotFile, PrototypeFileIsThePrototype) {
  const RobotDescription d = loadRobot(test::sourcePath("robots/prototype.json"));
  const Robot p = Robot::prototype();
  ASSERT_EQ(d.robot.numSegments(), 2u);
  EXPECT_EQ(d.name, "prototype");
  for (std::size_t i = 0; i < 2; ++i) {
    const Segment &a = d.robot.segment(i), &b = p.segment(i);
    EXPECT_DOUBLE_EQ(a.bendingLength, b.bendingLength);
    EXPECT_DOUBLE_EQ(a.rigidLength, b.rigidLength);
    EXPECT_DOUBLE_EQ(a.cableRadius, b.cableRadius);
    EXPECT_NEAR(a.thetaMax, b.thetaMax, 1e-12);
    ASSERT_EQ(a.holeAngles.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(a.holeAngles[k], b.holeAngles[k], 1e-12);
  }
  EXPECT_DOUBLE_EQ(d.limits.cableVelocity, TrajectoryLimits{}.cableVelocity);
  // Example 1's start: the same cable changes from either robot.
  Eigen::Vector4d q(1.57, 2.36, 1.10, 3.93);
  EXPECT_LT((cableChanges(d.robot, q) - cableChanges(p, q)).norm(), 1e-12);
}

TEST(RobotFile, DefaultHolesInterleaveEvenly) {
  const RobotDescription d = loadRobot(test::sourcePath("robots/four_cable.json"));
  ASSERT_EQ(d.robot.numCables(), 8u);
  // 8 holes at 45 deg: segment 1 at 0/90/180/270, segment 2 at 45/135/225/315.
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(d.robot.segment(i).holeAngles[k], (45.0 * i + 90.0 * k) * kPi / 180.0, 1e-12);
  // A segment's own cable changes sum to zero (the model's consistency check).
  Eigen::Vector4d q(0.7, 1.1, 0.4, 2.0);
  const Eigen::VectorXd dl = cableChanges(d.robot, q);
  EXPECT_NEAR(dl.head(4).sum(), 0.0, 1e-12);
  // Without explicit holes, three per segment reproduce the prototype's.
  const RobotDescription three = parseRobot(R"({"segments": [{"bending_length": 173, "rigid_length": 18},
                                                              {"bending_length": 101, "rigid_length": 12}]})");
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_NEAR(three.robot.segment(i).holeAngles[k], Robot::prototype().segment(i).holeAngles[k], 1e-12);
}

TEST(RobotFile, RoundTripAndLimits) {
  RobotDescription d = parseRobot(R"({"segments": [{"bending_length": 100, "theta_max_deg": 90}],
      "limits": {"cable_velocity": 4, "joint_velocity": [0.2, 0.3]}})");
  EXPECT_DOUBLE_EQ(d.limits.cableVelocity, 4.0);
  ASSERT_EQ(d.limits.jointVelocity.size(), 2);
  EXPECT_NEAR(d.robot.segment(0).thetaMax, kPi / 2, 1e-12);
  const RobotDescription e = parseRobot(robotToJson(d));
  EXPECT_NEAR(e.robot.segment(0).thetaMax, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(e.limits.cableVelocity, 4.0);
  EXPECT_DOUBLE_EQ(e.limits.jointVelocity[1], 0.3);
}

TEST(RobotFile, ErrorsNameTheJsonPath) {
  auto message = [](const std::string& text) {
    try {
      parseRobot(text, "r.json");
    } catch (const RobotFileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("{}"), "r.json: segments: missing");
  EXPECT_EQ(message(R"({"segments": [{"bending_length": 1}, {"bending_length": "x"}]})"),
            "r.json: segments[1].bending_length: must be a number (got string)");
  EXPECT_EQ(message(R"({"segments": [{"bending_length": -3}]})"), "r.json: segments[0].bending_length: must be > 0 (got -3)");
  EXPECT_NE(message(R"({"segments": [{"bending_length": 1}], "limits": {"cable_speed": 3}})")
                .find("limits.cable_speed: unknown key"),
            std::string::npos);
  EXPECT_NE(message(R"({"cables_per_segment": 5, "segments": [{"bending_length": 1}]})").find("cables_per_segment: must be 3 or 4"),
            std::string::npos);
  EXPECT_NE(message(R"({"segments": [{"bending_length": 1, "hole_angles_deg": [0, 10]}]})")
                .find("segments[0].hole_angles_deg: must be an array of 3 or 4"),
            std::string::npos);
  EXPECT_NE(message(R"({"segments": [{"bending_length": 1, "hole_angles_deg": [0, 0, 10]}]})").find("duplicate cable hole"),
            std::string::npos);
  EXPECT_NE(message(R"({"segments": [{"bending_length": 1}], "limits": {"joint_velocity": [1]}})")
                .find("limits.joint_velocity: must be an array of 2 numbers"),
            std::string::npos);
  EXPECT_NE(message(R"({"segments": [)").find("r.json: not valid JSON"), std::string::npos);
  EXPECT_NE(message(R"({"segments": [{"bending_length": 1, "theta_max_deg": 200}]})")
                .find("segments[0].theta_max_deg: must be <= 180"),
            std::string::npos);
  EXPECT_THROW(loadRobot(tempPath("missing.json")), RobotFileError);
}

// ------------------------------------------------------------------------- trajectory.csv

TEST(CableCommands, ReadsWhatTrajectoryWrites) {
  Eigen::Vector4d q0(1.57, 2.36, 1.10, 3.93), q1(1.2, 2.8, 0.9, 3.5);
  const Trajectory t(Robot::prototype(), {q0, q1});
  const CableCommands c = parseCableCommands(t.toCsv(0.05), "t.csv", &t.robot());
  const Eigen::MatrixXd s = t.sample(0.05);
  ASSERT_EQ(c.rows(), static_cast<std::size_t>(s.rows()));
  ASSERT_EQ(c.cables(), 6u);
  EXPECT_EQ(c.cableNames.front(), "dl1_1");
  EXPECT_EQ(c.cableNames.back(), "dl2_3");
  EXPECT_LT((c.times - s.col(0)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((c.setpoints - s.rightCols(6)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_FALSE(validateCableCommands(c, t.robot(), t.limits()).has_value());
}

TEST(CableCommands, ValidationNamesRowAndCable) {
  const Robot robot = Robot::prototype();
  const CableCommands good = moveCommands(1.0, 0.05);
  ASSERT_FALSE(validateCableCommands(good, robot, TrajectoryLimits{}).has_value());
  CableCommands c = good;
  c.setpoints(4, 2) = std::nan("");
  auto issue = validateCableCommands(c, robot, TrajectoryLimits{});
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->kind, CommandIssue::Kind::NotFinite);
  EXPECT_EQ(issue->row, 5u);
  EXPECT_EQ(issue->message, "row 5, dl1_3: setpoint is not finite");
  c = good;
  c.setpoints(7, 4) += 0.6;  // 0.6 mm in 50 ms: 12 mm/s > 10 mm/s
  issue = validateCableCommands(c, robot, TrajectoryLimits{});
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->kind, CommandIssue::Kind::Jump);
  EXPECT_EQ(issue->row, 8u);
  EXPECT_EQ(issue->cable, 4u);
  c = good;
  c.setpoints.col(0).array() += 30.0;  // beyond 7.25 * 2 pi / 3 = 15.2 mm on a segment-1 cable
  issue = validateCableCommands(c, robot, TrajectoryLimits{});
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->kind, CommandIssue::Kind::OutOfRange);
  EXPECT_EQ(issue->row, 1u);
  EXPECT_THROW(parseCableCommands("t,dl1_1\n0,1\n0.05,x\n", "bad.csv"), CableCommandsError);
  try {
    parseCableCommands("t,dl1_1\n0,1\n", "bad.csv", &robot);
    FAIL();
  } catch (const CableCommandsError& e) {
    EXPECT_NE(std::string(e.what()).find("do not match the robot's dl1_1,dl1_2"), std::string::npos);
  }
}

// --------------------------------------------------------------------------------- end to end

/** Checks a completed run: the controller saw every frame once, in order; every frame was
 *  acked; the measured positions followed the targets within the emulator's lag. */
void expectFaithfulRun(const StreamReport& r, const CableCommands& c, ControllerEmulator& emu, const EmulatorOptions& eo,
                       const std::string& logPath, double period) {
  ASSERT_EQ(r.reason, StopReason::Completed) << r.message;
  EXPECT_EQ(r.rowsSent, c.rows());
  EXPECT_EQ(r.holdFrames, 1u);
  const std::vector<std::uint32_t>& seen = emu.received();
  ASSERT_EQ(seen.size(), c.rows() + 1);
  for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], i);
  EXPECT_EQ(emu.rejected(), 0u);
  EXPECT_EQ(r.rejectedFeedback, 0u);
  EXPECT_EQ(r.lastAcked, c.rows());  // the hold frame
  EXPECT_EQ(r.latency.count, c.rows() + 1);
  EXPECT_TRUE(emu.holding());
  // The lag bound: a follower of time constant tau trails a ramp of speed v by v tau; the
  // feedback in a log row is one period, the ack delay and the link's latency older.
  double vmax = 0.0;
  for (Eigen::Index k = 1; k < c.setpoints.rows(); ++k)
    vmax = std::max(vmax, (c.setpoints.row(k) - c.setpoints.row(k - 1)).cwiseAbs().maxCoeff() / period);
  const double lag = eo.timeConstant + eo.delay + eo.ackDelay + 2.0 * period + r.latency.max;
  const Log log = readLog(logPath, c.cables());
  ASSERT_EQ(log.rows.size(), c.rows() + 1 + 4);  // setpoints, the hold, 4 drain rows
  EXPECT_EQ(log.trailer, "# stop,completed,all rows sent");
  std::size_t compared = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const LogRow& row = log.rows[i];
    EXPECT_EQ(row.kind, i < c.rows() ? "setpoint" : "hold");
    if (i < c.rows()) {
      EXPECT_EQ(row.seq, i);
    }
    for (std::size_t j = 0; j < c.cables(); ++j) {
      if (i < c.rows()) {
        EXPECT_NEAR(row.target[j], c.setpoints(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), 6e-4);
      }
      if (std::isnan(row.measured[j])) continue;
      EXPECT_LE(std::abs(row.measured[j] - row.target[j]), vmax * lag + 0.01) << "row " << i << " cable " << j;
      ++compared;
    }
  }
  EXPECT_GT(compared, c.rows() * c.cables() / 2);
  // The motors end at the goal.
  for (std::size_t j = 0; j < c.cables(); ++j)
    EXPECT_NEAR(emu.position(j), c.setpoints(c.setpoints.rows() - 1, static_cast<Eigen::Index>(j)), 0.02);
}

TEST(Stream, EndToEndThroughPseudoTerminal) {
  int master = -1, slave = -1;
  char name[256];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  makeRaw(slave, 115200, "pty");  // raw before the first byte, so nothing is translated
  FdLink controllerSide(master, master, true, "pty master");
  std::unique_ptr<ByteLink> host = openSerial(name, 115200);
  close(slave);  // the streamer holds its own descriptor
  const double period = 0.005;
  const CableCommands c = moveCommands(0.8, period);
  EmulatorOptions eo;
  eo.timeConstant = 0.02;
  EmulatorThread emu(controllerSide, c.cables(), eo);
  const std::string log = tempPath("pty.csv");
  StreamOptions so = fastOptions(period, log);
  so.ackTimeoutPeriods = 100;  // every ack is checked below; the timeout has its own tests
  const StreamReport r = streamCommands(*host, c, so);
  emu.join();
  expectFaithfulRun(r, c, emu.emulator(), eo, log, period);
  std::remove(log.c_str());
}

TEST(Stream, EndToEndThroughUdpWithDelayAndNoise) {
  UdpPair udp;
  const double period = 0.004;
  const CableCommands c = moveCommands(0.6, period, loadRobot(test::sourcePath("robots/four_cable.json")).robot);
  EmulatorOptions eo;
  eo.timeConstant = 0.02;
  eo.delay = 0.003;
  eo.ackDelay = 0.002;
  eo.noise = 0.002;
  EmulatorThread emu(*udp.controller, c.cables(), eo);
  const std::string log = tempPath("udp.csv");
  StreamOptions so = fastOptions(period, log);
  so.robot = loadRobot(test::sourcePath("robots/four_cable.json")).robot;
  so.ackTimeoutPeriods = 100;
  const StreamReport r = streamCommands(*udp.host, c, so);
  emu.join();
  expectFaithfulRun(r, c, emu.emulator(), eo, log, period);
  // The ack delay is a floor on send-to-ack latency.
  EXPECT_GE(r.latency.min, eo.ackDelay);
  std::remove(log.c_str());
}

TEST(Stream, PlainDescriptorSinkGetsEveryFrameOnceInOrder) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const CableCommands c = moveCommands(0.8, 0.004);
  StreamReport r;
  {
    FdLink sink(-1, fds[1], true, "pipe");
    StreamOptions so = fastOptions(0.004);
    so.ackTimeoutPeriods = 0;  // no feedback on a pipe
    so.drainPeriods = 0;
    r = streamCommands(sink, c, so);
  }
  ASSERT_EQ(r.reason, StopReason::Completed) << r.message;
  FrameParser parser;
  std::vector<Frame> frames;
  std::uint8_t buf[4096];
  for (long n; (n = read(fds[0], buf, sizeof buf)) > 0;)
    parser.feed(buf, static_cast<std::size_t>(n), [&frames](const Frame& f) { frames.push_back(f); });
  close(fds[0]);
  std::size_t k = 0;
  for (const Frame& f : frames) {
    EXPECT_EQ(f.sequence, k);
    EXPECT_EQ(f.type, k < c.rows() ? kTypeSetpoint : kTypeHold);
    const std::size_t row = std::min(k, c.rows() - 1);
    for (std::size_t j = 0; j < 6; ++j)
      EXPECT_EQ(f.values[j], toUnits(c.setpoints(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(j))));
    ++k;
  }
  EXPECT_EQ(k, c.rows() + 1);
  EXPECT_EQ(parser.rejected(), 0u);
  EXPECT_EQ(parser.skippedBytes(), 0u);
}

TEST(Stream, TenThousandPeriodsWithoutDrift) {
  UdpPair udp;
  const double period = 4e-4;
  const std::size_t rows = 10000;
  CableCommands c;
  c.cableNames = {"dl1_1", "dl1_2", "dl1_3", "dl2_1", "dl2_2", "dl2_3"};
  c.times = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(rows), 0.0, period * (rows - 1));
  c.setpoints = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows), 6);
  EmulatorThread emu(*udp.controller, 6);
  const std::string logPath = tempPath("drift.csv");
  StreamOptions so = fastOptions(period, logPath);
  so.ackTimeoutPeriods = 250;  // 0.1 s: a loaded machine may delay the emulator thread
  const StreamReport r = streamCommands(*udp.host, c, so);
  emu.join();
  ASSERT_EQ(r.reason, StopReason::Completed) << r.message;
  EXPECT_EQ(r.rowsSent, rows);
  EXPECT_EQ(emu.emulator().received().size(), rows + 1);
  EXPECT_NEAR(r.lastDeadlineOffset, period * (rows - 1), 1e-9);
  EXPECT_EQ(r.jitter.count, rows);
  EXPECT_GE(r.jitter.min, 0.0);
  // Absolute deadlines: lateness does not accumulate. A loop sleeping one period after each
  // send would be 10 000 wake-up overheads (at least 50 us each: half a second) late by the
  // end; here the last 1000 sends are about as punctual as the first 1000 (medians, robust to
  // single late wake-ups; the bound leaves room for a loaded machine's scheduling delays).
  std::ifstream in(logPath);
  std::string line;
  std::getline(in, line);
  std::vector<double> lateness;
  while (std::getline(in, line) && lateness.size() < rows) {
    std::stringstream ss(line);
    std::string kind, seq, t, sent;
    std::getline(ss, kind, ',');
    std::getline(ss, seq, ',');
    std::getline(ss, t, ',');
    std::getline(ss, sent, ',');
    if (kind == "setpoint") lateness.push_back(std::stod(sent) - std::stod(t));
  }
  std::remove(logPath.c_str());
  ASSERT_EQ(lateness.size(), rows);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double early = median({lateness.begin(), lateness.begin() + 1000});
  const double late = median({lateness.end() - 1000, lateness.end()});
  EXPECT_LT(late, 0.02);
  EXPECT_LT(std::abs(late - early), 0.02);
}

// ------------------------------------------------------------------------------------- faults

struct FaultRun {
  StreamReport report;
  Log log;
  std::size_t emulatorHolds = 0, emulatorRejected = 0, emulatorDropped = 0, feedbackCorrupted = 0, feedbackSent = 0;
  std::vector<std::uint32_t> received;
  std::vector<double> finalTargets;
};

FaultRun runWithFaults(const EmulatorOptions& eo, CableCommands c, double period, std::size_t ackTimeout = 25) {
  UdpPair udp;
  EmulatorThread emu(*udp.controller, c.cables(), eo);
  const std::string log = tempPath("fault.csv");
  StreamOptions so = fastOptions(period, log);
  so.ackTimeoutPeriods = ackTimeout;
  FaultRun f;
  f.report = streamCommands(*udp.host, c, so);
  emu.join();
  f.log = readLog(log, c.cables());
  std::remove(log.c_str());
  ControllerEmulator& e = emu.emulator();
  f.emulatorHolds = e.holdFrames();
  f.emulatorRejected = e.rejected();
  f.emulatorDropped = e.dropped();
  f.feedbackCorrupted = e.feedbackCorrupted();
  f.feedbackSent = e.feedbackSent();
  f.received = e.received();
  for (std::size_t j = 0; j < c.cables(); ++j) f.finalTargets.push_back(e.target(j));
  return f;
}

/** Stopped early with a hold at the last sent setpoint, logged completely. */
void expectSafeStop(const FaultRun& f, StopReason reason, const CableCommands& c) {
  EXPECT_EQ(f.report.reason, reason) << f.report.message;
  EXPECT_LT(f.report.rowsSent, c.rows());
  EXPECT_EQ(f.report.holdFrames, 1u);
  EXPECT_EQ(f.report.framesSent, f.report.rowsSent + 1);
  const Eigen::Index last = static_cast<Eigen::Index>(f.report.rowsSent) - 1;
  for (std::size_t j = 0; j < c.cables(); ++j)
    EXPECT_DOUBLE_EQ(f.report.lastTarget[static_cast<Eigen::Index>(j)], c.setpoints(std::max<Eigen::Index>(last, 0), static_cast<Eigen::Index>(j)));
  std::size_t setpointRows = 0;
  for (const LogRow& r : f.log.rows) setpointRows += r.kind == "setpoint";
  EXPECT_EQ(setpointRows, f.report.rowsSent);
  EXPECT_EQ(f.log.trailer.rfind(std::string("# stop,") + toString(reason) + ",", 0), 0u) << f.log.trailer;
}

TEST(StreamFaults, SilentControllerTriggersAckTimeoutAndHold) {
  const CableCommands c = moveCommands(1.0, 0.004);
  EmulatorOptions eo;
  eo.silentAfter = 0.1;
  const FaultRun f = runWithFaults(eo, c, 0.004);
  expectSafeStop(f, StopReason::AckTimeout, c);
  // Stopped about 25 periods after the silence began, not at the end.
  EXPECT_NEAR(static_cast<double>(f.report.rowsSent), 0.1 / 0.004 + 26, 6.0);
  EXPECT_EQ(f.emulatorHolds, 1u);  // the controller received the hold
  for (std::size_t j = 0; j < c.cables(); ++j) EXPECT_DOUBLE_EQ(f.finalTargets[j], std::round(f.report.lastTarget[static_cast<Eigen::Index>(j)] * 1000) / 1000);
}

TEST(StreamFaults, FaultBitStops) {
  const CableCommands c = moveCommands(1.0, 0.004);
  EmulatorOptions eo;
  eo.faultAt = 0.08;
  const FaultRun f = runWithFaults(eo, c, 0.004);
  expectSafeStop(f, StopReason::ControllerFault, c);
  EXPECT_NEAR(static_cast<double>(f.report.rowsSent), 0.08 / 0.004 + 1, 5.0);
  EXPECT_EQ(f.emulatorHolds, 1u);
}

TEST(StreamFaults, LateAckBeyondTheTimeoutStopsWithinItDoesNot) {
  const CableCommands c = moveCommands(0.6, 0.004);
  EmulatorOptions eo;
  eo.lateAckFrom = 0.1;
  eo.lateAckTo = 0.15;
  eo.lateAckExtra = 0.2;  // 50 periods, beyond the 25-period timeout
  expectSafeStop(runWithFaults(eo, c, 0.004), StopReason::AckTimeout, c);
  eo.lateAckExtra = 0.008;  // 2 periods
  const FaultRun ok = runWithFaults(eo, c, 0.004);
  ASSERT_EQ(ok.report.reason, StopReason::Completed) << ok.report.message;
  EXPECT_GE(ok.report.latency.max, 0.008);
}

TEST(StreamFaults, NanOutOfRangeAndJumpStopBeforeSending) {
  const CableCommands good = moveCommands(0.6, 0.004);
  struct Case {
    StopReason reason;
    double value;
    bool add;
  };
  for (const Case& k : {Case{StopReason::InvalidSetpoint, std::nan(""), false}, Case{StopReason::InvalidSetpoint, 40.0, false},
                        Case{StopReason::SetpointJump, 0.2, true}}) {
    CableCommands c = good;
    c.setpoints(30, 3) = k.add ? c.setpoints(30, 3) + k.value : k.value;
    const FaultRun f = runWithFaults(EmulatorOptions{}, c, 0.004);
    expectSafeStop(f, k.reason, c);
    EXPECT_EQ(f.report.rowsSent, 30u);
    EXPECT_NE(f.report.message.find("row 31, dl2_1"), std::string::npos) << f.report.message;
    // The controller never saw the bad row: its last setpoint is row 30's (the hold).
    ASSERT_EQ(f.received.size(), 31u);
    EXPECT_EQ(f.received.back(), 30u);
    EXPECT_NEAR(f.finalTargets[3], c.setpoints(29, 3), 6e-4);
  }
}

TEST(StreamFaults, CorruptedFeedbackIsCountedAndNeverApplied) {
  const CableCommands c = moveCommands(0.6, 0.004);
  EmulatorOptions eo;
  eo.corruptFeedbackEvery = 7;
  const FaultRun f = runWithFaults(eo, c, 0.004);
  ASSERT_EQ(f.report.reason, StopReason::Completed) << f.report.message;
  ASSERT_GT(f.feedbackCorrupted, 10u);
  EXPECT_GE(f.report.rejectedFeedback, f.feedbackCorrupted);
  EXPECT_EQ(f.report.acked, f.feedbackSent - f.feedbackCorrupted);
  // A corrupted position byte would be off by 0x5A * 256 um = 23 mm: no logged measurement is.
  for (const LogRow& r : f.log.rows)
    for (std::size_t j = 0; j < r.measured.size(); ++j)
      if (!std::isnan(r.measured[j])) {
        EXPECT_LT(std::abs(r.measured[j] - r.target[j]), 1.0);
      }
}

TEST(StreamFaults, CorruptedAndDroppedCommandsAreRejectedByTheController) {
  const CableCommands c = moveCommands(0.6, 0.004);
  EmulatorOptions eo;
  eo.corruptCommandEvery = 9;
  eo.dropEvery = 11;
  const FaultRun f = runWithFaults(eo, c, 0.004);
  // Cumulative acks: a lost frame is covered by the next one's ack.
  ASSERT_EQ(f.report.reason, StopReason::Completed) << f.report.message;
  EXPECT_GE(f.emulatorRejected, (c.rows() + 1) / 9);
  EXPECT_EQ(f.report.controllerRejected, f.emulatorRejected);  // reported back in the feedback
  EXPECT_GT(f.emulatorDropped, 0u);
  // What the controller applied is increasing and never a corrupted frame's.
  for (std::size_t i = 1; i < f.received.size(); ++i) EXPECT_GT(f.received[i], f.received[i - 1]);
  EXPECT_EQ(f.received.size() + f.emulatorRejected + f.emulatorDropped, c.rows() + 1);
}

TEST(StreamFaults, StalledMotorShowsInTheLog) {
  const CableCommands c = moveCommands(0.6, 0.004);
  EmulatorOptions eo;
  eo.stallCable = 1;
  eo.stallFrom = 0.2;
  eo.stallTo = 0.4;
  const FaultRun f = runWithFaults(eo, c, 0.004, 0);
  ASSERT_EQ(f.report.reason, StopReason::Completed) << f.report.message;
  // Measured cable 2 does not move inside the interval while its target does; afterwards it
  // catches up.
  double lo = 1e9, hi = -1e9, targetLo = 1e9, targetHi = -1e9;
  for (const LogRow& r : f.log.rows) {
    if (r.t < 0.23 || r.t > 0.38 || std::isnan(r.measured[1])) continue;
    lo = std::min(lo, r.measured[1]);
    hi = std::max(hi, r.measured[1]);
    targetLo = std::min(targetLo, r.target[1]);
    targetHi = std::max(targetHi, r.target[1]);
  }
  EXPECT_LT(hi - lo, 2e-3);
  EXPECT_GT(targetHi - targetLo, 0.1);
  EXPECT_NEAR(f.log.rows.back().measured[1], c.setpoints(c.setpoints.rows() - 1, 1), 0.05);
}

TEST(StreamFaults, StartCheckRefusesAFirstRowAwayFromTheRobot) {
  const CableCommands c = moveCommands(0.6, 0.004);
  for (bool atStart : {false, true}) {
    UdpPair udp;
    EmulatorOptions eo;
    eo.initialPositions.assign(c.cables(), 0.0);  // straight, while row 0 is bent
    if (atStart)
      for (std::size_t j = 0; j < c.cables(); ++j) eo.initialPositions[j] = c.setpoints(0, static_cast<Eigen::Index>(j));
    EmulatorThread emu(*udp.controller, c.cables(), eo);
    StreamOptions so = fastOptions(0.004);
    so.checkStart = true;
    const StreamReport r = streamCommands(*udp.host, c, so);
    emu.join();
    if (atStart) {
      EXPECT_EQ(r.reason, StopReason::Completed) << r.message;
      EXPECT_EQ(emu.emulator().received().size(), c.rows() + 1);
      EXPECT_EQ(r.acked, c.rows() + 1);  // the query's answer is not an ack
    } else {
      EXPECT_EQ(r.reason, StopReason::SetpointJump);
      EXPECT_EQ(r.message.rfind("row 1, dl1_1: the controller is at 0.000000 mm; the first setpoint", 0), 0u) << r.message;
      EXPECT_EQ(r.framesSent, 0u);
      EXPECT_TRUE(emu.emulator().received().empty());  // nothing commanded, not even a hold
    }
  }
  // A controller that does not answer the query gets nothing either.
  UdpPair udp;
  EmulatorOptions eo;
  eo.silentAfter = 0.0;
  EmulatorThread emu(*udp.controller, c.cables(), eo);
  StreamOptions so = fastOptions(0.004);
  so.checkStart = true;
  const StreamReport r = streamCommands(*udp.host, c, so);
  emu.join();
  EXPECT_EQ(r.reason, StopReason::AckTimeout);
  EXPECT_EQ(r.framesSent, 0u);
  EXPECT_TRUE(emu.emulator().received().empty());
}

TEST(StreamFaults, LogIsCompleteAfterSigint) {
  const std::string log = tempPath("sigint.csv");
  std::remove(log.c_str());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 99;
    try {
      UdpPair udp;
      const CableCommands c = moveCommands(6.0, 0.002);
      EmulatorThread emu(*udp.controller, c.cables());
      StreamOptions so = fastOptions(0.002, log);
      so.handleSignals = true;
      so.ackTimeoutPeriods = 100;
      const StreamReport r = streamCommands(*udp.host, c, so);
      emu.join();
      code = r.reason == StopReason::Interrupted ? 0 : 10 + static_cast<int>(r.reason);
    } catch (...) {
      code = 98;
    }
    _exit(code);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  kill(child, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const Log l = readLog(log, 6);
  std::size_t setpoints = 0, holds = 0;
  for (std::size_t i = 0; i < l.rows.size(); ++i) {
    if (l.rows[i].kind == "setpoint") {
      EXPECT_EQ(l.rows[i].seq, setpoints);
      EXPECT_EQ(holds, 0u);
      ++setpoints;
    } else {
      ++holds;
    }
  }
  EXPECT_GT(setpoints, 20u);
  EXPECT_LT(setpoints, 3000u);
  EXPECT_EQ(holds, 5u);  // the hold frame and 4 drain rows
  EXPECT_EQ(l.trailer, "# stop,interrupted,SIGINT received");
  std::remove(log.c_str());
}

// ---------------------------------------------------------------------------- links and alloc

TEST(StreamLinks, BadDevicesGiveClearErrors) {
  auto message = [](const std::string& dev, int baud) {
    try {
      openSerial(dev, baud);
    } catch (const LinkError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("/nonexistent/ttyUSB9", 115200), "serial device /nonexistent/ttyUSB9: No such file or directory");
  EXPECT_NE(message("/dev/null", 115200).find("serial device /dev/null: not a serial device"), std::string::npos);
  int master = -1, slave = -1;
  char name[256];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  EXPECT_NE(message(name, 12345).find("unsupported baud rate 12345"), std::string::npos);
  close(master);
  close(slave);
  EXPECT_THROW(UdpLink::connect("127.0.0.1"), LinkError);
  EXPECT_THROW(UdpLink::connect("nohost:5"), LinkError);
  EXPECT_THROW(UdpLink::connect("127.0.0.1:99999"), LinkError);
}

TEST(StreamAlloc, NoHeapAllocationPerPeriod) {
  // Everything the streamer allocates is allocated before the first period: from the 10th
  // period to the last, a run allocates nothing (read at the progress callback, which runs on
  // the streaming thread every period), however many rows it has.
  ASSERT_TRUE(allocationCounterSeesEigen());
  auto allocations = [](std::size_t rows) {
    UdpPair udp;
    CableCommands c;
    c.cableNames = {"dl1_1", "dl1_2", "dl1_3", "dl2_1", "dl2_2", "dl2_3"};
    c.times = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(rows), 0.0, 1e-3 * (rows - 1));
    c.setpoints = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(rows), 6, 0.5);
    EmulatorThread emu(*udp.controller, 6);
    const std::string log = tempPath("alloc.csv");
    StreamOptions so = fastOptions(1e-3, log);
    so.ackTimeoutPeriods = 200;
    std::size_t calls = 0;
    long atTenth = -1, atLast = -1;
    so.progress = [&](const StreamProgress&) {
      ++calls;
      if (calls == 10) atTenth = gAllocations.load();
      if (calls == rows) atLast = gAllocations.load();
    };
    gAllocations = 0;
    gCounting = true;
    const StreamReport r = streamCommands(*udp.host, c, so);
    gCounting = false;
    emu.join();
    EXPECT_EQ(r.reason, StopReason::Completed) << r.message;
    EXPECT_EQ(calls, rows);
    std::remove(log.c_str());
    EXPECT_GE(atTenth, 0);
    return atLast - atTenth;
  };
  EXPECT_EQ(allocations(100), 0);
  EXPECT_EQ(allocations(400), 0);
}

// ------------------------------------------------------------------------ the programs

/** `ccplan plan ... --stream DEV` against the ccplan_emulator program on a pseudo-terminal: the
 *  one command from a plan to moving (emulated) cables. */
TEST(StreamPrograms, PlanStreamsToTheEmulatorProgramOverAPty) {
  const std::string bin = CCPLAN_BINARY_DIR;
  const std::string out = tempPath("plan_stream");
  FILE* emu = popen((bin + "/ccplan_emulator --pty --exit-after-hold 0.2 2>" + out + ".emu").c_str(), "r");
  ASSERT_NE(emu, nullptr);
  char device[256] = {};
  ASSERT_NE(std::fgets(device, sizeof device, emu), nullptr) << "ccplan_emulator did not start";
  std::string dev(device);
  while (!dev.empty() && (dev.back() == '\n' || dev.back() == '\r')) dev.pop_back();
  ASSERT_EQ(dev.rfind("/dev/", 0), 0u) << dev;
  // Example 2 (a small change): a 1 s trajectory, sent every 10 ms. The acknowledgement
  // timeout is 1 s, not the default 50 ms: the emulator is an ordinary process, which a loaded
  // 2-core CI machine (ctest -j2) once kept from answering for 58 ms; the timeout itself is
  // tested in-process (StreamFaults.SilentControllerTriggersAckTimeoutAndHold).
  const std::string cmd = bin + "/ccplan plan --goal 1.40,2.20,1.00,3.80 --period 0.01 --ack-timeout 100 --stream " + dev +
                          " --out " + out + " > " + out + ".txt 2>&1";
  const int rc = std::system(cmd.c_str());
  pclose(emu);
  std::ifstream text(out + ".txt");
  const std::string printed((std::istreambuf_iterator<char>(text)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(rc));
  ASSERT_EQ(WEXITSTATUS(rc), 0) << printed;
  EXPECT_NE(printed.find("ccplan stream: completed: all "), std::string::npos) << printed;
  const CableCommands planned = loadCableCommands(out + "/trajectory.csv");
  const Log log = readLog(out + "/stream_log.csv", 6);
  std::size_t setpoints = 0;
  for (const LogRow& r : log.rows) setpoints += r.kind == "setpoint";
  EXPECT_EQ(setpoints, planned.rows());
  EXPECT_EQ(log.trailer, "# stop,completed,all rows sent");
  std::ifstream emuErr(out + ".emu");
  const std::string emuText((std::istreambuf_iterator<char>(emuErr)), std::istreambuf_iterator<char>());
  EXPECT_NE(emuText.find(std::to_string(planned.rows() + 1) + " frames applied, 0 rejected"), std::string::npos) << emuText;
  std::system(("rm -rf " + out + " " + out + ".txt " + out + ".emu").c_str());
}

}  // namespace
