#pragma once
/** \file stream/protocol.hpp
 *  \brief The wire format between the cable-command streamer and the motor controller.
 *
 *  Two frame kinds, both little-endian, both protected by a CRC-16/CCITT (polynomial 0x1021,
 *  initial value 0xFFFF, no reflection, no final XOR) over every byte before the CRC:
 *
 *      offset size  command frame (host -> controller)   feedback frame (controller -> host)
 *      0      2     magic 0x43 0x43 ("CC")               magic 0x43 0x43
 *      2      1     version (1)                          version (1)
 *      3      1     type: 0x01 setpoint, 0x02 hold,      type: 0x81 feedback
 *                   0x03 position query
 *      4      4     sequence number (uint32)             sequence acked: the newest command
 *                                                        frame applied (uint32)
 *      8      4     time stamp, us since stream start    controller time stamp, us (uint32)
 *                   (uint32, the row's trajectory time)
 *      12     1     cable count n (1..8)                 cable count n
 *      13     1     flags (0)                            status bits (kStatus*)
 *      14     2     reserved (0)                         rejected: command frames the
 *                                                        controller dropped for a bad CRC
 *                                                        (uint16, wraps)
 *      16     4 n   setpoints, int32 micrometres         measured cable positions, int32 um
 *      16+4n  2     CRC-16 (uint16)                      CRC-16
 *
 *  A position query (sequence kQuerySequence, setpoints 0) asks for one feedback frame and
 *  changes nothing; the host sends it before the first setpoint to check the robot is where
 *  the trajectory starts. A frame is 18 + 4 n bytes: 42 for the prototype's six cables (3.6 ms at 115200 baud 8N1).
 *  A hold frame carries the position the controller must hold; a controller that sees no
 *  setpoint for a while should hold on its own. Receivers resynchronise on the magic: a frame
 *  whose CRC fails is dropped one byte at a time until the next valid frame. */

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ccplan::stream {

constexpr std::uint8_t kMagic0 = 0x43, kMagic1 = 0x43;
constexpr std::uint8_t kProtocolVersion = 1;
constexpr std::uint8_t kTypeSetpoint = 0x01, kTypeHold = 0x02, kTypeQuery = 0x03, kTypeFeedback = 0x81;
constexpr std::uint32_t kQuerySequence = 0xFFFFFFFFu;  ///< the sequence number of a position query
constexpr std::size_t kMaxCables = 8;
constexpr std::size_t kHeaderSize = 16;
constexpr std::size_t kMaxFrameSize = kHeaderSize + 4 * kMaxCables + 2;
constexpr double kUnitsPerMm = 1000.0;  ///< setpoints and positions travel as int32 micrometres

/** Feedback status bits. */
constexpr std::uint8_t kStatusFault = 0x01;    ///< the controller has a fault: the host stops
constexpr std::uint8_t kStatusHolding = 0x02;  ///< holding (after a hold frame or a timeout)
constexpr std::uint8_t kStatusStalled = 0x04;  ///< a motor is not following its target

constexpr std::size_t frameSize(std::size_t cables) { return kHeaderSize + 4 * cables + 2; }

/** \brief CRC-16/CCITT-FALSE, bit by bit (frames are short; no table to keep in cache). */
inline std::uint16_t crc16(const std::uint8_t* data, std::size_t n) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b)
      crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

inline void putU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t getU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (static_cast<std::uint16_t>(p[1]) << 8));
}
inline std::uint32_t getU32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

/** \brief mm to the wire's int32 micrometres, rounded to nearest. The caller checks the value
 *  is finite and within the cable's range first (the streamer refuses anything else). */
inline std::int32_t toUnits(double mm) { return static_cast<std::int32_t>(std::lround(mm * kUnitsPerMm)); }
inline double fromUnits(std::int32_t units) { return static_cast<double>(units) / kUnitsPerMm; }

/** \brief A decoded frame of either kind. */
struct Frame {
  std::uint8_t type = 0;
  std::uint32_t sequence = 0;   ///< command: its number; feedback: the sequence acked
  std::uint32_t timeUs = 0;
  std::uint8_t count = 0;
  std::uint8_t flags = 0;       ///< command: flags; feedback: status bits
  std::uint16_t extra = 0;      ///< command: reserved; feedback: rejected-frame counter
  std::int32_t values[kMaxCables] = {};
};

