// Hostile and unusual inputs, checked at the door (issue 16): each case is a small file made here, read
// through the library or the real hdm executable, and must give either the right data or an error (exit
// status 1 from the CLI) whose message names the file and the cause.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/c3d.h"
#include "hdm/io/csv.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/trc.h"
#include "hdm/io/trial_io.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------------------
// Helpers

std::string write_file(const std::string& dir, const std::string& leaf, std::string_view content) {
  const std::string path = dir + "/" + leaf;
  write_text_file(path, content);
  return path;
}

std::string write_bytes(const std::string& dir, const std::string& leaf, const std::vector<std::uint8_t>& b) {
  return write_file(dir, leaf, std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
}

bool has_code(const Trial& t, const std::string& code) {
  for (const Diagnostic& d : t.diagnostics.items())
    if (d.code == code) return true;
  return false;
}

std::string message_of(const Trial& t, const std::string& code) {
  for (const Diagnostic& d : t.diagnostics.items())
    if (d.code == code) return d.message;
  return {};
}

// The error a read gives, "" when it succeeds.
template <typename Read>
std::string error_of(Read read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

ReadOptions strict() {
  ReadOptions o;
  o.strict = true;
  return o;
}

ReadOptions z_up() {
  ReadOptions o;
  o.up = UpAxis::kZ;
  return o;
}

// A tab-separated TRC of two markers at `rate` Hz whose Time column advances at `time_rate` Hz.
std::string trc_of(int rows, double rate, double time_rate) {
  std::string s =
      "PathFileType\t4\t(X/Y/Z)\tw.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n" + fmt::format("{0}\t{0}\t{1}\t2\tmm\n", rate, rows) +
      "Frame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n";
  for (int f = 0; f < rows; ++f)
    s += fmt::format("{}\t{:.6f}\t{}\t20\t1000\t{}\t-20\t1500\n", f + 1, f / time_rate, 100 + f, 200 + f);
  return s;
}

// The C3D float data layout of bytes hdm wrote: where frames start and how long one is.
struct Layout {
  std::size_t data_start = 0, frame_bytes = 0;
};
Layout layout_of(const std::vector<std::uint8_t>& b) {
  const std::size_t points = b[2] | (b[3] << 8), analog = b[4] | (b[5] << 8), block = b[16] | (b[17] << 8);
  return {(block - 1) * 512, (points * 4 + analog) * 4};
}

// Renames every parameter called `name` (same length) so the reader no longer finds it.
void rename_parameter(std::vector<std::uint8_t>& b, const std::string& name, const std::string& to) {
  ASSERT_EQ(name.size(), to.size());
  int n = 0;
  for (std::size_t i = 512; i + name.size() < b.size(); ++i)
    if (std::memcmp(&b[i], name.data(), name.size()) == 0) {
      std::memcpy(&b[i], to.data(), to.size());
      ++n;
    }
  ASSERT_GT(n, 0) << name;
}

// Overwrites FORCE_PLATFORM:CORNERS of the one plate hdm wrote with `corners` (12 floats, mm).
void set_corners(std::vector<std::uint8_t>& b, const std::array<Vec3, 4>& written_m, const std::array<float, 12>& corners) {
  std::array<float, 12> old{};
  for (std::size_t c = 0; c < 4; ++c)
    for (std::size_t k = 0; k < 3; ++k) old[3 * c + k] = static_cast<float>(written_m[c][static_cast<Eigen::Index>(k)] * 1000.0);
  for (std::size_t i = 512; i + sizeof old <= layout_of(b).data_start; ++i)
    if (std::memcmp(&b[i], old.data(), sizeof old) == 0) {
      std::memcpy(&b[i], corners.data(), sizeof corners);
      return;
    }
  FAIL() << "FORCE_PLATFORM:CORNERS not found";
}

// A trial with markers standing about 1.7 m tall in z, 100 Hz, and one 0.6 x 0.4 m type-2 plate
// whose corners are `corners_W`, loaded with 700 N along the plate's -z (the subject pushed up).
Trial trial_with_plate(const std::array<Vec3, 4>& corners_W, int frames = 10, int markers = 6) {
  Trial t;
  t.markers.rate_hz = 100;
  for (int k = 0; k < markers; ++k) t.markers.labels.push_back(fmt::format("M{}", k + 1));
  t.markers.resize(frames, markers, false);
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < markers; ++k) t.markers.at(f, k) = Vec3(0.3 + 0.01 * f + 0.02 * k, 0.2 + 0.03 * k, 0.1 + 0.3 * k);
  ForcePlate p;
  p.corners_W = corners_W;
  set_plate_geometry(p);
  p.rate_hz = 100;
  std::vector<Vec3> F(static_cast<std::size_t>(frames), Vec3(5, 3, -700)), M(static_cast<std::size_t>(frames), Vec3(2, -4, 1));
  set_plate_wrench(p, F, M);
  t.force_plates.push_back(p);
  return t;
}

// On the floor z = 0, plate z pointing down (C3D's usual numbering).
const std::array<Vec3, 4> kFloorPlate{Vec3(0.6, 0, 0), Vec3(0, 0, 0), Vec3(0, 0.4, 0), Vec3(0.6, 0.4, 0)};

// ---------------------------------------------------------------------------------------------------
// TRC header layouts

TEST(HostileTrc, SpaceSeparatedHeaderAsOpenSimAndOpenCapWriteIt) {
  const std::string text =
      "PathFileType  4 (X/Y/Z)  walk.trc\n"
      "DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames\n"
      "100  100  3  2  mm  100  1  3\n"
      "Frame#\tTime\tA\t\t\tB\t\t\n"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
      "\n"
      "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n";
  const Trial t = read_trc_text(text, "walk.trc", z_up());
  EXPECT_EQ(t.markers.labels, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(t.markers.frames(), 3);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
  EXPECT_EQ(t.metadata.at("file_units"), "mm");
  EXPECT_EQ(t.markers.at(1, 1), Vec3(4, 5, 6) * 1e-3);
}

TEST(HostileTrc, MixedTabsSpacesTrailingBlanksAndCrlf) {
  const std::string text =
      "PathFileType\t4 (X/Y/Z)\twalk.trc  \r\n"
      "DataRate CameraRate\tNumFrames NumMarkers\tUnits \t\r\n"
      "60 60\t2 1\tm\t\r\n"
      "Frame#  Time  A  \r\n"
      "  X1  Y1  Z1  \r\n"
      "1  0  1  2  3  \r\n"
      "2  0.0166667  1.5  2  3\t\r\n";
  const Trial t = read_trc_text(text, "mixed.trc", z_up());
  EXPECT_EQ(t.markers.labels, (std::vector<std::string>{"A"}));
  EXPECT_EQ(t.markers.frames(), 2);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 60.0);
  EXPECT_EQ(t.metadata.at("file_units"), "m");
  EXPECT_EQ(t.markers.at(1, 0), Vec3(1.5, 2, 3));
}

TEST(HostileTrc, SpaceHeaderThroughTheCli) {
  const std::string dir = test::temp_dir("trc");
  std::string text = trc_of(5, 100, 100);
  text.replace(0, text.find('\n'), "PathFileType  4 (X/Y/Z)   w.trc");
  const std::string path = write_file(dir, "w.trc", text);
  const test::CliRun r = test::run_hdm("info --json " + path);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 5);
  EXPECT_EQ(j["rate_hz"], 100.0);
}

