// BVH of a pose track and back: the same angles to 1e-6 rad, the skeleton's offsets are the model's
// joint centres, and BVH files that are not the model's are refused by name.
#include "hdm/model/bvh_motion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

double largest_difference(const BodyModel& model, const PoseTrack& a, const PoseTrack& b, double* position_m) {
  double worst = 0.0;
  *position_m = 0.0;
  for (int k = 0; k < a.frames(); ++k) {
    const Pose& p = a.poses[static_cast<std::size_t>(k)];
    const Pose& q = b.poses[static_cast<std::size_t>(k)];
    worst = std::max(worst, (p.q - q.q).cwiseAbs().maxCoeff());
    worst = std::max(worst, p.root_orientation_W.angularDistance(q.root_orientation_W));
    *position_m = std::max(*position_m, (p.root_position_W - q.root_position_W).norm());
  }
  (void)model;
  return worst;
}

TEST(BvhMotion, RandomPosesRoundTripThroughTheFile) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PoseTrack track;
  track.rate_hz = 100.0;
  for (int k = 0; k < 100; ++k) {
    Pose p = reference_pose(model);
    for (int i = 0; i < model.dof_count(); ++i) {
      const Dof& d = model.dofs()[static_cast<std::size_t>(i)];
      p.q[i] = d.lo_rad + (d.hi_rad - d.lo_rad) * u(rng);
    }
    p.root_position_W = Vec3(3 * u(rng), 3 * u(rng), 0.9 + 0.1 * u(rng));
    p.root_orientation_W = Quat(exp_so3(Vec3(0.3 * u(rng), 0.3 * u(rng), 6 * u(rng) - 3)));
    track.poses.push_back(p);
  }
  const std::string path = test::temp_dir("bvh_round_trip") + "/random.bvh";
  write_bvh(path, bvh_from_track(model, track));
  const PoseTrack back = track_from_bvh(model, read_bvh(path), path);
  ASSERT_EQ(back.frames(), track.frames());
  EXPECT_NEAR(back.rate_hz, 100.0, 1e-9);
  double position = 0.0;
  const double angle = largest_difference(model, track, back, &position);
  std::printf("100 random poses through BVH and back: angles within %.2e rad, root within %.2e m\n", angle, position);
  EXPECT_LT(angle, 1e-6);
  EXPECT_LT(position, 1e-6);
}

TEST(BvhMotion, TheSkeletonIsTheModelsInCentimetresYUp) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  const BvhMotion bvh = bvh_from_track(model, walk.truth);
  EXPECT_EQ(bvh.joints.front().name, "pelvis");
  EXPECT_EQ(bvh.joints.front().channels.size(), 6u);
  EXPECT_EQ(bvh.channel_count(), 6 + 3 * static_cast<int>(model.joints().size()));
  EXPECT_EQ(bvh.frames(), walk.truth.frames());
  // The knee's offset from the hip is the thigh's length between its joint centres, in cm, along -y
  // (down in a y-up file).
  const int knee = bvh.find("knee_r");
  ASSERT_GE(knee, 0);
  const Joint& j = model.joints()[static_cast<std::size_t>(*model.find_joint("knee_r"))];
  const Joint& hip = model.joints()[static_cast<std::size_t>(*model.find_joint("hip_r"))];
  EXPECT_EQ(bvh.joints[static_cast<std::size_t>(bvh.joints[static_cast<std::size_t>(knee)].parent)].name, "hip_r");
  EXPECT_NEAR(bvh.joints[static_cast<std::size_t>(knee)].offset.norm(), 100.0 * (j.anchor_parent_S - hip.anchor_child_S).norm(), 1e-9);
  EXPECT_LT(bvh.joints[static_cast<std::size_t>(knee)].offset.y(), -30.0);
  int ends = 0;
  for (const BvhJoint& b : bvh.joints) ends += b.end_site;
  EXPECT_EQ(ends, 5);  // head, hands, toes
  // The walk's pelvis height (about 0.9 m) is the root's Y position in cm.
  EXPECT_NEAR(bvh.values(0, 1), 100.0 * walk.truth.poses.front().root_position_W.z(), 1e-6);
  double position = 0.0;
  const PoseTrack back = track_from_bvh(model, read_bvh_text(bvh_text(bvh), "walk.bvh"), "walk.bvh");
  EXPECT_LT(largest_difference(model, walk.truth, back, &position), 1e-6);
  EXPECT_LT(position, 1e-6);
}

TEST(BvhMotion, FilesThatAreNotTheModelsAreRefused) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const std::string other = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
                            "Yrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n";
  EXPECT_THAT([&] { track_from_bvh(model, read_bvh_text(other, "hips.bvh"), "hips.bvh"); },
              ThrowsMessage<Error>(HasSubstr("hips.bvh: the BVH's root is 'Hips', not the model's root segment 'pelvis'")));
}

}  // namespace
}  // namespace hdm
