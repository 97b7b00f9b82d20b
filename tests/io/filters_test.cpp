// The zero-lag Butterworth low-pass and resampling to the marker rate.
#include "hdm/io/filters.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hdm/core/error.h"
#include "io_test_util.h"

namespace hdm {
namespace {

std::vector<double> sine(int n, double rate, double freq, double amp = 1.0) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = amp * std::sin(2 * std::numbers::pi * freq * i / rate);
  return x;
}

double middle_amplitude(const std::vector<double>& x) {
  double a = 0;
  for (std::size_t i = x.size() / 4; i < 3 * x.size() / 4; ++i) a = std::max(a, std::abs(x[i]));
  return a;
}

TEST(Filters, MinusThreeDecibelsAtTheCutoff) {
  std::vector<double> x = sine(4000, 1000, 6);
  lowpass_zero_lag(x, 1000, 6);
  EXPECT_NEAR(middle_amplitude(x), 1 / std::sqrt(2.0), 0.01);
}

TEST(Filters, PassbandPassesStopbandStops) {
  std::vector<double> low = sine(4000, 1000, 1), high = sine(4000, 1000, 60);
  lowpass_zero_lag(low, 1000, 6);
  lowpass_zero_lag(high, 1000, 6);
  EXPECT_NEAR(middle_amplitude(low), 1.0, 0.01);
  EXPECT_LT(middle_amplitude(high), 1e-3);  // 10x the cutoff: about -80 dB for 4th order
}

TEST(Filters, ZeroLag) {
  std::vector<double> x = sine(2000, 500, 2);
  const std::vector<double> before = x;
  lowpass_zero_lag(x, 500, 10);
  // The peaks stay where they were.
  auto peak = [](const std::vector<double>& v, std::size_t from, std::size_t to) {
    return std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(to)) - v.begin();
  };
  EXPECT_EQ(peak(x, 500, 750), peak(before, 500, 750));
}

TEST(Filters, LinesPassUnchangedToTheEnds) {
  std::vector<double> x(300);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 2.0 + 0.01 * static_cast<double>(i);
  const std::vector<double> before = x;
  lowpass_zero_lag(x, 100, 5);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], before[i], 1e-9) << i;
}

// A slow cosine (0.5 Hz, well inside the 6 Hz pass band) cut where it accelerates most: with
// keep_edge_curvature the second difference at each end is the signal's (within 5%), a line still
// passes unchanged, and the middle is the plain filter's; the plain odd reflection leaves the ends
// with a fraction of their acceleration (what inverse dynamics then reads as the first frame's force).
TEST(Filters, EdgesKeepTheirCurvatureWhenAsked) {
  const double rate = 100.0, w = std::numbers::pi;
  std::vector<double> x(300);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::cos(w * static_cast<double>(i) / rate);  // cut at a peak and a trough
  std::vector<double> kept = x, plain = x;
  lowpass_zero_lag(kept, rate, 6.0, true);
  lowpass_zero_lag(plain, rate, 6.0);
  auto accel = [&](const std::vector<double>& v, std::size_t i) { return (v[i + 1] - 2.0 * v[i] + v[i - 1]) * rate * rate; };
  const std::size_t n = x.size();
  for (std::size_t i : {std::size_t{1}, n - 2}) {
    const double truth = -w * w * std::cos(w * static_cast<double>(i) / rate);
    std::printf("sample %zu: acceleration %.2f (kept curvature) %.2f (plain) against %.2f\n", i, accel(kept, i), accel(plain, i), truth);
    EXPECT_NEAR(accel(kept, i), truth, 0.05 * std::abs(truth)) << i;
    EXPECT_LT(std::abs(accel(plain, i)), 0.8 * std::abs(truth)) << i;
  }
  for (std::size_t i = 100; i < 200; ++i) EXPECT_NEAR(kept[i], plain[i], 1e-6) << i;
  std::vector<double> line(300);
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = 2.0 + 0.01 * static_cast<double>(i);
  const std::vector<double> before = line;
  lowpass_zero_lag(line, 100, 5, true);
  for (std::size_t i = 0; i < line.size(); ++i) EXPECT_NEAR(line[i], before[i], 1e-9) << i;
}