// ---------------------------------------------------------------------------------------------------
// TRC rows

TEST(HostileTrc, DataRateContradictsTheTimeColumn) {
  // DataRate 1000 Hz, but the times step by 1/120 s: the rows are 120 Hz.
  const std::string text = trc_of(24, 1000, 120);
  const Trial t = read_trc_text(text, "rate.trc", z_up());
  EXPECT_NEAR(t.markers.rate_hz, 120.0, 1e-3);
  ASSERT_TRUE(has_code(t, "trc.rate_mismatch"));
  EXPECT_THAT(message_of(t, "trc.rate_mismatch"), HasSubstr("DataRate is 1000 Hz"));
  EXPECT_THAT(message_of(t, "trc.rate_mismatch"), HasSubstr("120 Hz"));
  const std::string e = error_of([&] { (void)read_trc_text(text, "rate.trc", strict()); });
  EXPECT_THAT(e, HasSubstr("rate.trc:3: DataRate is 1000 Hz but the time column advances at 120 Hz"));
}

TEST(HostileTrc, DataRateContradictionRefusedByStrictCli) {
  const std::string path = write_file(test::temp_dir("trc"), "rate.trc", trc_of(24, 1000, 120));
  const test::CliRun r = test::run_hdm("info --strict " + path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("DataRate is 1000 Hz"));
  EXPECT_THAT(r.out, HasSubstr("120 Hz"));
  EXPECT_EQ(test::run_hdm("info " + path).status, 0);
}

