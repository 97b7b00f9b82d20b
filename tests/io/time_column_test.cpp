// TimeColumn: times must increase; the rate they imply; whether a stated rate fits them.
#include "hdm/io/time_column.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hdm/core/error.h"

namespace hdm {
namespace {

TimeColumn column(int rows, double rate_hz, int decimals) {
  TimeColumn c;
  const double scale = std::pow(10.0, decimals);
  for (int i = 0; i < rows; ++i) c.add(std::round(i / rate_hz * scale) / scale, i + 7, "t.trc");
  return c;
}

TEST(TimeColumn, UniformTimesGiveTheirRate) {
  EXPECT_NEAR(*column(100, 120, 6).rate_hz(), 120.0, 1e-3);
  EXPECT_DOUBLE_EQ(*column(50, 250, 3).rate_hz(), 250.0);
}

TEST(TimeColumn, CoarselyPrintedTimesUseTheSpan) {
  // 120 Hz printed to the millisecond: steps of 8 and 9 ms, the span still gives 120 Hz.
  const TimeColumn c = column(241, 120, 3);
  EXPECT_NEAR(*c.rate_hz(), 120.0, 0.01);
  EXPECT_TRUE(c.agrees_with(120));
  EXPECT_FALSE(c.agrees_with(125));
}

TEST(TimeColumn, AnOddLastRowDoesNotBiasTheRate) {
  // OpenSim's downsampled tables: every 10th frame of 250 Hz, then the last frame.
  TimeColumn c;
  for (int i = 0; i < 125; ++i) c.add(i * 0.04, i + 1, "t.trc");
  c.add(4.992, 200, "t.trc");
  EXPECT_DOUBLE_EQ(*c.rate_hz(), 25.0);
  EXPECT_FALSE(c.agrees_with(250));
  EXPECT_TRUE(c.agrees_with(25));
}

TEST(TimeColumn, MissingTimesAreSkippedAndFewTimesCannotTell) {
  TimeColumn c;
  c.add(std::numeric_limits<double>::quiet_NaN(), 1, "t.trc");
  c.add(0.5, 2, "t.trc");
  EXPECT_FALSE(c.rate_hz());
  EXPECT_TRUE(c.agrees_with(1000));
  c.add(std::numeric_limits<double>::quiet_NaN(), 3, "t.trc");
  c.add(0.51, 4, "t.trc");
  EXPECT_NEAR(*c.rate_hz(), 200.0, 1e-9);  // two rows apart over 0.01 s
}

TEST(TimeColumn, TimesMustIncrease) {
  TimeColumn c;
  c.add(0.0, 6, "t.trc");
  c.add(0.01, 7, "t.trc");
  try {
    c.add(0.01, 8, "t.trc");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t.trc:8: the time 0.01 s is not after 0.01 s on line 7"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hdm
