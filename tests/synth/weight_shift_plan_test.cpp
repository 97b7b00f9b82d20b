#include "hdm/synth/weight_shift_plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// The feet stay put, the known forces carry the body (their total is m (a - g) of the centre of mass,
// checked here by an independent finite difference), the weight moves from one foot to the other, and
// quiet standing shares it evenly between mirror-image feet.
TEST(WeightShiftPlan, TheFeetStayAndTheKnownForcesCarryTheShiftingBody) {
  const WeightShiftPlan p = weight_shift_plan(model(), WeightShiftOptions{});
  ASSERT_EQ(p.track.frames(), 720);
  ASSERT_EQ(p.ground.size(), 2u);
  EXPECT_LT(p.max_foot_slip_m, 1e-9);
  EXPECT_GT(p.max_com_shift_m, 0.03);
  EXPECT_LT(p.max_com_shift_m, 0.09);
  const double dt = p.track.dt();
  double mean_fz = 0.0, share_lo = 1.0, share_hi = 0.0;
  for (int k = 1; k + 1 < p.track.frames(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    SegmentPoses a, b, c;
    forward_kinematics(model(), p.track.poses[i - 1], a);
    forward_kinematics(model(), p.track.poses[i], b);
    forward_kinematics(model(), p.track.poses[i + 1], c);
    const Vec3 acc = (center_of_mass_W(model(), a) - 2.0 * center_of_mass_W(model(), b) + center_of_mass_W(model(), c)) / (dt * dt);
    const Vec3 total = p.ground[0].force_W[i] + p.ground[1].force_W[i];
    EXPECT_LT((total - p.mass_kg * (acc + Vec3(0.0, 0.0, 9.81))).norm(), 1e-6) << "frame " << k;
    mean_fz += total.z();
    const double right = p.ground[0].force_W[i].z() / total.z();
    share_lo = std::min(share_lo, right);
    share_hi = std::max(share_hi, right);
    if (k < 100) EXPECT_NEAR(right, 0.5, 1e-3) << "quiet standing, frame " << k;
  }
  mean_fz /= p.track.frames() - 2;
  EXPECT_NEAR(mean_fz, p.weight_n, 1e-3 * p.weight_n);
  EXPECT_LT(share_lo, 0.2);
  EXPECT_GT(share_hi, 0.8);
  EXPECT_LT(p.max_cop_offset_m, 0.01);  // slow: the angular momentum barely moves the centre of pressure
}

TEST(WeightShiftPlan, OptionsOutOfRangeAreRefused) {
  WeightShiftOptions o;
  o.hip_angle_deg = 40.0;
  EXPECT_THROW(weight_shift_plan(model(), o), Error);
  o = WeightShiftOptions{};
  o.quiet_s = 4.0;
  EXPECT_THROW(weight_shift_plan(model(), o), Error);
}

}  // namespace
}  // namespace hdm
