// The folded marker links (sim/marker_tethers.h) solve the same equations as the paper's ball joints:
// the fits agree angle for angle, on the synthetic walk against its truth and on a real walk with its
// gaps, and the folded form takes the 3 rows per marker out of the step.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "hdm/fit/pose_fitter.h"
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

void report(const char* what, const BodyModel& model, const Pair& p) {
  const Agreement g = agreement(model, p.folded, p.rows);
  std::printf("%s: folded vs ball-joint links: angles %.2e rad RMS, worst %.2e rad (%s, frame %d); marker RMS %.4f vs %.4f mm; "
              "settle %d vs %d steps; %.0f vs %.0f frames/s\n",
              what, g.rms_rad, g.worst_rad, g.worst_dof.c_str(), g.worst_frame, p.folded.marker_rms_m * 1e3, p.rows.marker_rms_m * 1e3,
              p.folded.settle_steps, p.rows.settle_steps, p.folded.fps, p.rows.fps);
}

TEST(MarkerFolding, TheSyntheticWalkFitsAsWithBallJoints) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  const Pair p = fit_both(model, walk.markers);
  report("synthetic walk", model, p);
  const Agreement g = agreement(model, p.folded, p.rows);
  EXPECT_LT(g.rms_rad, 1e-4);
  EXPECT_LT(g.worst_rad, 2e-3) << g.worst_dof << " frame " << g.worst_frame;
  EXPECT_NEAR(p.folded.marker_rms_m, p.rows.marker_rms_m, 2e-5);
  EXPECT_TRUE(p.folded.settled);
}

TEST(MarkerFolding, TheCmuWalkFitsAsWithBallJoints) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const BodyModel model = BodyModel::compile(default_model_spec());
  const Pair p = fit_both(model, trial.markers);
  report("CMU 02_01", model, p);
  const Agreement g = agreement(model, p.folded, p.rows);
  EXPECT_LT(g.rms_rad, 1e-3);
  EXPECT_LT(g.worst_rad, 2e-2) << g.worst_dof << " frame " << g.worst_frame;
  EXPECT_NEAR(p.folded.marker_rms_m, p.rows.marker_rms_m, 5e-5);
}

}  // namespace
}  // namespace hdm
