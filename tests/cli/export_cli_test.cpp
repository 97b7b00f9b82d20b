// hdm export: the MJCF, URDF and OpenSim files of a model, its help, and other formats refused by name; an OpenSim
// export with hdm ik's angles.mot (--coordinates opensim) replays the fitted markers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hdm/io/axes.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/osim_model.h"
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
  const test::CliRun bad = test::run_hdm("export -o " + dir + "/subject.sdf");
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("subject.sdf has the extension '.sdf'"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/subject.sdf"));
  const test::CliRun urdf = test::run_hdm("export " + dir + "/subject.toml -o " + dir + "/subject.urdf");
  ASSERT_EQ(urdf.status, 0) << urdf.out;
  EXPECT_THAT(urdf.out, HasSubstr("URDF: 21 segment links, 48 revolute joints, 60.00 kg"));
  EXPECT_THAT(test::run_hdm("export --help").out, HasSubstr("MuJoCo MJCF"));
}

// The OpenSim user's path: hdm ik --coordinates opensim, hdm export -o model.osim, then the model driven by
// angles.mot (read here by hdm's own .osim reader, as OpenSim would load them) puts every marker where
// hdm ik's model_markers.trc has it.
TEST(ExportCli, TheOsimModelReplaysIksAnglesMot) {
  const std::string dir = test::temp_dir("export_osim_cli");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 1 -o " + dir + "/walk.c3d").status, 0);
  ASSERT_EQ(test::run_hdm("ik " + dir + "/walk.c3d --coordinates opensim -o " + dir + "/ik").status, 0);
  const test::CliRun r = test::run_hdm("export -o " + dir + "/model.osim");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("OpenSim 4: 21 bodies, 21 custom joints, 54 coordinates, 41 markers"));
  const OsimModel osim = OsimModel::read(dir + "/model.osim");
  const TimeSeriesTable angles = read_sto(dir + "/ik/angles.mot");
  ASSERT_TRUE(angles.in_degrees);
  const Trial fitted = read_trial(dir + "/ik/model_markers.trc");
  ASSERT_EQ(fitted.markers.frames(), angles.rows());
  std::vector<int> column;
  for (const OsimCoordinate& c : osim.coordinates()) {
    const auto k = angles.find(c.name);
    ASSERT_TRUE(k) << c.name << " is not a column of angles.mot";
    column.push_back(*k);
  }
  const Mat3 R_WG = R_world_from_file(UpAxis::kY);
  double worst = 0;
  for (int f = 0; f < angles.rows(); ++f) {
    std::vector<double> q;
    for (std::size_t c = 0; c < column.size(); ++c)
      q.push_back(angles.values(f, column[c]) * (osim.coordinates()[c].rotational ? 3.14159265358979323846 / 180.0 : 1.0));
    const std::vector<Vec3> at = osim.marker_positions(osim.place(q));
    for (std::size_t m = 0; m < at.size(); ++m) {
      const auto k = fitted.markers.find(osim.markers()[m].name);
      ASSERT_TRUE(k) << osim.markers()[m].name;
      worst = std::max(worst, (R_WG * at[m] - fitted.markers.at(f, *k)).norm());
    }
  }
  std::printf("hdm ik's angles.mot on the exported .osim: markers within %.2e m of model_markers.trc over %d frames\n", worst,
              angles.rows());
  EXPECT_LT(worst, 1e-6);  // angles.mot and the TRC hold 9 significant digits

  // --motion writes the motion beside the model: the same table as ik's angles.mot, from its hdm angles.
  const test::CliRun m = test::run_hdm("export -o " + dir + "/with.osim --motion " + dir + "/ik");
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_THAT(m.out, HasSubstr("with.mot (133 frames"));
  const TimeSeriesTable again = read_sto(dir + "/with.mot");
  ASSERT_EQ(again.columns, angles.columns);
  EXPECT_LT((again.values - angles.values).cwiseAbs().maxCoeff(), 1e-6);
  const test::CliRun q = test::run_hdm("export -o " + dir + "/with.xml --motion " + dir + "/ik/angles.mot");
  ASSERT_EQ(q.status, 0) << q.out;
  EXPECT_THAT(q.out, HasSubstr("with_qpos.csv (133 frames"));
  std::ifstream qpos(dir + "/with_qpos.csv");
  std::string header;
  std::getline(qpos, header);
  EXPECT_EQ(header.rfind("time_s,qpos_0,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(qpos, line);) ++rows;
  EXPECT_EQ(rows, 133);
  EXPECT_EQ(test::run_hdm("export -o " + dir + "/with.urdf --motion " + dir + "/ik").status, 1);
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
