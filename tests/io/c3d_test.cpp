// C3D reader and writer: OpenSim's expected tables for walking2/walking5, the BTK DEC file with type-4
// plates, the CMU float file, the Plug-in Gait files with events, round trips, and bad input.
#include "hdm/io/c3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <map>
#include <random>
#include <set>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/text_fields.h"
#include "hdm/io/trc.h"
#include "io_test_util.h"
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
  int first_significant = 0;     // 0: rounded once
  double last_digit_halves = 1;  // tolerance in halves of the last printed digit
};

struct Agreement {
  double max_abs = 0;    // largest |ours - std|
  double max_ratio = 0;  // largest |ours - std| / (half a unit of the last printed digit)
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
            << moment.max_ratio
            << "); beyond half a digit: " << force.beyond_half_digit + point.beyond_half_digit + moment.beyond_half_digit << " of "
            << force.compared + point.compared + moment.compared << "\n";
}

TEST(C3dOpenSim, Walking2MarkersMatchStdTable) {
  check_markers_against_opensim("walking2");
}
TEST(C3dOpenSim, Walking5MarkersMatchStdTable) {
  check_markers_against_opensim("walking5");
}
TEST(C3dOpenSim, Walking2ForcesMatchStdTable) {
  check_forces_against_opensim("walking2", false);
}
TEST(C3dOpenSim, Walking5ForcesMatchStdTable) {
  check_forces_against_opensim("walking5", false);
}
TEST(C3dOpenSim, Walking2CopMatchesStdTable) {
  check_forces_against_opensim("walking2", true, Printing{10, 2});
}
TEST(C3dOpenSim, Walking5CopMatchesStdTable) {
  check_forces_against_opensim("walking5", true);
}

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

TEST(C3dOpenSim, Walking2AnalogMatchesStdTable) {
  check_analog_against_opensim("walking2");
}
TEST(C3dOpenSim, Walking5AnalogMatchesStdTable) {
  check_analog_against_opensim("walking5");
}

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

// ---------------------------------------------------------------------------------------------------
// Other real files

TEST(C3dFiles, CmuFloatFileHas41LabelsAt120Hz) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial t = read_c3d(path);
  EXPECT_EQ(t.markers.markers(), 41);
  EXPECT_EQ(t.markers.frames(), 343);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 120.0);
  EXPECT_EQ(t.markers.first_frame, 50);
  EXPECT_EQ(t.markers.subject_prefix, "TakeoMonday:");
  EXPECT_EQ(t.markers.labels.front(), "LBWT");
  EXPECT_EQ(t.markers.labels.back(), "LMT5");
  EXPECT_TRUE(t.markers.find("STRN").has_value());
  EXPECT_EQ(t.analog.channels(), 0);
  EXPECT_TRUE(t.force_plates.empty());
  for (int k = 0; k < t.markers.markers(); ++k)
    EXPECT_EQ(marker_gaps(t.markers, k).gaps, 0) << t.markers.labels[static_cast<std::size_t>(k)];
  // Walking along +x about 3.3 m at about 1.16 m/s; the head is about 1.6 m above the floor (z up).
  const int lfhd = *t.markers.find("LFHD");
  const double dx = t.markers.at(342, lfhd).x() - t.markers.at(0, lfhd).x();
  EXPECT_GT(dx, 2.8);
  EXPECT_LT(dx, 3.8);
  EXPECT_GT(t.markers.at(0, lfhd).z(), 1.4);
  EXPECT_LT(t.markers.at(0, lfhd).z(), 1.9);
  EXPECT_GT(t.markers.residual(0, lfhd), 0.0);
}

