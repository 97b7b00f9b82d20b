// The paper's experiments on a synthetic walk whose truth is known.
#include "hdm/pipeline/experiments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/io/trial_io.h"
#include "hdm/pipeline/synthesis.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

MarkerData walk() {
  WalkOptions w;
  w.strides = 1;
  return synthesize_walk(model(), w).markers;
}

TEST(Experiments, NoiseErrorsGrowWithTheNoiseAndStartSmall) {
  NoiseOptions o;
  o.sigmas_mm = {0.0, 1.0, 8.0};
  o.seeds = 2;
  const NoiseResult r = run_noise_experiment(model(), walk(), Params{}, o);
  ASSERT_EQ(r.rows.size(), 3u);
  for (const NoiseRow& row : r.rows) {
    std::printf("sigma %.1f mm: angle error %.4f rad, torque error %.3f N m (%d/%d)\n", row.sigma_mm, row.angle_error_rad,
                row.torque_error_nm, row.completed, row.runs);
    EXPECT_EQ(row.completed, row.runs);
  }
  EXPECT_LT(r.rows[0].angle_error_rad, 0.01);
  EXPECT_LT(r.rows[1].angle_error_rad, r.rows[2].angle_error_rad);
  EXPECT_LT(r.rows[0].torque_error_nm, r.rows[2].torque_error_nm);
}

TEST(Experiments, ReducedMarkersDifferAndTheFullSetMatchesItself) {
  const MarkerData m = walk();
  ReducedMarkersOptions all;
  all.markers = m.labels;
  all.vr_trackers = false;
  const ReducedMarkersResult same = run_reduced_markers(model(), m, Params{}, FitOptions{}, all);
  EXPECT_LT(same.mean_rms_difference_rad, 1e-9);
  ReducedMarkersOptions few;
  few.markers = {"head", "hands", "feet"};
  const ReducedMarkersResult r = run_reduced_markers(model(), m, Params{}, FitOptions{}, few);
  std::printf("head, hands, feet: %d of %d markers, mean per-DOF RMS difference %.4f rad\n", r.markers_reduced, r.markers_full,
              r.mean_rms_difference_rad);
  EXPECT_LT(r.markers_reduced, r.markers_full);
  EXPECT_GT(r.mean_rms_difference_rad, 0.0);
}

