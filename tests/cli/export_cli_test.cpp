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
  const test::CliRun urdf = test::run_hdm("export " + dir + "/subject.toml -o " + dir + "/subject.urdf");
  ASSERT_EQ(urdf.status, 0) << urdf.out;
  EXPECT_THAT(urdf.out, HasSubstr("URDF: 21 segment links, 48 revolute joints, 60.00 kg"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/subject.osim"));
  EXPECT_THAT(test::run_hdm("export --help").out, HasSubstr("MuJoCo MJCF"));
}

// hdm export-motion: an hdm ik folder's angles as BVH, read back to the same angles by the library.
TEST(ExportCli, ExportMotionWritesTheFittedWalkAsBvh) {
  const std::string dir = test::temp_dir("export_motion_cli");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 1 -o " + dir + "/walk.c3d").status, 0);
  ASSERT_EQ(test::run_hdm("ik " + dir + "/walk.c3d -o " + dir + "/ik").status, 0);
  const test::CliRun r = test::run_hdm("export-motion " + dir + "/ik -o " + dir + "/walk.bvh");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("ik/angles.mot (the built-in model), 20 joints"));
  std::ifstream f(dir + "/walk.bvh");
  std::stringstream s;
  s << f.rdbuf();
  EXPECT_EQ(s.str().rfind("HIERARCHY\nROOT pelvis\n", 0), 0u);
  EXPECT_THAT(s.str(), HasSubstr("JOINT knee_r"));
  EXPECT_THAT(s.str(), HasSubstr("Frame Time: 0.008333333333"));
  std::filesystem::create_directory(dir + "/empty");
  const test::CliRun empty = test::run_hdm("export-motion " + dir + "/empty -o " + dir + "/none.bvh");
  EXPECT_EQ(empty.status, 1);
  EXPECT_THAT(empty.out, HasSubstr("holds neither ik/angles.mot"));
  EXPECT_EQ(test::run_hdm("export-motion " + dir + "/ik -o " + dir + "/walk.txt").status, 1);
}

}  // namespace
}  // namespace hdm