TEST(C3dFiles, BtkDecFileWithType4Plates) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/others/Gait.c3d");
  const Trial t = read_c3d(path);
  EXPECT_EQ(t.metadata.at("processor"), "DEC");
  EXPECT_EQ(t.metadata.at("storage"), "integer");
  EXPECT_EQ(t.markers.markers(), 33);
  EXPECT_EQ(t.markers.frames(), 487);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
  EXPECT_EQ(t.analog.channels(), 28);
  EXPECT_DOUBLE_EQ(t.analog.rate_hz, 1000.0);
  EXPECT_EQ(t.analog.labels[0], "F1X");
  ASSERT_EQ(t.force_plates.size(), 2u);
  for (const ForcePlate& fp : t.force_plates) {
    EXPECT_EQ(fp.type, 4);
    EXPECT_EQ(fp.cal_matrix.rows(), 6);
    EXPECT_GT(fp.cal_matrix(2, 2), 11.0);  // the Fz sensitivity sits on the diagonal (column-major storage)
    EXPECT_LT(fp.cal_matrix(2, 2), 12.0);
    double peak = 0;
    for (const Vec3& f : fp.force_W) peak = std::max(peak, f.z());
    EXPECT_GT(peak, 600.0);  // one stance each, body weight and more
    EXPECT_LT(peak, 1200.0);
  }
  // The walking subject's head is around 1.5-1.9 m up (DEC floats decoded right, z up).
  const int c7 = *t.markers.find("C7");
  double z = 0;
  int n = 0;
  for (int f = 0; f < t.markers.frames(); ++f)
    if (t.markers.valid(f, c7)) {
      z += t.markers.at(f, c7).z();
      ++n;
    }
  ASSERT_GT(n, 100);
  EXPECT_GT(z / n, 1.2);
  EXPECT_LT(z / n, 1.7);
}

TEST(C3dFiles, PlugInGaitEventsPlatesAndModelOutputs) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  const Trial t = read_c3d(path);
  EXPECT_EQ(t.markers.frames(), 315);
  EXPECT_EQ(t.markers.first_frame, 148);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
  EXPECT_EQ(t.markers.markers() + t.derived_points.points(), 193);
  EXPECT_EQ(t.derived_points.points(), 26 + 20 + 18 + 16);
  for (const char* m : {"LASI", "RASI", "LPSI", "RPSI", "LTIB", "RTOE", "C7", "CentreOfMass"})
    EXPECT_TRUE(t.markers.find(m).has_value()) << m;
  const auto knee = t.derived_points.find("LKneeAngles");
  ASSERT_TRUE(knee.has_value());
  EXPECT_EQ(t.derived_points.kinds[static_cast<std::size_t>(*knee)], "angle");
  EXPECT_EQ(t.derived_points.units[static_cast<std::size_t>(*knee)], "rad");
  EXPECT_EQ(t.derived_points.units[static_cast<std::size_t>(*t.derived_points.find("LKneeMoment"))], "N.m");
  // Events: 7 foot strikes and 5 foot offs, Left/Right, inside the trial (time 0 = frame 148).
  ASSERT_EQ(t.events.size(), 12u);
  int strikes = 0, offs = 0;
  for (const Event& e : t.events) {
    strikes += e.label == "Foot Strike";
    offs += e.label == "Foot Off";
    EXPECT_TRUE(e.context == "Left" || e.context == "Right");
    EXPECT_GE(e.time_s, 0.0);
    EXPECT_LE(e.time_s, t.markers.duration_s());
  }
  EXPECT_EQ(strikes, 7);
  EXPECT_EQ(offs, 5);
  EXPECT_NEAR(t.events[0].time_s, 3.05 - 1.47, 1e-6);  // EVENT:TIMES 3.05 s of capture; frame 148 is 1.47 s
  ASSERT_EQ(t.force_plates.size(), 2u);
  for (const ForcePlate& fp : t.force_plates) {
    EXPECT_EQ(fp.type, 2);
    EXPECT_NEAR((fp.corners_W[0] - fp.corners_W[1]).norm(), 0.4978, 1e-3);
    double peak = 0;
    for (const Vec3& f : fp.force_W) peak = std::max(peak, f.z());
    EXPECT_GT(peak, 0.9 * 47.5 * 9.81);  // 47.5 kg subject
    EXPECT_LT(peak, 1.6 * 47.5 * 9.81);
  }
  // Vicon's subject record: PROCESSING:Bodymass 47.5 (kg), Height 1505 (mm).
  EXPECT_EQ(t.metadata.at("subject_mass_kg"), "47.5");
  EXPECT_EQ(t.metadata.at("subject_height_m"), "1.505");
  // The subject walks: the plates are no scale here.
  EXPECT_FALSE(standing_weight_n(t.force_plates).has_value());
}

