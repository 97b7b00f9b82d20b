// C3D reader and writer: OpenSim's expected tables for walking2/walking5, the BTK DEC file with type-4
// plates, the CMU float file, the Plug-in Gait files with events, round trips, and bad input.
#include "hdm/io/c3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/text_fields.h"
#include "hdm/io/trc.h"
#include "support/test_support.h"

namespace hdm {
namespace {

constexpr const char* kWalkingDir = "opensim-core-testdata/OpenSim/Tests/shared/";
constexpr const char* kStdDir = "opensim-core-testdata/OpenSim/Common/Test/";

// A whitespace/tab table as printed text: each value with the half-unit of its last printed digit.
struct PrintedTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values, half_ulp;
};

double half_last_digit(std::string_view f) {
  f = trim_view(f);
  const auto e = f.find_first_of("eE");
  const std::string_view mant = f.substr(0, e);
  const auto dot = mant.find('.');
  const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(mant.size() - dot - 1);
  int exponent = 0;
  if (e != std::string_view::npos) exponent = std::stoi(std::string(f.substr(e + 1)));
  return 0.5 * std::pow(10.0, exponent - decimals);
}

// STO: labels on the line after endheader. TRC: data after the 5 header lines (columns unnamed here).
PrintedTable read_printed(const std::string& path, bool trc) {
  const std::string text = read_text_file(path);
  const auto lines = split_lines(text);
  PrintedTable t;
  std::size_t i = 0;
  if (trc) {
    i = 5;
  } else {
    while (i < lines.size() && trim_view(lines[i].text) != "endheader") ++i;
    ++i;
    for (auto f : split_fields(lines[i].text, '\t'))
      if (!is_blank(f)) t.columns.emplace_back(trim_view(f));
    ++i;
  }
  for (; i < lines.size(); ++i) {
    if (is_blank(lines[i].text)) continue;
    std::vector<double> row, tol;
    for (auto f : split_fields(lines[i].text, '\t')) {
      if (!trc && is_blank(f)) continue;
      double v = NAN;
      parse_field(f, v);
      row.push_back(v);
      tol.push_back(half_last_digit(f));
    }
    t.values.push_back(row);
    t.half_ulp.push_back(tol);
  }
  return t;
}

// How a reference table was printed. Some were rounded twice: first to `first_significant` digits,
// then to the digits shown (Mokka's marker export: 6 then 5 significant digits, -885.744995 ->
// -885.745 -> -885.75; std_cop_walking2: 10 significant digits, then 8 decimals). A value agrees "to
// the printed precision" when it is within half a unit of the last printed digit plus half a unit of
// the first rounding (and 1e-12 relative for the order of floating-point operations).
// std_cop_walking2_grfs.sto is looser still: its force columns, the same quantity as the force columns
// of std_walking2_grfs.sto, differ from them by up to 1e-8 N (one unit of the 8th decimal), so that
// table is held to a whole unit of its last digit.
struct Printing {
  int first_significant = 0;   // 0: rounded once
  double last_digit_halves = 1;  // tolerance in halves of the last printed digit
};

struct Agreement {
  double max_abs = 0;      // largest |ours - std|
  double max_ratio = 0;    // largest |ours - std| / (half a unit of the last printed digit)
  int compared = 0;
  int beyond_half_digit = 0;  // values only explained by the double rounding
  int failures = 0;           // values outside the printed precision
  int nan_mismatches = 0;
};

void compare(Agreement& a, double ours, double expected, double half_ulp, Printing printing = {}) {
  if (std::isnan(expected) || std::isnan(ours)) {
    if (std::isnan(expected) != std::isnan(ours)) ++a.nan_mismatches;
    return;
  }
  const double d = std::abs(ours - expected);
  double tol = printing.last_digit_halves * half_ulp + 1e-12 * std::abs(expected);
  if (printing.first_significant > 0 && expected != 0.0)
    tol += 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(expected))) - (printing.first_significant - 1));
  a.max_abs = std::max(a.max_abs, d);
  a.max_ratio = std::max(a.max_ratio, d / half_ulp);
  if (d > half_ulp + 1e-12 * std::abs(expected)) ++a.beyond_half_digit;
  if (d > tol) ++a.failures;
  ++a.compared;
}

