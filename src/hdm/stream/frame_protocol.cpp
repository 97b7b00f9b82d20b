#include "hdm/stream/frame_protocol.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace hdm {
namespace {

constexpr std::uint8_t kMagic[4] = {'H', 'D', 'M', 'F'};

template <typename T>
T read_le(const std::uint8_t* p) {
  T v{};
  std::uint8_t b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[i];  // the machine is little-endian (x86-64, arm64)
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <typename T>
void write_le(std::vector<std::uint8_t>& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

void write_header(std::vector<std::uint8_t>& out, PacketKind kind) {
  out.insert(out.end(), kMagic, kMagic + 4);
  out.push_back(kStreamProtocolVersion);
  out.push_back(static_cast<std::uint8_t>(kind));
  out.push_back(0);
  out.push_back(0);
}

}  // namespace

bool decode_packet(std::span<const std::uint8_t> bytes, StreamPacket& out, std::string& error) {
  if (bytes.size() < 8) {
    error = fmt::format("short packet: {} bytes, a header is 8", bytes.size());
    return false;
  }
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) {
    error = "not an hdm packet (it does not start with \"HDMF\")";
    return false;
  }
  if (bytes[4] != kStreamProtocolVersion) {
    error = fmt::format("protocol version {}, hdm reads version {}", bytes[4], kStreamProtocolVersion);
    return false;
  }
  const std::uint8_t kind = bytes[5];
  if (kind == static_cast<std::uint8_t>(PacketKind::kFrame)) {
    if (bytes.size() < kFrameHeaderBytes) {
      error = fmt::format("short frame packet: {} bytes, its header is {}", bytes.size(), kFrameHeaderBytes);
      return false;
    }
    const auto n = read_le<std::uint32_t>(bytes.data() + 24);
    if (n > kMaxStreamMarkers) {
      error = fmt::format("frame declares {} markers, at most {}", n, kMaxStreamMarkers);
      return false;
    }
    const std::size_t expected = kFrameHeaderBytes + 12 * static_cast<std::size_t>(n);
    if (bytes.size() != expected) {
      error = fmt::format("frame packet of {} bytes declares {} markers ({} bytes)", bytes.size(), n, expected);
      return false;
    }
    out.kind = PacketKind::kFrame;
    out.frame.frame = read_le<std::uint64_t>(bytes.data() + 8);
    out.frame.capture_time_us = read_le<std::int64_t>(bytes.data() + 16);
    out.frame.markers_W.resize(n);
    const std::uint8_t* p = bytes.data() + kFrameHeaderBytes;
    for (std::uint32_t i = 0; i < n; ++i, p += 12) {
      Vec3 v(read_le<float>(p), read_le<float>(p + 4), read_le<float>(p + 8));
      if (!v.allFinite()) v.setConstant(std::numeric_limits<double>::quiet_NaN());  // missing (or garbage): released
      out.frame.markers_W[i] = v;
    }
    return true;
  }
  if (kind == static_cast<std::uint8_t>(PacketKind::kLabels)) {
    if (bytes.size() < kLabelsHeaderBytes) {
      error = fmt::format("short labels packet: {} bytes, its header is {}", bytes.size(), kLabelsHeaderBytes);
      return false;
    }
    const auto n = read_le<std::uint32_t>(bytes.data() + 8);
    if (n == 0 || n > kMaxStreamMarkers) {
      error = fmt::format("labels packet declares {} labels (1 to {})", n, kMaxStreamMarkers);
      return false;
    }
    std::vector<std::string> labels;
    std::size_t pos = kLabelsHeaderBytes;
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto* start = bytes.data() + pos;
      const auto* end = static_cast<const std::uint8_t*>(std::memchr(start, 0, bytes.size() - pos));
      if (!end) {
        error = fmt::format("labels packet ends inside label {} of {}", i + 1, n);
        return false;
      }
      labels.emplace_back(reinterpret_cast<const char*>(start), static_cast<std::size_t>(end - start));
      if (labels.back().empty()) {
        error = fmt::format("labels packet: label {} is empty", i + 1);
        return false;
      }
      pos += labels.back().size() + 1;
    }
    if (pos != bytes.size()) {
      error = fmt::format("labels packet has {} bytes after its {} labels", bytes.size() - pos, n);
      return false;
    }
    out.kind = PacketKind::kLabels;
    out.labels = std::move(labels);
    return true;
  }
  error = fmt::format("unknown packet kind {}", kind);
  return false;
}

MarkerFrame trial_frame(const MarkerData& markers, std::uint64_t number, double rate_hz) {
  MarkerFrame f;
  f.frame = number;
  f.capture_time_us = static_cast<std::int64_t>(std::llround(1e6 * static_cast<double>(number) / rate_hz));
  const auto M = static_cast<std::ptrdiff_t>(markers.markers());
  const auto k = static_cast<std::ptrdiff_t>(number % static_cast<std::uint64_t>(markers.frames()));
  f.markers_W.assign(markers.positions_W.begin() + k * M, markers.positions_W.begin() + (k + 1) * M);
  return f;
}

std::vector<std::uint8_t> encode_frame(const MarkerFrame& frame) {
  std::vector<std::uint8_t> out;
  out.reserve(kFrameHeaderBytes + 12 * frame.markers_W.size());
  write_header(out, PacketKind::kFrame);
  write_le<std::uint64_t>(out, frame.frame);
  write_le<std::int64_t>(out, frame.capture_time_us);
  write_le<std::uint32_t>(out, static_cast<std::uint32_t>(frame.markers_W.size()));
  for (const Vec3& m : frame.markers_W)
    for (int c = 0; c < 3; ++c) write_le<float>(out, static_cast<float>(m[c]));
  return out;
}

std::vector<std::uint8_t> encode_labels(const std::vector<std::string>& labels) {
  std::vector<std::uint8_t> out;
  write_header(out, PacketKind::kLabels);
  write_le<std::uint32_t>(out, static_cast<std::uint32_t>(labels.size()));
  for (const std::string& l : labels) {
    out.insert(out.end(), l.begin(), l.end());
    out.push_back(0);
  }
  return out;
}

}  // namespace hdm
