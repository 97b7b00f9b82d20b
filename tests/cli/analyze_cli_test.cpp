// hdm id and hdm analyze end to end on a synthetic walk: the files and JSON keys the issues name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace hdm {
namespace {

using CmdRun = test::CliRun;

// JSON goes to stdout; the progress and notes on stderr are left out.
CmdRun run(const std::string& args) {
  return test::run_hdm(args, false);
}

TEST(AnalyzeCli, SyntheticWalkGivesEveryFileAndKey) {
  const std::string dir = test::temp_dir("analyze_cli");
  ASSERT_EQ(run("synth --motion walk --strides 2 -o " + dir + "/walk.c3d").status, 0);
  const CmdRun a = run("analyze " + dir + "/walk.c3d --mass 75 -o " + dir + "/out --json");
  ASSERT_EQ(a.status, 0) << a.out;
  const nlohmann::json s = nlohmann::json::parse(a.out);
  for (const char* key :
       {"marker_rms_m", "mean_vertical_grf_over_weight", "total_positive_work_j", "total_negative_work_j", "work_by_joint", "stages"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_TRUE(s["work_by_joint"].contains("knee_r"));
  EXPECT_TRUE(s["stages"].contains("pose fitting"));
  EXPECT_TRUE(s["stages"]["inverse dynamics"].contains("fps"));
  EXPECT_LT(s["marker_rms_m"].get<double>(), 0.002);
  EXPECT_NEAR(s["mean_vertical_grf_over_weight"].get<double>(), 1.0, 0.1);
  EXPECT_GT(s["total_positive_work_j"].get<double>(), 0.0);
  EXPECT_LT(s["total_negative_work_j"].get<double>(), 0.0);
  for (const char* f : {"report.html", "summary.json", "power.sto", "subject.toml", "ik/angles.mot", "id/joint_torques.sto", "id/grf.mot",
                        "id/joint_reactions.sto", "id/residuals.sto", "id/replay.sto", "id/id_summary.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  std::ifstream html(dir + "/out/report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_THAT(page, ::testing::HasSubstr("<svg"));
  EXPECT_THAT(page, ::testing::HasSubstr("Work by joint"));

  // hdm id on the angles hdm ik wrote, with the subject model: the id_summary.json contract.
  const CmdRun i = run("id " + dir + "/out/ik/angles.mot --model " + dir + "/out/subject.toml -o " + dir + "/id --json");
  ASSERT_EQ(i.status, 0) << i.out;
  const nlohmann::json j = nlohmann::json::parse(i.out);
  for (const char* key : {"frames", "mean_vertical_grf_over_weight", "residual_force_rms_n", "residual_torque_rms_nm",
                          "residual_saturated_fraction", "replay_drift_rad", "fps"})
    EXPECT_TRUE(j.contains(key)) << key;
  std::ifstream sto(dir + "/id/joint_torques.sto");
  const std::string table((std::istreambuf_iterator<char>(sto)), std::istreambuf_iterator<char>());
  EXPECT_THAT(table, ::testing::HasSubstr("knee_flexion_r_moment"));
  std::ifstream grf(dir + "/id/grf.mot");
  const std::string g((std::istreambuf_iterator<char>(grf)), std::istreambuf_iterator<char>());
  EXPECT_THAT(g, ::testing::HasSubstr("r_ground_force_vy"));
  EXPECT_THAT(g, ::testing::HasSubstr("l_ground_torque_y"));
}

#define HDM_PIG_FILES_OR_SKIP(motion, still)                                                                \
  HDM_SHARED_FILE_OR_SKIP(motion, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d"); \
  HDM_SHARED_FILE_OR_SKIP(still, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d")

// The BTK files record 47.5 kg (PROCESSING:Bodymass); their static trial's plates weigh 46.3 kg.
void expect_recorded_mass(const nlohmann::json& j) {
  EXPECT_NEAR(j["mass_kg"].get<double>(), 47.5, 1e-6);
  EXPECT_EQ(j["mass_source"], "file");
  EXPECT_NEAR(j["static_plates_mass_kg"].get<double>(), 46.3, 0.1);
}

// A trial with force plates analysed in contact mode: the plates are not used, but compared. No
// --mass: the motion file records 47.5 kg (PROCESSING:Bodymass), and the static trial's plates,
// stood on still, weigh the subject at 46.3 kg, more than 2% off, which is a warning.
TEST(AnalyzeCli, PlugInGaitComparesContactWithItsPlates) {
  HDM_PIG_FILES_OR_SKIP(motion, still);
  const std::string dir = test::temp_dir("analyze_btk");
  const CmdRun a = run("analyze " + motion + " --static " + still + " --markerset plug-in-gait -o " + dir + " --json");
  ASSERT_EQ(a.status, 0) << a.out;
  const nlohmann::json s = nlohmann::json::parse(a.out);
  expect_recorded_mass(s);
  bool weighed = false;
  for (const auto& d : s["diagnostics"]) weighed = weighed || (d["code"] == "body_mass_vs_plates" && d["severity"] == "warning");
  EXPECT_TRUE(weighed) << s["diagnostics"].dump();
  ASSERT_TRUE(s.contains("contact_vs_plates"));
  EXPECT_GT(s["contact_vs_plates"]["samples"].get<int>(), 50);
  const double rmse = s["contact_vs_plates"]["vertical_rmse_over_weight"].get<double>();
  EXPECT_TRUE(rmse > 0.0 && rmse < 0.6) << rmse;
  EXPECT_TRUE(s["lost_track_frame"].is_null());
  std::ifstream html(dir + "/report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_THAT(page, ::testing::HasSubstr("plates, vertical (measured)"));

  // hdm id with the distributed contact model on the calibrated subject: compared with the same plates.
  const CmdRun d = run("id " + motion + " --model " + dir + "/subject.toml --support distributed -o " + dir +
                       "/dist --json");
  ASSERT_EQ(d.status, 0) << d.out;
  const nlohmann::json j = nlohmann::json::parse(d.out);
  ASSERT_TRUE(j.contains("distributed_contacts"));
  EXPECT_LT(j["distributed_contacts"]["ground_velocity_m_s"][0].get<double>(), 0.2);  // overground
  ASSERT_TRUE(j.contains("contact_vs_plates"));
  EXPECT_LT(j["contact_vs_plates"]["vertical_rmse_over_weight"].get<double>(), rmse);
}

// hdm calibrate takes the recorded mass the same way and reports the static trial's plate weight;
// hdm info shows both.
TEST(AnalyzeCli, CalibrateTakesTheRecordedMassAndWeighsTheStaticTrial) {
  HDM_PIG_FILES_OR_SKIP(motion, still);
  const std::string dir = test::temp_dir("calibrate_btk");
  const CmdRun c = run("calibrate " + motion + " --static " + still + " --markerset plug-in-gait -o " + dir + "/subject.toml --json");
  ASSERT_EQ(c.status, 0) << c.out;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  expect_recorded_mass(j);
  const CmdRun given = run("calibrate " + motion + " --markerset plug-in-gait --mass 50 -o " + dir + "/given.toml --json");
  ASSERT_EQ(given.status, 0) << given.out;
  const nlohmann::json g = nlohmann::json::parse(given.out);
  EXPECT_NEAR(g["mass_kg"].get<double>(), 50.0, 1e-6);
  EXPECT_EQ(g["mass_source"], "given");
  EXPECT_TRUE(g["static_plates_mass_kg"].is_null());
  const CmdRun info = run("info " + still);
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out, ::testing::HasSubstr("subject: 47.5 kg, 1.505 m"));
  EXPECT_THAT(info.out, ::testing::HasSubstr("a subject of 46.3 kg"));
}

TEST(AnalyzeCli, SynthPhysicsWritesTheTruthTheModelProduced) {
  const std::string dir = test::temp_dir("synth_physics");
  const CmdRun r = run("synth --motion walk --strides 1 --physics residual -o " + dir + "/w.c3d --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"w.c3d", "w_true.mot", "w_true_torques.sto", "w_true_grf.mot", "w_true_residuals.sto"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  std::ifstream sto(dir + "/w_true_torques.sto");
  const std::string table((std::istreambuf_iterator<char>(sto)), std::istreambuf_iterator<char>());
  EXPECT_THAT(table, ::testing::HasSubstr("hip_flexion_r_moment"));
}

TEST(AnalyzeCli, BadInputIsAClearError) {
  const std::string dir = test::temp_dir("analyze_cli_bad");
  { std::ofstream(dir + "/empty.c3d") << ""; }
  const CmdRun a = run("analyze " + dir + "/empty.c3d --mass 70 -o " + dir + "/out");
  EXPECT_NE(a.status, 0);
  const CmdRun b = run("id " + dir + "/empty.c3d -o " + dir + "/out");
  EXPECT_NE(b.status, 0);
}

}  // namespace
}  // namespace hdm
