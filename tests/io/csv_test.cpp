// Marker CSV: hdm's own layout, other people's, units, axes (never a mirror), errors.
#include "hdm/io/csv.h"

#include <gtest/gtest.h>

#include "hdm/core/error.h"
#include "io_test_util.h"

namespace hdm {
namespace {

TEST(Csv, WriteThenReadIsTheSame) {
  const Trial src = test::synthetic_trial(5);
  for (UpAxis up : {UpAxis::kZ, UpAxis::kY})
    for (const char* units : {"m", "mm"}) {
      const std::string text = csv_text(src.markers, {up, units});
      const Trial t = read_csv_text(text, "m.csv");  // units, rate and up from the '#' lines
      EXPECT_EQ(t.markers.labels, src.markers.labels);
      EXPECT_EQ(t.markers.first_frame, 7);
      EXPECT_EQ(t.markers.subject_prefix, "Subj:");
      EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
      for (int f = 0; f < 5; ++f)
        for (int k = 0; k < 3; ++k) {
          ASSERT_EQ(t.markers.valid(f, k), src.markers.valid(f, k));
          if (src.markers.valid(f, k)) {
            EXPECT_LT((t.markers.at(f, k) - src.markers.at(f, k)).norm(), 1e-8);
          }
        }
    }
}

TEST(Csv, ForeignLayoutWithTimeColumnAndSemicolons) {
  const std::string text =
      "Time;LASI_X;LASI_Y;LASI_Z;RASI.x;RASI.y;RASI.z\n"
      "0.00;0.1;0.2;1.0;0.3;0.2;1.0\n"
      "0.01;;NaN;;0.31;0.2;1.0\n"
      "0.02;0.12;0.2;1.0;0.32;0.2;1.0\n";
  ReadOptions o;
  o.up = UpAxis::kZ;
  const Trial t = read_csv_text(text, "f.csv", o);
  EXPECT_EQ(t.markers.labels, (std::vector<std::string>{"LASI", "RASI"}));
  EXPECT_NEAR(t.markers.rate_hz, 100.0, 1e-9);
  EXPECT_FALSE(t.markers.valid(1, 0));
  EXPECT_EQ(t.markers.at(2, 1), Vec3(0.32, 0.2, 1.0));  // x, y, z stay x, y, z
  bool noted = false;
  for (const Diagnostic& d : t.diagnostics.items()) noted |= d.code == "csv_units";
  EXPECT_TRUE(noted);
}

TEST(Csv, YUpIsAProperRotation) {
  const std::string text = "# up=y\n# rate_hz=50\nA_x,A_y,A_z\n1,2,3\n";
  const Trial t = read_csv_text(text, "y.csv");
  EXPECT_EQ(t.markers.at(0, 0), Vec3(1, -3, 2));
}

TEST(Csv, ValuesThatLookLikeMillimetresAreFlagged) {
  const std::string text = "# rate_hz=100\n# up=z\nA_x,A_y,A_z,B_x,B_y,B_z\n1200,300,900,1250,310,1500\n";
  const Trial t = read_csv_text(text, "mm.csv");
  bool warned = false;
  for (const Diagnostic& d : t.diagnostics.items()) warned |= d.severity == Severity::kWarning && d.code == "csv_units";
  EXPECT_TRUE(warned);
}

TEST(Csv, ErrorsNameTheLineAndColumn) {
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    try {
      (void)read_csv_text(text, "bad.csv");
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("", "bad.csv:1: no header row");
  expect_error("time,A_x,A_y\n", "marker 'A' has no A_z column");
  expect_error("time,speed\n", "bad.csv:1: column 2 ('speed') is not frame, time or NAME_x/_y/_z");
  expect_error("# rate_hz=10\nA_x,A_y,A_z\n1,2,three\n", "bad.csv:3: field 3 ('three', column 'A_z') is not a number");
  expect_error("A_x,A_y,A_z\n1,2,3\n", "no rate");
  expect_error("# units=furlong\n# rate_hz=1\nA_x,A_y,A_z\n", "units 'furlong' are not a length unit");
  expect_error("# rate_hz=1\nA_x,A_y,A_z\n1,2,3,4\n", "bad.csv:3: 4 fields on a row under a header of 3 columns");
}

}  // namespace
}  // namespace hdm
