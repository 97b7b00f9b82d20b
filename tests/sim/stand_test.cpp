#include "hdm/sim/stand.h"

#include <gtest/gtest.h>

#include "hdm/model/default_model.h"

namespace hdm {
namespace {

// A standing model at rest: the ground carries exactly its weight and the joints hold together.
TEST(Stand, GroundCarriesTheWeightAndJointsHold) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  StandOptions o;
  o.seconds = 2.0;
  const StandResult r = run_stand_demo(model, Params{}, o);
  EXPECT_NEAR(r.weight_n, model.total_mass_kg() * 9.81, 1e-9);
  EXPECT_NEAR(r.vertical_grf_n / r.weight_n, 1.0, 0.005);
  EXPECT_LT(r.max_joint_separation_m, 1e-4);
  EXPECT_NEAR(r.grf_right_n, r.grf_left_n, 0.01 * r.weight_n);  // symmetric stance
  EXPECT_NEAR(r.grf_right_n + r.grf_left_n, r.vertical_grf_n, 1e-6 * r.weight_n);
  EXPECT_LT(r.com_drift_m, 0.01);
  EXPECT_EQ(r.contact_points, 6);
}

TEST(Stand, HoldsForALighterSubjectAndOtherGravity) {
  ModelSpec spec = default_model_spec();
  spec.subject.mass_kg = 55.0;
  const BodyModel model = BodyModel::compile(spec);
  Params p;
  p.world.gravity_m_s2 = Vec3(0, 0, -1.62);  // the Moon
  StandOptions o;
  o.seconds = 1.5;
  o.dt_s = 1.0 / 200.0;
  const StandResult r = run_stand_demo(model, p, o);
  EXPECT_NEAR(r.weight_n, 55.0 * 1.62, 1e-9);
  EXPECT_NEAR(r.vertical_grf_n / r.weight_n, 1.0, 0.005);
  EXPECT_LT(r.max_joint_separation_m, 1e-4);
}

}  // namespace
}  // namespace hdm