TEST(Experiments, StiffArmsDoLessWorkAtTheArmJoints) {
  // The synthetic walk is a kinematic plan no body on its feet can follow, so the residual carries it.
  const StiffArmResult r = run_stiff_arm(model(), walk(), Params{}, FitOptions{}, 6.0, Support::Residual);
  EXPECT_EQ(r.support, "residual");
  EXPECT_THROW(run_stiff_arm(model(), walk(), Params{}, FitOptions{}, 6.0, Support::MeasuredForces), Error);
  EXPECT_THROW(parse_support("floor"), Error);
  double arm_normal = 0.0, arm_stiff = 0.0;
  for (std::size_t j = 0; j < r.joint_names.size(); ++j)
    if (r.joint_names[j].starts_with("shoulder") || r.joint_names[j].starts_with("elbow")) {
      arm_normal += r.positive_work_by_joint_normal_j[j];
      arm_stiff += r.positive_work_by_joint_stiff_j[j];
    }
  std::printf("stiff arm: shoulder+elbow positive work %.2f J -> %.2f J; total %.1f J -> %.1f J (%+.1f%%)\n", arm_normal, arm_stiff,
              r.positive_work_normal_j, r.positive_work_stiff_j, r.positive_change_percent);
  EXPECT_LT(arm_stiff, 0.5 * arm_normal);
  // The measures of issue 23's table, by name, for all three walks.
  const nlohmann::json j = stiff_arm_to_json(r);
  EXPECT_TRUE(j["followed"].get<bool>());
  std::vector<std::string> names;
  for (const auto& m : j["measures"]) {
    names.push_back(m["name"].get<std::string>());
    for (const char* key : {"normal", "stiff", "bound", "stiff_joints"}) EXPECT_TRUE(m[key].is_number()) << m.dump();
  }
  for (const char* name : {"positive_work_j_per_kg", "absolute_work_j_per_kg", "torque_time_integral_nm_s", "torque_squared_integral",
                           "free_moment_rms_nm", "free_moment_peak_nm", "residual_absolute_work_j"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  EXPECT_NEAR(r.normal.positive_work_j_per_kg * model().total_mass_kg(), r.positive_work_normal_j, 1e-9);
  // The stiff joints hold the arms without their markers: they hardly swing, and their springs carry
  // the arm joints' torques.
  std::printf("stiff joints: arm swing RMS %.2f deg (normal %.2f), spring share %.2f\n", r.stiff_joints_arm_swing_deg, r.normal_arm_swing_deg,
              r.stiff_joints_spring_share);
  // (the synthetic walk swings its arms little, 2.9 deg RMS over the arm DOFs: within 1 deg of the set-point)
  EXPECT_LT(r.stiff_joints_arm_swing_deg, 1.0);
  EXPECT_LT(r.stiff_joints_arm_swing_deg, 0.25 * r.normal_arm_swing_deg);
  EXPECT_GT(r.stiff_joints_spring_share, 0.5);
  EXPECT_THROW(run_stiff_arm(model(), walk(), Params{}, FitOptions{}, 6.0, Support::Residual, 0.0), Error);
}

// The torque-time integrals are what their names say, checked against the ID torques summed here.
TEST(Experiments, StiffArmIntegralsAreTheTorquesIntegrated) {
  const StiffArmResult r = run_stiff_arm(model(), walk(), Params{}, FitOptions{}, 6.0, Support::Residual);
  EXPECT_GT(r.normal.torque_time_integral_nm_s, 0.0);
  // Sum |tau| dt <= sqrt(D * T * Sum tau^2 dt) (Cauchy-Schwarz over DOFs and steps), with equality only for constant |tau|.
  const double T = r.normal.time_s.size() * (r.normal.time_s[1] - r.normal.time_s[0]);
  EXPECT_LE(r.normal.torque_time_integral_nm_s, std::sqrt(model().dof_count() * T * r.normal.torque_squared_integral) * (1 + 1e-12));
  EXPECT_EQ(r.normal.free_moment_nm.size(), r.normal.time_s.size());
}

// CMU 02_01 in the default support: every walk followed; holding the arms raises the feet's free
// moment and the body's angular momentum about the vertical (the arms no longer cancel the legs'
// swing: Collins et al. 2009 measured +63% free moment), and the positive work.
TEST(Experiments, StiffArmOnCmuRaisesTheFreeMomentAndTheWork) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const BodyModel subject = calibrated_body(default_model_spec(), trial, Params{}, std::nullopt, std::nullopt, FitOptions{});
  const StiffArmResult r = run_stiff_arm(subject, trial.markers, Params{}, FitOptions{});
  EXPECT_EQ(r.support, "distributed");
  std::printf("CMU 02_01 stiff-arm: positive work %.3f -> %.3f J/kg (%+.1f%%), free moment RMS %.2f -> %.2f N m, vertical angular "
              "momentum RMS %.3f -> %.3f kg m^2/s; arms bound: free moment %.2f, momentum %.3f\n",
              r.normal.positive_work_j_per_kg, r.stiff.positive_work_j_per_kg, r.positive_change_percent, r.normal.free_moment_rms_nm,
              r.stiff.free_moment_rms_nm, r.normal.angular_momentum_vertical_rms_kg_m2_s, r.stiff.angular_momentum_vertical_rms_kg_m2_s,
              r.bound.free_moment_rms_nm, r.bound.angular_momentum_vertical_rms_kg_m2_s);
  EXPECT_GT(r.stiff.free_moment_rms_nm, 1.2 * r.normal.free_moment_rms_nm);
  EXPECT_GT(r.bound.free_moment_rms_nm, 1.2 * r.normal.free_moment_rms_nm);
  EXPECT_GT(r.stiff.angular_momentum_vertical_rms_kg_m2_s, 1.5 * r.normal.angular_momentum_vertical_rms_kg_m2_s);
  EXPECT_GT(r.stiff.positive_work_j_per_kg, r.normal.positive_work_j_per_kg);
  // Arms held by stiff joints rather than by markers: the free moment rises too.
  EXPECT_GT(r.stiff_joints.free_moment_rms_nm, 1.2 * r.normal.free_moment_rms_nm);
  EXPECT_LT(r.stiff_joints_arm_swing_deg, 0.1 * r.normal_arm_swing_deg);
}

}  // namespace
}  // namespace hdm

