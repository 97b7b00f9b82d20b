// The folded marker links (sim/marker_tethers.h) solve the same equations as the paper's ball joints:
// the fits agree angle for angle, on the synthetic walk against its truth and on a real walk with its
// gaps, and the folded form takes the 3 rows per marker out of the step.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hdm/calibrate/calibrate.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/pose_lowpass.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/model/model_file.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

struct Agreement {
  double worst_rad = 0.0;  // largest difference of any DOF in any frame
  double rms_rad = 0.0;    // over all DOF and frames
  std::string worst_dof;
  int worst_frame = 0;
};

Agreement agreement(const BodyModel& model, const FitResult& a, const FitResult& b) {
  Agreement g;
  double ss = 0.0;
  long n = 0;
  for (int f = 0; f < a.frames(); ++f)
    for (int i = 0; i < model.dof_count(); ++i) {
      const double d = std::abs(a.track.poses[static_cast<std::size_t>(f)].q[i] - b.track.poses[static_cast<std::size_t>(f)].q[i]);
      ss += d * d;
      ++n;
      if (d > g.worst_rad) {
        g.worst_rad = d;
        g.worst_dof = model.dofs()[static_cast<std::size_t>(i)].name;
        g.worst_frame = f;
      }
    }
  g.rms_rad = std::sqrt(ss / static_cast<double>(n));
  return g;
}

struct Pair {
  FitResult folded, rows;
};

Pair fit_both(const BodyModel& model, const MarkerData& markers) {
  FitOptions folded;
  FitOptions rows;
  rows.fold_marker_links = false;
  return Pair{fit_poses(model, markers, Params{}, folded), fit_poses(model, markers, Params{}, rows)};
}

// Prints how far the two fits are apart and checks it: angles within rms_rad RMS and worst_rad at
// any DOF and frame, marker RMS within marker_m.
void expect_agree(const char* what, const BodyModel& model, const Pair& p, double rms_rad, double worst_rad, double marker_m) {
  const Agreement g = agreement(model, p.folded, p.rows);
  std::printf("%s: folded vs ball-joint links: angles %.2e rad RMS, worst %.2e rad (%s, frame %d); marker RMS %.4f vs %.4f mm; "
              "settle %d vs %d steps; %.0f vs %.0f frames/s\n",
              what, g.rms_rad, g.worst_rad, g.worst_dof.c_str(), g.worst_frame, p.folded.marker_rms_m * 1e3, p.rows.marker_rms_m * 1e3,
              p.folded.settle_steps, p.rows.settle_steps, p.folded.fps, p.rows.fps);
  EXPECT_LT(g.rms_rad, rms_rad);
  EXPECT_LT(g.worst_rad, worst_rad) << g.worst_dof << " frame " << g.worst_frame;
  EXPECT_NEAR(p.folded.marker_rms_m, p.rows.marker_rms_m, marker_m);
}

TEST(MarkerFolding, TheSyntheticWalkFitsAsWithBallJoints) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  const Pair p = fit_both(model, walk.markers);
  expect_agree("synthetic walk", model, p, 1e-4, 2e-3, 2e-5);
  EXPECT_TRUE(p.folded.settled);
}

// Gaps and jumps release a marker's link and tie it again: its segment's folded mass and origin are
// made again each time, and the fit still follows the ball-joint one.
TEST(MarkerFolding, GapsAndJumpsRefoldTheSegments) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  MarkerData& m = walk.markers;
  const Vec3 nan = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  // A heel marker gone for 30 frames, the right hand's markers for 10 (the segment has none left), and
  // a thigh marker that jumps 20 cm for 3 frames.
  auto column = [&](const char* name) { return *m.find(name); };
  for (int f = 40; f < 70; ++f) m.at(f, column("LHEE")) = nan;
  for (const char* name : {"RWRA", "RWRB", "RFIN"})
    if (m.find(name))
      for (int f = 100; f < 110; ++f) m.at(f, column(name)) = nan;
  for (int f = 150; f < 153; ++f) m.at(f, column("RTHI")) += Vec3(0.2, 0.0, 0.0);
  const Pair p = fit_both(model, m);
  expect_agree("synthetic walk with gaps and a jump", model, p, 1e-4, 5e-3, 2e-5);
  EXPECT_GT(p.folded.frames_flagged, 40);
  EXPECT_EQ(p.folded.frames_flagged, p.rows.frames_flagged);
}

