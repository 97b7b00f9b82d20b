#include "hdm/synth/walk_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "hdm/model/default_model.h"

namespace hdm {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

TEST(WalkPlan, PeriodicCurvePassesThroughItsKnotsAndWraps) {
  const std::vector<std::pair<double, double>> knots{{0, 1}, {30, 5}, {60, -2}, {90, 0}};
  for (const auto& [t, v] : knots) EXPECT_NEAR(periodic_curve(knots, t), v, 1e-12);
  EXPECT_NEAR(periodic_curve(knots, 10.0), periodic_curve(knots, 110.0), 1e-12);
  EXPECT_NEAR(periodic_curve(knots, -5.0), periodic_curve(knots, 95.0), 1e-12);
  // Continuous across the wrap between the last knot and 100 %.
  EXPECT_NEAR(periodic_curve(knots, 99.9999), periodic_curve(knots, 0.0), 1e-4);
}

TEST(WalkPlan, LooksLikeWalking) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  WalkOptions o;
  o.strides = 2;
  const JointAngleSequence s = walk_plan(model, o);
  ASSERT_EQ(s.q.size(), static_cast<std::size_t>(std::lround(2 * 1.1 * 120)) + 1);
  const int knee = *model.find_dof("knee_flexion_r"), hip = *model.find_dof("hip_flexion_l");
  double knee_max = -1e9, hip_min = 1e9, hip_max = -1e9;
  for (const auto& q : s.q) {
    knee_max = std::max(knee_max, q[knee] * kRadToDeg);
    hip_min = std::min(hip_min, q[hip] * kRadToDeg);
    hip_max = std::max(hip_max, q[hip] * kRadToDeg);
    for (int i = 0; i < model.dof_count(); ++i) {
      const Dof& d = model.dofs()[static_cast<std::size_t>(i)];
      EXPECT_GE(q[i], d.lo_rad - 1e-12) << d.name;
      EXPECT_LE(q[i], d.hi_rad + 1e-12) << d.name;
    }
  }
  EXPECT_NEAR(knee_max, 60.0, 3.0);  // swing-phase knee flexion peak
  EXPECT_LT(hip_min, -5.0);
  EXPECT_GT(hip_max, 28.0);
}

}  // namespace
}  // namespace hdm