TEST(HostileTrc, AgreeingRatesAreQuiet) {
  const Trial t = read_trc_text(trc_of(24, 120, 120), "ok.trc", strict());
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 120.0);
  EXPECT_FALSE(has_code(t, "trc.rate_mismatch"));
}

TEST(HostileTrc, NonMonotonicTimeNamesTheLine) {
  std::string text = trc_of(6, 100, 100);
  text.replace(text.find("4\t0.030000"), 10, "4\t0.005000");  // line 10
  const std::string e = error_of([&] { (void)read_trc_text(text, "order.trc", z_up()); });
  EXPECT_THAT(e, HasSubstr("order.trc:10: the time 0.005 s is not after 0.02 s on line 9"));
}

TEST(HostileTrc, RepeatedTimeIsNotIncreasing) {
  std::string text = trc_of(6, 100, 100);
  text.replace(text.find("4\t0.030000"), 10, "4\t0.020000");
  EXPECT_THAT(error_of([&] { (void)read_trc_text(text, "same.trc", z_up()); }), HasSubstr("same.trc:10: the time 0.02 s is not after"));
}

TEST(HostileTrc, DuplicateLabelsNameBothColumns) {
  std::string text = trc_of(3, 100, 100);
  text.replace(text.find("\tB\t"), 3, "\tA\t");
  const std::string e = error_of([&] { (void)read_trc_text(text, "dup.trc", z_up()); });
  EXPECT_THAT(e, HasSubstr("dup.trc:4: the marker label 'A' is given twice, to columns 3-5 (marker 1) and 6-8 (marker 2)"));
}

TEST(HostileTrc, ShortRowNamesTheLine) {
  std::string text = trc_of(5, 100, 100);
  const std::size_t at = text.find("3\t0.020000");
  text.replace(at, text.find('\n', at) - at, "3\t0.020000\t102\t20\t1000");  // line 9: marker B's fields are gone
  const std::string e = error_of([&] { (void)read_trc_text(text, "short.trc", z_up()); });
  EXPECT_THAT(e, HasSubstr("short.trc:9: the row has 5 of the 8 fields"));
  EXPECT_THAT(e, HasSubstr("fix or remove the line"));
}

TEST(HostileTrc, EmptyFieldsBetweenTabsAreGaps) {
  std::string text = trc_of(3, 100, 100);
  const std::size_t at = text.find("2\t0.010000");
  text.replace(at, text.find('\n', at) - at, "2\t0.010000\t\t\t\t201\t-20\t1500");
  const Trial t = read_trc_text(text, "gaps.trc", strict());
  EXPECT_EQ(t.markers.frames(), 3);
  EXPECT_FALSE(t.markers.valid(1, 0));
  EXPECT_TRUE(t.markers.valid(1, 1));
}

TEST(HostileTrc, TruncatedFinalRowIsDroppedWithAWarning) {
  std::string text = trc_of(5, 100, 100);
  text.resize(text.size() - 10);  // the last row loses marker B's Y and Z (and its line ending)
  const Trial t = read_trc_text(text, "cut.trc", z_up());
  EXPECT_EQ(t.markers.frames(), 4);
  ASSERT_TRUE(has_code(t, "trc.truncated"));
  EXPECT_THAT(message_of(t, "trc.truncated"), HasSubstr("cut.trc:11: the row has 6 of the 8 fields"));
  EXPECT_THAT(error_of([&] { (void)read_trc_text(text, "cut.trc", strict()); }), HasSubstr("cut.trc:11: the row has 6 of the 8 fields"));
}

TEST(HostileTrc, AllZeroMarkerIsAGapFrameByFrame) {
  std::string text = trc_of(3, 100, 100);
  const std::size_t at = text.find("2\t0.010000");
  text.replace(at, text.find('\n', at) - at, "2\t0.010000\t0\t0\t0\t0\t-20\t1500");
  const Trial t = read_trc_text(text, "zero.trc", z_up());
  EXPECT_FALSE(t.markers.valid(1, 0));  // (0, 0, 0)
  EXPECT_TRUE(t.markers.valid(1, 1));   // one zero coordinate is a position
  EXPECT_TRUE(t.markers.valid(0, 0));
  EXPECT_TRUE(t.markers.valid(2, 0));
}

// ---------------------------------------------------------------------------------------------------
// CSV