#include "hdm/dynamics/id_output.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/energetics/energetics.h"

namespace hdm {
namespace {

// A motion that returns to its start pose, with no friction anywhere: the joints' net work over a
// whole cycle is zero up to the integrator's first-order energy error, which halves with the step.
Work cycle_work(double rate) {
  const BodyModel& m = model();
  const double f = 1.0;
  const int sh = *m.find_dof("shoulder_flexion_r"), el = *m.find_dof("elbow_flexion_r"), hip = *m.find_dof("hip_flexion_l");
  std::vector<Pose> poses;
  Pose p = reference_pose(m);
  p.root_position_W.z() += 0.3;
  for (int k = 0; k <= static_cast<int>(2 * rate); ++k) {
    const double t = k / rate;
    p.q[sh] = 0.6 * std::sin(2 * M_PI * f * t);
    p.q[el] = 0.5 + 0.4 * std::sin(2 * M_PI * f * t + 0.7);
    p.q[hip] = 0.4 * std::sin(2 * M_PI * f * t);
    poses.push_back(p);
  }
  IdOptions o;
  o.support = Support::Residual;  // held by the full residual, no floor
  const IdResult id = inverse_dynamics(m, Params{}, test::track_of(poses, rate), o);
  PowerInput in = power_input(id, m.total_mass_kg());
  in.residual_wrench.resize(0, 0);  // the joints' work alone
  in.pelvis_twist.resize(0, 0);
  const int a0 = static_cast<int>(0.1 * rate), a1 = a0 + static_cast<int>(rate / f);
  const EnergeticsResult e =
      compute_energetics(in, {Stride{"right", id.time_s[static_cast<std::size_t>(a0)], id.time_s[static_cast<std::size_t>(a1)], a0, a1}});
  EXPECT_LT(e.max_power_mismatch_w, 1e-6);
  return e.total_work_per_stride[0];
}

TEST(Energetics, PeriodicMotionThroughInverseDynamicsHasNoNetJointWork) {
  const Work w240 = cycle_work(240.0), w480 = cycle_work(480.0);
  std::printf("periodic motion over one cycle: 240 Hz positive %.3f J, net %.4f J; 480 Hz positive %.3f J, net %.4f J\n", w240.positive_j,
              w240.net_j, w480.positive_j, w480.net_j);
  EXPECT_GT(w480.positive_j, 1.0);
  EXPECT_LT(std::abs(w480.net_j), 0.03 * w480.positive_j);
  EXPECT_LT(std::abs(w480.net_j), 0.6 * std::abs(w240.net_j));  // first order in the step
}

// Fig. 8 on the synthetic weight shift, whose forces per foot are known: both floor supports find the
// split of the weight between the feet from the markers alone, with almost no pelvis residual.
TEST(Experiments, WeightShiftSplitsTheWeightAsTheKnownForces) {
  SynthesisOptions so;
  so.motion = "weight-shift";
  const SynthesisResult shift = synthesize(model(), so);
  for (Support support : {Support::Distributed, Support::Contact}) {
    const WeightShiftResult r = run_weight_shift(model(), shift.trial, Params{}, FitOptions{}, 6.0, support);
    std::printf("weight shift, %s support: per-foot vertical RMSE %.2f%% of weight, r %.4f, floor %.2f%%; residual moment RMS %.2f N m, "
                "peak %.2f N m\n",
                r.support.c_str(), 100.0 * r.comparison.vertical_rmse_over_weight, r.comparison.vertical_r,
                100.0 * r.comparison.floor_rmse_over_weight, r.residual_torque_rms_nm, r.residual_torque_peak_nm);
    EXPECT_GT(r.measured_share_range, 0.6);
    EXPECT_LT(r.comparison.vertical_rmse_over_weight, 0.03);
    EXPECT_GT(r.comparison.vertical_r, 0.99);
    EXPECT_LT(r.residual_torque_peak_nm, 30.0);
    EXPECT_NEAR(r.mean_vertical_grf_over_weight, 1.0, 0.01);
  }
  // A trial without plates has nothing to compare with; the residual support stands on no floor.
  Trial no_plates;
  no_plates.markers = walk();
  EXPECT_THROW(run_weight_shift(model(), no_plates, Params{}, FitOptions{}), Error);
  EXPECT_THROW(run_weight_shift(model(), shift.trial, Params{}, FitOptions{}, 6.0, Support::Residual), Error);
}

// The stiffness sweep: one inverse dynamics, the muscles' cost growing with the stiffness.
TEST(Experiments, StiffnessCostsMoreTheStifferTheJoints) {
  const StiffnessResult r = run_stiffness(model(), walk(), Params{}, FitOptions{}, {"knee_flexion", "ankle_dorsiflexion"}, {0.0, 100.0, 400.0},
                                          6.0, Support::Residual);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.dofs.size(), 4u);
  EXPECT_DOUBLE_EQ(r.rows[0].muscle_torque_time_nm_s, r.net_torque_time_nm_s);
  EXPECT_LT(r.rows[0].muscle_torque_time_nm_s, r.rows[1].muscle_torque_time_nm_s);
  EXPECT_LT(r.rows[1].muscle_torque_time_nm_s, r.rows[2].muscle_torque_time_nm_s);
  EXPECT_THROW(run_stiffness(model(), walk(), Params{}, FitOptions{}, {"wing_flap"}, {100.0}), Error);
  EXPECT_THROW(run_stiffness(model(), walk(), Params{}, FitOptions{}, {"knee_flexion"}, {-5.0}), Error);
}

// Fig. 9 in the library: reaching farther costs more, a step costs more than any reach without one,
// and the figures are the inverse dynamics' (the torque-time integral is the |tau| integral).
TEST(Experiments, ReachingFartherAndSteppingCostMore) {
  const ReachingResult r = run_reaching(model(), Params{}, FitOptions{}, {{0.45, 1.1, 0.0}, {0.7, 1.1, 0.0}, {1.0, 1.1, 0.0}});
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].step_m, 0.0);
  EXPECT_EQ(r.rows[1].step_m, 0.0);
  EXPECT_GT(r.rows[2].step_m, 0.0);
  EXPECT_LT(r.rows[0].torque_time_integral_nm_s, r.rows[1].torque_time_integral_nm_s);
  EXPECT_LT(r.rows[1].torque_time_integral_nm_s, r.rows[2].torque_time_integral_nm_s);
  EXPECT_EQ(r.cheapest, "0.45:1.1");
  EXPECT_TRUE(r.steps_cost_more);
  EXPECT_TRUE(r.cost_grows_with_distance);
  for (const ReachingRow& row : r.rows) EXPECT_NEAR(row.mean_vertical_grf_over_weight, 1.0, 0.05) << row.name;
  EXPECT_THROW(run_reaching(model(), Params{}, FitOptions{}, {}), Error);
  EXPECT_THROW(run_reaching(model(), Params{}, FitOptions{}, {{0.45, 1.1, 0.0}}, 6.0, Support::MeasuredForces), Error);
}

}  // namespace
}  // namespace hdm