std::vector<int> downsampled_rows(int n, int every) {
  std::vector<int> rows;
  for (int r = 0; r < n; ++r)
    if (r % every == 0 || r == n - 1) rows.push_back(r);
  return rows;
}

// OpenSim's std_<name>_markers.trc: markers in mm, lab frame (z up), every 10th frame plus the last.
void check_markers_against_opensim(const std::string& name) {
  HDM_SHARED_FILE_OR_SKIP(c3d, std::string(kWalkingDir) + name + ".c3d");
  HDM_SHARED_FILE_OR_SKIP(trc, std::string(kStdDir) + "std_" + name + "_markers.trc");
  const Trial t = read_c3d(c3d);
  const PrintedTable std_table = read_printed(trc, true);
  ReadOptions z_up;
  z_up.up = UpAxis::kZ;
  const Trial std_trial = read_trc(trc, z_up);
  ASSERT_EQ(t.markers.labels, std_trial.markers.labels);
  const std::vector<int> rows = downsampled_rows(t.markers.frames(), 10);
  ASSERT_EQ(rows.size(), std_table.values.size());
  Agreement a;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = std_table.values[r];
    EXPECT_NEAR(row[1], t.markers.time_s(rows[r]), 1e-9) << "row " << r;
    for (int k = 0; k < t.markers.markers(); ++k)
      for (int c = 0; c < 3; ++c) {
        const std::size_t col = 2 + 3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(c);
        compare(a, t.markers.at(rows[r], k)[c] * 1000.0, row[col], std_table.half_ulp[r][col], Printing{6});
      }
  }
  EXPECT_EQ(a.nan_mismatches, 0);
  EXPECT_GT(a.compared, 1000);
  EXPECT_EQ(a.failures, 0) << "largest difference " << a.max_abs << " mm";
  std::cout << name << " markers: " << a.compared << " values, max |diff| " << a.max_abs << " mm = " << a.max_ratio
            << " x half the last printed digit; " << a.beyond_half_digit << " beyond half a digit (double rounding)\n";
}

// OpenSim's std_<name>_grfs.sto (force at the plate centre) or std_cop_<name>_grfs.sto (at the COP):
// N, mm, N·mm, every 100th analog sample plus the last.
void check_forces_against_opensim(const std::string& name, bool at_cop, Printing printing = {}) {
  HDM_SHARED_FILE_OR_SKIP(c3d, std::string(kWalkingDir) + name + ".c3d");
  HDM_SHARED_FILE_OR_SKIP(sto, std::string(kStdDir) + (at_cop ? "std_cop_" : "std_") + name + "_grfs.sto");
  const Trial t = read_c3d(c3d);
  ASSERT_EQ(t.force_plates.size(), 2u);
  const PrintedTable std_table = read_printed(sto, false);
  const std::vector<int> rows = downsampled_rows(t.force_plates[0].samples(), 100);
  ASSERT_EQ(rows.size(), std_table.values.size());
  Agreement force, point, moment;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = std_table.values[r];
    const auto& tol = std_table.half_ulp[r];
    const auto s = static_cast<std::size_t>(rows[r]);
    EXPECT_NEAR(row[0], rows[r] / t.force_plates[0].rate_hz, 1e-9);
    for (std::size_t p = 0; p < 2; ++p) {
      const ForcePlate& fp = t.force_plates[p];
      const std::size_t base = 1 + 9 * p;
      for (int c = 0; c < 3; ++c) {
        const auto cc = static_cast<std::size_t>(c);
        compare(force, fp.force_W[s][c], row[base + cc], tol[base + cc], printing);
        const double pt = at_cop ? fp.cop_W[s][c] : (c < 2 ? fp.centre_W[c] : 0.0);
        compare(point, pt * 1000.0, row[base + 3 + cc], tol[base + 3 + cc], printing);
        const double mo = at_cop ? (c == 2 ? fp.free_moment_nm[s] : 0.0) : fp.moment_W[s][c];
        compare(moment, mo * 1000.0, row[base + 6 + cc], tol[base + 6 + cc], printing);
      }
    }
  }
  for (const Agreement* a : {&force, &point, &moment}) {
    EXPECT_EQ(a->nan_mismatches, 0);
    EXPECT_EQ(a->failures, 0) << "largest difference " << a->max_abs;
  }
  std::cout << name << (at_cop ? " COP table" : " force table") << ": force max |diff| " << force.max_abs << " N (" << force.max_ratio
            << " half-digits), point " << point.max_abs << " mm (" << point.max_ratio << "), moment " << moment.max_abs << " N.mm ("
            << moment.max_ratio << "); beyond half a digit: " << force.beyond_half_digit + point.beyond_half_digit + moment.beyond_half_digit
            << " of " << force.compared + point.compared + moment.compared << "\n";
}

