// Skeleton motions through the whole pipeline (docs/io.md, "Skeleton motions"): an AMC walk on CMU's
// ASF skeleton, and hdm's own BVH of CMU 02_01's fitted walk, each read as virtual markers by hdm
// analyze, calibrated, fitted and taken through inverse dynamics to a finished analysis.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "hdm/io/asf_amc.h"
#include "hdm/io/sto.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

// A walk on the ASF skeleton at `speed` m/s and one stride a second, written as AMC: the hips swing
// +-22 deg about 8 deg of flexion (their 20 deg rest splay taken in), the knees flex in swing, the
// ankles and arms swing, and the root is as high as puts the lower foot on the floor.
std::string walk_amc(const AsfSkeleton& s, double seconds, double speed) {
  std::string out = ":FULLY-SPECIFIED\n:DEGREES\n";
  const double pi = std::numbers::pi;
  for (int f = 0; f < static_cast<int>(seconds * 120); ++f) {
    const double t = f / 120.0, phase = 2 * pi * t;
    std::string bones;
    for (const AsfBone& b : s.bones) {
      if (b.dofs.empty()) continue;
      std::vector<double> v(b.dofs.size(), 0.0);
      auto set = [&](int dof, double value) {
        for (std::size_t i = 0; i < b.dofs.size(); ++i)
          if (b.dofs[i] == dof) v[i] = value;
      };
      const char side = b.name[0];
      const double p = phase + (side == 'r' ? pi : 0.0);
      const std::string bone = b.name.substr(1);
      if (bone == "femur") {
        set(3, -(8 + 22 * std::cos(p)));
        set(5, side == 'l' ? -20 : 20);
      }
      if (bone == "tibia") set(3, 5 + 60 * std::pow(std::max(0.0, std::sin(p - 0.6)), 2));
      if (bone == "foot") set(3, 5 * std::sin(p));
      if (bone == "humerus") set(3, -15 * std::cos(p));
      if (bone == "radius") set(3, 20);
      bones += b.name;
      for (double x : v) bones += fmt::format(" {:.4f}", x);
      bones += "\n";
    }
    // The lowest end of a foot or toe bone with the root at height 0, lifted 2 cm above the floor.
    const AmcMotion at_zero = read_amc_text("1\nroot 0 0 0 0 0 0\n" + bones, s, "walk.amc");
    const AsfPose pose = asf_pose(s, &at_zero, 0);
    double lowest = 0;
    for (std::size_t b = 0; b < s.bones.size(); ++b)
      if (s.bones[b].name.find("foot") != std::string::npos || s.bones[b].name.find("toes") != std::string::npos)
        lowest = std::min(lowest, pose.end[b].y());
    out += fmt::format("{}\nroot 0 {:.5f} {:.5f} 0 0 0\n{}", f + 1, (0.02 - lowest) / s.length_unit_m, speed * t / s.length_unit_m, bones);
  }
  return out;
}

TEST(SkeletonTrialCli, AnAmcWalkRunsThroughAnalyze) {
  HDM_SHARED_FILE_OR_SKIP(asf, "cmu-02_01-walk/examples/135.asf");
  const std::string dir = test::temp_dir("amc_cli");
  {
    std::ofstream f(dir + "/135_01.amc");
    f << walk_amc(read_asf(asf), 3.0, 1.1);
  }
  // Without its skeleton beside it, the AMC is refused with what to do.
  const test::CliRun alone = test::run_hdm("info " + dir + "/135_01.amc");
  EXPECT_EQ(alone.status, 1);
  EXPECT_THAT(alone.out, HasSubstr("needs its ASF skeleton"));
  EXPECT_THAT(alone.out, HasSubstr("--skeleton FILE.asf"));
  // CMU's layout: 135.asf beside 135_01.amc.
  std::filesystem::copy_file(asf, dir + "/135.asf");
  const test::CliRun info = test::run_hdm("info " + dir + "/135_01.amc");
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out, HasSubstr("41 at 120 Hz, 360 frames"));

  const test::CliRun a = test::run_hdm("analyze " + dir + "/135_01.amc --mass 70 -o " + dir + "/out --json", false);
  ASSERT_EQ(a.status, 0) << test::run_hdm("analyze " + dir + "/135_01.amc --mass 70 -o " + dir + "/out2").out;
  const nlohmann::json s = nlohmann::json::parse(a.out);
  const nlohmann::json& g = s["spatiotemporal"]["both"];
  std::printf(
      "AMC walk (1.10 m/s, 120 steps/min) through hdm analyze: speed %.3f m/s, cadence %.1f steps/min, marker RMS %.1f mm, "
      "mean vertical GRF %.2f BW\n",
      g["speed_m_s"]["mean"].get<double>(), g["cadence_steps_per_min"]["mean"].get<double>(), s["marker_rms_m"].get<double>() * 1e3,
      s["mean_vertical_grf_over_weight"].get<double>());
  EXPECT_NEAR(g["speed_m_s"]["mean"].get<double>(), 1.1, 0.05);
  EXPECT_NEAR(g["cadence_steps_per_min"]["mean"].get<double>(), 120.0, 3.0);
  EXPECT_LT(s["marker_rms_m"].get<double>(), 0.025);
  for (const char* f : {"report.html", "summary.json", "ik/angles.mot", "id/joint_torques.sto"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
}

// CMU 02_01 analysed from its C3D, its fitted motion exported as BVH (hdm's skeleton), and that BVH
// analysed again as virtual markers: the knee and hip angles come back.
TEST(SkeletonTrialCli, TheBvhOfAnAnalysisAnalysesToTheSameAngles) {
  HDM_SHARED_FILE_OR_SKIP(walk, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = test::temp_dir("bvh_cli");
  ASSERT_EQ(test::run_hdm("analyze " + walk + " -o " + dir + "/a").status, 0);
  ASSERT_EQ(test::run_hdm("export-motion " + dir + "/a -o " + dir + "/walk.bvh").status, 0);
  const test::CliRun b = test::run_hdm("analyze " + dir + "/walk.bvh -o " + dir + "/b");
  ASSERT_EQ(b.status, 0) << b.out;
  auto angles = [&](const std::string& run) {
    const std::string hdm_file = dir + "/" + run + "/ik/angles_hdm.mot";
    return read_sto(std::filesystem::exists(hdm_file) ? hdm_file : dir + "/" + run + "/ik/angles.mot");
  };
  const TimeSeriesTable x = angles("a"), y = angles("b");
  ASSERT_EQ(x.rows(), y.rows());
  for (const char* dof : {"knee_flexion_r", "knee_flexion_l", "hip_flexion_r", "hip_flexion_l"}) {
    const auto i = x.find(dof), j = y.find(dof);
    ASSERT_TRUE(i && j) << dof;
    const Eigen::VectorXd p = x.values.col(*i), q = y.values.col(*j);
    const double rms = std::sqrt((p - q).squaredNorm() / static_cast<double>(p.size()));
    const Eigen::VectorXd pc = p.array() - p.mean(), qc = q.array() - q.mean();
    const double r = pc.dot(qc) / std::sqrt(pc.squaredNorm() * qc.squaredNorm());
    std::printf("CMU 02_01 -> BVH -> virtual markers -> analyze: %s r %.4f, RMS difference %.2f deg\n", dof, r, rms);
    EXPECT_GT(r, 0.98) << dof;
    EXPECT_LT(rms, 5.0) << dof;
  }
}

}  // namespace
}  // namespace hdm
