#include "hdm/report/ticks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hdm::report {
namespace {

using ::testing::ElementsAre;

bool is_nice_step(double step) {
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  return std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9;
}

TEST(Ticks, UnitRangeInTenths) {
  const Ticks t = nice_ticks(0.0, 1.0, 5, true);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.values.size(), 6u);
  EXPECT_EQ(format_ticks(t.values, t.step), (std::vector<std::string>{"0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
}

TEST(Ticks, ExpandsToMultiplesOfTheStep) {
  const Ticks t = nice_ticks(-0.93, 103.0, 6, true);
  EXPECT_DOUBLE_EQ(t.step, 20.0);
  EXPECT_DOUBLE_EQ(t.lo, -20.0);
  EXPECT_DOUBLE_EQ(t.hi, 120.0);
  EXPECT_THAT(t.values, ElementsAre(-20, 0, 20, 40, 60, 80, 100, 120));
}

TEST(Ticks, WithoutExpansionTicksStayInsideTheRange) {
  const Ticks t = nice_ticks(0.13, 2.47, 5, false);
  EXPECT_DOUBLE_EQ(t.lo, 0.13);
  EXPECT_DOUBLE_EQ(t.hi, 2.47);
  EXPECT_DOUBLE_EQ(t.step, 0.5);
  EXPECT_THAT(t.values, ElementsAre(0.5, 1.0, 1.5, 2.0));
}

TEST(Ticks, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  for (double span : {1e-7, 3e-4, 0.7, 1.0, 2.2, 7.5, 13.0, 99.0, 480.0, 12000.0, 3.3e8, 1e15}) {
    for (int target : {2, 4, 7, 10}) {
      const Ticks t = nice_ticks(-0.3 * span, span, target, true);
      EXPECT_TRUE(is_nice_step(t.step)) << "span " << span << " step " << t.step;
      EXPECT_GE(t.values.size(), 2u) << "span " << span;
      EXPECT_LE(t.values.size(), static_cast<std::size_t>(2 * target + 2)) << "span " << span;
      EXPECT_LE(t.lo, -0.3 * span);
      EXPECT_GE(t.hi, span);
    }
  }
}

TEST(Ticks, ZeroIsExactlyZero) {
  const Ticks t = nice_ticks(-0.3, 0.3, 6, true);
  bool has_zero = false;
  for (double v : t.values) {
    if (v == 0.0) {
      has_zero = true;
      EXPECT_FALSE(std::signbit(v));
    }
  }
  EXPECT_TRUE(has_zero);
}

TEST(Ticks, DegenerateRangesArePadded) {
  EXPECT_EQ(padded_range(0, 0), std::make_pair(-1.0, 1.0));
  EXPECT_DOUBLE_EQ(padded_range(5, 5).first, 4.75);
  EXPECT_DOUBLE_EQ(padded_range(5, 5).second, 5.25);
  EXPECT_DOUBLE_EQ(padded_range(-2, -2).first, -2.1);
  EXPECT_DOUBLE_EQ(padded_range(-2, -2).second, -1.9);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(padded_range(inf, -inf), std::make_pair(0.0, 1.0));  // no data
  EXPECT_EQ(padded_range(nan, nan), std::make_pair(0.0, 1.0));
  const auto [lo, hi] = padded_range(1e9, 1e9 + 1e-7);
  EXPECT_GE(hi - lo, 0.99);  // 1e-9 of the magnitude
  for (double v : {0.0, 1e-300, 7.0, -3e12, 1e300}) {
    const Ticks t = nice_ticks(v, v, 5, true);
    EXPECT_TRUE(std::isfinite(t.lo) && std::isfinite(t.hi) && std::isfinite(t.step)) << v;
    EXPECT_LT(t.lo, t.hi) << v;
    EXPECT_FALSE(t.values.empty()) << v;
  }
}

TEST(Ticks, HugeSpansStayFinite) {
  const Ticks t = nice_ticks(-1e300, 1e300, 5, true);
  EXPECT_TRUE(std::isfinite(t.step));
  EXPECT_TRUE(std::isfinite(t.lo) && std::isfinite(t.hi));
  EXPECT_GE(t.values.size(), 2u);
}

TEST(TickLabels, FixedDecimalsFollowTheStep) {
  EXPECT_EQ(format_tick(12000, 2000), "12000");
  EXPECT_EQ(format_tick(-40, 20), "-40");
  EXPECT_EQ(format_tick(0.25, 0.05), "0.25");
  EXPECT_EQ(format_tick(1.5, 0.5), "1.5");
  EXPECT_EQ(format_tick(2, 0.5), "2.0");
  EXPECT_EQ(format_tick(0.002, 0.001), "0.002");
  EXPECT_EQ(format_tick(1e-17, 0.1), "0");  // rounding noise at zero
}

TEST(TickLabels, ScientificForHugeAndTiny) {
  EXPECT_EQ(format_tick(1e-4, 1e-4), "1e-4");
  EXPECT_EQ(format_tick(1.5e-4, 5e-5), "1.5e-4");
  EXPECT_EQ(format_tick(-2e-7, 1e-7), "-2e-7");
  EXPECT_EQ(format_tick(2.5e6, 5e5), "2.5e6");
  EXPECT_EQ(format_tick(3e12, 1e12), "3e12");
}

TEST(TickLabels, OneNotationPerAxis) {
  // 0 .. 2e6 in steps of 5e5: every label in scientific notation, even 500000.
  EXPECT_EQ(format_ticks({0, 5e5, 1e6, 1.5e6, 2e6}, 5e5), (std::vector<std::string>{"0", "5e5", "1e6", "1.5e6", "2e6"}));
  EXPECT_EQ(format_ticks({0, 2e-4, 4e-4}, 2e-4), (std::vector<std::string>{"0", "2e-4", "4e-4"}));
  EXPECT_EQ(format_ticks({-1, 0, 1}, 1), (std::vector<std::string>{"-1", "0", "1"}));
}

TEST(TickLabels, LabelsOfOneAxisAreDistinct) {
  for (double span : {1e-6, 0.003, 1.0, 37.0, 12000.0, 5e7}) {
    const Ticks t = nice_ticks(0.1 * span, 1.1 * span, 6, true);
    const auto labels = format_ticks(t.values, t.step);
    for (std::size_t i = 1; i < labels.size(); ++i) EXPECT_NE(labels[i - 1], labels[i]) << "span " << span;
  }
}

}  // namespace
}  // namespace hdm::report
