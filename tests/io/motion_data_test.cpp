// The in-memory motion types: indexing, lookup, time base, gaps.
#include "hdm/io/motion_data.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdm {
namespace {

MarkerData two_markers() {
  MarkerData m;
  m.labels = {"A", "B"};
  m.rate_hz = 100;
  m.first_frame = 11;
  m.resize(6, 2, true);
  for (int f = 0; f < 6; ++f) m.at(f, 0) = Vec3(f, 0, 0);
  m.at(0, 1) = Vec3(0, 1, 0);
  m.at(4, 1) = Vec3(0, 1, 0);
  return m;
}

TEST(MarkerData, FrameMajorIndexing) {
  MarkerData m = two_markers();
  EXPECT_EQ(m.frames(), 6);
  EXPECT_EQ(m.markers(), 2);
  EXPECT_EQ(&m.at(3, 1), &m.positions_W[3 * 2 + 1]);
  EXPECT_EQ(m.at(3, 0).x(), 3.0);
  EXPECT_TRUE(m.valid(0, 1));
  EXPECT_FALSE(m.valid(1, 1));
  EXPECT_TRUE(std::isnan(m.residual(0, 0)));  // allocated but absent
}

TEST(MarkerData, LookupAndTime) {
  const MarkerData m = two_markers();
  EXPECT_EQ(m.find("B"), 1);
  EXPECT_FALSE(m.find("C").has_value());
  EXPECT_DOUBLE_EQ(m.time_s(0), 0.0);
  EXPECT_DOUBLE_EQ(m.time_s(5), 0.05);
  EXPECT_DOUBLE_EQ(m.start_time_s(), 0.10);  // frame 11 at 100 Hz, frame 1 at t = 0
  EXPECT_DOUBLE_EQ(m.duration_s(), 0.05);
  MarkerData empty;
  EXPECT_EQ(empty.frames(), 0);
  EXPECT_DOUBLE_EQ(empty.time_s(3), 0.0);
}

TEST(MarkerData, ResizeWithoutResiduals) {
  MarkerData m;
  m.resize(3, 4, false);
  EXPECT_EQ(m.markers(), 4);
  EXPECT_EQ(m.frames(), 3);
  EXPECT_TRUE(m.residuals.empty());
  EXPECT_TRUE(std::isnan(m.residual(2, 3)));
  EXPECT_FALSE(m.valid(2, 3));
}

TEST(MarkerData, GapsAreRunsOfMissingFrames) {
  const MarkerData m = two_markers();
  EXPECT_EQ(marker_gaps(m, 0).gaps, 0);
  const MarkerGaps g = marker_gaps(m, 1);  // valid at frames 0 and 4: missing 1-3 and 5
  EXPECT_EQ(g.gaps, 2);
  EXPECT_EQ(g.missing_frames, 4);
  EXPECT_EQ(g.longest_gap, 3);
}

TEST(OtherTables, FindByName) {
  AnalogData a;
  a.labels = {"Fx1", "Fy1"};
  a.values.resize(4, 2);
  EXPECT_EQ(a.find("Fy1"), 1);
  EXPECT_EQ(a.samples(), 4);
  EXPECT_EQ(a.channels(), 2);
  TimeSeriesTable t;
  t.columns = {"knee_angle_r"};
  EXPECT_EQ(t.find("knee_angle_r"), 0);
  EXPECT_FALSE(t.find("time").has_value());
  DerivedPoints d;
  d.labels = {"LKneeAngles"};
  EXPECT_EQ(d.find("LKneeAngles"), 0);
  EXPECT_EQ(d.points(), 1);
}

}  // namespace
}  // namespace hdm