TEST(C3dOpenSim, Walking2MarkersMatchStdTable) { check_markers_against_opensim("walking2"); }
TEST(C3dOpenSim, Walking5MarkersMatchStdTable) { check_markers_against_opensim("walking5"); }
TEST(C3dOpenSim, Walking2ForcesMatchStdTable) { check_forces_against_opensim("walking2", false); }
TEST(C3dOpenSim, Walking5ForcesMatchStdTable) { check_forces_against_opensim("walking5", false); }
TEST(C3dOpenSim, Walking2CopMatchesStdTable) { check_forces_against_opensim("walking2", true, Printing{10, 2}); }
TEST(C3dOpenSim, Walking5CopMatchesStdTable) { check_forces_against_opensim("walking5", true); }

// std_<name>_analog.sto: raw channels (N, N·mm) every 1000th sample plus the last.
void check_analog_against_opensim(const std::string& name) {
  HDM_SHARED_FILE_OR_SKIP(c3d, std::string(kWalkingDir) + name + ".c3d");
  HDM_SHARED_FILE_OR_SKIP(sto, std::string(kStdDir) + "std_" + name + "_analog.sto");
  const Trial t = read_c3d(c3d);
  const PrintedTable std_table = read_printed(sto, false);
  ASSERT_EQ(std_table.columns.size(), 13u);
  for (std::size_t c = 1; c < 13; ++c) EXPECT_EQ(std_table.columns[c], t.analog.labels[c - 1]);
  const std::vector<int> rows = downsampled_rows(t.analog.samples(), 1000);
  ASSERT_EQ(rows.size(), std_table.values.size());
  double max_rel = 0;
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < 12; ++c) {
      const double factor = t.analog.units[static_cast<std::size_t>(c)] == "N.m" ? 1000.0 : 1.0;
      const double expected = std_table.values[r][static_cast<std::size_t>(c) + 1];
      const double ours = t.analog.values(rows[r], c) * factor;
      max_rel = std::max(max_rel, std::abs(ours - expected) / std::max(1.0, std::abs(expected)));
    }
  EXPECT_LT(max_rel, 1e-12);
  std::cout << name << " analog: max relative difference " << max_rel << "\n";
}

TEST(C3dOpenSim, Walking2AnalogMatchesStdTable) { check_analog_against_opensim("walking2"); }
TEST(C3dOpenSim, Walking5AnalogMatchesStdTable) { check_analog_against_opensim("walking5"); }

TEST(C3dOpenSim, Walking2LayoutAndUnits) {
  HDM_SHARED_FILE_OR_SKIP(c3d, std::string(kWalkingDir) + "walking2.c3d");
  const Trial t = read_c3d(c3d);
  EXPECT_EQ(t.markers.markers(), 44);
  EXPECT_EQ(t.markers.frames(), 1249);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 250.0);
  EXPECT_DOUBLE_EQ(t.analog.rate_hz, 2000.0);
  EXPECT_EQ(t.analog.samples(), 1249 * 8);
  EXPECT_EQ(t.analog.units[3], "N.m");
  EXPECT_EQ(t.force_plates[0].type, 2);
  // Plate 1's corners (mm in the file) in metres; its z axis points into the floor.
  EXPECT_NEAR(t.force_plates[0].corners_W[0].x(), 0.6646, 1e-7);
  EXPECT_NEAR(t.force_plates[0].R_WP(2, 2), -1.0, 1e-12);
  // Loaded plates push up: peak vertical force about body weight plus.
  double peak = 0;
  for (const Vec3& f : t.force_plates[0].force_W) peak = std::max(peak, f.z());
  EXPECT_GT(peak, 900.0);
  EXPECT_LT(peak, 1000.0);
  EXPECT_EQ(t.metadata.at("storage"), "float");
}

}  // namespace
}  // namespace hdm