const char* kCsvHeader = "# units=m\nframe,time,A_x,A_y,A_z,B_x,B_y,B_z\n";

TEST(HostileCsv, AllZeroMarkerIsAGap) {
  const std::string text = std::string(kCsvHeader) + "1,0,0.1,0.2,1,0.3,0.2,1.5\n2,0.01,0,0,0,0.3,0.2,1.5\n3,0.02,0.1,0.2,1,0.3,0.2,1.5\n";
  const Trial t = read_csv_text(text, "zero.csv");
  EXPECT_FALSE(t.markers.valid(1, 0));
  EXPECT_TRUE(t.markers.valid(1, 1));
  EXPECT_TRUE(t.markers.valid(0, 0));
}

TEST(HostileCsv, RateContradictsTheTimeColumn) {
  std::string text = "# rate_hz=1000\n" + std::string(kCsvHeader);
  for (int f = 0; f < 12; ++f) text += fmt::format("{},{:.6f},0.1,0.2,1,0.3,0.2,1.5\n", f + 1, f / 120.0);
  const Trial t = read_csv_text(text, "rate.csv");
  EXPECT_NEAR(t.markers.rate_hz, 120.0, 1e-3);
  EXPECT_THAT(message_of(t, "csv.rate_mismatch"), HasSubstr("says 1000 Hz but the time column advances at 120 Hz"));
  EXPECT_THAT(error_of([&] { (void)read_csv_text(text, "rate.csv", strict()); }), HasSubstr("rate.csv: '# rate_hz=1000' says 1000 Hz"));
}

TEST(HostileCsv, NonMonotonicTimeNamesTheLine) {
  const std::string text = std::string(kCsvHeader) + "1,0,0.1,0.2,1,0.3,0.2,1.5\n2,0.02,0.1,0.2,1,0.3,0.2,1.5\n3,0.01,0.1,0.2,1,0.3,0.2,1.5\n";
  EXPECT_THAT(error_of([&] { (void)read_csv_text(text, "order.csv"); }), HasSubstr("order.csv:5: the time 0.01 s is not after 0.02 s on line 4"));
}

TEST(HostileCsv, ShortRowNamesTheLineAndDuplicateColumnsNameBoth) {
  const std::string text = std::string(kCsvHeader) + "1,0,0.1,0.2,1,0.3,0.2,1.5\n2,0.01,0.1,0.2\n3,0.02,0.1,0.2,1,0.3,0.2,1.5\n";
  EXPECT_THAT(error_of([&] { (void)read_csv_text(text, "short.csv"); }), HasSubstr("short.csv:4: the row has 4 of the header's 8 fields"));
  const std::string dup = "frame,time,A_x,A_y,A_z,A_x\n1,0,1,2,3,4\n";
  EXPECT_THAT(error_of([&] { (void)read_csv_text(dup, "dup.csv"); }), HasSubstr("column 6 ('A_x') repeats column 3 ('A_x')"));
}

// ---------------------------------------------------------------------------------------------------
// Truncated C3D

// A 40-frame trial cut inside frame 30: 29 whole frames and half of the 30th.
std::vector<std::uint8_t> truncated_c3d() {
  std::vector<std::uint8_t> b = c3d_bytes(trial_with_plate(kFloorPlate, 40));
  const Layout L = layout_of(b);
  b.resize(L.data_start + 29 * L.frame_bytes + L.frame_bytes / 2);
  return b;
}

TEST(HostileC3d, TruncatedCaptureReadsTheFramesPresent) {
  const Trial t = read_c3d_bytes(truncated_c3d(), "crash.c3d");
  EXPECT_EQ(t.markers.frames(), 29);
  ASSERT_EQ(t.force_plates.size(), 1u);
  EXPECT_EQ(t.force_plates[0].samples(), 29);
  EXPECT_EQ(t.analog.samples(), 29);
  ASSERT_TRUE(has_code(t, "c3d.truncated"));
  EXPECT_THAT(message_of(t, "c3d.truncated"), HasSubstr("crash.c3d: byte "));
  EXPECT_THAT(message_of(t, "c3d.truncated"), HasSubstr("the header says 40 frames but only 29 are present"));
  // The frames present are the file's: the same as the whole file's first 29.
  const Trial whole = read_c3d_bytes(c3d_bytes(trial_with_plate(kFloorPlate, 40)), "whole.c3d");
  for (int f = 0; f < 29; ++f) EXPECT_EQ(t.markers.at(f, 2), whole.markers.at(f, 2));
}

