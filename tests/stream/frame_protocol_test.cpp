#include "hdm/stream/frame_protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hdm {
namespace {

TEST(FrameProtocol, FramesAndLabelsRoundTrip) {
  MarkerFrame f;
  f.frame = 123456789012ULL;
  f.capture_time_us = -42;
  f.markers_W = {Vec3(0.5, -1.25, 2.0), Vec3::Constant(std::nan("")), Vec3(1e-3, 0, 3)};
  const auto bytes = encode_frame(f);
  EXPECT_EQ(bytes.size(), kFrameHeaderBytes + 12 * 3);
  StreamPacket p;
  std::string error;
  ASSERT_TRUE(decode_packet(bytes, p, error)) << error;
  EXPECT_EQ(p.kind, PacketKind::kFrame);
  EXPECT_EQ(p.frame.frame, f.frame);
  EXPECT_EQ(p.frame.capture_time_us, -42);
  ASSERT_EQ(p.frame.markers_W.size(), 3u);
  EXPECT_EQ(p.frame.markers_W[0], Vec3(0.5, -1.25, 2.0));  // exact in float32
  EXPECT_TRUE(p.frame.markers_W[1].array().isNaN().all());
  EXPECT_EQ(p.frame.markers_W[2].x(), static_cast<double>(1e-3f));

  const auto lb = encode_labels({"LASI", "RASI", "C7"});
  ASSERT_TRUE(decode_packet(lb, p, error)) << error;
  EXPECT_EQ(p.kind, PacketKind::kLabels);
  EXPECT_EQ(p.labels, (std::vector<std::string>{"LASI", "RASI", "C7"}));
}

TEST(FrameProtocol, GarbageIsRefusedWithTheReason) {
  StreamPacket p;
  std::string error;
  MarkerFrame f;
  f.markers_W.assign(2, Vec3(1, 2, 3));
  const auto good = encode_frame(f);
  auto expect_refused = [&](std::vector<std::uint8_t> bytes, const std::string& reason) {
    error.clear();
    EXPECT_FALSE(decode_packet(bytes, p, error));
    EXPECT_NE(error.find(reason), std::string::npos) << error;
  };
  expect_refused({}, "short packet");
  expect_refused({'H', 'D', 'M'}, "short packet");
  expect_refused({'X', 'D', 'M', 'F', 1, 1, 0, 0}, "not an hdm packet");
  auto v = good;
  v[4] = 9;
  expect_refused(v, "protocol version 9");
  v = good;
  v[5] = 7;
  expect_refused(v, "unknown packet kind 7");
  v = good;
  v.pop_back();
  expect_refused(v, "declares 2 markers");
  v = good;
  v.resize(20);
  expect_refused(v, "short frame packet");
  v = good;
  v[24] = 0xff, v[25] = 0xff, v[26] = 0xff, v[27] = 0xff;  // 4 billion markers in 52 bytes
  expect_refused(v, "at most");
  auto l = encode_labels({"A", "B"});
  l.pop_back();  // the last label's terminating zero
  expect_refused(l, "ends inside label 2");
  l = encode_labels({"A", ""});
  expect_refused(l, "label 2 is empty");
  l = encode_labels({"A"});
  l.push_back('x');
  expect_refused(l, "after its 1 labels");
}

TEST(FrameProtocol, NonFiniteAndHugeCoordinatesAreMissingMarkers) {
  MarkerFrame f;
  f.markers_W = {Vec3(std::numeric_limits<double>::infinity(), 0, 0), Vec3(1e300, 0, 0), Vec3(0, 0, 1)};
  StreamPacket p;
  std::string error;
  ASSERT_TRUE(decode_packet(encode_frame(f), p, error));
  EXPECT_TRUE(p.frame.markers_W[0].array().isNaN().all());
  EXPECT_TRUE(p.frame.markers_W[1].array().isNaN().all());  // overflows float32: missing, never infinite
  EXPECT_EQ(p.frame.markers_W[2], Vec3(0, 0, 1));
}

}  // namespace
}  // namespace hdm
