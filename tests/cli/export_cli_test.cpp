// hdm export: the MJCF file of a model, its help, and the formats not built yet refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

TEST(ExportCli, WritesMjcfOfTheDefaultAndOfAModelFile) {
  const std::string dir = test::temp_dir("export_cli");
  const test::CliRun a = test::run_hdm("export -o " + dir + "/default.xml --mass 70");
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_THAT(a.out, HasSubstr("MuJoCo MJCF: 21 bodies, 48 DOF + a free root, 70.00 kg"));
  std::ifstream f(dir + "/default.xml");
  std::stringstream s;
  s << f.rdbuf();
  EXPECT_THAT(s.str(), HasSubstr("<mujoco model="));
  ASSERT_EQ(test::run_hdm("model write-default " + dir + "/subject.toml --mass 60").status, 0);
  const test::CliRun b = test::run_hdm("export " + dir + "/subject.toml -o " + dir + "/subject.xml");
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_THAT(b.out, HasSubstr("60.00 kg"));
  const test::CliRun osim = test::run_hdm("export -o " + dir + "/subject.osim");
  EXPECT_EQ(osim.status, 1);
  EXPECT_THAT(osim.out, HasSubstr("subject.osim has the extension '.osim'"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/subject.osim"));
  EXPECT_THAT(test::run_hdm("export --help").out, HasSubstr("MuJoCo MJCF"));
}

}  // namespace
}  // namespace hdm
