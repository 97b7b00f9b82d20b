// The quality gate and the checks at the door, through the real hdm executable: a result that fails a
// plausibility check exits with code 3 and writes nothing (unless --accept-poor), a trial whose markers
// no marker set names is refused naming the closest sets, and mistakes in the options or the file are
// refused before any computing with a message that names the cause.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "hdm/core/file_util.h"
#include "hdm/io/trial_io.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

constexpr int kPoor = 3;

// A short synthetic walk (two strides at 120 Hz) made by hdm synth, once per test binary.
const std::string& walk_c3d() {
  static const std::string path = [] {
    const std::string dir = test::temp_dir("gate_walk");
    const std::string p = dir + "/walk.c3d";
    const test::CliRun r = test::run_hdm("synth --motion walk --strides 2 -o " + p);
    EXPECT_EQ(r.status, 0) << r.out;
    return p;
  }();
  return path;
}

// The walk with every marker removed in trial frames first..last (a camera outage).
std::string walk_with_outage(const std::string& name, int first, int last) {
  Trial t = read_trial(walk_c3d());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int f = first; f <= last && f < t.markers.frames(); ++f)
    for (int m = 0; m < t.markers.markers(); ++m) t.markers.at(f, m) = Vec3(nan, nan, nan);
  const std::string path = test::temp_dir("gate_" + name) + "/" + name + ".c3d";
  write_trial(path, t);
  return path;
}

TEST(QualityGate, AGoodTrialPassesAndSaysSoInTheSummary) {
  const std::string out = test::temp_dir("gate_good") + "/out";
  const test::CliRun r = test::run_hdm("analyze " + walk_c3d() + " --mass 75 -o " + out + " --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_TRUE(s["quality"]["passed"].get<bool>());
  EXPECT_FALSE(s["quality"]["accepted_poor"].get<bool>());
  EXPECT_GE(s["quality"]["checks"].size(), 7u);
  EXPECT_THAT(read_text_file(out + "/report.html"), Not(HasSubstr("POOR RESULT")));
}

TEST(QualityGate, TightenedLimitFailsTheSameTrialWithExitCode3AndWritesNothing) {
  // The same good trial with the marker-RMS limit set below what any fit reaches: the gate must bite.
  const std::string out = test::temp_dir("gate_tight") + "/out";
  const test::CliRun r = test::run_hdm("analyze " + walk_c3d() + " --mass 75 --set quality.max_marker_rms_mm=0.0001 -o " + out);
  EXPECT_EQ(r.status, kPoor) << r.out;
  EXPECT_THAT(r.out, HasSubstr("quality.marker_rms"));
  EXPECT_THAT(r.out, HasSubstr("--accept-poor"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
}

TEST(QualityGate, CameraOutageIsAPoorResultNotAnInventedOne) {
  // Every marker missing for 50 frames of 265: the body there is the model's guess.
  const std::string trial = walk_with_outage("outage", 100, 149);
  const std::string dir = fs::path(trial).parent_path().string();
  const test::CliRun r = test::run_hdm("analyze " + trial + " --mass 75 -o " + dir + "/out");
  EXPECT_EQ(r.status, kPoor) << r.out;
  EXPECT_THAT(r.out, HasSubstr("quality.sparse_frames"));
  EXPECT_THAT(r.out, HasSubstr("50 of 265 frames"));
  EXPECT_FALSE(fs::exists(dir + "/out/summary.json"));

  // hdm ik, hdm id and hdm calibrate apply the same gate to their part.
  const test::CliRun ik = test::run_hdm("ik " + trial + " -o " + dir + "/ik");
  EXPECT_EQ(ik.status, kPoor) << ik.out;
  EXPECT_THAT(ik.out, HasSubstr("quality.sparse_frames"));
  EXPECT_FALSE(fs::exists(dir + "/ik/ik_summary.json"));
  const test::CliRun id = test::run_hdm("id " + trial + " --mass 75 -o " + dir + "/id");
  EXPECT_EQ(id.status, kPoor) << id.out;
  EXPECT_FALSE(fs::exists(dir + "/id/id_summary.json"));
  const test::CliRun cal = test::run_hdm("calibrate " + trial + " --mass 75 -o " + dir + "/subject.toml");
  EXPECT_EQ(cal.status, kPoor) << cal.out;
  EXPECT_THAT(cal.out, HasSubstr("quality.sparse_frames"));
  EXPECT_FALSE(fs::exists(dir + "/subject.toml"));
}

TEST(QualityGate, AcceptPoorWritesTheResultMarkedAsPoor) {
  const std::string trial = walk_with_outage("accept", 100, 149);
  const std::string out = fs::path(trial).parent_path().string() + "/out";
  const test::CliRun r = test::run_hdm("analyze " + trial + " --mass 75 --accept-poor -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("POOR RESULT"));
  const nlohmann::json s = nlohmann::json::parse(read_text_file(out + "/summary.json"));
  EXPECT_FALSE(s["quality"]["passed"].get<bool>());
  EXPECT_TRUE(s["quality"]["accepted_poor"].get<bool>());
  EXPECT_THAT(s["quality"]["failed"].dump(), HasSubstr("quality.sparse_frames"));
  const std::string page = read_text_file(out + "/report.html");
  EXPECT_THAT(page, HasSubstr("POOR RESULT, written because of --accept-poor"));
  EXPECT_LT(page.find("POOR RESULT"), page.find(">Summary</h2>"));  // at the top, before the first section
}

TEST(QualityGate, ConsoleShowsTheWarningsThatMatterOneLineEach) {
  const std::string trial = walk_with_outage("console", 100, 149);
  const std::string out = fs::path(trial).parent_path().string() + "/out";
  const test::CliRun r = test::run_hdm("analyze " + trial + " --mass 75 --accept-poor -o " + out, false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("listed in the report")));
  int lines = 0;
  std::size_t at = 0;
  while ((at = r.out.find("  warning: ", at)) != std::string::npos) ++lines, ++at;
  EXPECT_GE(lines, 2);
  EXPECT_LE(lines, 6);
  EXPECT_THAT(r.out, HasSubstr("more like it"));  // 41 marker gaps are one line
}

TEST(DoorChecks, EveryMarkerMissingInEveryFrameNamesTheCause) {
  const std::string trial = walk_with_outage("allgone", 0, 100000);
  const test::CliRun r = test::run_hdm("analyze " + trial + " --mass 75 -o " + fs::path(trial).parent_path().string() + "/out");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("has a position in any of its 265 frames"));
  EXPECT_THAT(r.out, Not(HasSubstr("tilted")));  // not the symptom downstream
}

TEST(DoorChecks, TenHertzTrialIsRefusedForDynamicsNamingTheRate) {
  const std::string dir = test::temp_dir("gate_10hz");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 2 --rate 10 -o " + dir + "/slow.c3d").status, 0);
  const test::CliRun r = test::run_hdm("analyze " + dir + "/slow.c3d --mass 75 -o " + dir + "/out");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("sampled at 10 Hz"));
}

TEST(DoorChecks, MillimetreValuesUnderAMetreHeaderNameTheUnit) {
  // A TRC in mm whose header says m: the body spans more than a kilometre.
  const std::string dir = test::temp_dir("gate_units");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 1 -o " + dir + "/walk.trc").status, 0);
  std::string text = read_text_file(dir + "/walk.trc");
  const std::size_t units = text.find("\tmm\t");
  ASSERT_NE(units, std::string::npos);
  text.replace(units, 4, "\tm\t");
  test::write_file(dir + "/wrong.trc", text);
  const test::CliRun r = test::run_hdm("analyze " + dir + "/wrong.trc --mass 75 -o " + dir + "/out");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("length unit is wrong"));
  EXPECT_THAT(r.out, Not(HasSubstr("marker-set file")));
}