TEST(C3dFiles, PlugInGaitStaticTrial) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const Trial t = read_c3d(path);
  EXPECT_EQ(t.markers.frames(), 94);
  EXPECT_EQ(t.markers.markers() + t.derived_points.points(), 137);
  EXPECT_EQ(t.force_plates.size(), 2u);
  // Standing still on both plates: 454 N, steady within 1%, i.e. 46.3 kg against the 47.5 kg recorded.
  const std::optional<double> weight = standing_weight_n(t.force_plates);
  ASSERT_TRUE(weight.has_value());
  EXPECT_NEAR(*weight, 454.1, 1.0);
}

// ---------------------------------------------------------------------------------------------------
// Round trips

void expect_same_layout(const Trial& a, const Trial& b) {
  EXPECT_EQ(a.markers.labels, b.markers.labels);
  EXPECT_EQ(a.markers.subject_prefix, b.markers.subject_prefix);
  EXPECT_EQ(a.markers.frames(), b.markers.frames());
  EXPECT_EQ(a.markers.first_frame, b.markers.first_frame);
  EXPECT_DOUBLE_EQ(a.markers.rate_hz, b.markers.rate_hz);
  EXPECT_EQ(a.events.size(), b.events.size());
  EXPECT_EQ(a.force_plates.size(), b.force_plates.size());
  EXPECT_EQ(a.derived_points.labels, b.derived_points.labels);
}

TEST(C3dRoundTrip, FloatFileIsExactAfterWriteAndRead) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kWalkingDir) + "walking2.c3d");
  const Trial a = read_c3d(path);
  const Trial b = read_c3d_bytes(c3d_bytes(a), "walking2-rewritten.c3d");
  expect_same_layout(a, b);
  // Float storage in mm: metres -> mm -> float reproduces the file's floats, so positions are identical.
  EXPECT_EQ(a.markers.positions_W.size(), b.markers.positions_W.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.markers.positions_W.size(); ++i) {
    const Vec3& p = a.markers.positions_W[i];
    const Vec3& q = b.markers.positions_W[i];
    if (p.allFinite() != q.allFinite() || (p.allFinite() && p != q)) ++differ;
  }
  EXPECT_EQ(differ, 0);
  // Analog channels are written in SI (N.m instead of N.mm): float precision.
  ASSERT_EQ(a.analog.channels(), b.analog.channels());
  EXPECT_EQ(a.analog.units, b.analog.units);
  for (int c = 0; c < a.analog.channels(); ++c)
    for (int s = 0; s < a.analog.samples(); s += 7)
      EXPECT_NEAR(a.analog.values(s, c), b.analog.values(s, c), 6e-8 * std::abs(a.analog.values(s, c)) + 1e-30);
  for (std::size_t p = 0; p < a.force_plates.size(); ++p)
    for (int s = 0; s < a.force_plates[p].samples(); s += 13) {
      EXPECT_LT((a.force_plates[p].force_W[s] - b.force_plates[p].force_W[s]).norm(), 1e-6 * (1 + a.force_plates[p].force_W[s].norm()));
      EXPECT_LT((a.force_plates[p].moment_W[s] - b.force_plates[p].moment_W[s]).norm(), 1e-6 * (1 + a.force_plates[p].moment_W[s].norm()));
    }
  // Residuals are quantised to the written POINT:SCALE step.
  for (std::size_t i = 0; i < a.markers.residuals.size(); i += 11)
    if (std::isfinite(a.markers.residuals[i])) {
      EXPECT_NEAR(a.markers.residuals[i], b.markers.residuals[i], 0.5e-5 + 1e-12);
    }
  // A second pass changes nothing at all.
  const Trial c = read_c3d_bytes(c3d_bytes(b), "walking2-again.c3d");
  EXPECT_EQ(c3d_bytes(b), c3d_bytes(c));
}

