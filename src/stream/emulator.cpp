// The motor-controller emulator (model in stream/emulator.hpp).
#include "ccplan/stream/emulator.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <poll.h>

namespace ccplan::stream {

namespace {
double nowMonotonic() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

ControllerEmulator::ControllerEmulator(std::size_t cables, EmulatorOptions options)
    : n_(std::min(cables, kMaxCables)), o_(options), rng_(options.seed) {
  received_.reserve(1 << 16);
  if (!o_.initialPositions.empty()) {
    o_.startAtFirstSetpoint = false;
    for (std::size_t j = 0; j < n_ && j < o_.initialPositions.size(); ++j) x_[j] = target_[j] = o_.initialPositions[j];
  }
}

void ControllerEmulator::receive(const std::uint8_t* data, std::size_t n, double now) {
  if (n == 0) return;
  advance(now);
  ++rawFrames_;
  auto onFrame = [this, now](const Frame& f) { apply(f, now); };
  if (o_.corruptCommandEvery > 0 && rawFrames_ % o_.corruptCommandEvery == 0) {
    // Line noise: one flipped byte in the middle of this chunk (the setpoints).
    std::uint8_t copy[4 * kMaxFrameSize];
    const std::size_t m = std::min(n, sizeof copy);
    std::copy(data, data + m, copy);
    copy[m / 2] ^= 0x5A;
    parser_.feed(copy, m, onFrame);
  } else {
    parser_.feed(data, n, onFrame);
  }
}

void ControllerEmulator::apply(const Frame& f, double now) {
  {
    if (f.type == kTypeQuery) {
      // Answered like a setpoint's ack, but nothing moves and nothing is recorded.
      if (o_.silentAfter >= 0.0 && since(now) >= o_.silentAfter) return;
      if (acksSize_ < kQueue) {
        const std::size_t i = (acksHead_ + acksSize_++) % kQueue;
        acks_[i] = now + o_.ackDelay;
        ackSeq_[i] = f.sequence;
      }
      return;
    }
    if (f.type != kTypeSetpoint && f.type != kTypeHold) return;
    if (!started_) {
      started_ = true;
      t0_ = now;
      if (o_.startAtFirstSetpoint)
        for (std::size_t j = 0; j < n_ && j < f.count; ++j) x_[j] = target_[j] = fromUnits(f.values[j]);
    }
    ++validFrames_;
    if (o_.dropEvery > 0 && validFrames_ % o_.dropEvery == 0) {
      ++dropped_;
      return;
    }
    if (received_.size() < received_.capacity()) received_.push_back(f.sequence);
    if (f.type == kTypeHold) ++holdFrames_;
    if (targetsSize_ < kQueue) {
      Pending& p = targets_[(targetsHead_ + targetsSize_++) % kQueue];
      p.due = now + o_.delay;
      p.sequence = f.sequence;
      p.hold = f.type == kTypeHold;
      for (std::size_t j = 0; j < n_ && j < f.count; ++j) p.values[j] = f.values[j];
    }
    const double t = since(now);
    if (o_.silentAfter >= 0.0 && t >= o_.silentAfter) return;
    double due = now + o_.ackDelay;
    if (o_.lateAckExtra > 0.0 && t >= o_.lateAckFrom && t < o_.lateAckTo) due += o_.lateAckExtra;
    if (acksSize_ < kQueue) {
      const std::size_t i = (acksHead_ + acksSize_++) % kQueue;
      acks_[i] = due;
      ackSeq_[i] = f.sequence;
    }
  }
}

void ControllerEmulator::applyDue(double now) {
  while (targetsSize_ > 0 && targets_[targetsHead_].due <= now) {
    const Pending& p = targets_[targetsHead_];
    for (std::size_t j = 0; j < n_; ++j) target_[j] = fromUnits(p.values[j]);
    holding_ = p.hold;
    lastApplied_ = p.sequence;
    targetsHead_ = (targetsHead_ + 1) % kQueue;
    --targetsSize_;
  }
}

void ControllerEmulator::advance(double now) {
  if (lastStep_ == 0.0) lastStep_ = now;
  while (lastStep_ + o_.step <= now) {
    lastStep_ += o_.step;
    applyDue(lastStep_);
    const double t = since(lastStep_);
    for (std::size_t j = 0; j < n_; ++j) {
      if (static_cast<int>(j) == o_.stallCable && t >= o_.stallFrom && t < o_.stallTo) {
        v_[j] = 0.0;  // stalled: the motor holds wherever it is
        continue;
      }
      // First-order follower, velocity and acceleration saturated.
      double vd = (target_[j] - x_[j]) / o_.timeConstant;
      vd = std::clamp(vd, -o_.maxVelocity, o_.maxVelocity);
      const double dv = std::clamp(vd - v_[j], -o_.maxAcceleration * o_.step, o_.maxAcceleration * o_.step);
      v_[j] += dv;
      x_[j] += v_[j] * o_.step;
    }
  }
  applyDue(now);
}

std::size_t ControllerEmulator::takeFeedback(std::uint8_t* out, double now) {
  if (acksSize_ == 0 || acks_[acksHead_] > now) return 0;
  advance(now);
  const std::uint32_t seq = ackSeq_[acksHead_];
  acksHead_ = (acksHead_ + 1) % kQueue;
  --acksSize_;
  const double t = since(now);
  Frame f;
  f.type = kTypeFeedback;
  f.sequence = seq;
  f.timeUs = static_cast<std::uint32_t>(std::llround(t * 1e6));
  f.count = static_cast<std::uint8_t>(n_);
  f.flags = 0;
  if (o_.faultAt >= 0.0 && t >= o_.faultAt) f.flags |= kStatusFault;
  if (holding_) f.flags |= kStatusHolding;
  if (o_.stallCable >= 0 && t >= o_.stallFrom && t < o_.stallTo) f.flags |= kStatusStalled;
  f.extra = static_cast<std::uint16_t>(parser_.rejected());
  for (std::size_t j = 0; j < n_; ++j) {
    const double noisy = x_[j] + (o_.noise > 0.0 ? o_.noise * gauss_(rng_) : 0.0);
    f.values[j] = toUnits(noisy);
  }
  const std::size_t size = encode(f, out);
  ++feedbackSent_;
  if (o_.corruptFeedbackEvery > 0 && feedbackSent_ % o_.corruptFeedbackEvery == 0) {
    out[kHeaderSize + 1] ^= 0x5A;
    ++feedbackCorrupted_;
  }
  return size;
}

void runEmulator(ByteLink& link, ControllerEmulator& emulator, const volatile std::sig_atomic_t* stop) {
  std::uint8_t buf[512], frame[kMaxFrameSize];
  while (!(stop && *stop)) {
    pollfd p{link.fd(), POLLIN, 0};
    // 0.5 ms: the motors advance and due acks go out between frames.
    const timespec wait{0, 500000};
    ppoll(&p, 1, &wait, nullptr);
    const double now = nowMonotonic();
    for (;;) {
      const long got = link.read(buf, sizeof buf);
      if (got < 0) return;
      if (got == 0) break;
      emulator.receive(buf, static_cast<std::size_t>(got), now);
    }
    emulator.advance(now);
    for (std::size_t size; (size = emulator.takeFeedback(frame, nowMonotonic())) > 0;) link.write(frame, size);
  }
}

}  // namespace ccplan::stream