TEST(DoorChecks, NegativeFilterCutoffIsRefused) {
  const test::CliRun r = test::run_hdm("analyze " + walk_c3d() + " --filter-hz -1 -o " + test::temp_dir("gate_filter") + "/out");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--filter-hz"));
}

TEST(DoorChecks, ImplausibleMassIsAWarningNamingTheFactor) {
  for (const char* mass : {"1", "500"}) {
    const std::string dir = test::temp_dir(std::string("gate_mass_") + mass);
    const test::CliRun r = test::run_hdm("calibrate " + walk_c3d() + " --mass " + mass + " -o " + dir + "/subject.toml --json", false);
    ASSERT_EQ(r.status, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_THAT(j.dump(), HasSubstr("mass_plausibility")) << mass;
  }
  const std::string dir = test::temp_dir("gate_mass_ok");
  const test::CliRun ok = test::run_hdm("calibrate " + walk_c3d() + " --mass 80 -o " + dir + "/subject.toml --json", false);
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_THAT(ok.out, Not(HasSubstr("mass_plausibility")));
}

TEST(MarkersetChoice, LabelsNoSetNamesAreRefusedNamingTheClosestSets) {
  Trial t = read_trial(walk_c3d());
  for (std::size_t i = 0; i < t.markers.labels.size(); ++i) t.markers.labels[i] = "M" + std::to_string(i);
  t.markers.labels[0] = "LFHD";  // one stray match is not a marker set
  const std::string dir = test::temp_dir("gate_nomatch");
  write_trial(dir + "/anon.c3d", t);
  const test::CliRun r = test::run_hdm("analyze " + dir + "/anon.c3d --mass 75 -o " + dir + "/out");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no marker set names this trial's markers"));
  EXPECT_THAT(r.out, HasSubstr("cmu41 (1 of 41)"));
  EXPECT_THAT(r.out, HasSubstr("M1, M2"));
  EXPECT_THAT(r.out, HasSubstr("--markerset"));
}

TEST(MarkersetChoice, PlugInGaitTrialWithoutMarkersetGetsPlugInGait) {
  HDM_SHARED_FILE_OR_SKIP(motion, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  const std::string dir = test::temp_dir("gate_pig");
  // The default body, uncalibrated, fits BTK's markers at about 65 mm RMS by the forward kinematics of
  // its angles, over the gate's 50 mm: accepted as poor here, where the set chosen is what is checked.
  const test::CliRun r = test::run_hdm("ik " + motion + " --accept-poor -o " + dir + "/ik");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("marker set plug-in-gait (built-in marker set)"));
  const nlohmann::json s = nlohmann::json::parse(read_text_file(dir + "/ik/ik_summary.json"));
  EXPECT_THAT(s["markerset"].get<std::string>(), HasSubstr("plug-in-gait"));
}

TEST(MarkersetChoice, CmuTrialKeepsTheDefaultSet) {
  HDM_SHARED_FILE_OR_SKIP(walk, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("gate_cmu");
  const test::CliRun r = test::run_hdm("ik " + walk + " --last 60 -o " + dir + "/ik");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("marker set cmu41 (built-in marker set): 41 of its 41"));
}

}  // namespace
}  // namespace hdm
