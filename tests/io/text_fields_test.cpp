// Lines, fields and numbers for the text readers.
#include "hdm/io/text_fields.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdm {
namespace {

TEST(TextFields, EveryLineEnding) {
  const auto lines = split_lines("a\nb\r\nc\rd");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].text, "a");
  EXPECT_EQ(lines[1].text, "b");
  EXPECT_EQ(lines[2].text, "c");
  EXPECT_EQ(lines[3].text, "d");
  EXPECT_EQ(lines[3].number, 4);
  EXPECT_EQ(split_lines("x\r\n\r\ny\n").size(), 3u);  // the blank line counts
  EXPECT_TRUE(split_lines("").empty());
}

TEST(TextFields, FieldsKeepEmptiesWhitespaceDoesNot) {
  EXPECT_EQ(split_fields("a\t\tb\t", '\t'), (std::vector<std::string_view>{"a", "", "b", ""}));
  EXPECT_EQ(split_whitespace("  a \t b  "), (std::vector<std::string_view>{"a", "b"}));
  EXPECT_EQ(trim_view(" \t x y \r"), "x y");
}

TEST(TextFields, NumbersAndMissingValues) {
  double v = 0;
  EXPECT_EQ(parse_field("1.23E-01", v), FieldKind::kNumber);
  EXPECT_DOUBLE_EQ(v, 0.123);
  EXPECT_EQ(parse_field(" +4.5e+2 ", v), FieldKind::kNumber);
  EXPECT_DOUBLE_EQ(v, 450.0);
  EXPECT_EQ(parse_field("-7", v), FieldKind::kNumber);
  EXPECT_DOUBLE_EQ(v, -7.0);
  EXPECT_EQ(parse_field(".5", v), FieldKind::kNumber);
  EXPECT_EQ(parse_field("1e-400", v), FieldKind::kNumber);
  EXPECT_EQ(v, 0.0);
  for (const char* m :
       {"", "   ", "NaN", "nan", "NAN", "naN", "-nan", "-nan(ind)", "1.#QNAN", "-1.#IND", "#N/A", "inf", "-Infinity", "1e999"})
    EXPECT_EQ(parse_field(m, v), FieldKind::kMissing) << m;
  for (const char* bad : {"abc", "1,5", "3-", "+-2", "--1", "1e", "0x10", "1 2", "nanx"})
    EXPECT_EQ(parse_field(bad, v), FieldKind::kInvalid) << bad;
}

TEST(TextFields, Integers) {
  EXPECT_EQ(parse_integer(" 12 "), 12);
  EXPECT_EQ(parse_integer("12.0"), 12);
  EXPECT_EQ(parse_integer("+3"), 3);
  EXPECT_FALSE(parse_integer("12.5").has_value());
  EXPECT_FALSE(parse_integer("x").has_value());
  EXPECT_FALSE(parse_integer("").has_value());
}

TEST(TextFields, NineSignificantDigitsReproduceFloats) {
  EXPECT_EQ(format_number(NAN), "NaN");
  EXPECT_EQ(format_number(617.24762), "617.24762");
  EXPECT_EQ(format_number(0.004), "0.004");
  // Any float, in mm, printed in m and read back, rounds to the same float in mm.
  for (float f : {1234.5677f, -0.001f, 9876.543f, 3.3333333f, 16383.999f}) {
    double back = 0;
    ASSERT_EQ(parse_field(format_number(f * 1e-3), back), FieldKind::kNumber);
    EXPECT_EQ(static_cast<float>(back * 1000.0), f) << f;
  }
}

}  // namespace
}  // namespace hdm