// Equal numbers, NaN where the other is NaN.
bool same_numbers(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

// hdm convert x.c3d y.c3d on every C3D in ../shared/data: every parameter of the groups the writer does
// not own comes back with its type, dimensions and values (PiG's PROCESSING with the body mass among
// them), and the data the writer owns comes back as the reader gave it.
TEST(C3dRoundTrip, EverySharedFileKeepsTheGroupsTheWriterDoesNotOwn) {
  const std::filesystem::path root = test::shared_data_dir();
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared data folder " << root << " is absent; this test needs it";
  const std::set<std::string> owned{"POINT", "ANALOG", "FORCE_PLATFORM", "TRIAL", "EVENT"};
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || file_extension(e.path().string()) != "c3d") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    const std::string content = read_text_file(e.path().string());
    const std::vector<std::uint8_t> in(content.begin(), content.end());
    const C3dParameters raw_in = read_c3d_parameters(in, "in.c3d");
    const Trial a = read_c3d_bytes(in, "in.c3d");
    const std::vector<std::uint8_t> out = c3d_bytes(a);
    const C3dParameters raw_out = read_c3d_parameters(out, "out.c3d");
    // What the writer sets itself, in SUBJECTS and MANUFACTURER too: the same trial without its groups.
    Trial bare = a;
    bare.c3d_groups.clear();
    const std::vector<std::uint8_t> bare_bytes = c3d_bytes(bare);
    const C3dParameters written = read_c3d_parameters(bare_bytes, "bare.c3d");
    // The k-th record named group:name (files repeat some: PiG's PROCESSING has 34 names twice).
    auto nth = [](const C3dParameters& raw, const C3dParameter& p, int k) -> const C3dParameter* {
      for (const C3dParameter& q : raw.parameters)
        if (q.group == p.group && q.name == p.name && k-- == 0) return &q;
      return nullptr;
    };
    std::map<std::string, int> seen;
    int kept = 0;
    for (const C3dParameter& p : raw_in.parameters) {
      if (owned.count(p.group) || written.find(p.group, p.name)) continue;
      SCOPED_TRACE(p.group + ":" + p.name);
      const C3dParameter* q = nth(raw_out, p, seen[p.group + ":" + p.name]++);
      ASSERT_NE(q, nullptr);
      EXPECT_EQ(q->type, p.type);
      EXPECT_EQ(q->dims, p.dims);
      EXPECT_TRUE(same_numbers(q->numbers, p.numbers));
      EXPECT_EQ(q->strings, p.strings);
      EXPECT_EQ(q->description, p.description);
      EXPECT_EQ(q->locked, p.locked);
      ++kept;
    }
    // Not one parameter more than the writer's own and the kept ones.
    std::size_t foreign = 0;
    for (const C3dParameter& p : raw_in.parameters) foreign += !owned.count(p.group) && !written.find(p.group, p.name);
    EXPECT_EQ(raw_out.parameters.size(), written.parameters.size() + foreign);
    if (e.path().filename().string().starts_with("PiG_")) {
      EXPECT_GT(kept, 10);
      ASSERT_NE(raw_out.find("PROCESSING", "BODYMASS"), nullptr);
    }
    // The data the writer owns comes back as read.
    const Trial b = read_c3d_bytes(out, "out.c3d");
    EXPECT_EQ(b.markers.labels, a.markers.labels);
    EXPECT_EQ(b.markers.first_frame, a.markers.first_frame);
    EXPECT_FLOAT_EQ(static_cast<float>(b.markers.rate_hz), static_cast<float>(a.markers.rate_hz));
    ASSERT_EQ(b.markers.positions_W.size(), a.markers.positions_W.size());
    int differ = 0;
    for (std::size_t i = 0; i < a.markers.positions_W.size(); ++i) {
      const Vec3& p = a.markers.positions_W[i];
      const Vec3& q = b.markers.positions_W[i];
      if (p.allFinite() != q.allFinite() || (p.allFinite() && (p - q).norm() > 1e-4 * (1 + p.norm()))) ++differ;
    }
    EXPECT_EQ(differ, 0);
    // The file's channels, then six per plate the writer could not carry on the file's own channels.
    ASSERT_GE(b.analog.channels(), a.analog.channels());
    EXPECT_EQ((b.analog.channels() - a.analog.channels()) % 6, 0);
    for (int c = 0; c < a.analog.channels(); ++c)
      for (int s = 0; s < a.analog.samples(); s += 97)
        EXPECT_NEAR(b.analog.values(s, c), a.analog.values(s, c), 1e-6 * std::abs(a.analog.values(s, c)) + 1e-9);
    ASSERT_EQ(b.force_plates.size(), a.force_plates.size());
    for (std::size_t p = 0; p < a.force_plates.size(); ++p)
      for (int s = 0; s < a.force_plates[p].samples(); s += 101)
        EXPECT_LT((a.force_plates[p].force_W[s] - b.force_plates[p].force_W[s]).norm(), 1e-5 * (1 + a.force_plates[p].force_W[s].norm()));
    ASSERT_EQ(b.events.size(), a.events.size());
    for (std::size_t i = 0; i < a.events.size(); ++i) {
      EXPECT_EQ(b.events[i].label, a.events[i].label);
      EXPECT_NEAR(b.events[i].time_s, a.events[i].time_s, 1e-5);
    }
    EXPECT_EQ(b.metadata.count("subject_mass_kg") ? b.metadata.at("subject_mass_kg") : "",
              a.metadata.count("subject_mass_kg") ? a.metadata.at("subject_mass_kg") : "");
  }
  EXPECT_GE(files, 5) << "expected the shared folder's C3D files under " << root;
}

