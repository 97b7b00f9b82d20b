// TRC reader and writer: every TRC edge case in ../shared/data, the axis mapping, round trips, errors.
#include "hdm/io/trc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "io_test_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

constexpr const char* kTest = "opensim-core-testdata/OpenSim/Common/Test/";

ReadOptions z_up() {
  ReadOptions o;
  o.up = UpAxis::kZ;
  return o;
}

// Equal positions, NaN (missing) where the other is NaN.
bool same_positions(const MarkerData& a, const MarkerData& b) {
  if (a.positions_W.size() != b.positions_W.size()) return false;
  for (std::size_t i = 0; i < a.positions_W.size(); ++i) {
    const Vec3 &p = a.positions_W[i], &q = b.positions_W[i];
    for (int c = 0; c < 3; ++c)
      if (!(p[c] == q[c] || (std::isnan(p[c]) && std::isnan(q[c])))) return false;
  }
  return true;
}

void expect_vec(const Vec3& got, const Vec3& want, double tol) {
  EXPECT_NEAR(got.x(), want.x(), tol);
  EXPECT_NEAR(got.y(), want.y(), tol);
  EXPECT_NEAR(got.z(), want.z(), tol);
}

TEST(TrcFiles, ENotation) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "dataWithEformat.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.markers(), 14);
  EXPECT_EQ(t.markers.frames(), 5);
  EXPECT_NEAR(t.markers.rate_hz, 119.88012, 1e-9);
  EXPECT_EQ(t.markers.labels[0], "RFAsuperior");
  expect_vec(t.markers.at(0, 0), Vec3(-0.273, 0.0746, -1.57), 1e-15);  // units m
  expect_vec(t.markers.at(1, 0), Vec3(-0.273, 0.0745, -1.57), 1e-15);
}

TEST(TrcFiles, NaNsOfDifferentCases) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "dataWithNaNsOfDifferentCases.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.markers(), 14);
  EXPECT_EQ(t.markers.frames(), 5);
  const int thigh = *t.markers.find("thigh");
  for (int f = 0; f < 5; ++f) EXPECT_FALSE(t.markers.valid(f, thigh)) << "frame " << f;  // NaN, NAN, Nan, naN, nan
  expect_vec(t.markers.at(0, 0), Vec3(175.798014, -333.753526, 33.121135) * 1e-3, 1e-15);
  EXPECT_TRUE(t.markers.valid(4, *t.markers.find("hip")));
}

TEST(TrcFiles, RightAlignedNaNsAndLyingFrameCount) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "dataWithNaNsWithSpaces.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.markers(), 42);
  EXPECT_EQ(t.markers.frames(), 427);  // NumFrames 427 is right; OrigNumFrames 128 is not
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
  EXPECT_FALSE(t.markers.valid(0, *t.markers.find("LASI")));  // "       NaN"
  expect_vec(t.markers.at(0, *t.markers.find("RASI")), Vec3(1009.526917, 1016.496277, -198.410294) * 1e-3, 1e-15);
}

TEST(TrcFiles, BlankFieldsForMissingMarkers) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "dataWithBlanksForMissingMarkers.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.markers(), 40);
  EXPECT_EQ(t.markers.frames(), 464);
  EXPECT_EQ(t.markers.first_frame, 1);
  EXPECT_FALSE(t.markers.valid(0, 0));
  int valid = 0, missing = 0;
  for (int f = 0; f < t.markers.frames(); ++f)
    for (int k = 0; k < t.markers.markers(); ++k) (t.markers.valid(f, k) ? valid : missing)++;
  EXPECT_GT(valid, 1000);
  EXPECT_GT(missing, 1000);
}

TEST(TrcFiles, MinimalExampleWithBlanksAndNanSpellings) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "exampleFormat.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.labels, (std::vector<std::string>{"marker1", "marker2", "marker3"}));
  EXPECT_EQ(t.markers.frames(), 5);
  EXPECT_FALSE(t.markers.valid(0, 0));  // blank
  EXPECT_FALSE(t.markers.valid(2, 1));  // Nan nan NAN
  expect_vec(t.markers.at(0, 1), Vec3(-0.152, 0.245, -1.71), 1e-15);
  expect_vec(t.markers.at(2, 2), Vec3(-0.0517, 0.305, -1.7), 1e-15);
}

