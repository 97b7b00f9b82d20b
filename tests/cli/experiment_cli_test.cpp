// hdm experiment stiff-arm on CMU 02_01: the table of cost measures by the names (a contract),
// and a walk that loses the recording is a failure with its message, not a number.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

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

}  // namespace
}  // namespace hdm