TEST(C3dRoundTrip, EveryProcessorAndStorage) {
  const Trial t = test::synthetic_trial();
  for (int proc : {84, 85, 86})
    for (bool integer : {false, true}) {
      SCOPED_TRACE(testing::Message() << "processor " << proc << (integer ? " integer" : " float"));
      const Trial r = read_c3d_bytes(c3d_bytes(t, {proc, integer}), "synthetic.c3d");
      expect_same_layout(t, r);
      EXPECT_EQ(r.metadata.at("storage"), integer ? "integer" : "float");
      // Float: float32 precision of mm. Integer: half the coordinate step (largest coordinate / 32000).
      const double tol = integer ? 0.5 * 1000.0 / 32000.0 * 1e-3 + 1e-12 : 1e-7;
      for (int f = 0; f < t.markers.frames(); ++f)
        for (int k = 0; k < t.markers.markers(); ++k) {
          ASSERT_EQ(t.markers.valid(f, k), r.markers.valid(f, k));
          if (t.markers.valid(f, k)) {
            EXPECT_LT((t.markers.at(f, k) - r.markers.at(f, k)).cwiseAbs().maxCoeff(), tol);
          }
        }
      EXPECT_NEAR(r.events[0].time_s, t.events[0].time_s, 1e-6);
      EXPECT_EQ(r.events[0].label, "Foot Strike");
      EXPECT_EQ(r.events[0].context, "Left");
      ASSERT_EQ(r.force_plates.size(), 1u);
      const ForcePlate& p = t.force_plates[0];
      const ForcePlate& q = r.force_plates[0];
      for (int c = 0; c < 4; ++c) EXPECT_LT((p.corners_W[c] - q.corners_W[c]).norm(), 1e-9);
      for (int s = 0; s < p.samples(); ++s) {
        const double rel = integer ? 1e-4 : 1e-6;
        EXPECT_LT((p.force_W[s] - q.force_W[s]).norm(), rel * p.force_W[s].norm());
        EXPECT_LT((p.moment_W[s] - q.moment_W[s]).norm(), rel * 10 * (1 + p.moment_W[s].norm()));
        EXPECT_LT((p.cop_W[s] - q.cop_W[s]).norm(), 1e-5);
        EXPECT_NEAR(p.free_moment_nm[s], q.free_moment_nm[s], 1e-3);
      }
      // Float storage is a fixed point: re-encoding what was read reproduces the same bytes.
      if (!integer) {
        EXPECT_EQ(c3d_bytes(r, {proc, integer}), c3d_bytes(read_c3d_bytes(c3d_bytes(r, {proc, integer}), "again.c3d"), {proc, integer}));
      }
    }
}

