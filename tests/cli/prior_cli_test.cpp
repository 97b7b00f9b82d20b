// hdm prior build and --prior; hdm experiment reduced-markers with the prior, by the keys (a
// contract): mean_rms_difference_deg, knee_rms_difference_deg, mean_rms_difference_deg_without_prior.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/core/file_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

nlohmann::json json_of(const test::CliRun& r) {
  const std::size_t at = r.out.find('{');
  return nlohmann::json::parse(r.out.substr(at == std::string::npos ? 0 : at));
}

TEST(PriorCli, BuildsAPriorThatAReducedFitUses) {
  const std::string dir = test::temp_dir("prior_cli");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 2 --noise-mm 1 --seed 4 -o " + dir + "/walk.c3d").status, 0);
  auto r = test::run_hdm("ik " + dir + "/walk.c3d -o " + dir + "/ik");
  ASSERT_EQ(r.status, 0) << r.out;
  r = test::run_hdm("prior build " + dir + "/ik -o " + dir + "/prior.toml --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json built = json_of(r);
  EXPECT_GE(built["components"].get<int>(), 1);
  EXPECT_GE(built["explained_fraction"].get<double>(), 0.95);
  EXPECT_NE(read_text_file(dir + "/prior.toml").find("[[component]]"), std::string::npos);
  r = test::run_hdm("ik " + dir + "/walk.c3d --markers head,hands,feet --prior " + dir + "/prior.toml -o " + dir + "/ik_prior --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("pose_prior"), std::string::npos) << "the fit says it used the prior";
  r = test::run_hdm("ik " + dir + "/walk.c3d --prior " + dir + "/none.toml -o " + dir + "/x");
  EXPECT_NE(r.status, 0);
  test::write_file(dir + "/bad.toml", "[prior]\nformat = \"other\"\n");
  r = test::run_hdm("ik " + dir + "/walk.c3d --prior " + dir + "/bad.toml -o " + dir + "/x");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("bad.toml"), std::string::npos) << r.out;
}

TEST(PriorCli, ReducedMarkersReportsWithAndWithoutThePrior) {
  const std::string dir = test::temp_dir("reduced_prior_cli");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 3 --noise-mm 1 --seed 6 -o " + dir + "/walk.c3d").status, 0);
  const test::CliRun plain = test::run_hdm("experiment reduced-markers " + dir + "/walk.c3d --json -o " + dir + "/plain", false);
  ASSERT_EQ(plain.status, 0) << plain.out;
  const nlohmann::json p = json_of(plain);
  EXPECT_EQ(p["prior"], "none");
  EXPECT_DOUBLE_EQ(p["mean_rms_difference_deg"].get<double>(), p["mean_rms_difference_deg_without_prior"].get<double>());
  const test::CliRun loso =
      test::run_hdm("experiment reduced-markers " + dir + "/walk.c3d --leave-one-stride-out --json -o " + dir + "/loso", false);
  ASSERT_EQ(loso.status, 0) << loso.out;
  const nlohmann::json j = json_of(loso);
  EXPECT_EQ(j["prior"], "leave-one-stride-out");
  for (const char* key : {"mean_rms_difference_deg", "knee_rms_difference_deg", "mean_rms_difference_deg_without_prior"})
    EXPECT_TRUE(j[key].is_number()) << key;
  EXPECT_LT(j["mean_rms_difference_deg"].get<double>(), j["mean_rms_difference_deg_without_prior"].get<double>());
  EXPECT_TRUE(j["vr_trackers"]["mean_rms_difference_deg"].is_number());
  EXPECT_LE(j["vr_trackers"]["markers_used"].get<int>(), 15);
  EXPECT_TRUE(std::filesystem::exists(dir + "/loso/reduced_markers.svg"));
}

}  // namespace
}  // namespace hdm