TEST(HostileC3d, TruncatedCaptureRefusedInStrict) {
  const std::string e = error_of([&] { (void)read_c3d_bytes(truncated_c3d(), "crash.c3d", strict()); });
  EXPECT_THAT(e, HasSubstr("crash.c3d: byte "));
  EXPECT_THAT(e, HasSubstr("the header says 40 frames but only 29 are present"));
}

TEST(HostileC3d, TruncatedCaptureThroughTheCli) {
  const std::string dir = test::temp_dir("c3d");
  const std::string path = write_bytes(dir, "crash.c3d", truncated_c3d());
  const test::CliRun strict_run = test::run_hdm("convert --strict " + path + " " + dir + "/out.trc");
  EXPECT_EQ(strict_run.status, 1) << strict_run.out;
  EXPECT_THAT(strict_run.out, HasSubstr("the header says 40 frames but only 29 are present"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.trc"));
  const test::CliRun r = test::run_hdm("convert " + path + " " + dir + "/out.trc");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("warning: "));
  EXPECT_THAT(r.out, HasSubstr("29 frames"));
}

TEST(HostileC3d, NoWholeFrameIsAnError) {
  std::vector<std::uint8_t> b = c3d_bytes(trial_with_plate(kFloorPlate, 40));
  const Layout L = layout_of(b);
  b.resize(L.data_start + L.frame_bytes / 2);
  EXPECT_THAT(error_of([&] { (void)read_c3d_bytes(b, "stub.c3d"); }), HasSubstr("stub.c3d: byte "));
}

// ---------------------------------------------------------------------------------------------------
// The vertical from the force plates

// An analog-only file (no markers) whose plate lies in the file's y = 0 plane, loaded along file +y,
// without POINT:Y_SCREEN: the plates, not the convention (z), must decide.
std::vector<std::uint8_t> analog_only_y_plate() {
  Trial t;
  t.markers.rate_hz = 100;
  ForcePlate p;
  p.corners_W = {Vec3(0.6, 0, -0.4), Vec3(0.0, 0, -0.4), Vec3(0.0, 0, 0.0), Vec3(0.6, 0, 0.0)};  // y-up file frame
  set_plate_geometry(p);
  p.rate_hz = 100;
  const Vec3 F_F(5, 700, 3);  // on the subject, file frame: up is +y
  std::vector<Vec3> F, M;
  for (int s = 0; s < 20; ++s) {
    F.push_back(p.R_WP.transpose() * F_F);
    M.emplace_back(0, 0, 0);
  }
  set_plate_wrench(p, F, M);
  t.force_plates.push_back(p);
  std::vector<std::uint8_t> b = c3d_bytes(t);
  rename_parameter(b, "Y_SCREEN", "Q_SCREEN");
  return b;
}

TEST(HostileC3d, AnalogOnlyFileTakesTheVerticalFromItsPlates) {
  const Trial t = read_c3d_bytes(analog_only_y_plate(), "plates.c3d");
  EXPECT_EQ(t.markers.markers(), 0);
  ASSERT_EQ(t.force_plates.size(), 1u);
  EXPECT_THAT(t.metadata.at("up_axis"), HasSubstr("y (from the force plates"));
  // After the turn to z up the vertical force is the 700 N the plate carried along file y.
  EXPECT_NEAR(t.force_plates[0].force_W[3].z(), 700.0, 1e-3);
  EXPECT_NEAR(std::abs(t.force_plates[0].R_WP.col(2).z()), 1.0, 1e-12);
  EXPECT_FALSE(has_code(t, "plates.vertical_disagrees"));
}

TEST(HostileC3d, PlatesDisagreeingWithTheMetadataWarn) {
  std::vector<std::uint8_t> b = analog_only_y_plate();
  rename_parameter(b, "Q_SCREEN", "Y_SCREEN");  // back: POINT:Y_SCREEN +Z, but the plate says y
  const Trial t = read_c3d_bytes(b, "disagree.c3d");
  EXPECT_THAT(t.metadata.at("up_axis"), HasSubstr("y (from the force plates"));
  EXPECT_THAT(message_of(t, "plates.vertical_disagrees"), HasSubstr("disagree.c3d: the force plates make y the vertical"));
  EXPECT_THAT(message_of(t, "plates.vertical_disagrees"), HasSubstr("metadata says z"));
  EXPECT_THAT(error_of([&] { (void)read_c3d_bytes(b, "disagree.c3d", strict()); }), HasSubstr("the force plates make y the vertical"));
  // --up wins, with no warning.
  ReadOptions z;
  z.up = UpAxis::kZ;
  EXPECT_FALSE(has_code(read_c3d_bytes(b, "disagree.c3d", z), "plates.vertical_disagrees"));
}

TEST(HostileC3d, FloorPlatesAgreeWithZUpMarkers) {
  const Trial t = read_c3d_bytes(c3d_bytes(trial_with_plate(kFloorPlate)), "floor.c3d", strict());
  EXPECT_THAT(t.metadata.at("up_axis"), HasSubstr("z (from the force plates"));
  EXPECT_NEAR(t.force_plates[0].force_W[0].z(), 700.0, 1e-3);
}

// ---------------------------------------------------------------------------------------------------
// Junk plate corners

TEST(HostileC3d, PlateCentredFarAwayIsLeftOut) {
  std::array<Vec3, 4> far = kFloorPlate;
  for (Vec3& c : far) c += Vec3(1e10, 0, 0);
  const Trial t = read_c3d_bytes(c3d_bytes(trial_with_plate(far)), "far.c3d");
  EXPECT_TRUE(t.force_plates.empty());
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("far.c3d: force plate 1 skipped"));
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("more than 1000 m from the origin"));
}

