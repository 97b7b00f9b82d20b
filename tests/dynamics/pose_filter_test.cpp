// Conditioning of fitted motion before inverse dynamics: floor alignment, snapping, feet flattening,
// filtering; checked on a synthetic walk whose feet meet a level floor by construction.
#include "hdm/dynamics/pose_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/model/default_model.h"
#include "hdm/synth/ground_placement.h"
#include "hdm/synth/walk_plan.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

std::vector<Pose> walk() {
  WalkOptions w;
  w.strides = 2;
  return place_on_ground(model(), walk_plan(model(), w));
}

TEST(PoseFilter, FloorAlignmentFindsATiltedRaisedFloorAndUndoesIt) {
  std::vector<Pose> poses = walk();
  const std::vector<Pose> truth = poses;
  const Quat tilt(Eigen::AngleAxisd(2.0 * M_PI / 180.0, Vec3(1, 1, 0).normalized()));
  for (Pose& p : poses) {
    p.root_position_W = tilt * p.root_position_W + Vec3(0, 0, 0.01);
    p.root_orientation_W = tilt * p.root_orientation_W;
  }
  const FloorAlignment f = align_to_floor(model(), poses);
  std::printf("floor: tilt %.3f deg (made 2), height %.2f mm, scatter %.2f mm\n", f.tilt_rad * 180 / M_PI, f.height_m * 1e3, f.rms_m * 1e3);
  EXPECT_NEAR(f.tilt_rad * 180 / M_PI, 2.0, 0.05);
  EXPECT_LT(f.rms_m, 3e-3);  // the tilt changes which point of a foot is lowest by about a millimetre
  double worst = 0.0;
  SegmentPoses sp;
  for (const Pose& p : poses) {
    forward_kinematics(model(), p, sp);
    double low = 1e9;
    for (int g = 0; g < 2; ++g) low = std::min(low, lowest_contact_point(model(), sp, g).point_W.z());
    worst = std::max(worst, std::abs(low));
  }
  EXPECT_LT(worst, 2e-3);
}

TEST(PoseFilter, FlattenFeetUndoesAConstantAnkleError) {
  std::vector<Pose> poses = walk();
  const int dof = *model().find_dof("ankle_dorsiflexion_r");
  std::vector<Pose> clean = poses;
  const std::vector<FootFlattening> before = flatten_feet(model(), clean, 120.0);
  for (Pose& p : poses) p.q[dof] += 0.15;  // the fitted foot turned 8.6 deg
  const std::vector<FootFlattening> f = flatten_feet(model(), poses, 120.0);
  ASSERT_EQ(f.size(), 2u);
  std::printf("flatten: right foot offset %.4f rad (made -0.15 relative to %.4f on the clean walk), %d stance frames\n", f[0].offset_rad,
              before[0].offset_rad, f[0].stance_frames);
  EXPECT_GT(f[0].stance_frames, 20);
  EXPECT_NEAR(f[0].offset_rad - before[0].offset_rad, -0.15, 0.02);
  EXPECT_NEAR(f[1].offset_rad, before[1].offset_rad, 1e-9);
}

TEST(PoseFilter, LowpassKeepsAStraightLineAndSmoothsNoise) {
  std::vector<Pose> poses(200, reference_pose(model()));
  for (std::size_t k = 0; k < poses.size(); ++k) {
    poses[k].q[3] = 0.01 * static_cast<double>(k);
    poses[k].q[4] = (k % 2 ? 0.05 : -0.05);
  }
  const std::vector<Pose> out = lowpass_poses(poses, 120.0, 6.0);
  double line = 0.0, noise = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    line = std::max(line, std::abs(out[k].q[3] - 0.01 * static_cast<double>(k)));
    if (k > 20 && k < 180) noise = std::max(noise, std::abs(out[k].q[4]));
  }
  EXPECT_LT(line, 1e-6);
  EXPECT_LT(noise, 1e-3);
}

}  // namespace
}  // namespace hdm