TEST(Filters, GapsStayGapsAndRunsAreFilteredApart) {
  std::vector<double> x(200, 1.0);
  for (std::size_t i = 80; i < 90; ++i) x[i] = NAN;
  for (std::size_t i = 90; i < 200; ++i) x[i] = 5.0;
  lowpass_zero_lag(x, 100, 4);
  for (std::size_t i = 80; i < 90; ++i) EXPECT_TRUE(std::isnan(x[i]));
  EXPECT_NEAR(x[79], 1.0, 1e-9);  // nothing leaks across the gap
  EXPECT_NEAR(x[90], 5.0, 1e-9);
}

TEST(Filters, CutoffMustBeBelowCorrectedNyquist) {
  std::vector<double> x(10, 0.0);
  EXPECT_THROW(lowpass_zero_lag(x, 100, 45), Error);
  EXPECT_THROW(lowpass_zero_lag(x, 100, 0), Error);
  EXPECT_THROW(lowpass_zero_lag(x, 0, 5), Error);
  EXPECT_NO_THROW(lowpass_zero_lag(x, 100, 40));
}

TEST(Filters, MarkersAnalogAndPlates) {
  const Trial t = test::synthetic_trial(40);
  const MarkerData m = lowpass_markers(t.markers, 10);
  EXPECT_FALSE(m.valid(2, 1));
  EXPECT_TRUE(m.valid(3, 1));
  const AnalogData a = lowpass_analog(t.analog, 20);
  EXPECT_NEAR(a.values(40, 0), t.analog.values(40, 0), 1e-9);  // a straight line
  const std::vector<ForcePlate> p = lowpass_force_plates(t.force_plates, 20);
  // COP and free moment are recomputed from the filtered wrench, consistently.
  for (int s = 0; s < p[0].samples(); ++s) {
    const Vec3 d = p[0].cop_W[s] - p[0].centre_W;
    const Vec3 M_cop = p[0].moment_W[s] - d.cross(p[0].force_W[s]);
    EXPECT_NEAR(M_cop.x(), 0.0, 1e-9);
    EXPECT_NEAR(M_cop.z(), p[0].free_moment_nm[s], 1e-9);
  }
}

TEST(Filters, ResampleLinearHitsTheSamples) {
  Eigen::MatrixXd x(9, 1);
  for (int i = 0; i < 9; ++i) x(i, 0) = 3.0 * i;
  const Eigen::MatrixXd y = resample_linear(x, 8.0, 2.0, 4);  // every 4th sample
  EXPECT_EQ(y(0, 0), 0.0);
  EXPECT_EQ(y(1, 0), 12.0);
  EXPECT_EQ(y(3, 0), 24.0);
  const Eigen::MatrixXd z = resample_linear(x, 8.0, 16.0, 3);  // halfway points
  EXPECT_DOUBLE_EQ(z(1, 0), 1.5);
  const Eigen::MatrixXd past = resample_linear(x, 8.0, 1.0, 3);  // t = 2 s is past the end: last sample
  EXPECT_EQ(past(2, 0), 24.0);
}

TEST(Filters, AnalogAndPlatesAtTheMarkerRate) {
  const Trial t = test::synthetic_trial(30);
  const AnalogData a = analog_at_rate(t.analog, 100, 30, 0);  // no anti-alias filter: the samples at the frames
  EXPECT_EQ(a.samples(), 30);
  EXPECT_DOUBLE_EQ(a.rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(a.values(5, 0), t.analog.values(10, 0));
  const std::vector<ForcePlate> p = force_plates_at_rate(t.force_plates, 100, 30);
  EXPECT_EQ(p[0].samples(), 30);
  EXPECT_NEAR(p[0].force_W[5].z(), t.force_plates[0].force_W[10].z(), 1e-6);  // a ramp survives the filter
  EXPECT_TRUE(p[0].cop_W[5].allFinite());
}

}  // namespace
}  // namespace hdm