TEST(C3dRoundTrip, IntegerDecFileSurvivesFloatRewrite) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/others/Gait.c3d");
  const Trial a = read_c3d(path);
  const Trial b = read_c3d_bytes(c3d_bytes(a), "gait-float.c3d");
  expect_same_layout(a, b);
  for (std::size_t i = 0; i < a.markers.positions_W.size(); ++i) {
    const Vec3& p = a.markers.positions_W[i];
    ASSERT_EQ(p.allFinite(), b.markers.positions_W[i].allFinite());
    if (p.allFinite()) {
      EXPECT_LT((p - b.markers.positions_W[i]).norm(), 1e-7 * (1 + p.norm()));
    }
  }
  // Type-4 plates are written as type 2 with channels computed from the calibrated wrench.
  ASSERT_EQ(b.force_plates.size(), 2u);
  EXPECT_EQ(b.force_plates[0].type, 2);
  for (std::size_t p = 0; p < 2; ++p)
    for (int s = 0; s < a.force_plates[p].samples(); s += 17)
      EXPECT_LT((a.force_plates[p].force_W[s] - b.force_plates[p].force_W[s]).norm(), 1e-5 * (1 + a.force_plates[p].force_W[s].norm()));
}

TEST(C3dRoundTrip, LongTrialUsesTrialFields) {
  Trial t;
  t.markers.labels = {"A"};
  t.markers.rate_hz = 1000;
  t.markers.first_frame = 70000;
  t.markers.resize(3, 1, false);
  for (int f = 0; f < 3; ++f) t.markers.at(f, 0) = Vec3(f, 1, 2);
  const Trial r = read_c3d_bytes(c3d_bytes(t), "long.c3d");
  EXPECT_EQ(r.markers.first_frame, 70000);
  EXPECT_EQ(r.markers.frames(), 3);
}

TEST(C3dRoundTrip, LongLabelListsAndManyChannelsAreSplit) {
  // 300 markers need POINT:LABELS and LABELS2; 260 analog channels ANALOG:SCALE2, LABELS2, ...
  Trial t;
  t.markers.rate_hz = 50;
  for (int k = 0; k < 300; ++k) t.markers.labels.push_back("M" + std::to_string(k));
  t.markers.resize(2, 300, false);
  for (int k = 0; k < 300; ++k) t.markers.at(1, k) = Vec3(k, 1, 2);
  t.analog.rate_hz = 100;
  t.analog.values = Eigen::MatrixXd::Zero(4, 260);
  for (int c = 0; c < 260; ++c) {
    t.analog.labels.push_back("A" + std::to_string(c));
    t.analog.units.emplace_back(c % 2 ? "V" : "N");
    t.analog.values(3, c) = c;
  }
  for (bool integer : {false, true}) {
    const std::vector<std::uint8_t> b = c3d_bytes(t, {84, integer});
    const C3dParameters p = read_c3d_parameters(b, "many.c3d");
    EXPECT_NE(p.find("POINT", "LABELS2"), nullptr);
    EXPECT_NE(p.find("ANALOG", "SCALE2"), nullptr);
    const Trial r = read_c3d_bytes(b, "many.c3d");
    EXPECT_EQ(r.markers.labels, t.markers.labels);
    EXPECT_EQ(r.analog.labels, t.analog.labels);
    EXPECT_EQ(r.analog.units[259], "V");
    EXPECT_NEAR(r.analog.values(3, 259), 259.0, integer ? 259.0 / 32000 : 0.0);
    EXPECT_NEAR(r.markers.at(1, 299).x(), 299.0, integer ? 1e-2 : 0.0);
    EXPECT_FALSE(r.markers.valid(0, 299));
  }
}

TEST(C3dRoundTrip, WriterRefusesWhatC3dCannotHold) {
  Trial t = test::synthetic_trial(3);
  t.markers.at(0, 0) = Vec3(1e40, 0, 0);
  EXPECT_THROW((void)c3d_bytes(t), Error);
  t = test::synthetic_trial(3);
  t.analog.rate_hz = 150;  // not a whole multiple of 100 Hz
  t.force_plates.clear();
  try {
    (void)c3d_bytes(t);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a whole multiple of the marker rate"), std::string::npos) << e.what();
  }
  t = test::synthetic_trial(3);
  t.force_plates[0].type = 0;
  EXPECT_THROW((void)c3d_bytes(t), Error);
}

