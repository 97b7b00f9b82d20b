// End-to-end checks of the hdm executable: JSON contracts, exit codes, error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

using test::CliRun;

CliRun hdm(const std::string& args) {
  return test::run_hdm(args);
}

TEST(Cli, VersionAndHelp) {
  EXPECT_THAT(hdm("--version").out, HasSubstr("hdm 0."));
  for (const char* verb : {"model show", "model write-default", "params show", "params write", "demo stand"}) {
    const CliRun r = hdm(std::string(verb) + " --help");
    EXPECT_EQ(r.status, 0) << verb;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << verb;
  }
  EXPECT_NE(hdm("").status, 0);  // a verb is required
}

TEST(Cli, ModelShowJsonContract) {
  const CliRun r = hdm("model show --json --mass 70");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dof"], 48);
  EXPECT_NEAR(j["mass_kg"].get<double>(), 70.0, 1e-9);
  ASSERT_EQ(j["segments"].size(), 21u);
  ASSERT_EQ(j["joints"].size(), 20u);
  ASSERT_EQ(j["markers"].size(), 41u);
  for (const char* key : {"segments", "joints", "markers"})
    for (const auto& o : j[key]) EXPECT_TRUE(o.contains("name")) << key;
  EXPECT_EQ(j["joints"][0]["dofs"][0].count("lo_deg"), 1u);
  EXPECT_THAT(hdm("model show").out, HasSubstr("21 segments, 20 joints, 48 internal DOF + 6 root DOF, 41 markers"));
}

TEST(Cli, WriteDefaultThenShowTheFile) {
  const std::string path = test::temp_dir("cli") + "/m.toml";
  ASSERT_EQ(hdm("model write-default " + path + " --mass 65").status, 0);
  const CliRun r = hdm("model show --json --model " + path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["mass_kg"].get<double>(), 65.0, 1e-9);
  // A broken file: clear error naming the file and line, exit status 1.
  std::ofstream(path, std::ios::app) << "\n[[segments]]\nname = \"extra\"\nshape = \"sphere\"\nradius_m = 0.1\nglow = 1\n";
  const CliRun bad = hdm("model show --model " + path);
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("hdm: error: " + path + ":"));
  EXPECT_THAT(bad.out, HasSubstr("unknown key 'glow'"));
}

TEST(Cli, DemoStandJsonContract) {
  const CliRun r = hdm("demo stand --seconds 1 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertical_grf_n", "weight_n", "max_joint_separation_m"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["vertical_grf_n"].get<double>() / j["weight_n"].get<double>(), 1.0, 0.005);
}

TEST(Cli, ParamsOverridesAndErrors) {
  const CliRun r = hdm("params show --json --set contact.friction=0.5");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["contact"]["friction"], 0.5);
  const CliRun bad = hdm("params show --set contact.frikshun=0.5");
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("unknown parameter 'contact.frikshun'"));
}

// Every stage fits with the dense solver; --iterations alone would be ignored, so it is an error that
// names the missing --solver quick. --coordinates takes hdm or opensim only.
TEST(Cli, IterationsWithoutTheQuickSolverAndUnknownCoordinatesAreErrors) {
  const std::string dir = test::temp_dir("cli_iterations");
  ASSERT_EQ(hdm("synth --motion walk --strides 1 -o " + dir + "/walk.c3d").status, 0);
  const CliRun it = hdm("ik " + dir + "/walk.c3d --iterations 30 -o " + dir + "/ik");
  EXPECT_EQ(it.status, 1);
  EXPECT_THAT(it.out, HasSubstr("add --solver quick"));
  EXPECT_EQ(hdm("ik " + dir + "/walk.c3d --solver quick --iterations 30 -o " + dir + "/ik").status, 0);
  const CliRun co = hdm("ik " + dir + "/walk.c3d --coordinates osim -o " + dir + "/ik2");
  EXPECT_NE(co.status, 0);
  EXPECT_THAT(co.out, HasSubstr("--coordinates"));
  const CliRun set = hdm("params show --set output.coordinates=osim");
  EXPECT_EQ(set.status, 1);
  EXPECT_THAT(set.out, HasSubstr("output.coordinates"));
}

}  // namespace
}  // namespace hdm