TEST(HostileC3d, NonPlanarPlateIsLeftOut) {
  std::array<Vec3, 4> warped = kFloorPlate;
  warped[2].z() = 0.2;
  const Trial t = read_c3d_bytes(c3d_bytes(trial_with_plate(warped)), "warped.c3d");
  EXPECT_TRUE(t.force_plates.empty());
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("off the plate's plane"));
}

TEST(HostileC3d, DegeneratePlateIsLeftOut) {
  std::vector<std::uint8_t> b = c3d_bytes(trial_with_plate(kFloorPlate));
  set_corners(b, kFloorPlate, {300, 200, 0, 300, 200, 0, 300, 200, 0, 300, 200, 0});  // four times one point
  const Trial t = read_c3d_bytes(b, "point.c3d");
  EXPECT_TRUE(t.force_plates.empty());
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("point.c3d: force plate 1 skipped"));
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("is 0 m long"));
}

TEST(HostileC3d, NaNCornersAreLeftOutAndStrictRefuses) {
  std::vector<std::uint8_t> b = c3d_bytes(trial_with_plate(kFloorPlate));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  set_corners(b, kFloorPlate, {600, 0, 0, nan, 0, 0, 0, 400, 0, 600, 400, 0});
  const Trial t = read_c3d_bytes(b, "nan.c3d");
  EXPECT_TRUE(t.force_plates.empty());
  EXPECT_THAT(message_of(t, "plates.corners"), HasSubstr("corner 2 is not a finite point"));
  EXPECT_THAT(error_of([&] { (void)read_c3d_bytes(b, "nan.c3d", strict()); }), HasSubstr("nan.c3d: force plate 1 skipped"));
}

TEST(HostileC3d, JunkPlateAmongGoodOnesOnlyDropsItself) {
  Trial t = trial_with_plate(kFloorPlate);
  ForcePlate second = t.force_plates[0];
  for (Vec3& c : second.corners_W) c += Vec3(0.7, 0, 0);
  set_plate_geometry(second);
  t.force_plates.push_back(second);
  std::vector<std::uint8_t> b = c3d_bytes(t);
  set_corners(b, kFloorPlate, {6e15f, 0, 0, 0, 0, 0, 0, 4e15f, 0, 6e15f, 4e15f, 0});  // plate 1 centred 3e12 m away
  const Trial r = read_c3d_bytes(b, "mixed.c3d");
  ASSERT_EQ(r.force_plates.size(), 1u);
  EXPECT_NEAR(r.force_plates[0].centre_W.x(), 1.0, 1e-6);
  EXPECT_THAT(message_of(r, "plates.corners"), HasSubstr("force plate 1 skipped"));
}

TEST(HostileC3d, JunkPlateThroughTheCli) {
  std::array<Vec3, 4> far = kFloorPlate;
  for (Vec3& c : far) c *= 1e9;
  const std::string path = write_bytes(test::temp_dir("c3d"), "far.c3d", c3d_bytes(trial_with_plate(far)));
  const test::CliRun r = test::run_hdm("info --strict " + path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("force plate 1 skipped"));
}

