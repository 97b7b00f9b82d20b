// Joint springs and co-contraction (energetics/joint_springs.h) on an analytic motion: the spring's
// share is -k (q - q0) - c qdot, a pure spring does no net work over a whole period, and the muscles'
// torque-time integral is the integral of max(|tau|, k / alpha), growing with k.
#include "hdm/energetics/joint_springs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"

namespace hdm {
namespace {

// The default model with a spring of stiffness k and damping c on knee_flexion_r.
BodyModel knee_spring(double k, double c) {
  ModelSpec spec = default_model_spec();
  for (JointSpec& j : spec.joints)
    for (DofSpec& d : j.dofs)
      if (d.name == "knee_flexion_r") d.stiffness_nm_per_rad = k, d.damping_nm_s_per_rad = c;
  return BodyModel::compile(spec);
}

// One period of q = q0 + A sin(w t) at the right knee, with tau = 30 sin(w t + 1) N m there.
IdResult knee_motion(const BodyModel& model, int steps = 600) {
  const int knee = *model.find_dof("knee_flexion_r");
  const double rate = 600.0, w = 2.0 * std::numbers::pi * rate / steps, A = 0.4;
  const double q0 = model.dofs()[static_cast<std::size_t>(knee)].preferred_rad;
  IdResult id;
  id.rate_hz = rate;
  id.tau_nm = Eigen::MatrixXd::Zero(steps, model.dof_count());
  id.qdot_rad_s = Eigen::MatrixXd::Zero(steps, model.dof_count());
  for (int k = 0; k <= steps; ++k) {
    Pose p = reference_pose(model);
    p.q[knee] = q0 + A * std::sin(w * k / rate);
    id.achieved.push_back(p);
  }
  for (int k = 0; k < steps; ++k) {
    id.time_s.push_back(k / rate);
    id.qdot_rad_s(k, knee) = (id.achieved[k + 1].q[knee] - id.achieved[k].q[knee]) * rate;
    id.tau_nm(k, knee) = 30.0 * std::sin(w * (k + 0.5) / rate + 1.0);
  }
  return id;
}

TEST(JointSprings, TheSpringsShareAndTheCoContractionsCost) {
  const BodyModel none = BodyModel::compile(default_model_spec());
  EXPECT_FALSE(has_joint_springs(none));
  const IdResult id = knee_motion(none);
  const JointSpringResult zero = joint_springs(none, id);
  EXPECT_TRUE(zero.dofs.empty());
  EXPECT_DOUBLE_EQ(zero.cocontraction_torque_time_nm_s, 0.0);
  EXPECT_DOUBLE_EQ(zero.muscle_torque_time_nm_s, zero.net_torque_time_nm_s);
  // |30 sin| over one second's period integrates to 60 / pi.
  EXPECT_NEAR(zero.net_torque_time_nm_s, 60.0 / std::numbers::pi, 1e-3);

  const BodyModel spring = knee_spring(200.0, 0.0);
  ASSERT_TRUE(has_joint_springs(spring));
  const int knee = *spring.find_dof("knee_flexion_r");
  const JointSpringResult r = joint_springs(spring, id);
  ASSERT_EQ(r.dofs, std::vector<int>{knee});
  const double q0 = spring.dofs()[static_cast<std::size_t>(knee)].preferred_rad;
  for (int k : {0, 150, 433}) {
    const double q = 0.5 * (id.achieved[k].q[knee] + id.achieved[k + 1].q[knee]);
    EXPECT_NEAR(r.spring_nm(k, knee), -200.0 * (q - q0), 1e-12);
  }
  // A spring stores and returns: no net work over a whole period; the damper only takes.
  EXPECT_NEAR(r.spring_net_work_j, 0.0, 1e-9);
  EXPECT_GT(r.spring_positive_work_j, 1.0);
  const JointSpringResult damped = joint_springs(knee_spring(0.0, 5.0), id);
  EXPECT_LT(damped.spring_net_work_j, -1.0);
  EXPECT_DOUBLE_EQ(damped.spring_positive_work_j, 0.0);
  // The muscles: max(|tau|, k / alpha) integrated, here computed again.
  double expected = 0.0;
  for (int k = 0; k < id.steps(); ++k) expected += std::max(std::abs(id.tau_nm(k, knee)), 200.0 / 8.0) / id.rate_hz;
  EXPECT_NEAR(r.muscle_torque_time_nm_s, expected, 1e-9);
  EXPECT_GT(r.cocontraction_torque_time_nm_s, 0.0);
  // Stiffer costs more, never less.
  double before = 0.0;
  for (double k : {0.0, 50.0, 100.0, 240.0, 400.0, 1000.0}) {
    const double cost = joint_springs(knee_spring(k, 0.0), id).muscle_torque_time_nm_s;
    EXPECT_GE(cost, before) << k;
    before = cost;
  }
  EXPECT_THROW(joint_springs(spring, id, JointSpringOptions{0.0}), Error);
}

TEST(JointSprings, TheModelFileCarriesThemAndRefusesNegativeOnes) {
  const BodyModel spring = knee_spring(120.0, 2.5);
  const std::string text = format_model(spring.spec());
  EXPECT_NE(text.find("stiffness_nm_per_rad = 120"), std::string::npos);
  const BodyModel back = BodyModel::compile(parse_model(text, "subject.toml"));
  const Dof& knee = back.dofs()[static_cast<std::size_t>(*back.find_dof("knee_flexion_r"))];
  EXPECT_EQ(knee.stiffness_nm_per_rad, 120.0);
  EXPECT_EQ(knee.damping_nm_s_per_rad, 2.5);
  // A model without springs writes as before: no spring keys.
  EXPECT_EQ(format_model(default_model_spec()).find("stiffness_nm_per_rad"), std::string::npos);
  EXPECT_THROW(knee_spring(-1.0, 0.0), Error);
}

// A time profile of the spring: at each step, k(t) (q - q0) + c(t) qdot with k and c scaled by the
// profile's factor, linear between its pairs and held beyond them; the model file carries it and
// refuses profiles that go back in time, negative factors or a profile without a spring to scale.
TEST(JointSprings, AStiffnessProfileScalesTheSpringOverTime) {
  ModelSpec spec = default_model_spec();
  for (JointSpec& j : spec.joints)
    for (DofSpec& d : j.dofs)
      if (d.name == "knee_flexion_r") {
        d.stiffness_nm_per_rad = 200.0;
        d.damping_nm_s_per_rad = 4.0;
        d.stiffness_profile = {{{0.25, 0.0}}, {{0.5, 2.0}}, {{0.75, 1.0}}};
      }
  const BodyModel model = BodyModel::compile(spec);
  const IdResult id = knee_motion(model);
  const int knee = *model.find_dof("knee_flexion_r");
  const Dof& dof = model.dofs()[static_cast<std::size_t>(knee)];
  const JointSpringResult r = joint_springs(model, id);
  // The factor by hand: 0 before 0.25 s, up to 2 at 0.5 s, down to 1 at 0.75 s, then 1.
  auto factor = [](double t) {
    if (t <= 0.25) return 0.0;
    if (t <= 0.5) return 2.0 * (t - 0.25) / 0.25;
    if (t <= 0.75) return 2.0 - (t - 0.5) / 0.25;
    return 1.0;
  };
  for (int k : {10, 149, 200, 299, 375, 500, 599}) {
    const double t = id.time_s[static_cast<std::size_t>(k)] + 0.5 / id.rate_hz;
    const double q = 0.5 * (id.achieved[k].q[knee] + id.achieved[k + 1].q[knee]);
    const double expected = -factor(t) * (200.0 * (q - dof.preferred_rad) + 4.0 * id.qdot_rad_s(k, knee));
    EXPECT_NEAR(r.spring_nm(k, knee), expected, 1e-9) << "step " << k;
    EXPECT_NEAR(spring_factor(dof, t), factor(t), 1e-12) << "step " << k;
  }
  const std::string text = format_model(spec);
  EXPECT_NE(text.find("stiffness_profile = [[0.25, 0.0], [0.5, 2.0], [0.75, 1.0]]"), std::string::npos) << text.substr(0, 200);
  const BodyModel back = BodyModel::compile(parse_model(text, "subject.toml"));
  EXPECT_EQ(back.dofs()[static_cast<std::size_t>(knee)].stiffness_profile, dof.stiffness_profile);
  auto with_profile = [&](std::vector<std::array<double, 2>> profile, double k) {
    ModelSpec s = default_model_spec();
    for (JointSpec& j : s.joints)
      for (DofSpec& d : j.dofs)
        if (d.name == "knee_flexion_r") d.stiffness_nm_per_rad = k, d.stiffness_profile = std::move(profile);
    return BodyModel::compile(s);
  };
  EXPECT_THROW(with_profile({{{0.5, 1.0}}, {{0.5, 2.0}}}, 100.0), Error);   // not increasing
  EXPECT_THROW(with_profile({{{0.0, -1.0}}}, 100.0), Error);                // a negative factor
  EXPECT_THROW(with_profile({{{0.0, 1.0}}}, 0.0), Error);                   // nothing to scale
  // In the file, an entry that is not two numbers names the key.
  std::string bad = text;
  bad.replace(bad.find("[[0.25, 0.0], [0.5, 2.0], [0.75, 1.0]]"), 38, "[[0.25], [0.5, 2]]");
  try {
    parse_model(bad, "subject.toml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness_profile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hdm
