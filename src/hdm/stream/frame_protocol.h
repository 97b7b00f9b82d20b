#pragma once
// hdm's live marker packets (docs/stream.md): what a lab's bridge from its motion-capture SDK sends to
// `hdm stream` over UDP or ZeroMQ. Little-endian, one packet per datagram or message:
//
//   every packet   bytes 0-3 "HDMF", byte 4 version (1), byte 5 kind, bytes 6-7 zero
//   kind 1, frame  bytes 8-15 frame number (u64), 16-23 capture time (i64, microseconds on the
//                  sender's clock), 24-27 marker count n (u32), then n x 3 float32: x, y, z in metres,
//                  world frame, z up; NaN for a missing marker. 28 + 12 n bytes.
//   kind 2, labels bytes 8-11 label count n (u32), then n labels, each UTF-8 ending in a zero byte: the
//                  order of the markers in the frames that follow. Sent once at the start (and again
//                  after a restart); without it the frames are in the model's marker order.
//
// Decoding never throws: a packet that is short, long, of another kind or version, or holds a count
// that disagrees with its size is refused with the reason, which the stream counts.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hdm/core/rotation.h"
#include "hdm/io/motion_data.h"

namespace hdm {

inline constexpr std::uint8_t kStreamProtocolVersion = 1;
inline constexpr std::size_t kFrameHeaderBytes = 28;
inline constexpr std::size_t kLabelsHeaderBytes = 12;
// The largest marker count a frame may declare (a packet of 28 + 12 x 4096 bytes fits a UDP datagram).
inline constexpr std::uint32_t kMaxStreamMarkers = 4096;

struct MarkerFrame {
  std::uint64_t frame = 0;
  std::int64_t capture_time_us = 0;
  std::vector<Vec3> markers_W;  // m, world, z up; NaN = missing
};

// Frame `number` of a stream that plays `markers` at rate_hz (looping past its end): that stored frame's
// markers, captured at number / rate_hz (rounded to the microsecond). What a replay, hdm stream-send and
// the offline causal run send.
MarkerFrame trial_frame(const MarkerData& markers, std::uint64_t number, double rate_hz);

enum class PacketKind { kFrame = 1, kLabels = 2 };

struct StreamPacket {
  PacketKind kind = PacketKind::kFrame;
  MarkerFrame frame;                // kind kFrame
  std::vector<std::string> labels;  // kind kLabels
};

// Fills `out` and returns true, or returns false with `error` saying why the packet was refused.
bool decode_packet(std::span<const std::uint8_t> bytes, StreamPacket& out, std::string& error);

std::vector<std::uint8_t> encode_frame(const MarkerFrame& frame);
std::vector<std::uint8_t> encode_labels(const std::vector<std::string>& labels);

}  // namespace hdm
