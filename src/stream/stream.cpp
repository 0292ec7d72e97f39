// The cable-command streamer: links, deadline schedule, feedback, log, safe stops.
#include "ccplan/stream/stream.hpp"

#include <algorithm>
#include <array>
#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "ccplan/stream/protocol.hpp"

namespace ccplan::stream {

namespace {

std::string osError(const std::string& what) { return what + ": " + std::strerror(errno); }

void setNonBlocking(int fd) {
  const int flags = fcntl(fd, F_GETFL);
  if (flags >= 0) fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}

double monotonicNow() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

timespec toTimespec(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(t));
  ts.tv_nsec = static_cast<long>((t - std::floor(t)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

volatile std::sig_atomic_t gSignal = 0;
extern "C" void onStopSignal(int sig) { gSignal = sig; }

/** SIGINT/SIGTERM set gSignal for the lifetime of the object, without SA_RESTART so the sleeps
 *  return at once; the previous handlers come back afterwards. */
class SignalGuard {
 public:
  explicit SignalGuard(bool install) : installed_(install) {
    gSignal = 0;
    if (!installed_) return;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &oldInt_);
    sigaction(SIGTERM, &sa, &oldTerm_);
  }
  ~SignalGuard() {
    if (!installed_) return;
    sigaction(SIGINT, &oldInt_, nullptr);
    sigaction(SIGTERM, &oldTerm_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  bool installed_;
  struct sigaction oldInt_ {}, oldTerm_{};
};

/** SCHED_FIFO at priority for the lifetime of the object (priority <= 0: nothing), then the
 *  calling thread's previous policy. */
class RealtimeGuard {
 public:
  explicit RealtimeGuard(int priority) {
    if (priority <= 0) return;
    if (pthread_getschedparam(pthread_self(), &oldPolicy_, &oldParam_) != 0) return;
    sched_param p{};
    p.sched_priority = std::min(priority, sched_get_priority_max(SCHED_FIFO));
    active_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  }
  ~RealtimeGuard() {
    if (active_) pthread_setschedparam(pthread_self(), oldPolicy_, &oldParam_);
  }
  RealtimeGuard(const RealtimeGuard&) = delete;
  RealtimeGuard& operator=(const RealtimeGuard&) = delete;
  bool active() const { return active_; }

 private:
  bool active_ = false;
  int oldPolicy_ = SCHED_OTHER;
  sched_param oldParam_{};
};

speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    default: return 0;
  }
}

bool parseHostPort(const std::string& hostPort, sockaddr_in& addr, std::string& error) {
  const auto colon = hostPort.rfind(':');
  if (colon == std::string::npos) {
    error = "'" + hostPort + "' is not HOST:PORT";
    return false;
  }
  std::string host = hostPort.substr(0, colon);
  const std::string port = hostPort.substr(colon + 1);
  if (host == "localhost" || host.empty()) host = "127.0.0.1";
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535) {
    error = "'" + port + "' is not a port number (0..65535)";
    return false;
  }
  std::memset(&addr, 0, sizeof addr);
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(p));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    error = "'" + host + "' is not an IPv4 address";
    return false;
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------- links

FdLink::FdLink(int readFd, int writeFd, bool own, std::string name)
    : readFd_(readFd), writeFd_(writeFd), own_(own), name_(std::move(name)) {
  if (readFd_ >= 0) setNonBlocking(readFd_);
  if (writeFd_ != readFd_) setNonBlocking(writeFd_);
  tty_ = readFd_ >= 0 && isatty(readFd_) == 1;
}

FdLink::~FdLink() {
  if (!own_) return;
  if (readFd_ >= 0) close(readFd_);
  if (writeFd_ != readFd_) close(writeFd_);
}

bool FdLink::write(const std::uint8_t* data, std::size_t n) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(writeFd_, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    return false;  // EAGAIN: the device does not take the frame now; anything else: broken
  }
  return true;
}

long FdLink::read(std::uint8_t* buf, std::size_t cap) {
  if (readFd_ < 0) return 0;  // a sink without feedback
  for (;;) {
    const ssize_t r = ::read(readFd_, buf, cap);
    if (r > 0) return static_cast<long>(r);
    // A raw terminal with VMIN = VTIME = 0 reads 0 bytes when none are waiting; a hung-up one
    // fails with EIO. Elsewhere 0 is the end of the stream.
    if (r == 0) return tty_ ? 0 : -1;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    return -1;
  }
}

void makeRaw(int fd, int baud, const std::string& what) {
  const speed_t speed = baudConstant(baud);
  if (speed == 0)
    throw LinkError(what + ": unsupported baud rate " + std::to_string(baud) +
                    " (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1000000, 2000000)");
  termios tio;
  if (tcgetattr(fd, &tio) != 0) throw LinkError(osError(what + ": not a serial device"));
  cfmakeraw(&tio);  // no echo, no line editing, no signals, no CR/LF translation, 8 bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) throw LinkError(osError(what + ": cannot configure"));
}

std::unique_ptr<ByteLink> openSerial(const std::string& device, int baud) {
  if (device.empty()) throw LinkError("serial device: empty path");
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw LinkError(osError("serial device " + device));
  try {
    if (!isatty(fd)) throw LinkError("serial device " + device + ": not a serial device (not a terminal)");
    makeRaw(fd, baud, "serial device " + device);
  } catch (...) {
    close(fd);
    throw;
  }
  tcflush(fd, TCIOFLUSH);
  return std::make_unique<FdLink>(fd, fd, true, "serial " + device + " @ " + std::to_string(baud));
}

std::unique_ptr<UdpLink> UdpLink::connect(const std::string& hostPort) {
  sockaddr_in addr;
  std::string error;
  if (!parseHostPort(hostPort, addr, error)) throw LinkError("udp " + hostPort + ": " + error);
  if (addr.sin_port == 0) throw LinkError("udp " + hostPort + ": port 0 is not a destination");
  std::unique_ptr<UdpLink> link(new UdpLink());
  link->fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (link->fd_ < 0) throw LinkError(osError("udp " + hostPort + ": socket"));
  if (::connect(link->fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    throw LinkError(osError("udp " + hostPort + ": connect"));
  setNonBlocking(link->fd_);
  link->name_ = "udp " + hostPort;
  return link;
}

std::unique_ptr<UdpLink> UdpLink::listen(const std::string& host, int port) {
  sockaddr_in addr;
  std::string error;
  const std::string hp = host + ":" + std::to_string(port);
  if (!parseHostPort(hp, addr, error)) throw LinkError("udp " + hp + ": " + error);
  std::unique_ptr<UdpLink> link(new UdpLink());
  link->fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (link->fd_ < 0) throw LinkError(osError("udp " + hp + ": socket"));
  if (::bind(link->fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    throw LinkError(osError("udp " + hp + ": bind"));
  setNonBlocking(link->fd_);
  link->listening_ = true;
  link->name_ = "udp listen " + host + ":" + std::to_string(link->port());
  return link;
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) close(fd_);
}

int UdpLink::port() const {
  sockaddr_in addr;
  socklen_t len = sizeof addr;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  return ntohs(addr.sin_port);
}

bool UdpLink::write(const std::uint8_t* data, std::size_t n) {
  ssize_t w;
  if (listening_) {
    if (!havePeer_) return false;
    w = ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(peer_), sizeof(sockaddr_in));
  } else {
    w = ::send(fd_, data, n, 0);
  }
  // A refused datagram (nobody listening yet, ECONNREFUSED from an earlier one) is a lost
  // frame, as on a serial line with the controller unplugged: the ack timeout catches it.
  return w == static_cast<ssize_t>(n) || (w < 0 && errno == ECONNREFUSED);
}

long UdpLink::read(std::uint8_t* buf, std::size_t cap) {
  for (;;) {
    sockaddr_in from;
    socklen_t len = sizeof from;
    const ssize_t r = ::recvfrom(fd_, buf, cap, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (r >= 0) {
      if (listening_) {
        std::memcpy(peer_, &from, sizeof from);
        havePeer_ = true;
      }
      return static_cast<long>(r);
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED) return 0;
    return -1;
  }
}

std::unique_ptr<ByteLink> openLink(const std::string& target, int baud) {
  if (target.rfind("udp:", 0) == 0) return UdpLink::connect(target.substr(4));
  return openSerial(target, baud);
}

// ---------------------------------------------------------------------------------- statistics

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::Completed: return "completed";
    case StopReason::AckTimeout: return "ack_timeout";
    case StopReason::InvalidSetpoint: return "invalid_setpoint";
    case StopReason::SetpointJump: return "setpoint_jump";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::ControllerFault: return "controller_fault";
    case StopReason::LinkError: return "link_error";
    case StopReason::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

TimingStats timingStats(std::vector<double> v) {
  TimingStats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
  };
  s.min = v.front();
  s.max = v.back();
  s.median = at(0.5);
  s.p99 = at(0.99);
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

// ------------------------------------------------------------------------------------ streamer

namespace {

/** Everything the send loop touches, allocated before it starts. */
class Streamer {
 public:
  Streamer(ByteLink& link, const CableCommands& c, const StreamOptions& o)
      : link_(link), c_(c), o_(o), n_(c.cables()), range_(cableRanges(o.robot)) {
    const std::size_t capacity = c.rows() + o.drainPeriods + 8;
    jitter_.reserve(capacity);
    r_.latencies.reserve(capacity);
    r_.lastTarget = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n_));
    measured_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n_));
    target_.fill(0);
    if (c.rows() > 1)
      nominalPeriod_ = o.period > 0.0 ? o.period
                                      : (c.times[c.times.size() - 1] - c.times[0]) / static_cast<double>(c.rows() - 1);
    else
      nominalPeriod_ = o.period > 0.0 ? o.period : 0.05;
    if (!o.logPath.empty()) {
      log_ = std::fopen(o.logPath.c_str(), "w");
      if (!log_) throw LinkError(osError("log " + o.logPath));
      logBuffer_.resize(1 << 16);
      std::setvbuf(log_, logBuffer_.data(), _IOFBF, logBuffer_.size());
      std::fputs("kind,seq,t,send_s", log_);
      for (const std::string& name : c.cableNames) std::fprintf(log_, ",target_%s", name.c_str());
      for (const std::string& name : c.cableNames) std::fprintf(log_, ",measured_%s", name.c_str());
      std::fputs(",acked_seq,latency_ms,status\n", log_);
    }
  }
  ~Streamer() {
    if (log_) std::fclose(log_);
  }
  Streamer(const Streamer&) = delete;
  Streamer& operator=(const Streamer&) = delete;

  StreamReport run() {
    if (n_ != o_.robot.numCables() || n_ == 0 || n_ > kMaxCables) {
      stop(StopReason::InvalidInput, "the command table has " + std::to_string(n_) + " cables, the robot " +
                                         std::to_string(o_.robot.numCables()));
      return finish();
    }
    if (c_.rows() == 0) {
      stop(StopReason::InvalidInput, "the command table has no rows");
      return finish();
    }
    SignalGuard signals(o_.handleSignals);
    RealtimeGuard realtime(o_.realtimePriority);
    r_.realtime = realtime.active();
    if (o_.checkStart && !startMatches()) return finish();
    // Row 0 goes out one period from now: the link and the log are ready by then.
    start_ = monotonicNow() + std::min(nominalPeriod_, 0.01);
    r_.startTime = start_;
    for (std::size_t k = 0; k < c_.rows() && r_.reason == StopReason::Completed && !stopped_; ++k) {
      const double offset = o_.period > 0.0 ? static_cast<double>(k) * o_.period : c_.times[static_cast<Eigen::Index>(k)] - c_.times[0];
      const double deadline = start_ + offset;
      waitUntil(deadline);
      const double now = monotonicNow();
      if (checkStops(now)) break;
      if (!rowAcceptable(k)) break;
      jitter_.push_back(now - deadline);
      if (now - deadline > nominalPeriod_) ++r_.missedDeadlines;
      if (!send(kTypeSetpoint, offset, now)) break;
      ++r_.rowsSent;
      r_.lastSendOffset = now - start_;
      r_.lastDeadlineOffset = offset;
      drainFeedback();
      logRow("setpoint", offset, now);
      if (o_.progress) {
        progress_.row = k + 1;
        progress_.rows = c_.rows();
        progress_.acked = r_.acked;
        o_.progress(progress_);
      }
    }
    hold();
    return finish();
  }

 private:
  void stop(StopReason reason, std::string message) {
    if (stopped_) return;
    stopped_ = true;
    r_.reason = reason;
    r_.message = std::move(message);
  }

  /** Sleeps until t: on the link's descriptor while feedback may arrive (so acks are time
   *  stamped when they come), then the last stretch with an absolute clock_nanosleep, which
   *  does not accumulate error from one period to the next. */
  void waitUntil(double t) {
    constexpr double kGuard = 3e-4;
    for (;;) {
      if (gSignal != 0 || (o_.stopFlag && *o_.stopFlag)) return;
      const double now = monotonicNow();
      const double left = t - now;
      if (left <= 0.0) return;
      if (left > kGuard && link_.fd() >= 0) {
        pollfd p{link_.fd(), POLLIN, 0};
        const timespec wait = toTimespec(left - kGuard);
        const int ready = ppoll(&p, 1, &wait, nullptr);
        if (ready > 0) drainFeedback();
        if (ready > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN)) {
          // A hung-up pty or closed socket: sleep the rest; the ack timeout decides.
          const timespec abs = toTimespec(t);
          clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &abs, nullptr);
        }
        continue;
      }
      const timespec abs = toTimespec(t);
      const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &abs, nullptr);
      if (rc == 0) return;
      // EINTR: a signal; the loop checks the flags.
    }
  }

  /** The position query before row 0 (StreamOptions::checkStart). */
  bool startMatches() {
    noHold_ = true;  // until the robot is known to be at row 0, nothing may be commanded
    Frame q;
    q.type = kTypeQuery;
    q.sequence = kQuerySequence;
    q.count = static_cast<std::uint8_t>(n_);
    const std::size_t size = encode(q, frame_);
    if (!link_.write(frame_, size)) {
      stop(StopReason::LinkError, link_.describe() + ": cannot send the position query");
      return false;
    }
    const double sent = monotonicNow();
    const double wait = static_cast<double>(std::max<std::size_t>(o_.ackTimeoutPeriods, 5)) * nominalPeriod_;
    for (double t = sent; !haveStart_ && t < sent + wait && gSignal == 0;) {
      t = std::min(t + nominalPeriod_, sent + wait);
      waitUntil(t);
      drainFeedback();
    }
    if (gSignal != 0) {
      stop(StopReason::Interrupted, gSignal == SIGTERM ? "SIGTERM received" : "SIGINT received");
      return false;
    }
    if (!haveStart_) {
      stop(StopReason::AckTimeout, "no answer to the position query before the first setpoint");
      return false;
    }
    const double dt = c_.rows() > 1 ? (o_.period > 0.0 ? o_.period : c_.times[1] - c_.times[0]) : nominalPeriod_;
    const double allowed = o_.limits.cableVelocity * dt + kJumpToleranceMm;
    for (std::size_t j = 0; j < n_; ++j) {
      const double target = c_.setpoints(0, static_cast<Eigen::Index>(j)), at = startPosition_[j];
      if (!(std::abs(target - at) <= allowed)) {
        stop(StopReason::SetpointJump, rowCable(0, j) + ": the controller is at " + std::to_string(at) +
                                           " mm; the first setpoint " + std::to_string(target) + " mm is a jump of " +
                                           std::to_string(std::abs(target - at)) + " mm, more than the " +
                                           std::to_string(allowed) + " mm allowed in one period");
        return false;
      }
    }
    noHold_ = false;
    // The query is not an acknowledged setpoint: the counters start with row 0.
    start_ = monotonicNow() + std::min(nominalPeriod_, 0.01);
    r_.startTime = start_;
    return true;
  }

  bool checkStops(double now) {
    if (gSignal != 0) {
      stop(StopReason::Interrupted, gSignal == SIGTERM ? "SIGTERM received" : "SIGINT received");
      return true;
    }
    if (o_.stopFlag && *o_.stopFlag) {
      stop(StopReason::Interrupted, "stop requested");
      return true;
    }
    if (linkClosed_) {
      stop(StopReason::LinkError, link_.describe() + ": the link was closed");
      return true;
    }
    if (fault_) {
      stop(StopReason::ControllerFault, "the controller reported a fault (status bits 0x" + hex(lastStatus_) + ")");
      return true;
    }
    if (o_.ackTimeoutPeriods > 0 && nextSeq_ > 0) {
      const std::uint32_t oldest = r_.anyAck ? r_.lastAcked + 1 : 0;
      if (oldest < nextSeq_) {
        const double sentAt = sendTimes_[oldest % kRing];
        if (now - sentAt > static_cast<double>(o_.ackTimeoutPeriods) * nominalPeriod_) {
          stop(StopReason::AckTimeout, "no acknowledgement of frame " + std::to_string(oldest) + " for " +
                                           std::to_string(o_.ackTimeoutPeriods) + " periods");
          return true;
        }
      }
    }
    return false;
  }

  bool rowAcceptable(std::size_t k) {
    const Eigen::Index ki = static_cast<Eigen::Index>(k);
    for (std::size_t j = 0; j < n_; ++j) {
      const Eigen::Index ji = static_cast<Eigen::Index>(j);
      const double v = c_.setpoints(ki, ji);
      if (!std::isfinite(v)) {
        stop(StopReason::InvalidSetpoint, rowCable(k, j) + ": setpoint is not finite");
        return false;
      }
      if (std::abs(v) > range_[ji] + kJumpToleranceMm) {
        stop(StopReason::InvalidSetpoint, rowCable(k, j) + ": setpoint " + std::to_string(v) +
                                              " mm is outside the cable's range +-" + std::to_string(range_[ji]) + " mm");
        return false;
      }
      if (r_.rowsSent > 0) {
        const double dt = o_.period > 0.0 ? o_.period : c_.times[ki] - c_.times[ki - 1];
        const double step = std::abs(v - r_.lastTarget[ji]);
        const double allowed = o_.limits.cableVelocity * dt + kJumpToleranceMm;
        if (!(step <= allowed)) {
          stop(StopReason::SetpointJump, rowCable(k, j) + ": jump of " + std::to_string(step) +
                                             " mm in one period exceeds the " + std::to_string(allowed) + " mm allowed");
          return false;
        }
      }
    }
    for (std::size_t j = 0; j < n_; ++j) {
      r_.lastTarget[static_cast<Eigen::Index>(j)] = c_.setpoints(ki, static_cast<Eigen::Index>(j));
      target_[j] = toUnits(c_.setpoints(ki, static_cast<Eigen::Index>(j)));
    }
    return true;
  }

  std::string rowCable(std::size_t k, std::size_t j) const {
    return "row " + std::to_string(k + 1) + ", " + (j < c_.cableNames.size() ? c_.cableNames[j] : "cable " + std::to_string(j + 1));
  }
  static std::string hex(unsigned v) {
    char b[8];
    std::snprintf(b, sizeof b, "%02x", v);
    return b;
  }

  bool send(std::uint8_t type, double offset, double now) {
    Frame f;
    f.type = type;
    f.sequence = nextSeq_;
    f.timeUs = static_cast<std::uint32_t>(std::llround(std::max(0.0, offset) * 1e6));
    f.count = static_cast<std::uint8_t>(n_);
    for (std::size_t j = 0; j < n_; ++j) f.values[j] = target_[j];
    const std::size_t size = encode(f, frame_);
    sendTimes_[nextSeq_ % kRing] = now;
    sentSeq_[nextSeq_ % kRing] = nextSeq_;
    if (!link_.write(frame_, size)) {
      stop(StopReason::LinkError, link_.describe() + ": cannot send frame " + std::to_string(nextSeq_));
      return false;
    }
    ++nextSeq_;
    ++r_.framesSent;
    return true;
  }

  void drainFeedback() {
    for (;;) {
      const long got = link_.read(readBuf_, sizeof readBuf_);
      if (got < 0) {
        linkClosed_ = true;
        break;
      }
      if (got == 0) break;
      const double now = monotonicNow();
      parser_.feed(readBuf_, static_cast<std::size_t>(got), [this, now](const Frame& f) {
        if (f.type != kTypeFeedback || f.count != n_)
          ++wrongFrames_;
        else
          accept(f, now);
      });
    }
    r_.rejectedFeedback = parser_.rejected() + wrongFrames_;
  }

  void accept(const Frame& f, double now) {
    if (f.sequence == kQuerySequence) {
      for (std::size_t j = 0; j < n_; ++j) startPosition_[j] = fromUnits(f.values[j]);
      haveStart_ = true;
      if (f.flags & kStatusFault) fault_ = true;
      return;
    }
    ++r_.acked;
    lastStatus_ = f.flags;
    if (f.flags & kStatusFault) fault_ = true;
    r_.controllerRejected = f.extra;
    double maxError = 0.0;
    for (std::size_t j = 0; j < n_; ++j) {
      measured_[static_cast<Eigen::Index>(j)] = fromUnits(f.values[j]);
      maxError = std::max(maxError, std::abs(fromUnits(f.values[j]) - r_.lastTarget[static_cast<Eigen::Index>(j)]));
    }
    haveMeasured_ = true;
    progress_.maxError = maxError;
    // Acks are cumulative: only a newer sequence than any seen before is a new ack.
    if (f.sequence < nextSeq_ && (!r_.anyAck || f.sequence > r_.lastAcked)) {
      if (sentSeq_[f.sequence % kRing] == f.sequence) {
        const double latency = now - sendTimes_[f.sequence % kRing];
        if (r_.latencies.size() < r_.latencies.capacity()) r_.latencies.push_back(latency);
        progress_.lastLatency = latency;
        lastLatency_ = latency;
      }
      r_.lastAcked = f.sequence;
      r_.anyAck = true;
    }
  }

  void logRow(const char* kind, double offset, double now) {
    if (!log_) return;
    char* p = line_;
    char* const end = line_ + sizeof line_;
    p += std::snprintf(p, static_cast<std::size_t>(end - p), "%s,%u,%.6f,%.6f", kind, nextSeq_ - 1, offset, now - start_);
    for (std::size_t j = 0; j < n_ && p < end; ++j)
      p += std::snprintf(p, static_cast<std::size_t>(end - p), ",%.3f", r_.lastTarget[static_cast<Eigen::Index>(j)]);
    for (std::size_t j = 0; j < n_ && p < end; ++j) {
      if (haveMeasured_)
        p += std::snprintf(p, static_cast<std::size_t>(end - p), ",%.3f", measured_[static_cast<Eigen::Index>(j)]);
      else
        p += std::snprintf(p, static_cast<std::size_t>(end - p), ",");
    }
    if (p < end) {
      if (r_.anyAck)
        p += std::snprintf(p, static_cast<std::size_t>(end - p), ",%u,%.3f,%u\n", r_.lastAcked, lastLatency_ * 1e3,
                           static_cast<unsigned>(lastStatus_));
      else
        p += std::snprintf(p, static_cast<std::size_t>(end - p), ",,,\n");
    }
    std::fwrite(line_, 1, static_cast<std::size_t>(std::min(p, end) - line_), log_);
  }

  /** The safe end of every run: one hold frame at the last sent target (row 0's if nothing was
   *  sent), then feedback for drainPeriods periods, logged as hold rows. */
  void hold() {
    if (noHold_) return;
    if (r_.rowsSent == 0 && c_.rows() > 0 && r_.reason != StopReason::InvalidInput) {
      bool finite = true;
      for (std::size_t j = 0; j < n_; ++j) finite = finite && std::isfinite(c_.setpoints(0, static_cast<Eigen::Index>(j)));
      if (!finite) return;  // nothing valid to hold at; the controller keeps its own position
      for (std::size_t j = 0; j < n_; ++j) {
        r_.lastTarget[static_cast<Eigen::Index>(j)] = c_.setpoints(0, static_cast<Eigen::Index>(j));
        target_[j] = toUnits(c_.setpoints(0, static_cast<Eigen::Index>(j)));
      }
    }
    if (r_.reason == StopReason::InvalidInput) return;
    const double offset = r_.lastDeadlineOffset + nominalPeriod_;
    const bool wasStopped = stopped_;
    const double now = monotonicNow();
    if (send(kTypeHold, offset, now)) {
      ++r_.holdFrames;
      drainFeedback();
      logRow("hold", offset, now);
    }
    // Drain: the final positions for the log. A second signal ends the drain at once.
    const double drainStart = monotonicNow();
    gSignal = 0;
    for (std::size_t i = 1; i <= o_.drainPeriods; ++i) {
      waitUntil(drainStart + static_cast<double>(i) * nominalPeriod_);
      if (gSignal != 0) break;
      drainFeedback();
      logRow("hold", offset + static_cast<double>(i) * nominalPeriod_, monotonicNow());
    }
    if (!wasStopped && fault_) stop(StopReason::ControllerFault, "the controller reported a fault at the end of the stream");
  }

  StreamReport finish() {
    r_.jitter = timingStats(jitter_);
    r_.latency = timingStats(r_.latencies);
    if (haveMeasured_) r_.lastMeasured = measured_;
    if (log_) {
      std::fprintf(log_, "# stop,%s,%s\n", toString(r_.reason), r_.message.empty() ? "all rows sent" : r_.message.c_str());
      const bool ok = std::fflush(log_) == 0 && std::ferror(log_) == 0;
      std::fclose(log_);
      log_ = nullptr;
      if (!ok && r_.reason == StopReason::Completed) {
        r_.reason = StopReason::LinkError;
        r_.message = "log " + o_.logPath + ": write failed";
      }
    }
    if (r_.message.empty()) r_.message = "all " + std::to_string(r_.rowsSent) + " rows sent";
    return r_;
  }

  static constexpr std::size_t kRing = 4096;
  ByteLink& link_;
  const CableCommands& c_;
  const StreamOptions& o_;
  std::size_t n_;
  Eigen::VectorXd range_;
  StreamReport r_;
  StreamProgress progress_;
  std::vector<double> jitter_;
  Eigen::VectorXd measured_;
  std::array<std::int32_t, kMaxCables> target_{};
  std::array<double, kRing> sendTimes_{};
  std::array<double, kMaxCables> startPosition_{};
  std::array<std::uint32_t, kRing> sentSeq_{};
  FrameParser parser_;
  std::uint8_t frame_[kMaxFrameSize] = {};
  std::uint8_t readBuf_[512] = {};
  char line_[1024] = {};
  std::vector<char> logBuffer_;
  std::FILE* log_ = nullptr;
  double start_ = 0.0, nominalPeriod_ = 0.05, lastLatency_ = 0.0;
  std::uint32_t nextSeq_ = 0;
  std::uint8_t lastStatus_ = 0;
  std::size_t wrongFrames_ = 0;
  bool fault_ = false, haveMeasured_ = false, stopped_ = false, linkClosed_ = false;
  bool haveStart_ = false, noHold_ = false;  ///< the position query's answer; nothing to hold
};

}  // namespace

StreamReport streamCommands(ByteLink& link, const CableCommands& commands, const StreamOptions& options) {
  auto streamer = std::make_unique<Streamer>(link, commands, options);
  return streamer->run();
}

}  // namespace ccplan::stream
