#include "hdm/synth/reach_plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/core/error.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// Checked here by forward kinematics of the plan's poses, not by the plan's own report: the hand is
// at the target through the hold, the standing feet do not move, the centre of mass stays over the
// feet, and every angle lies within its range.
void expect_a_good_reach(const ReachPlan& p, bool step) {
  ASSERT_GT(p.track.frames(), 10);
  const int hand = *model().find_segment("hand_r");
  const int heel_l = *model().find_segment("heel_l"), heel_r = *model().find_segment("heel_r");
  const SegmentPoses first = forward_kinematics(model(), p.track.poses.front());
  const auto H = static_cast<std::size_t>(hand), L = static_cast<std::size_t>(heel_l), R = static_cast<std::size_t>(heel_r);
  double worst_hand = 0.0, worst_left = 0.0, worst_com = 0.0;
  for (int k = 0; k < p.track.frames(); ++k) {
    const Pose& pose = p.track.poses[static_cast<std::size_t>(k)];
    const SegmentPoses s = forward_kinematics(model(), pose);
    if (k >= p.hold_start_frame && k < p.hold_end_frame) worst_hand = std::max(worst_hand, (s.p_W[H] - p.target_W).norm());
    worst_left = std::max(worst_left, (s.p_W[L] - first.p_W[L]).norm());
    // The centre of mass over the feet: within the box around the sole points of the feet on the floor
    // (both, or the left alone while the right swings).
    std::vector<Vec3> soles;
    for (std::size_t g = 0; g < model().contact_groups().size(); ++g)
      for (int seg : model().contact_groups()[g].segments) {
        const auto i = static_cast<std::size_t>(seg);
        std::vector<Vec3> points;
        sole_points(model().segments()[i].shape, s.p_W[i], s.R_W[i], points);
        for (const Vec3& q : points)
          if (q.z() < 0.01) soles.push_back(q);
      }
    Vec3 lo = soles.front(), hi = soles.front();
    for (const Vec3& q : soles) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const Vec3 c = center_of_mass_W(model(), s);
    const double dx = std::max({0.0, lo.x() - c.x(), c.x() - hi.x()}), dy = std::max({0.0, lo.y() - c.y(), c.y() - hi.y()});
    worst_com = std::max(worst_com, std::hypot(dx, dy));
    for (int d = 0; d < model().dof_count(); ++d) {
      const Dof& dof = model().dofs()[static_cast<std::size_t>(d)];
      ASSERT_GE(pose.q[d], dof.lo_rad - 1e-12) << dof.name << " frame " << k;
      ASSERT_LE(pose.q[d], dof.hi_rad + 1e-12) << dof.name << " frame " << k;
    }
  }
  const SegmentPoses last = forward_kinematics(model(), p.track.poses.back());
  const double right_moved = (last.p_W[R] - first.p_W[R]).norm();
  std::printf("reach to %.2f/%.2f m: hand within %.1f mm, left foot moved %.2g m, right foot %.3f m (step %.3f), centre of mass %.3f m "
              "outside the feet at worst\n",
              p.options.target.forward_m, p.options.target.height_m, worst_hand * 1e3, worst_left, right_moved, p.step_m, worst_com);
  EXPECT_LT(worst_hand, 0.03);
  EXPECT_LT(worst_left, 1e-3);
  EXPECT_LT(worst_com, 1e-9);
  if (step) {
    EXPECT_GT(p.step_m, 0.0);
    EXPECT_NEAR(right_moved, p.step_m, 1e-3);
  } else {
    EXPECT_EQ(p.step_m, 0.0);
    EXPECT_LT(right_moved, 1e-3);
  }
}

TEST(ReachPlan, ANearTargetIsTouchedWithTheFeetInPlace) {
  ReachOptions o;
  o.target = {0.45, 1.1, 0.0};
  expect_a_good_reach(reach_plan(model(), o), false);
  o.target = {0.45, 0.5, 0.0};  // low: a crouch
  expect_a_good_reach(reach_plan(model(), o), false);
}

TEST(ReachPlan, AFarTargetIsTouchedAfterAStep) {
  ReachOptions o;
  o.target = {1.0, 1.1, 0.0};
  expect_a_good_reach(reach_plan(model(), o), true);
}

TEST(ReachPlan, OutOfReachAndOutOfRangeAreClearErrors) {
  ReachOptions o;
  o.target = {1.8, 2.4, 0.0};
  try {
    reach_plan(model(), o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of reach"), std::string::npos) << e.what();
  }
  o.target = {0.45, -1.0, 0.0};
  EXPECT_THROW(reach_plan(model(), o), Error);
  EXPECT_EQ(parse_reach_target("0.5:1.2").height_m, 1.2);
  EXPECT_EQ(parse_reach_target("0.5:1.2:-0.1").side_m, -0.1);
  EXPECT_THROW(parse_reach_target("0.5"), Error);
  EXPECT_THROW(parse_reach_target("0.5:high"), Error);
  EXPECT_THROW(parse_reach_target("1:2:3:4"), Error);
}

}  // namespace
}  // namespace hdm
