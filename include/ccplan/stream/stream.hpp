#pragma once
/** \file stream/stream.hpp
 *  \brief Sending cable-length commands to the motor controller in real time: byte links
 *  (serial port, file descriptor, UDP on localhost), the deadline-scheduled streamer with
 *  feedback, latency and jitter statistics, a CSV log and safe stops. The wire format is in
 *  stream/protocol.hpp.
 *
 *  The paper's prototype (Section 6) receives six cable setpoints every 50 ms over a serial
 *  line and answers with the encoder positions; the streamer is the host side of that loop. */

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/kinematics/robot.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan::stream {

/** \brief A link that cannot be opened or configured: names the device and the OS error. */
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief A bidirectional byte link. read() never blocks; write() sends a whole frame or
 *  fails. Neither allocates. */
class ByteLink {
 public:
  virtual ~ByteLink() = default;
  /** \brief Sends n bytes; false when they cannot all be sent now (link full or broken). */
  virtual bool write(const std::uint8_t* data, std::size_t n) = 0;
  /** \brief Reads what is available, up to cap bytes: > 0 bytes read, 0 nothing yet, -1 the
   *  link is closed or broken. */
  virtual long read(std::uint8_t* buf, std::size_t cap) = 0;
  /** \brief A descriptor that polls readable when read() has data (-1: none). */
  virtual int fd() const = 0;
  /** \brief "serial /dev/ttyUSB0 @ 115200", "udp 127.0.0.1:5005", ... */
  virtual std::string describe() const = 0;
};

/** \brief Two file descriptors (or one for both directions), set non-blocking. readFd -1 is a
 *  sink without feedback (a pipe, a file, a logger: stream with ackTimeoutPeriods = 0). */
class FdLink : public ByteLink {
 public:
  /** \brief own: close the descriptors on destruction. */
  FdLink(int readFd, int writeFd, bool own, std::string name = "fd");
  ~FdLink() override;
  FdLink(const FdLink&) = delete;
  FdLink& operator=(const FdLink&) = delete;
  bool write(const std::uint8_t* data, std::size_t n) override;
  long read(std::uint8_t* buf, std::size_t cap) override;
  int fd() const override { return readFd_; }
  std::string describe() const override { return name_; }

 protected:
  int readFd_, writeFd_;
  bool own_, tty_ = false;
  std::string name_;
};

/** \brief Opens a serial device raw 8N1 at baud (termios: no echo, no flow control, no line
 *  processing). Throws LinkError naming the device for a missing device, a device that is not
 *  a terminal, or an unsupported baud rate. Also works on a pseudo-terminal's slave side. */
std::unique_ptr<ByteLink> openSerial(const std::string& device, int baud);

/** \brief Sets a terminal descriptor raw 8N1 at baud; throws LinkError naming what. */
void makeRaw(int fd, int baud, const std::string& what);

/** \brief UDP: a datagram per frame. connect mode sends to host:port; listen mode binds port
 *  on host and answers whoever sent the last datagram. */
class UdpLink : public ByteLink {
 public:
  /** \brief "HOST:PORT" (host: an IPv4 address or "localhost"). Throws LinkError. */
  static std::unique_ptr<UdpLink> connect(const std::string& hostPort);
  /** \brief Binds host:port (port 0: any free port, see port()). Throws LinkError. */
  static std::unique_ptr<UdpLink> listen(const std::string& host, int port);
  ~UdpLink() override;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;
  bool write(const std::uint8_t* data, std::size_t n) override;
  long read(std::uint8_t* buf, std::size_t cap) override;
  int fd() const override { return fd_; }
  std::string describe() const override { return name_; }
  /** \brief The local port (useful after listen on port 0). */
  int port() const;

 private:
  UdpLink() = default;
  int fd_ = -1;
  bool listening_ = false, havePeer_ = false;
  unsigned char peer_[16] = {};  ///< sockaddr_in of the peer
  std::string name_;
};

/** \brief Opens "udp:HOST:PORT" or a serial device path. Throws LinkError. */
std::unique_ptr<ByteLink> openLink(const std::string& target, int baud);

/** \brief Why the streamer stopped. */
enum class StopReason {
  Completed,        ///< every row sent, hold commanded at the goal
  AckTimeout,       ///< no feedback acknowledged a frame for ackTimeoutPeriods periods
  InvalidSetpoint,  ///< a setpoint is not finite or outside its cable's range
  SetpointJump,     ///< a setpoint changes more than the cable velocity limit allows in a period
  Interrupted,      ///< SIGINT or SIGTERM (or the stop flag)
  ControllerFault,  ///< the controller's feedback had the fault bit set
  LinkError,        ///< the link refused a frame or closed
  InvalidInput,     ///< bad options or a command table that does not fit the robot
};
const char* toString(StopReason r);

/** \brief min / median / p99 / max of a set of durations, s. */
struct TimingStats {
  std::size_t count = 0;
  double min = 0.0, median = 0.0, p99 = 0.0, max = 0.0, mean = 0.0;
};
TimingStats timingStats(std::vector<double> samples);

/** \brief Progress of a running stream, passed to StreamOptions::progress once per period. */
struct StreamProgress {
  std::size_t row = 0, rows = 0;  ///< rows sent so far, of rows
  std::size_t acked = 0;          ///< feedback frames accepted
  double lastLatency = 0.0;       ///< s, send to ack of the newest acked frame (0 before one)
  double maxError = 0.0;          ///< mm, largest |target - measured| of the newest feedback
};

struct StreamOptions {
  /** \brief Send period, s. 0: the command table's own times (row k at its t). */
  double period = 0.0;
  /** \brief Stop when the oldest unacknowledged frame is this many periods old (0: never;
   *  for links without feedback). */
  std::size_t ackTimeoutPeriods = 5;
  /** \brief Before row 0, query the controller's positions (a kTypeQuery frame) and stop with
   *  SetpointJump, sending nothing else, when row 0 is farther from them than one period's
   *  cable travel allows; no answer within ackTimeoutPeriods periods (at least 5) is an
   *  AckTimeout. Needs a controller that answers queries. */
  bool checkStart = false;
  /** \brief After the last row (or a stop), wait this many periods for the final feedback. */
  std::size_t drainPeriods = 4;
  /** \brief CSV log of target vs measured per cable ("" for none). */
  std::string logPath;
  /** \brief Install SIGINT/SIGTERM handlers for the run (restored afterwards). */
  bool handleSignals = true;
  /** \brief Polled every period; a non-zero value stops like a signal (tests, embedding). */
  const volatile std::sig_atomic_t* stopFlag = nullptr;
  /** \brief > 0: run the send loop on the real-time scheduler (SCHED_FIFO at this priority,
   *  1..99) and restore the caller's policy afterwards; on a loaded machine the normal scheduler
   *  can wake the loop milliseconds late. Without the permission (CAP_SYS_NICE or an rtprio
   *  limit) the run goes on with the normal scheduler and StreamReport::realtime says so. */
  int realtimePriority = 0;
  /** \brief Called once per period after the send (must not block). */
  std::function<void(const StreamProgress&)> progress;
  /** \brief The robot and limits every setpoint is checked against (range, one-period jump). */
  Robot robot = Robot::prototype();
  TrajectoryLimits limits;
};

/** \brief Outcome of a stream. */
struct StreamReport {
  StopReason reason = StopReason::Completed;
  std::string message;
  std::size_t rowsSent = 0;         ///< setpoint frames sent (rows of the table)
  std::size_t framesSent = 0;       ///< including hold frames
  std::size_t holdFrames = 0;
  std::size_t acked = 0;            ///< feedback frames accepted
  std::uint32_t lastAcked = 0;      ///< the newest sequence acknowledged
  bool anyAck = false;
  std::size_t rejectedFeedback = 0; ///< feedback frames dropped for a bad header or CRC
  std::uint16_t controllerRejected = 0; ///< the controller's count of bad command frames
  std::size_t missedDeadlines = 0;  ///< periods whose send started more than one period late
  bool realtime = false;            ///< the loop ran on SCHED_FIFO
  double startTime = 0.0;           ///< CLOCK_MONOTONIC at row 0's deadline, s
  double lastSendOffset = 0.0;      ///< last setpoint send - startTime, s
  double lastDeadlineOffset = 0.0;  ///< its deadline - startTime, s
  TimingStats jitter;               ///< send start - deadline, s
  TimingStats latency;              ///< send to ack, s
  std::vector<double> latencies;    ///< every send-to-ack latency, s
  Eigen::VectorXd lastTarget;       ///< mm, the position the hold frame commands
  Eigen::VectorXd lastMeasured;     ///< mm, the newest feedback (empty without any)
  bool completed() const { return reason == StopReason::Completed; }
};

/** \brief Streams commands over link: row k at start + k period (or its time stamp), each
 *  checked before it is sent; feedback read without blocking between deadlines. On any stop
 *  reason it sends a hold frame with the last sent setpoints (the first row's when none was
 *  sent), drains feedback for drainPeriods, then flushes and closes the log. Never throws for
 *  what happens on the link; throws LinkError only when the log cannot be opened. The send loop
 *  does no heap allocation. */
StreamReport streamCommands(ByteLink& link, const CableCommands& commands, const StreamOptions& options);

}  // namespace ccplan::stream