TEST(TrcFiles, CrlfLineEndings) {
  // The shared copy of this OpenSim fixture has LF endings (git normalised it upstream: its blob is
  // the one in the manifest), so the test makes the CRLF and CR-only versions itself.
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-core-testdata/OpenSim/Tests/shared/gait10dof18musc_walk_CRLF_line_ending.trc");
  const std::string lf = read_text_file(path);
  std::string crlf, cr;
  for (char c : lf) {
    if (c == '\n') {
      crlf += "\r\n";
      cr += '\r';
    } else {
      crlf += c;
      cr += c;
    }
  }
  const Trial t = read_trc_text(crlf, "crlf.trc");
  EXPECT_EQ(t.markers.markers(), 41);
  EXPECT_EQ(t.markers.frames(), 10);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 60.0);
  EXPECT_EQ(t.markers.labels.back(), "Top.Head");
  // OpenSim's y-up frame: file (x, y, z) -> world (x, -z, y).
  expect_vec(t.markers.at(0, 0), Vec3(617.24762, -170.78198, 1055.27502) * 1e-3, 1e-12);
  EXPECT_EQ(read_trc_text(cr, "cr.trc").markers.positions_W, t.markers.positions_W);
  EXPECT_EQ(read_trc(path).markers.positions_W, t.markers.positions_W);
}

TEST(TrcFiles, MotionAnalysisHeaderCountsThatLie) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/TRCSamples/Gait.trc");
  const Trial t = read_trc(path);
  EXPECT_EQ(t.markers.markers(), 33);  // NumMarkers says 66
  EXPECT_EQ(t.markers.frames(), 487);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 100.0);
  EXPECT_EQ(t.markers.labels[0], "R.Shoulder");
  EXPECT_EQ(t.markers.labels[32], "PX");
  // Motion Analysis files are z up; the reader works that out from the markers.
  EXPECT_NE(t.metadata.at("up_axis").find("z (guessed"), std::string::npos) << t.metadata.at("up_axis");
  bool told = false;
  for (const Diagnostic& d : t.diagnostics.items()) told |= d.code == "trc_header_markers";
  EXPECT_TRUE(told);
  // About 207 of the 487 frames are blank for each marker.
  const MarkerGaps g = marker_gaps(t.markers, 0);
  EXPECT_GT(g.missing_frames, 150);
  EXPECT_LT(g.missing_frames, 300);
  ReadOptions strict;
  strict.strict = true;
  EXPECT_NO_THROW((void)read_trc(path, strict)) << "header count differences are notes, not warnings";
}

TEST(TrcFiles, NamesWithSpacesAndBlankMarkers) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/TRCSamples/Knee.trc");
  const Trial t = read_trc(path, z_up());
  EXPECT_EQ(t.markers.markers(), 71);
  EXPECT_EQ(t.markers.frames(), 200);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 200.0);
  EXPECT_EQ(t.markers.labels[0], "genou1_ NewMarker");
  EXPECT_EQ(t.markers.labels[3], "genou1_NewMarker3");  // surrounding blanks trimmed
  // *Unnamed_60 .. *Unnamed_71 are blank throughout; *Unnamed_58 and 59 only in the first row.
  for (int k = 60; k <= 71; ++k) EXPECT_EQ(marker_gaps(t.markers, *t.markers.find("*Unnamed_" + std::to_string(k))).missing_frames, 200);
  EXPECT_EQ(marker_gaps(t.markers, *t.markers.find("*Unnamed_58")).missing_frames, 1);
  expect_vec(t.markers.at(0, 0), Vec3(256.84422, 113.24970, 121.77992) * 1e-3, 1e-15);
}

TEST(TrcFiles, OpenSimSubjectIsYUp) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/subject01_walk1.trc");
  const Trial t = read_trc(path);
  EXPECT_EQ(t.markers.markers(), 41);
  EXPECT_EQ(t.markers.frames(), 151);
  EXPECT_NE(t.metadata.at("up_axis").find("y (guessed"), std::string::npos) << t.metadata.at("up_axis");
  // After the rotation the head is up and the right ASIS is on the right (-y when walking along +x).
  const int head = *t.markers.find("Top.Head"), rasis = *t.markers.find("R.ASIS"), lasis = *t.markers.find("L.ASIS");
  EXPECT_GT(t.markers.at(0, head).z(), 1.5);
  EXPECT_LT(t.markers.at(0, rasis).y(), t.markers.at(0, lasis).y());
  // The same file read as y-up explicitly gives the same numbers.
  ReadOptions y;
  y.up = UpAxis::kY;
  EXPECT_EQ(read_trc(path, y).markers.positions_W, t.markers.positions_W);
}

