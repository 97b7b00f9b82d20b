// Reading and writing by extension, and the conversions `hdm convert` makes, on real files.
#include "hdm/io/trial_io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/sto.h"
#include "io_test_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

constexpr const char* kWalking2 = "opensim-core-testdata/OpenSim/Tests/shared/walking2.c3d";

TEST(TrialIo, Extensions) {
  for (const char* e : {"c3d", "trc", "csv", "mot", "sto"}) EXPECT_TRUE(is_trial_extension(e));
  EXPECT_FALSE(is_trial_extension("txt"));
  try {
    (void)read_trial("walk.txt");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("walk.txt: unknown extension '.txt'"), std::string::npos);
  }
  EXPECT_THROW(write_trial(test::temp_dir("io") + "/x.bvh", test::synthetic_trial()), Error);
}

TEST(TrialIo, C3dToTrcToC3dIsExactAtStoragePrecision) {
  HDM_SHARED_FILE_OR_SKIP(path, kWalking2);
  const std::string dir = test::temp_dir("io");
  const Trial a = read_trial(path);
  write_trial(dir + "/w.trc", a);              // y up, mm, 9 significant digits
  const Trial b = read_trial(dir + "/w.trc");  // the up axis is guessed back from the markers
  EXPECT_NE(b.metadata.at("up_axis").find("y (guessed"), std::string::npos);
  write_trial(dir + "/w.c3d", b);
  const Trial c = read_trial(dir + "/w.c3d");
  ASSERT_EQ(a.markers.labels, c.markers.labels);
  ASSERT_EQ(a.markers.frames(), c.markers.frames());
  // Every coordinate comes back as the very float the original file stored.
  int differ = 0;
  for (std::size_t i = 0; i < a.markers.positions_W.size(); ++i) {
    const Vec3& p = a.markers.positions_W[i];
    const Vec3& q = c.markers.positions_W[i];
    if (p.allFinite() != q.allFinite() || (p.allFinite() && p != q)) ++differ;
  }
  EXPECT_EQ(differ, 0);
}

TEST(TrialIo, C3dToCsvToC3dIsExactAtStoragePrecision) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("io");
  const Trial a = read_trial(path);
  write_trial(dir + "/w.csv", a);
  write_trial(dir + "/w.c3d", read_trial(dir + "/w.csv"));
  const Trial c = read_trial(dir + "/w.c3d");
  EXPECT_EQ(c.markers.subject_prefix, "TakeoMonday:");
  EXPECT_EQ(c.markers.first_frame, 50);
  EXPECT_EQ(a.markers.positions_W, c.markers.positions_W);
}

TEST(TrialIo, ForcePlatesToGrfMot) {
  HDM_SHARED_FILE_OR_SKIP(path, kWalking2);
  const std::string dir = test::temp_dir("io");
  const Trial a = read_trial(path);
  WriteOptions o;
  o.grf_min_force_n = 0;
  write_trial(dir + "/walk_grf.mot", a, o);
  const TimeSeriesTable t = read_sto(dir + "/walk_grf.mot");
  ASSERT_EQ(t.cols(), 18);
  EXPECT_EQ(t.rows(), a.force_plates[0].samples());
  EXPECT_EQ(t.columns[9], "ground_force_2_vx");
  // OpenSim's ground is y up: vy is the vertical force, py the height of the plate surface.
  const auto s = static_cast<Eigen::Index>(5434);  // mid stance on plate 1
  EXPECT_NEAR(t.values(s, 1), a.force_plates[0].force_W[5434].z(), 1e-5 * std::abs(t.values(s, 1)));
  EXPECT_NEAR(t.values(s, 4), 0.0, 1e-9);
  // Read back as a trial: the same forces and COP in the world frame.
  const Trial g = read_trial(dir + "/walk_grf.mot");
  ASSERT_EQ(g.force_plates.size(), 2u);
  EXPECT_LT((g.force_plates[0].force_W[5434] - a.force_plates[0].force_W[5434]).norm(), 1e-5);
  EXPECT_LT((g.force_plates[0].cop_W[5434] - a.force_plates[0].cop_W[5434]).norm(), 1e-8);
  EXPECT_NEAR(g.force_plates[0].free_moment_nm[5434], a.force_plates[0].free_moment_nm[5434], 1e-6);
}

TEST(TrialIo, CommandLineInfoAndConvert) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  // The hdm executable sits in the build folder, one level above this test program.
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() / "hdm";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << "no hdm executable at " << exe;
  const std::string hdm = exe.string();
  const std::string dir = test::temp_dir("io");
  ASSERT_EQ(std::system((hdm + " info '" + path + "' --json > '" + dir + "/info.json'").c_str()), 0);
  const std::string json = read_text_file(dir + "/info.json");
  for (const char* key : {"\"rate_hz\": 100.0", "\"frames\": 315", "\"markers\"", "\"gaps\"", "\"force_plates\"", "\"type\": 2",
                          "\"analog_channels\"", "\"duration_s\"", "\"corners_m\"", "\"events\"", "\"Foot Strike\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  ASSERT_EQ(std::system((hdm + " convert '" + path + "' '" + dir + "/walk_grf.mot' > /dev/null").c_str()), 0);
  EXPECT_EQ(read_trial(dir + "/walk_grf.mot").force_plates.size(), 2u);
  ASSERT_EQ(std::system((hdm + " convert '" + path + "' '" + dir + "/walk.trc' > /dev/null").c_str()), 0);
  EXPECT_EQ(read_trial(dir + "/walk.trc").markers.markers(), read_trial(path).markers.markers());
  EXPECT_NE(std::system((hdm + " convert '" + path + "' '" + dir + "/walk.xyz' 2> /dev/null").c_str()), 0);
  EXPECT_EQ(std::system((hdm + " info --help > /dev/null").c_str()), 0);
  EXPECT_EQ(std::system((hdm + " convert --help > /dev/null").c_str()), 0);
  // A table that is not ground reaction forces is described as a table.
  if (const auto ik = test::shared_file("opensim-core-testdata/Applications/IK/tests/resources/std_subject01_walk1_ik.mot")) {
    ASSERT_EQ(std::system((hdm + " info '" + *ik + "' --json > '" + dir + "/ik.json'").c_str()), 0);
    const std::string j = read_text_file(dir + "/ik.json");
    EXPECT_NE(j.find("\"in_degrees\": true"), std::string::npos) << j.substr(0, 300);
    EXPECT_NE(j.find("\"frames\": 73"), std::string::npos);
  }
}

}  // namespace
}  // namespace hdm
