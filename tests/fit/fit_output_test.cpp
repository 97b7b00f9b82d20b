// What hdm ik writes is the pose it measured: on a real walk, every angle written lies inside the
// model's range, and the model markers and marker errors reported are where the forward kinematics of
// the written angles, read back from angles.mot, puts the markers (not the ODE bodies held by soft
// joints, which stand a little apart).
#include "hdm/fit/fit_output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

TEST(FitOutput, CmuWalkAnglesAreInRangeAndTheirForwardKinematicsAreTheReportedMarkers) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const BodyModel model = BodyModel::compile(default_model_spec());
  const FitResult fit = fit_poses(model, trial.markers, Params{}, kinematics_fit_options());
  const std::string dir = test::temp_dir("fit_output_fk");
  write_fit_outputs(dir, model, fit, path, fit_summary_json(model, fit, path));

  // Every angle of every frame, as written, inside its range (the .mot holds degrees to 9 digits).
  Diagnostics notes;
  const PoseTrack written = track_from_angle_table(model, read_sto(dir + "/angles.mot"), "angles.mot", notes);
  ASSERT_EQ(written.frames(), fit.frames());
  int outside = 0;
  for (const Pose& p : written.poses)
    for (int i = 0; i < model.dof_count(); ++i) {
      const Dof& d = model.dofs()[static_cast<std::size_t>(i)];
      const double tol = 1e-7 * std::max(1.0, std::abs(p.q[i]));  // the file's rounding
      if (p.q[i] < d.lo_rad - tol || p.q[i] > d.hi_rad + tol) ++outside;
    }
  EXPECT_EQ(outside, 0);

  // The reported model markers (model_markers.trc, and the distances behind the marker RMS) are those
  // of the forward kinematics of the written angles.
  const Trial reported = read_trial(dir + "/model_markers.trc");
  ASSERT_EQ(reported.markers.frames(), fit.frames());
  double worst = 0.0, worst_distance = 0.0;
  SegmentPoses sp;
  for (int f = 0; f < fit.frames(); ++f) {
    forward_kinematics(model, written.poses[static_cast<std::size_t>(f)], sp);
    const std::vector<Vec3> fk = marker_positions(model, sp);
    for (int i = 0; i < fit.markers(); ++i) {
      const Vec3& p = fk[static_cast<std::size_t>(fit.model_marker[static_cast<std::size_t>(i)])];
      const int col = *reported.markers.find(fit.marker_names[static_cast<std::size_t>(i)]);
      worst = std::max(worst, (p - reported.markers.at(f, col)).norm());
      const double d = fit.marker_distance_m(f, i);
      if (std::isnan(d)) continue;
      const Vec3& measured = trial.markers.at(f, fit.trial_marker[static_cast<std::size_t>(i)]);
      worst_distance = std::max(worst_distance, std::abs((p - measured).norm() - d));
    }
  }
  std::printf("CMU 02_01: %d frames, every angle in range; model markers from FK of angles.mot within %.4f mm of model_markers.trc, "
              "distances within %.4f mm; marker RMS %.2f mm\n",
              fit.frames(), worst * 1e3, worst_distance * 1e3, fit.marker_rms_m * 1e3);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(worst_distance, 1e-4);
}

// The pose fitter names every DOF that sits at a stop of its range in more than 10% of the frames, and
// no other.
TEST(FitOutput, ADofHeldAtItsStopIsAWarning) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const BodyModel model = BodyModel::compile(default_model_spec());
  const FitResult fit = fit_poses(model, trial.markers, Params{}, kinematics_fit_options());
  int warned = 0;
  for (const Diagnostic& d : fit.diagnostics.items())
    if (d.code == "dof_at_stop") {
      ++warned;
      const int i = *model.find_dof(d.subject);
      const Dof& dof = model.dofs()[static_cast<std::size_t>(i)];
      int at = 0;
      for (const Pose& p : fit.track.poses) at += p.q[i] <= dof.lo_rad + kDofAtStopTolRad || p.q[i] >= dof.hi_rad - kDofAtStopTolRad;
      EXPECT_GT(at, kDofAtStopWarnFraction * fit.frames()) << d.subject;
    }
  // And every DOF not warned about is at a stop in at most that fraction of the frames.
  for (int i = 0; i < model.dof_count(); ++i) {
    const Dof& dof = model.dofs()[static_cast<std::size_t>(i)];
    bool listed = false;
    for (const Diagnostic& d : fit.diagnostics.items()) listed |= d.code == "dof_at_stop" && d.subject == dof.name;
    if (listed) continue;
    int at = 0;
    for (const Pose& p : fit.track.poses) at += p.q[i] <= dof.lo_rad + kDofAtStopTolRad || p.q[i] >= dof.hi_rad - kDofAtStopTolRad;
    EXPECT_LE(at, kDofAtStopWarnFraction * fit.frames()) << dof.name;
  }
  std::printf("CMU 02_01 with the default model: %d DOF at a stop in more than %.0f%% of the frames\n", warned,
              100 * kDofAtStopWarnFraction);
}

}  // namespace
}  // namespace hdm