TEST(TrcFiles, OpenSimWalkingTableIsZUp) {
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "std_walking2_markers.trc");
  const Trial t = read_trc(path);
  EXPECT_EQ(t.markers.markers(), 44);
  EXPECT_EQ(t.markers.frames(), 126);
  EXPECT_NE(t.metadata.at("up_axis").find("z (guessed"), std::string::npos) << t.metadata.at("up_axis");
}

TEST(TrcFiles, DownsampledTableKeepsTheCaptureDataRate) {
  // OpenSim's std_walking2_markers.trc is every 10th frame of a 250 Hz capture (and the last one) but
  // keeps DataRate 250: the time column's 25 Hz wins, with a warning that --strict turns into an error.
  HDM_SHARED_FILE_OR_SKIP(path, std::string(kTest) + "std_walking2_markers.trc");
  const Trial t = read_trc(path);
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 25.0);
  bool told = false;
  for (const Diagnostic& d : t.diagnostics.items())
    if (d.code == "trc.rate_mismatch") {
      told = true;
      EXPECT_NE(d.message.find("DataRate is 250 Hz but the time column advances at 25 Hz"), std::string::npos) << d.message;
    }
  EXPECT_TRUE(told);
  ReadOptions strict;
  strict.strict = true;
  EXPECT_THROW((void)read_trc(path, strict), Error);
}

TEST(TrcFiles, EverySharedTrcFileReads) {
  const std::filesystem::path root = test::shared_data_dir();
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared data folder " << root << " is absent; this test needs it";
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || file_extension(e.path().string()) != "trc") continue;
    ++n;
    SCOPED_TRACE(e.path().string());
    const std::string text = read_text_file(e.path().string());
    Trial t;
    ASSERT_NO_THROW(t = read_trc_text(text, "shared.trc"));
    EXPECT_GT(t.markers.frames(), 0);
    EXPECT_GT(t.markers.markers(), 0);
    // The same file with its header's tabs turned into runs of spaces, as OpenSim and OpenCap write
    // it, and with CRLF line endings, gives the same trial.
    std::string spaced, crlf;
    int line = 1;
    for (char c : text) {
      if (c == '\n') ++line;
      spaced += (c == '\t' && line <= 3) ? std::string("  ") : std::string(1, c);
      crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    }
    const Trial s = read_trc_text(spaced, "shared.trc");
    EXPECT_EQ(s.markers.labels, t.markers.labels);
    EXPECT_EQ(s.markers.rate_hz, t.markers.rate_hz);
    EXPECT_TRUE(same_positions(s.markers, t.markers));
    if (text.find('\r') == std::string::npos) {
      EXPECT_TRUE(same_positions(read_trc_text(crlf, "shared.trc").markers, t.markers));
    }
  }
  EXPECT_GE(n, 10) << "expected the shared folder's TRC files under " << root;
}

// ---------------------------------------------------------------------------------------------------

TEST(TrcRoundTrip, WriteThenReadGivesTheSameMarkers) {
  const Trial src = test::synthetic_trial(6);
  for (UpAxis up : {UpAxis::kY, UpAxis::kZ})
    for (const char* units : {"mm", "m"}) {
      SCOPED_TRACE(testing::Message() << to_string(up) << " " << units);
      const std::string text = trc_text(src.markers, "x.trc", {up, units});
      ReadOptions o;
      o.up = up;
      const Trial t = read_trc_text(text, "x.trc", o);
      EXPECT_EQ(t.markers.labels, src.markers.labels);
      EXPECT_EQ(t.markers.first_frame, src.markers.first_frame);
      EXPECT_DOUBLE_EQ(t.markers.rate_hz, src.markers.rate_hz);
      for (int f = 0; f < src.markers.frames(); ++f)
        for (int k = 0; k < 3; ++k) {
          ASSERT_EQ(src.markers.valid(f, k), t.markers.valid(f, k));
          if (src.markers.valid(f, k)) {
            EXPECT_LT((src.markers.at(f, k) - t.markers.at(f, k)).norm(), 1e-8);  // 9 significant digits
          }
        }
    }
}

