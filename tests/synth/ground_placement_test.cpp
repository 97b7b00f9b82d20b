#include "hdm/synth/ground_placement.h"

#include <gtest/gtest.h>

#include "hdm/model/default_model.h"

namespace hdm {
namespace {

TEST(GroundPlacement, StanceFootOnTheFloorNeitherBelowNorAbove) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  WalkOptions o;
  const JointAngleSequence s = walk_plan(model, o);
  PlacementReport rep;
  const std::vector<Pose> poses = place_on_ground(model, s, &rep);
  ASSERT_EQ(poses.size(), s.q.size());
  // Checked independently of the report: every frame's lowest body point is on z = 0.
  for (const Pose& p : poses) {
    const SegmentPoses sp = forward_kinematics(model, p);
    double lowest = 1e9;
    for (std::size_t i = 0; i < sp.p_W.size(); ++i) lowest = std::min(lowest, shape_lowest_z(model.segments()[i].shape, sp.p_W[i], sp.R_W[i]));
    EXPECT_NEAR(lowest, 0.0, 1e-9);
  }
  EXPECT_LT(rep.max_penetration_m, 1e-9);
  EXPECT_LT(rep.max_float_m, 1e-9);
  // The walker walks forward (+y) at a plausible speed.
  const double speed = (poses.back().root_position_W.y() - poses.front().root_position_W.y()) / s.time_s.back();
  EXPECT_GT(speed, 0.8);
  EXPECT_LT(speed, 1.6);
  // The swing foot clears the floor in mid-swing: in each frame one foot is at least 5 mm up.
  int airborne_frames = 0;
  for (const Pose& p : poses) {
    const SegmentPoses sp = forward_kinematics(model, p);
    const double r = lowest_contact_point(model, sp, 0).point_W.z(), l = lowest_contact_point(model, sp, 1).point_W.z();
    airborne_frames += std::max(r, l) > 0.005;
  }
  EXPECT_GT(airborne_frames, static_cast<int>(0.6 * poses.size()));
}

}  // namespace
}  // namespace hdm
