#pragma once
/** \file stream/emulator.hpp
 *  \brief A motor-controller emulator speaking the streamer's protocol (stream/protocol.hpp),
 *  for tests and for trying the streamer without the hardware.
 *
 *  Each motor is a first-order follower of its setpoint (time constant tau) whose velocity and
 *  acceleration are limited, as a DC gear motor's position loop behaves; setpoints reach the
 *  motors after a transport delay, feedback leaves after an acknowledgement delay, and the
 *  measured positions carry Gaussian noise. Faults: dropped command frames, corrupted bytes
 *  (either direction), a stalled motor over a time interval (the paper's Fig. 16 shows such
 *  intervals), late acks over an interval, the fault status bit from a given time, and silence
 *  (no feedback at all) from a given time. */

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "ccplan/stream/stream.hpp"
#include "ccplan/stream/protocol.hpp"

namespace ccplan::stream {

struct EmulatorOptions {
  double timeConstant = 0.03;     ///< s, first-order lag of each motor's position loop
  double maxVelocity = 30.0;      ///< mm/s
  double maxAcceleration = 300.0; ///< mm/s^2
  double delay = 0.0;             ///< s, a received setpoint reaches the motor after this
  double ackDelay = 0.001;        ///< s, receive to feedback
  double noise = 0.0;             ///< mm, standard deviation of the measured positions' noise
  std::uint32_t seed = 1;         ///< noise and fault randomness
  /** \brief The motors start at the first setpoint received (the robot sits at the plan's
   *  start); false: at 0 (straight). */
  bool startAtFirstSetpoint = true;
  /** \brief Where the motors start, mm, one per cable (overrides startAtFirstSetpoint when
   *  not empty). */
  std::vector<double> initialPositions;
  double step = 2.5e-4;           ///< s, integration step of the motor model
  // Faults. Times are seconds since the first command frame arrived.
  std::size_t dropEvery = 0;          ///< ignore every k-th valid command frame (0: none)
  std::size_t corruptCommandEvery = 0;   ///< flip a byte in every k-th command frame received
  std::size_t corruptFeedbackEvery = 0;  ///< flip a byte in every k-th feedback frame sent
  int stallCable = -1;                ///< this motor (0-based) does not move in [stallFrom, stallTo)
  double stallFrom = 0.0, stallTo = 0.0;
  double lateAckFrom = 0.0, lateAckTo = 0.0, lateAckExtra = 0.0;  ///< acks delayed by lateAckExtra s
  double faultAt = -1.0;              ///< fault bit from this time on (< 0: never)
  double silentAfter = -1.0;          ///< no feedback from this time on (< 0: never)
};

/** \brief The emulated controller: feed it received bytes and the time, take its output. No
 *  allocation after construction. */
class ControllerEmulator {
 public:
  explicit ControllerEmulator(std::size_t cables, EmulatorOptions options = {});

  /** \brief Bytes that arrived at time now (s, any monotonic clock). */
  void receive(const std::uint8_t* data, std::size_t n, double now);
  /** \brief Integrates the motors up to now. */
  void advance(double now);
  /** \brief The next feedback frame due by now, if any, into out (kMaxFrameSize bytes);
   *  returns its size or 0. */
  std::size_t takeFeedback(std::uint8_t* out, double now);

  std::size_t cables() const { return n_; }
  /** \brief Motor positions, mm (without measurement noise). */
  double position(std::size_t cable) const { return x_[cable]; }
  double target(std::size_t cable) const { return target_[cable]; }
  bool holding() const { return holding_; }
  /** \brief Sequence numbers of the valid command frames received, in arrival order (the
   *  first capacity ones; see the constructor). */
  const std::vector<std::uint32_t>& received() const { return received_; }
  std::size_t rejected() const { return parser_.rejected(); }
  std::size_t dropped() const { return dropped_; }
  std::size_t holdFrames() const { return holdFrames_; }
  std::size_t feedbackSent() const { return feedbackSent_; }
  std::size_t feedbackCorrupted() const { return feedbackCorrupted_; }

 private:
  struct Pending {
    double due = 0.0;
    std::uint32_t sequence = 0;
    std::int32_t values[kMaxCables] = {};
    bool hold = false;
  };
  static constexpr std::size_t kQueue = 256;
  double since(double now) const { return started_ ? now - t0_ : 0.0; }
  void applyDue(double now);
  void apply(const Frame& f, double now);

  std::size_t n_;
  EmulatorOptions o_;
  FrameParser parser_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double x_[kMaxCables] = {}, v_[kMaxCables] = {}, target_[kMaxCables] = {};
  Pending targets_[kQueue];
  std::size_t targetsHead_ = 0, targetsSize_ = 0;
  double acks_[kQueue] = {};
  std::uint32_t ackSeq_[kQueue] = {};
  std::size_t acksHead_ = 0, acksSize_ = 0;
  std::vector<std::uint32_t> received_;
  double t0_ = 0.0, lastStep_ = 0.0;
  bool started_ = false, holding_ = false;
  std::uint32_t lastApplied_ = 0;
  std::size_t validFrames_ = 0, rawFrames_ = 0, dropped_ = 0, holdFrames_ = 0;
  std::size_t feedbackSent_ = 0, feedbackCorrupted_ = 0;
};

/** \brief Serves the emulator on link until *stop is non-zero or the link closes, on the
 *  monotonic clock; polls with a short timeout so motors advance between frames. */
void runEmulator(ByteLink& link, ControllerEmulator& emulator, const volatile std::sig_atomic_t* stop);

}  // namespace ccplan::stream