TEST(MarkerFolding, TheCmuWalkFitsAsWithBallJoints) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const BodyModel model = BodyModel::compile(default_model_spec());
  const Pair p = fit_both(model, trial.markers);
  expect_agree("CMU 02_01", model, p, 1e-3, 2e-2, 5e-5);
}

// Inverse dynamics (the default support) of both fits of a calibrated subject: the torques differ by
// at most `whole_body` of their RMS over all DOF, and no DOF carrying more than 5 N m RMS by more
// than `per_dof` of its own.
void expect_same_torques(const char* what, const BodyModel& model, const MarkerData& markers, double whole_body, double per_dof) {
  const Pair p = fit_both(model, markers);
  const Params params;
  const IdResult a = inverse_dynamics(model, params, lowpass_poses(p.folded.track, 6.0), IdOptions{});
  const IdResult b = inverse_dynamics(model, params, lowpass_poses(p.rows.track, 6.0), IdOptions{});
  ASSERT_EQ(a.tau_nm.rows(), b.tau_nm.rows());
  const Eigen::MatrixXd d = a.tau_nm - b.tau_nm;
  const double whole = d.norm() / b.tau_nm.norm();
  double worst = 0.0;
  std::string worst_dof;
  for (int i = 0; i < model.dof_count(); ++i) {
    const double rms = b.tau_nm.col(i).norm() / std::sqrt(static_cast<double>(b.tau_nm.rows()));
    if (rms < 5.0) continue;
    const double rel = d.col(i).norm() / b.tau_nm.col(i).norm();
    if (rel > worst) {
      worst = rel;
      worst_dof = model.dofs()[static_cast<std::size_t>(i)].name;
    }
  }
  std::printf("%s: torques of the folded fit vs the ball-joint fit: %.3f%% of their RMS over the whole body, worst DOF %s %.3f%%; "
              "lost track %d vs %d\n",
              what, 100.0 * whole, worst_dof.c_str(), 100.0 * worst, a.lost_track_frame, b.lost_track_frame);
  EXPECT_LT(whole, whole_body);
  EXPECT_LT(worst, per_dof) << worst_dof;
  EXPECT_EQ(a.lost_track_frame, b.lost_track_frame);
}

// The performance issue's target: the same downstream torques within 2%.
TEST(MarkerFolding, CmuAndSubject01TorquesAreThoseOfTheBallJointFit) {
  HDM_SHARED_FILE_OR_SKIP(cmu_path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const std::string dir = "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/";
  HDM_SHARED_FILE_OR_SKIP(walk, dir + "subject01_walk1.trc");
  HDM_SHARED_FILE_OR_SKIP(still, dir + "subject01_static.trc");
  const Params params;
  {
    const Trial trial = read_trial(cmu_path);
    CalibrationOptions co;
    co.mass_kg = 70.0;
    const BodyModel model = BodyModel::compile(calibrate_subject(default_model_spec(), trial.markers, nullptr, params, co).spec);
    expect_same_torques("CMU 02_01", model, trial.markers, 0.02, 0.05);
  }
  {
    const Trial motion = read_trial(walk), standing = read_trial(still);
    ModelSpec spec = default_model_spec();
    spec.markers = load_markerset("opensim-gait2354").markers;
    CalibrationOptions co;
    co.mass_kg = 72.6;
    const BodyModel model = BodyModel::compile(calibrate_subject(spec, motion.markers, &standing.markers, params, co).spec);
    expect_same_torques("subject01", model, motion.markers, 0.02, 0.05);
  }
}

}  // namespace
}  // namespace hdm
