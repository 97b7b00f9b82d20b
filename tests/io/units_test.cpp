// Unit strings to SI factors.
#include "hdm/io/units.h"

#include <gtest/gtest.h>

#include <numbers>

namespace hdm {
namespace {

TEST(Units, SpellingsOfTheSameUnit) {
  for (const char* s : {"Nmm", "N.mm", "N mm", "n*mm", "N\xC2\xB7mm", "mmN"}) {
    const auto u = parse_unit(s);
    ASSERT_TRUE(u.has_value()) << s;
    EXPECT_EQ(u->kind, UnitKind::kTorque) << s;
    EXPECT_DOUBLE_EQ(u->to_si, 1e-3) << s;
    EXPECT_EQ(u->si_name, "N.m") << s;
  }
  EXPECT_DOUBLE_EQ(parse_unit("Nm")->to_si, 1.0);
  EXPECT_DOUBLE_EQ(parse_unit("deg")->to_si, std::numbers::pi / 180.0);
  EXPECT_EQ(parse_unit("\xC2\xB0")->si_name, "rad");
  EXPECT_DOUBLE_EQ(parse_unit("mV")->to_si, 1e-3);
  EXPECT_EQ(parse_unit("mV")->kind, UnitKind::kVoltage);
  EXPECT_EQ(parse_unit("Nmm/kg")->si_name, "N.m/kg");
  EXPECT_DOUBLE_EQ(parse_unit("Nmm/kg")->to_si, 1e-3);
  EXPECT_FALSE(parse_unit("furlongs").has_value());
  EXPECT_FALSE(parse_unit("").has_value());
}

TEST(Units, LengthsOnly) {
  EXPECT_DOUBLE_EQ(*length_to_m("mm"), 1e-3);
  EXPECT_DOUBLE_EQ(*length_to_m("M"), 1.0);
  EXPECT_DOUBLE_EQ(*length_to_m("cm"), 1e-2);
  EXPECT_DOUBLE_EQ(*length_to_m("in"), 0.0254);
  EXPECT_FALSE(length_to_m("N").has_value());
  EXPECT_FALSE(length_to_m("Nm").has_value());
}

}  // namespace
}  // namespace hdm
