// hdm experiment stiff-arm on CMU 02_01: the table of cost measures by the names (a contract),
// and a walk that loses the recording is a failure with its message, not a number.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/core/file_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

TEST(ExperimentCli, StiffArmReportsItsMeasuresOrFailsWhenAWalkIsLost) {
  HDM_SHARED_FILE_OR_SKIP(walk, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("stiff_arm_cli");
  const test::CliRun r = test::run_hdm("experiment stiff-arm " + walk + " -o " + dir + "/default --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["followed"].get<bool>());
  EXPECT_EQ(j["support"], "distributed");  // the default support, as hdm analyze's
  for (const auto& m : j["measures"]) {
    EXPECT_TRUE(m["normal"].is_number() && m["stiff"].is_number()) << m.dump();
    if (m["normal"].get<double>() != 0.0)
      EXPECT_NEAR(m["change_percent"].get<double>(), 100.0 * (m["stiff"].get<double>() / m["normal"].get<double>() - 1.0), 1e-9);
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/default/stiff_arm.svg"));
  // The paper's contact solver loses CMU 02_01's normal walk late in the trial: no number, a message naming it.
  const test::CliRun contact = test::run_hdm("experiment stiff-arm " + walk + " --support contact -o " + dir + "/contact", true);
  EXPECT_EQ(contact.status, 1) << contact.out;
  EXPECT_THAT(contact.out, HasSubstr("lost the recording from frame"));
  EXPECT_THAT(contact.out, HasSubstr("gives no number"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/contact/stiff_arm.json"));
}

// Fig. 8 on a recorded standing trial on two plates (BTK's Plug-in Gait static trial, 47.5 kg): the
// feet's forces from the markers against the plates; and hdm synth's weight shift with its known forces.
TEST(ExperimentCli, WeightShiftAgainstThePlates) {
  HDM_SHARED_FILE_OR_SKIP(standing, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const std::string dir = test::temp_dir("weight_shift_cli");
  const test::CliRun r = test::run_hdm("experiment weight-shift " + standing + " -o " + dir + "/btk --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::printf("BTK standing on two plates: per-foot vertical RMSE %.2f%% of weight (floor %.2f%%), r %.3f, residual moment peak %.2f N m\n",
              100.0 * j["per_foot_vertical_rmse_over_weight"].get<double>(), 100.0 * j["floor_rmse_over_weight"].get<double>(),
              j["vertical_r"].get<double>(), j["residual_torque_peak_nm"].get<double>());
  EXPECT_LT(j["per_foot_vertical_rmse_over_weight"].get<double>(), 0.05);
  EXPECT_LT(j["residual_torque_peak_nm"].get<double>(), 30.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/btk/weight_shift.svg"));

  ASSERT_EQ(test::run_hdm("synth --motion weight-shift --seconds 4 -o " + dir + "/shift.c3d").status, 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/shift_true_grf.mot"));
  const test::CliRun s = test::run_hdm("model write-default " + dir + "/model.toml");
  ASSERT_EQ(s.status, 0) << s.out;
  const test::CliRun w = test::run_hdm("experiment weight-shift " + dir + "/shift.c3d --model " + dir + "/model.toml -o " + dir + "/shift --json");
  ASSERT_EQ(w.status, 0) << w.out;
  EXPECT_LT(nlohmann::json::parse(w.out)["per_foot_vertical_rmse_over_weight"].get<double>(), 0.03);
  const test::CliRun bad = test::run_hdm("synth --motion weight-shift --physics residual -o " + dir + "/bad.c3d", true);
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("dynamically consistent already"));
}

// A model with joint springs: hdm id reports each spring's share and the co-contraction's cost; the
// stiffness experiment sweeps them on CMU 02_01.
TEST(ExperimentCli, JointSpringsInIdAndTheStiffnessSweep) {
  HDM_SHARED_FILE_OR_SKIP(walk, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("stiffness_cli");
  ASSERT_EQ(test::run_hdm("model write-default " + dir + "/model.toml").status, 0);
  std::string text = read_text_file(dir + "/model.toml");
  const std::string knee = "name = \"knee_flexion_r\"";
  const auto at = text.find(knee);
  ASSERT_NE(at, std::string::npos);
  const auto end = text.find(" }", at);
  text.insert(end, ", stiffness_nm_per_rad = 150, damping_nm_s_per_rad = 1");
  test::write_file(dir + "/springs.toml", text);
  const test::CliRun id = test::run_hdm("id " + walk + " --model " + dir + "/springs.toml -o " + dir + "/id --json");
  ASSERT_EQ(id.status, 0) << id.out;
  const nlohmann::json j = nlohmann::json::parse(read_text_file(dir + "/id/id_summary.json"));
  ASSERT_TRUE(j.contains("joint_springs")) << j.dump();
  EXPECT_EQ(j["joint_springs"]["dofs"], nlohmann::json::array({"knee_flexion_r"}));
  EXPECT_GT(j["joint_springs"]["cocontraction_torque_time_nm_s"].get<double>(), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/id/joint_springs.sto"));

  const test::CliRun s = test::run_hdm("experiment stiffness " + walk + " --stiffness 0,200,800 -o " + dir + "/sweep --json");
  ASSERT_EQ(s.status, 0) << s.out;
  const nlohmann::json sweep = nlohmann::json::parse(s.out);
  ASSERT_EQ(sweep["rows"].size(), 3u);
  EXPECT_LT(sweep["rows"][0]["muscle_torque_time_nm_s"].get<double>(), sweep["rows"][1]["muscle_torque_time_nm_s"].get<double>());
  EXPECT_LT(sweep["rows"][1]["muscle_torque_time_nm_s"].get<double>(), sweep["rows"][2]["muscle_torque_time_nm_s"].get<double>());
  EXPECT_EQ(test::run_hdm("experiment stiffness " + walk + " --stiffness 0,stiff -o " + dir + "/bad").status, 1);
}

// Fig. 9 from the command line: the default targets reproduce the paper's ranking (the comfortable
// target cheapest, every reach with a step dearer than every one without, the cost growing with the
// distance at each height), in the keys a script reads; a bad target is a clear error.
TEST(ExperimentCli, ReachingRanksTheTargetsAsThePaperDid) {
  const std::string dir = test::temp_dir("reaching_cli");
  const test::CliRun r = test::run_hdm("experiment reaching -o " + dir + "/default --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["targets"].size(), 8u);
  int steps = 0;
  for (const auto& t : j["targets"]) {
    std::printf("reach %-9s step %.2f m: torque-time %7.1f N m s (true poses %7.1f), positive work %6.1f J, GRF/weight %.3f\n",
                t["name"].get<std::string>().c_str(), t["step_m"].get<double>(), t["torque_time_integral_nm_s"].get<double>(),
                t["torque_time_integral_truth_nm_s"].get<double>(), t["positive_work_j"].get<double>(),
                t["mean_vertical_grf_over_weight"].get<double>());
    if (t["step_m"].get<double>() > 0.0) ++steps;
    // The fit from the markers gives the cost of the poses that made them.
    EXPECT_NEAR(t["torque_time_integral_nm_s"].get<double>(), t["torque_time_integral_truth_nm_s"].get<double>(),
                0.05 * t["torque_time_integral_truth_nm_s"].get<double>());
  }
  EXPECT_EQ(steps, 4);
  EXPECT_EQ(j["cheapest"], "0.45:1.1");
  EXPECT_TRUE(j["steps_cost_more"].get<bool>());
  EXPECT_TRUE(j["cost_grows_with_distance"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(dir + "/default/reaching.svg"));
  const test::CliRun bad = test::run_hdm("experiment reaching --targets 0.5:tall -o " + dir + "/bad", true);
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("'tall' is not a number of metres"));
  const test::CliRun far = test::run_hdm("synth --motion reach --target 1.9:2.4 -o " + dir + "/far.c3d", true);
  EXPECT_EQ(far.status, 1) << far.out;
  EXPECT_THAT(far.out, HasSubstr("out of reach"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/far.c3d"));
}

// Issue 23 item 4: contact mode's ankle strategy (balance.strategy = ankle) holds a model standing on
// its flat feet with no pelvis residual at all, where the paper's residual springs carry some; a
// strategy the parameters do not know is refused by name.
TEST(ExperimentCli, AnkleStrategyHoldsAStandingModelWithoutThePelvisResidual) {
  const std::string dir = test::temp_dir("ankle_strategy_cli");
  ASSERT_EQ(test::run_hdm("synth --motion static --seconds 2 -o " + dir + "/stand.c3d").status, 0);
  ASSERT_EQ(test::run_hdm("model write-default " + dir + "/model.toml").status, 0);
  const std::string id = "id " + dir + "/stand.c3d --model " + dir + "/model.toml --support contact --no-replay --json ";
  const test::CliRun ankle = test::run_hdm(id + "--set balance.strategy=ankle -o " + dir + "/ankle", false);
  ASSERT_EQ(ankle.status, 0) << ankle.out;
  const nlohmann::json a = nlohmann::json::parse(ankle.out);
  const test::CliRun paper = test::run_hdm(id + "-o " + dir + "/residual", false);
  ASSERT_EQ(paper.status, 0) << paper.out;
  const nlohmann::json r = nlohmann::json::parse(paper.out);
  std::printf("standing in contact mode: pelvis residual torque RMS %.3g N m (ankle strategy, feet flat in %.0f%% of their loaded steps, "
              "largest ankle correction %.2g deg, tilt error at most %.2g rad) against %.3g N m (the paper's residual)\n",
              a["residual_torque_rms_nm"].get<double>(), 100.0 * a["ankle_flat_fraction"].get<double>(),
              a["ankle_correction_max_rad"].get<double>() * 180.0 / 3.141592653589793, a["pelvis_tilt_error_max_rad"].get<double>(),
              r["residual_torque_rms_nm"].get<double>());
  EXPECT_EQ(a["balance"], "ankle");
  EXPECT_EQ(r["balance"], "residual");
  EXPECT_TRUE(a["lost_track_frame"].is_null());
  EXPECT_LT(a["residual_torque_rms_nm"].get<double>(), 1e-9);
  EXPECT_GT(r["residual_torque_rms_nm"].get<double>(), 0.1);
  EXPECT_GT(a["ankle_flat_fraction"].get<double>(), 0.9);
  EXPECT_LT(a["pelvis_tilt_error_max_rad"].get<double>(), 0.01);
  EXPECT_NEAR(a["mean_vertical_grf_over_weight"].get<double>(), 1.0, 0.01);
  const test::CliRun bad = test::run_hdm(id + "--set balance.strategy=hip -o " + dir + "/bad", true);
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("balance.strategy"));
}

}  // namespace
}  // namespace hdm
