// hdm id and hdm analyze end to end on a synthetic walk: the files and JSON keys the issues name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hdm/core/sha256.h"
#include "hdm/core/version.h"
#include "hdm/io/sto.h"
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

#define HDM_PIG_FILES_OR_SKIP(motion, still)                                                             \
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
TEST(AnalyzeCli, PlugInGaitComparesItsForcesWithItsPlates) {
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
  // The default support is the distributed model (about 15% of body weight here: docs/dynamics.md).
  EXPECT_EQ(s["support"], "distributed");
  const double rmse = s["contact_vs_plates"]["vertical_rmse_over_weight"].get<double>();
  EXPECT_TRUE(rmse > 0.0 && rmse < 0.2) << rmse;
  EXPECT_TRUE(s["lost_track_frame"].is_null());
  std::ifstream html(dir + "/report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_THAT(page, ::testing::HasSubstr("plates, vertical (measured)"));
  EXPECT_THAT(page, ::testing::HasSubstr("both feet loaded in double support"));
  EXPECT_THAT(page, ::testing::HasSubstr("force plates cover (every foot in stance on a plate)"));
  EXPECT_THAT(page, ::testing::HasSubstr("consistency replay (every recovered load applied again)"));

  // hdm id with the paper's contact solver on the calibrated subject, against the same plates: the
  // default measures better. hdm id alone defaults to the distributed model too.
  // The contact solver loses this recording (docs/dynamics.md), so the quality gate refuses it (exit 3)
  // unless --accept-poor, which writes it marked as poor.
  EXPECT_EQ(run("id " + motion + " --model " + dir + "/subject.toml --support contact -o " + dir + "/contact").status, 3);
  const CmdRun c = run("id " + motion + " --model " + dir + "/subject.toml --support contact --accept-poor -o " + dir + "/contact --json");
  ASSERT_EQ(c.status, 0) << c.out;
  const nlohmann::json cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["support"], "contact");
  EXPECT_FALSE(cj["quality"]["passed"].get<bool>());
  EXPECT_THAT(cj["quality"]["failed"].dump(), ::testing::HasSubstr("quality.lost_track"));
  EXPECT_GT(cj["contact_vs_plates"]["vertical_rmse_over_weight"].get<double>(), rmse);
  const CmdRun d = run("id " + motion + " --model " + dir + "/subject.toml -o " + dir + "/dist --json");
  ASSERT_EQ(d.status, 0) << d.out;
  const nlohmann::json j = nlohmann::json::parse(d.out);
  ASSERT_TRUE(j.contains("distributed_contacts"));
  EXPECT_LT(j["distributed_contacts"]["ground_velocity_m_s"][0].get<double>(), 0.2);  // overground
  ASSERT_TRUE(j.contains("contact_vs_plates"));
  EXPECT_EQ(j["support"], "distributed");
  EXPECT_LT(j["contact_vs_plates"]["vertical_rmse_over_weight"].get<double>(), 0.2);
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

namespace hdm {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Every summary says what made it: this version, the SHA-256 of the params.toml beside it, and each
// input file with its SHA-256, checked here against the files themselves.
void expect_provenance(const std::string& summary_path, const std::vector<std::string>& inputs) {
  const nlohmann::json s = read_json(summary_path);
  const std::string dir = std::filesystem::path(summary_path).parent_path().string();
  EXPECT_EQ(s.at("hdm_version").get<std::string>(), version()) << summary_path;
  EXPECT_EQ(s.at("params_sha256").get<std::string>(), sha256_file(dir + "/params.toml")) << summary_path;
  ASSERT_EQ(s.at("inputs").size(), inputs.size()) << summary_path;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_EQ(s["inputs"][i].at("path").get<std::string>(), inputs[i]) << summary_path;
    EXPECT_EQ(s["inputs"][i].at("sha256").get<std::string>(), sha256_file(inputs[i])) << summary_path;
  }
}

TEST(AnalyzeCli, EverySummaryCarriesItsProvenance) {
  const std::string dir = test::temp_dir("provenance_cli");
  const std::string walk = dir + "/walk.c3d";
  ASSERT_EQ(run("synth --motion walk --strides 2 -o " + walk).status, 0);
  ASSERT_EQ(run("analyze " + walk + " --mass 75 --support residual -o " + dir + "/a --set contact.friction=0.9").status, 0);
  for (const char* f : {"/a/summary.json", "/a/id/id_summary.json", "/a/ik/ik_summary.json", "/a/subject_calibration.json"})
    expect_provenance(dir + f, {walk});
  // The parameters hashed are the effective ones: the override is in params.toml.
  std::ifstream params(dir + "/a/params.toml");
  const std::string text((std::istreambuf_iterator<char>(params)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, ::testing::HasSubstr("friction = 0.9"));
  ASSERT_EQ(run("ik " + walk + " --model " + dir + "/a/subject.toml -o " + dir + "/ik").status, 0);
  expect_provenance(dir + "/ik/ik_summary.json", {walk});
  ASSERT_EQ(run("calibrate " + walk + " --mass 75 -o " + dir + "/cal/subject.toml").status, 0);
  expect_provenance(dir + "/cal/subject_calibration.json", {walk});
}

// A stage run alone gives the numbers hdm analyze gives: hdm id on the trial with the subject model
// runs the same fit and the same dynamics recipe as hdm analyze with that model.
TEST(AnalyzeCli, IdAloneGivesTheNumbersOfAnalyze) {
  const std::string dir = test::temp_dir("stages_agree_cli");
  const std::string walk = dir + "/walk.c3d";
  ASSERT_EQ(run("synth --motion walk --strides 2 -o " + walk).status, 0);
  ASSERT_EQ(run("analyze " + walk + " --mass 75 --support residual -o " + dir + "/a").status, 0);
  const std::string model = " --model " + dir + "/a/subject.toml";
  ASSERT_EQ(run("analyze " + walk + model + " --support residual -o " + dir + "/b").status, 0);
  ASSERT_EQ(run("id " + walk + model + " --support residual -o " + dir + "/id").status, 0);
  const nlohmann::json from_analyze = read_json(dir + "/b/id/id_summary.json"), alone = read_json(dir + "/id/id_summary.json");
  for (const char* key : {"mean_vertical_grf_over_weight", "residual_force_rms_n", "residual_torque_rms_nm", "max_abs_torque_nm",
                          "tracking_rms_rad", "replay_drift_rad"})
    EXPECT_EQ(alone.at(key), from_analyze.at(key)) << key;
  std::ifstream a(dir + "/b/id/joint_torques.sto"), b(dir + "/id/joint_torques.sto");
  const std::string ta((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string tb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ta.substr(ta.find("endheader")), tb.substr(tb.find("endheader")));
}

// The case: hdm calibrate, then hdm ik, then hdm id on the angles it wrote, gives the torques
// hdm analyze gives on the same real trial (every stage fits with the same solver, the angles file
// carries the pose to 9 digits, and id runs the analysis' dynamics recipe).
TEST(AnalyzeCli, CalibrateIkIdChainGivesTheTorquesOfAnalyze) {
  HDM_SHARED_FILE_OR_SKIP(walk, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("stage_chain_cli");
  ASSERT_EQ(run("calibrate " + walk + " -o " + dir + "/cal/subject.toml").status, 0);
  const std::string model = " --model " + dir + "/cal/subject.toml";
  ASSERT_EQ(run("ik " + walk + model + " -o " + dir + "/ik").status, 0);
  ASSERT_EQ(run("id " + dir + "/ik/angles.mot" + model + " -o " + dir + "/id").status, 0);
  ASSERT_EQ(run("analyze " + walk + " -o " + dir + "/an").status, 0);
  const TimeSeriesTable chain = read_sto(dir + "/id/joint_torques.sto"), whole = read_sto(dir + "/an/id/joint_torques.sto");
  ASSERT_EQ(chain.columns, whole.columns);
  ASSERT_EQ(chain.rows(), whole.rows());
  double worst_rel = 0.0;
  std::string worst;
  for (int c = 0; c < static_cast<int>(whole.columns.size()); ++c) {
    const double peak = whole.values.col(c).cwiseAbs().maxCoeff();
    if (peak < 1.0) continue;  // a DOF that carries almost nothing
    const double rel = (chain.values.col(c) - whole.values.col(c)).cwiseAbs().maxCoeff() / peak;
    if (rel > worst_rel) worst_rel = rel, worst = whole.columns[static_cast<std::size_t>(c)];
  }
  std::printf("CMU 02_01: calibrate -> ik -> id against analyze: largest torque difference %.2g%% of the DOF's peak (%s)\n",
              100 * worst_rel, worst.c_str());
  EXPECT_LT(worst_rel, 0.02) << worst;
  const nlohmann::json a = read_json(dir + "/id/id_summary.json"), b = read_json(dir + "/an/id/id_summary.json");
  EXPECT_NEAR(a.at("mean_vertical_grf_over_weight").get<double>(), b.at("mean_vertical_grf_over_weight").get<double>(), 1e-3);
  EXPECT_EQ(a.at("lost_track_frame"), b.at("lost_track_frame"));
  // The gait numbers too: hdm id's spatiotemporal parameters and moments over the gait cycle are
  // hdm analyze's.
  const nlohmann::json whole_summary = read_json(dir + "/an/summary.json");
  for (const char* key : {"speed_m_s", "cadence_steps_per_min", "stride_length_m", "step_length_m", "step_width_m", "stance_percent",
                          "double_support_percent"}) {
    const nlohmann::json &x = a["spatiotemporal"]["both"][key], &y = whole_summary["spatiotemporal"]["both"][key];
    ASSERT_TRUE(x["mean"].is_number()) << key;
    EXPECT_EQ(x["n"], y["n"]) << key;
    EXPECT_NEAR(x["mean"].get<double>(), y["mean"].get<double>(), 1e-3 * std::abs(y["mean"].get<double>())) << key;
  }
  const auto moments = [](const std::string& path) {
    std::ifstream f(path);
    std::vector<double> v;
    for (std::string line; std::getline(f, line);)
      if (line.rfind("knee_flexion_moment,left,", 0) == 0) v.push_back(std::stod(line.substr(line.find(',', 25) + 1)));
    return v;
  };
  const std::vector<double> mc = moments(dir + "/id/gait_cycle.csv"), mw = moments(dir + "/an/gait_cycle.csv");
  ASSERT_EQ(mc.size(), 101u);
  ASSERT_EQ(mw.size(), 101u);
  for (std::size_t i = 0; i < mc.size(); ++i) EXPECT_NEAR(mc[i], mw[i], 0.02 * 1.0) << "knee moment at " << i << "% (N m/kg)";
}

}  // namespace
}  // namespace hdm