// ---------------------------------------------------------------------------------------------------
// Bad input: always an hdm::Error naming the file and a byte offset, never a crash or a huge allocation.

std::vector<std::uint8_t> bytes_of(const std::string& path) {
  const std::string s = read_text_file(path);
  return {s.begin(), s.end()};
}

void expect_error_with_byte(const std::vector<std::uint8_t>& b, const std::string& name, const std::string& fragment = "") {
  try {
    (void)read_c3d_bytes(b, name);
    ADD_FAILURE() << "no error for " << name;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(name + ": byte "), std::string::npos) << m;
    if (!fragment.empty()) {
      EXPECT_NE(m.find(fragment), std::string::npos) << m;
    }
  }
}

TEST(C3dBadInput, EmptyFile) {
  const std::string dir = test::temp_dir("c3d");
  const std::string path = dir + "/empty.c3d";
  write_text_file(path, "");
  try {
    (void)read_c3d(path);
    ADD_FAILURE() << "empty file accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": byte 0: the file has 0 bytes"), std::string::npos) << e.what();
  }
}

TEST(C3dBadInput, MissingFile) {
  try {
    (void)read_c3d("/nonexistent/walk.c3d");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/walk.c3d: cannot open"), std::string::npos) << e.what();
  }
}

TEST(C3dBadInput, NotAC3dFile) {
  std::vector<std::uint8_t> b(1024, 'a');
  expect_error_with_byte(b, "text.c3d", "not the C3D key");
}

TEST(C3dBadInput, TruncatedAnywhere) {
  const std::vector<std::uint8_t> full = c3d_bytes(test::synthetic_trial(40));
  // Cut in the header or the parameters: an error naming the byte.
  for (std::size_t cut : {std::size_t{3}, std::size_t{511}, std::size_t{515}, std::size_t{600}, std::size_t{1100}}) {
    SCOPED_TRACE(cut);
    expect_error_with_byte(std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)), "cut.c3d");
  }
  // Cut in the frames: the whole frames present, with c3d.truncated; strict refuses naming the byte.
  const int frames = read_c3d_bytes(full, "full.c3d").markers.frames();
  for (std::size_t cut : {full.size() - 700, full.size() - 513}) {
    SCOPED_TRACE(cut);
    const std::vector<std::uint8_t> b(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut));
    const Trial t = read_c3d_bytes(b, "cut.c3d");
    EXPECT_LT(t.markers.frames(), frames);
    EXPECT_GT(t.markers.frames(), 0);
    ASSERT_FALSE(t.diagnostics.items().empty());
    EXPECT_EQ(t.diagnostics.items().back().code, "c3d.truncated");
    ReadOptions strict;
    strict.strict = true;
    try {
      (void)read_c3d_bytes(b, "cut.c3d", strict);
      ADD_FAILURE() << "strict accepted a truncated file";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("cut.c3d: byte "), std::string::npos) << e.what();
    }
  }
}

TEST(C3dBadInput, TruncatedRealFileKeepsTheWholeFrames) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kWalkingDir) + "walking5.c3d");
  std::vector<std::uint8_t> b = bytes_of(path);
  const Trial whole = read_c3d_bytes(b, "walking5.c3d");
  b.resize(b.size() / 2);
  const Trial half = read_c3d_bytes(b, "half.c3d");
  EXPECT_GT(half.markers.frames(), 0);
  EXPECT_LT(half.markers.frames(), whole.markers.frames());
  std::string message;
  for (const Diagnostic& d : half.diagnostics.items())
    if (d.code == "c3d.truncated") message = d.message;
  EXPECT_NE(message.find(fmt::format("the header says {} frames but only {} are present", whole.markers.frames(), half.markers.frames())),
            std::string::npos)
      << message;
  for (int f = 0; f < half.markers.frames(); f += 50)
    for (int k = 0; k < half.markers.markers(); ++k) {
      ASSERT_EQ(half.markers.valid(f, k), whole.markers.valid(f, k));
      if (whole.markers.valid(f, k)) EXPECT_EQ(half.markers.at(f, k), whole.markers.at(f, k));
    }
  ASSERT_EQ(half.force_plates.size(), whole.force_plates.size());
  EXPECT_EQ(half.analog.samples(), half.markers.frames() * whole.analog.samples() / whole.markers.frames());
  ReadOptions strict;
  strict.strict = true;
  try {
    (void)read_c3d_bytes(b, "half.c3d", strict);
    ADD_FAILURE() << "strict accepted a truncated file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the file ends inside frame"), std::string::npos) << e.what();
  }
}