// ---------------------------------------------------------------------------------------------------
// Only regular files

TEST(HostileFiles, FifoIsRefusedWithoutBlocking) {
  const std::string path = test::temp_dir("fifo") + "/live.trc";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << std::strerror(errno);
  EXPECT_THAT(error_of([&] { (void)read_trial(path); }), HasSubstr(path + ": is a FIFO, not a regular file"));
  const test::CliRun r = test::run_hdm("info " + path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("is a FIFO, not a regular file"));
}

TEST(HostileFiles, SymlinkToDevZeroIsRefused) {
  const std::string path = test::temp_dir("zero") + "/walk.c3d";
  std::filesystem::create_symlink("/dev/zero", path);
  EXPECT_THAT(error_of([&] { (void)read_trial(path); }), HasSubstr(path + ": is a character device, not a regular file"));
  const test::CliRun r = test::run_hdm("convert " + path + " " + test::temp_dir("zero-out") + "/x.trc");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("is a character device, not a regular file"));
}

TEST(HostileFiles, SymlinkToARegularFileIsRead) {
  const std::string dir = test::temp_dir("link");
  const std::string target = write_file(dir, "real.trc", trc_of(3, 100, 100));
  std::filesystem::create_symlink(target, dir + "/link.trc");
  EXPECT_EQ(read_trial(dir + "/link.trc").markers.frames(), 3);
}

TEST(HostileFiles, DirectoryIsRefused) {
  const std::string path = test::temp_dir("dir") + "/walk.c3d";
  std::filesystem::create_directories(path);
  EXPECT_THAT(error_of([&] { (void)read_trial(path); }), HasSubstr(path + ": is a directory, not a regular file"));
  const test::CliRun r = test::run_hdm("info " + path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("is a directory, not a regular file"));
}

TEST(HostileFiles, EmptyFilesNameTheFile) {
  const std::string dir = test::temp_dir("empty");
  for (const char* leaf : {"e.c3d", "e.trc", "e.csv", "e.mot"}) {
    SCOPED_TRACE(leaf);
    const std::string path = write_file(dir, leaf, "");
    EXPECT_THAT(error_of([&] { (void)read_trial(path); }), HasSubstr(path + ":"));
    const test::CliRun r = test::run_hdm(std::string("info ") + path);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr(path));
  }
}

TEST(HostileFiles, MissingFileNamesThePath) {
  EXPECT_THAT(error_of([&] { (void)read_trial("/nonexistent/dir/walk.trc"); }), HasSubstr("/nonexistent/dir/walk.trc: cannot open"));
}

// ---------------------------------------------------------------------------------------------------
// hdm convert keeps the C3D groups it does not own

TEST(HostileC3d, ConvertKeepsUnknownGroups) {
  const std::string dir = test::temp_dir("keep");
  Trial t = trial_with_plate(kFloorPlate);
  C3dGroup processing{"PROCESSING", "subject measurements", {}};
  C3dParameter mass;
  mass.group = "PROCESSING";
  mass.name = "BODYMASS";
  mass.type = 4;
  mass.numbers = {47.5};
  mass.description = "kg";
  C3dParameter side;
  side.group = "PROCESSING";
  side.name = "SIDES";
  side.type = -1;
  side.dims = {5, 2};
  side.strings = {"Left", "Right"};
  processing.parameters = {mass, side};
  t.c3d_groups.push_back(processing);
  const std::string in = write_bytes(dir, "in.c3d", c3d_bytes(t));
  const test::CliRun r = test::run_hdm("convert " + in + " " + dir + "/out.c3d");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string out = read_text_file(dir + "/out.c3d");
  const C3dParameters p = read_c3d_parameters(std::span(reinterpret_cast<const std::uint8_t*>(out.data()), out.size()), "out.c3d");
  const C3dParameter* m = p.find("PROCESSING", "BODYMASS");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->type, 4);
  EXPECT_EQ(m->numbers, std::vector<double>{47.5});
  const C3dParameter* s = p.find("PROCESSING", "SIDES");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->dims, (std::vector<int>{5, 2}));
  EXPECT_EQ(s->strings, (std::vector<std::string>{"Left", "Right"}));
  EXPECT_EQ(read_trial(dir + "/out.c3d").metadata.at("subject_mass_kg"), "47.5");
}

}  // namespace
}  // namespace hdm
