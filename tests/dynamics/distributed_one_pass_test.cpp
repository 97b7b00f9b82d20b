// The distributed support's one pass (the feet's loads added to the held pass's frame, the default)
// gives the frames of stepping the world a second time with the loads applied, field by field, on a
// real walk.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/pose_lowpass.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

double worst_vec(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double w = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) w = std::max(w, (a[i] - b[i]).norm());
  return w;
}

TEST(DistributedOnePass, GivesTheFramesOfTheSecondPass) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  ModelSpec spec = default_model_spec();
  spec.subject.mass_kg = 70.0;
  const BodyModel model = BodyModel::compile(spec);
  const Params params;
  const FitResult fit = fit_poses(model, trial.markers, params, FitOptions{});
  const PoseTrack track = lowpass_poses(fit.track, 6.0);
  IdOptions one;
  IdOptions two;
  two.distributed_second_pass = true;
  InverseDynamicsSolver a(model, params, one), b(model, params, two);
  a.start(track.poses[0], track.poses[1], track.rate_hz);
  b.start(track.poses[0], track.poses[1], track.rate_hz);
  double tau = 0.0, force = 0.0, torque = 0.0, actuated = 0.0, seg_f = 0.0, seg_t = 0.0, res_f = 0.0, res_t = 0.0, achieved = 0.0;
  double tau_ss = 0.0, tau_ref_ss = 0.0, res_ss = 0.0;
  double tau_peak = 0.0, check_a = 0.0, check_b = 0.0, root = 0.0;
  const int steps = track.frames() - 1;
  for (int k = 0; k < steps; ++k) {
    IdStepInput in;
    in.next = &track.poses[static_cast<std::size_t>(k + 1)];
    const IdFrame& fa = a.step(in);
    const IdFrame& fb = b.step(in);
    tau = std::max(tau, (fa.tau_nm - fb.tau_nm).cwiseAbs().maxCoeff());
    tau_peak = std::max(tau_peak, fb.tau_nm.cwiseAbs().maxCoeff());
    tau_ss += (fa.tau_nm - fb.tau_nm).squaredNorm();
    tau_ref_ss += fb.tau_nm.squaredNorm();
    res_ss += (fa.residual_force_W - fb.residual_force_W).squaredNorm();
    force = std::max(force, worst_vec(fa.joint_force_W, fb.joint_force_W));
    torque = std::max(torque, worst_vec(fa.joint_torque_W, fb.joint_torque_W));
    actuated = std::max(actuated, worst_vec(fa.actuated_torque_P, fb.actuated_torque_P));
    seg_f = std::max(seg_f, worst_vec(fa.segment_force_W, fb.segment_force_W));
    seg_t = std::max(seg_t, worst_vec(fa.segment_torque_W, fb.segment_torque_W));
    res_f = std::max(res_f, (fa.residual_force_W - fb.residual_force_W).norm());
    res_t = std::max(res_t, (fa.residual_torque_W - fb.residual_torque_W).norm());
    achieved = std::max(achieved, (fa.achieved.q - fb.achieved.q).cwiseAbs().maxCoeff());
    if (fa.checked) check_a = std::max(check_a, fa.check_rad);
    if (fb.checked) check_b = std::max(check_b, fb.check_rad);
    root = std::max(root, (fa.achieved.root_position_W - fb.achieved.root_position_W).norm());
  }
  const double n = static_cast<double>(steps) * model.dof_count();
  const double tau_rms = std::sqrt(tau_ss / n), tau_ref_rms = std::sqrt(tau_ref_ss / n), res_rms = std::sqrt(res_ss / steps);
  std::printf("one pass vs two, %d steps: torques %.3g N m RMS apart (%.3f%% of their RMS), largest %.3g N m (peak %.0f); joint force "
              "%.3g N, joint torque %.3g N m, actuated %.3g N m, ground on segments %.3g N / %.3g N m, residual %.3g N RMS (largest %.3g N, "
              "%.3g N m), achieved angles %.3g rad, pelvis %.3g m; step checks: one pass %.3g rad, two passes %.3g rad\n",
              steps, tau_rms, 100.0 * tau_rms / tau_ref_rms, tau, tau_peak, force, torque, actuated, seg_f, seg_t, res_rms, res_f, res_t,
              achieved, root, check_a, check_b);
  // The one pass holds the held pass's motion; the second pass lets the soft residual (residual.cfm)
  // move the pelvis under the feet's loads by up to a tenth of a millimetre, which is where the two
  // differ (most at the first step, where the second pass starts with the residual unloaded).
  EXPECT_LT(check_a, 1e-6);  // the one-pass frames move the body as the held pass did
  EXPECT_LT(tau_rms, 0.01 * tau_ref_rms);
  EXPECT_LT(tau, 2.0);
  EXPECT_LT(seg_f, 1e-6);
  EXPECT_LT(seg_t, 0.01);
  EXPECT_LT(res_rms, 5.0);
  EXPECT_LT(achieved, 1e-6);
}

}  // namespace
}  // namespace hdm