TEST(TrcRoundTrip, OpenSimHeaderLayout) {
  const Trial src = test::synthetic_trial(2);
  const std::string text = trc_text(src.markers, "walk.trc");
  EXPECT_EQ(text.substr(0, text.find('\n')), "PathFileType\t4\t(X/Y/Z)\twalk.trc");
  EXPECT_NE(text.find("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n100\t100\t2\t3"
                      "\tmm\t100\t7\t2\n"),
            std::string::npos);
  EXPECT_NE(text.find("Frame#\tTime\tLASI\t\t\tRASI\t\t\tLHEE\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n\n7\t0\t"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------

void expect_trc_error(const std::string& text, const std::string& fragment) {
  try {
    (void)read_trc_text(text, "bad.trc");
    ADD_FAILURE() << "accepted: " << text.substr(0, 80);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

const char* kHeader =
    "PathFileType\t4\t(X/Y/Z)\tb.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "100\t100\t2\t1\tmm\t100\t1\t2\n"
    "Frame#\tTime\tA\t\t\n"
    "\t\tX1\tY1\tZ1\n";

TEST(TrcFiles, SpaceSeparatedRows) {
  const std::string text = std::string(
                               "PathFileType 4 (X/Y/Z) s.trc\nDataRate CameraRate NumFrames NumMarkers Units\n50 50 2 2 m\n"
                               "Frame# Time A B\n X1 Y1 Z1 X2 Y2 Z2\n") +
                           "1 0 1 2 3 4 5 6\n2 0.02  1.5 2 3   NaN NaN NaN\n";
  const Trial t = read_trc_text(text, "s.trc", z_up());
  EXPECT_EQ(t.markers.labels, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(t.markers.at(1, 0), Vec3(1.5, 2, 3));
  EXPECT_FALSE(t.markers.valid(1, 1));
  EXPECT_DOUBLE_EQ(t.markers.rate_hz, 50.0);
}

TEST(TrcBadInput, ErrorsNameTheLineAndField) {
  expect_trc_error("", "bad.trc:1: the file is empty");
  expect_trc_error("hello\n", "bad.trc:1: expected 'PathFileType'");
  expect_trc_error("PathFileType\t4\n", "bad.trc:1: the file ends inside the 5-line TRC header");
  expect_trc_error(std::string(kHeader) + "1\t0\t1\t2\tabc\n", "bad.trc:6: field 5 ('abc', Z of marker 'A')");
  expect_trc_error(std::string(kHeader) + "x\t0\t1\t2\t3\n", "bad.trc:6: field 1 ('x') is not a frame number");
  expect_trc_error(std::string(kHeader) + "1\t0\t1\t2\t3\t4e\n", "bad.trc:6: field 6 ('4e') after the last named marker");
}

TEST(TrcBadInput, HeaderCountsAreNeverAllocated) {
  std::string text = kHeader;
  text.replace(text.find("100\t100\t2\t1"), 11, "100\t100\t999999999999\t999999999");
  text += "1\t0\t1\t2\t3\n";
  const Trial t = read_trc_text(text, "liar.trc", z_up());
  EXPECT_EQ(t.markers.frames(), 1);
  EXPECT_EQ(t.markers.markers(), 1);
}

TEST(TrcBadInput, ManyNamesAndRowsAreBounded) {
  // 100000 names and 200000 two-byte rows: far more cells than a 1 MB file can describe. Every row
  // must list every column, so the first row already refuses the file.
  std::string text = "PathFileType\t4\t(X/Y/Z)\tb.trc\nDataRate\tUnits\n100\tmm\nFrame#\tTime";
  for (int i = 0; i < 100000; ++i) text += "\ta" + std::to_string(i);
  text += "\n\t\tX1\n";
  for (int i = 0; i < 200000; ++i) text += "1\n";
  expect_trc_error(text, "bad.trc:6: the row has 1 of the 300002 fields");
}

TEST(TrcBadInput, FuzzerRegressions) {
  const std::filesystem::path dir = std::filesystem::path(test::source_dir()) / "tests" / "io" / "regressions";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.path().filename().string().starts_with("trc-")) continue;
    ++n;
    SCOPED_TRACE(entry.path().string());
    try {
      const Trial t = read_trc(entry.path().string());
      (void)read_trc_text(trc_text(t.markers, "again.trc"), "again.trc");
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(": "), std::string::npos);
    }
  }
  EXPECT_GT(n, 0) << "no trc-* files in " << dir;
}

}  // namespace
}  // namespace hdm