/** \brief Writes frame f into out (at least frameSize(f.count) bytes); returns its size. */
inline std::size_t encode(const Frame& f, std::uint8_t* out) {
  out[0] = kMagic0;
  out[1] = kMagic1;
  out[2] = kProtocolVersion;
  out[3] = f.type;
  putU32(out + 4, f.sequence);
  putU32(out + 8, f.timeUs);
  out[12] = f.count;
  out[13] = f.flags;
  putU16(out + 14, f.extra);
  for (std::size_t i = 0; i < f.count; ++i) putU32(out + kHeaderSize + 4 * i, static_cast<std::uint32_t>(f.values[i]));
  const std::size_t body = kHeaderSize + 4 * f.count;
  putU16(out + body, crc16(out, body));
  return body + 2;
}

/** \brief Byte-stream frame extraction with resynchronisation; fixed storage, no allocation.
 *  push() bytes as they arrive, then call next() until it returns false. */
class FrameParser {
 public:
  /** \brief Appends bytes; when the buffer would overflow, the oldest bytes are dropped
   *  (counted in droppedBytes()): push at most kMaxFrameSize bytes between next() loops, or
   *  use feed(). */
  void push(const std::uint8_t* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (size_ == sizeof(buf_)) {
        discard(1);
        ++droppedBytes_;
      }
      buf_[size_++] = data[i];
    }
  }

  /** \brief Pushes n bytes of any length and calls onFrame(const Frame&) for every valid frame,
   *  a frame's worth at a time so the fixed buffer never overflows. */
  template <class OnFrame>
  void feed(const std::uint8_t* data, std::size_t n, OnFrame&& onFrame) {
    Frame f;
    while (n > 0) {
      const std::size_t m = n < kMaxFrameSize ? n : kMaxFrameSize;
      push(data, m);
      data += m;
      n -= m;
      while (next(f)) onFrame(f);
    }
  }

  /** \brief Extracts the next valid frame into f. Bytes that cannot start a valid frame are
   *  skipped; a frame whose header or CRC is wrong counts once in rejected(). */
  bool next(Frame& f) {
    while (size_ > 0) {
      std::size_t s = 0;
      while (s < size_ && buf_[s] != kMagic0) ++s;
      if (s > 0) {
        skippedBytes_ += s;
        discard(s);
        continue;
      }
      if (size_ < 2) return false;
      if (buf_[1] != kMagic1) {
        ++skippedBytes_;
        discard(1);
        continue;
      }
      if (size_ < kHeaderSize) return false;
      const std::uint8_t type = buf_[3], count = buf_[12];
      const bool typeOk = type == kTypeSetpoint || type == kTypeHold || type == kTypeQuery || type == kTypeFeedback;
      if (buf_[2] != kProtocolVersion || !typeOk || count == 0 || count > kMaxCables) {
        ++rejected_;
        discard(1);
        continue;
      }
      const std::size_t n = frameSize(count);
      if (size_ < n) return false;
      if (crc16(buf_, n - 2) != getU16(buf_ + n - 2)) {
        ++rejected_;
        discard(1);
        continue;
      }
      f.type = type;
      f.sequence = getU32(buf_ + 4);
      f.timeUs = getU32(buf_ + 8);
      f.count = count;
      f.flags = buf_[13];
      f.extra = getU16(buf_ + 14);
      for (std::size_t i = 0; i < count; ++i) f.values[i] = static_cast<std::int32_t>(getU32(buf_ + kHeaderSize + 4 * i));
      discard(n);
      return true;
    }
    return false;
  }

  /** \brief Frames whose header or CRC was wrong (resynchronised past). */
  std::size_t rejected() const { return rejected_; }
  std::size_t skippedBytes() const { return skippedBytes_; }
  std::size_t droppedBytes() const { return droppedBytes_; }

 private:
  void discard(std::size_t n) {
    std::memmove(buf_, buf_ + n, size_ - n);
    size_ -= n;
  }
  std::uint8_t buf_[4 * kMaxFrameSize] = {};
  std::size_t size_ = 0;
  std::size_t rejected_ = 0, skippedBytes_ = 0, droppedBytes_ = 0;
};

}  // namespace ccplan::stream