TEST(C3dBadInput, HugeCountsInTheHeaderAreNotAllocated) {
  const std::vector<std::uint8_t> good = c3d_bytes(test::synthetic_trial());
  {
    auto b = good;  // 65535 points per frame
    b[2] = 0xff;
    b[3] = 0xff;
    expect_error_with_byte(b, "points.c3d", "the file ends inside frame 1");
  }
  {
    auto b = good;  // 65535 analog values per frame: no longer a whole number of 1 + 6 channels' samples, or too many bytes
    b[4] = 0xff;
    b[5] = 0xff;
    expect_error_with_byte(b, "analog.c3d");
  }
  {
    auto b = good;  // last frame 65535 and TRIAL fields removed from play by a bigger header range
    b[8] = 0xff;
    b[9] = 0xff;
    b[6] = 1;
    b[7] = 0;
    Trial t = read_c3d_bytes(good, "good.c3d");
    (void)t;
    try {
      const Trial r = read_c3d_bytes(b, "frames.c3d");
      EXPECT_LE(r.markers.frames(), 5);  // the TRIAL fields win over the header
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("frames.c3d: byte "), std::string::npos);
    }
  }
}

TEST(C3dBadInput, HugeParameterDimensions) {
  std::vector<std::uint8_t> b = c3d_bytes(test::synthetic_trial());
  // The first parameter record after the groups: find POINT:USED and claim 255x255x255 int16s.
  const std::string key = "USED";
  for (std::size_t i = 512; i + 16 < b.size(); ++i) {
    if (b[i] == key.size() && b[i + 1] == 1 && std::memcmp(&b[i + 2], key.data(), key.size()) == 0) {
      const std::size_t type = i + 2 + key.size() + 2;
      b[type + 1] = 3;  // three dimensions
      b[type + 2] = b[type + 3] = b[type + 4] = 255;
      break;
    }
  }
  expect_error_with_byte(b, "dims.c3d", "the data of parameter 'USED'");
}

TEST(C3dBadInput, RandomBytesNeverCrash) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(512 + 64 * (trial % 40)));
    for (auto& x : b) x = static_cast<std::uint8_t>(byte(rng));
    b[1] = 0x50;
    if (trial % 2) b[0] = 2;
    if (trial % 3 == 0 && b.size() > 515) b[515] = static_cast<std::uint8_t>(84 + trial % 3);
    try {
      (void)read_c3d_bytes(b, "random.c3d");
    } catch (const Error& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("random.c3d"), std::string::npos);
    }
  }
  EXPECT_GT(errors, 250);
}

// Inputs the fuzzer found (tests/io/regressions/c3d-*): each must give an hdm::Error or a trial.
TEST(C3dBadInput, FuzzerRegressions) {
  const std::filesystem::path dir = std::filesystem::path(test::source_dir()) / "tests" / "io" / "regressions";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.path().filename().string().starts_with("c3d-")) continue;
    ++n;
    SCOPED_TRACE(entry.path().string());
    try {
      const Trial t = read_c3d(entry.path().string());
      (void)read_c3d_bytes(c3d_bytes(t), "rewritten.c3d");
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(": "), std::string::npos);
    }
  }
  EXPECT_GT(n, 0) << "no c3d-* files in " << dir;
}

}  // namespace
}  // namespace hdm
