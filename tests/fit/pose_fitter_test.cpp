#include "hdm/fit/pose_fitter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/allocation_counter.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

const SyntheticTrial& walk() {
  static const SyntheticTrial t = synthesize_walk(model(), WalkOptions{});
  return t;
}

struct AngleErrors {
  double mean_abs = 0.0;
  double worst_dof_rms = 0.0;
  std::string worst_dof;
};

AngleErrors angle_errors(const FitResult& r, const std::vector<Pose>& truth) {
  AngleErrors e;
  std::vector<double> ss(static_cast<std::size_t>(model().dof_count()), 0.0);
  long n = 0;
  for (int f = 0; f < r.frames(); ++f) {
    for (int i = 0; i < model().dof_count(); ++i) {
      const double d = r.track.poses[static_cast<std::size_t>(f)].q[i] - truth[static_cast<std::size_t>(f)].q[i];
      e.mean_abs += std::abs(d);
      ss[static_cast<std::size_t>(i)] += d * d;
      ++n;
    }
  }
  e.mean_abs /= static_cast<double>(n);
  for (int i = 0; i < model().dof_count(); ++i) {
    const double rms = std::sqrt(ss[static_cast<std::size_t>(i)] / r.frames());
    if (rms > e.worst_dof_rms) {
      e.worst_dof_rms = rms;
      e.worst_dof = model().dofs()[static_cast<std::size_t>(i)].name;
    }
  }
  return e;
}

// The acceptance test: markers from the synthetic walk, fitted back with the same model.
void expect_recovers_walk(const FitOptions& o, const char* label) {
  const FitResult r = fit_poses(model(), walk().markers, Params{}, o);
  ASSERT_EQ(r.frames(), walk().markers.frames());
  const AngleErrors e = angle_errors(r, walk().truth.poses);
  std::printf(
      "%s: mean |angle error| %.5f rad, worst DOF %s %.4f rad RMS, marker RMS %.3f mm (max %.3f mm), settle %d steps, %.0f frames/s\n",
      label, e.mean_abs, e.worst_dof.c_str(), e.worst_dof_rms, r.marker_rms_m * 1e3, r.marker_max_m * 1e3, r.settle_steps, r.fps);
  EXPECT_LE(e.mean_abs, 0.01);
  EXPECT_LE(e.worst_dof_rms, 0.05) << e.worst_dof;
  EXPECT_LE(r.marker_rms_m, 0.002);
  EXPECT_TRUE(r.settled);
  EXPECT_EQ(r.frames_flagged, 0);
}

FitOptions quick_options() {
  FitOptions o;
  o.solver_iterations = 50;  // --solver quick
  return o;
}

TEST(PoseFitter, RecoversTheSyntheticWalkQuickSolver) {
  expect_recovers_walk(quick_options(), "quick (QuickStep, 50)");
}

TEST(PoseFitter, QuickSolverIsDeterministic) {
  const MarkerData m = walk().markers;
  const FitResult a = fit_poses(model(), m, Params{}, quick_options());
  const FitResult b = fit_poses(model(), m, Params{}, quick_options());
  double worst = 0.0;
  for (int f = 0; f < a.frames(); ++f)
    worst = std::max(worst,
                     (a.track.poses[static_cast<std::size_t>(f)].q - b.track.poses[static_cast<std::size_t>(f)].q).cwiseAbs().maxCoeff());
  EXPECT_EQ(worst, 0.0);
}

TEST(PoseFitter, RecoversTheSyntheticWalkShippedConfiguration) {
  EXPECT_EQ(kinematics_fit_options().solver_iterations, 0);  // hdm ik fits as every other stage does
  expect_recovers_walk(kinematics_fit_options(), "shipped (dense)");
}

class OccludedMarker : public ::testing::TestWithParam<int> {};

TEST_P(OccludedMarker, IsReleasedAndReported) {
  FitOptions o;
  o.solver_iterations = GetParam();  // the shipped dense solver and the quick one
  const FitResult full = fit_poses(model(), walk().markers, Params{}, o);
  MarkerData occluded = walk().markers;
  const int lkne = *occluded.find("LKNE");
  for (int f = 100; f < 130; ++f) occluded.at(f, lkne) = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const FitResult r = fit_poses(model(), occluded, Params{}, o);
  double worst = 0.0;
  for (int f = 0; f < r.frames(); ++f)
    for (int i = 0; i < r.markers(); ++i) {
      if (r.marker_names[static_cast<std::size_t>(i)] == "LKNE") continue;
      const auto k = static_cast<std::size_t>(f) * static_cast<std::size_t>(r.markers()) + static_cast<std::size_t>(i);
      worst = std::max(worst, (r.model_markers_W[k] - full.model_markers_W[k]).norm());
    }
  EXPECT_LT(worst, 0.005);
  const int col = static_cast<int>(std::find(r.marker_names.begin(), r.marker_names.end(), "LKNE") - r.marker_names.begin());
  EXPECT_TRUE(std::isnan(r.marker_distance_m(110, col)));
  EXPECT_EQ(r.frames_flagged, 30);
  bool reported = false;
  for (const auto& d : r.diagnostics.items()) reported |= d.code == "marker_gap" && d.subject == "LKNE" && d.frame == 100;
  EXPECT_TRUE(reported);
  std::printf("occlusion (%s): other markers within %.2f mm of the unoccluded fit\n", GetParam() ? "quick" : "dense", worst * 1e3);
}

INSTANTIATE_TEST_SUITE_P(PoseFitter, OccludedMarker, ::testing::Values(0, quick_options().solver_iterations));

TEST(PoseFitter, JumpingMarkerIsFlaggedAndReleased) {
  MarkerData jumpy = walk().markers;
  const int c7 = *jumpy.find("C7");
  jumpy.at(200, c7) += Vec3(0.3, 0, 0);  // one wild frame
  const FitResult r = fit_poses(model(), jumpy, Params{}, FitOptions{});
  EXPECT_TRUE(r.track.flags[200] & kFrameMarkerJump);
  EXPECT_TRUE(r.track.flags[201] & kFrameMarkerJump);  // and back
  const int col = static_cast<int>(std::find(r.marker_names.begin(), r.marker_names.end(), "C7") - r.marker_names.begin());
  EXPECT_TRUE(std::isnan(r.marker_distance_m(200, col)));
  EXPECT_LT(r.marker_max_m, 0.01);  // the fit never followed the wild point
}

TEST(PoseFitter, SegmentWithoutMarkersIsFlagged) {
  MarkerData md = walk().markers;
  for (const char* name : {"LMT5", "LTOE"})
    for (int f = 50; f < 60; ++f) md.at(f, *md.find(name)) = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const FitResult r = fit_poses(model(), md, Params{}, FitOptions{});
  for (int f = 50; f < 60; ++f) EXPECT_TRUE(r.track.flags[static_cast<std::size_t>(f)] & kFrameSegmentUnmarked);
  EXPECT_FALSE(r.track.flags[49] & kFrameSegmentUnmarked);
  bool reported = false;
  for (const auto& d : r.diagnostics.items()) reported |= d.code == "segment_unmarked" && d.subject == "toes_l";
  EXPECT_TRUE(reported);
  FitOptions strict;
  strict.strict = true;
  EXPECT_THROW((void)fit_poses(model(), md, Params{}, strict), Error);
}

TEST(PoseFitter, ReducedMarkerSetStillWalks) {
  FitOptions o;
  o.markers = {"head,hands,feet"};
  const FitResult r = fit_poses(model(), walk().markers, Params{}, o);
  EXPECT_EQ(r.markers(), 18);
  const AngleErrors e = angle_errors(r, walk().truth.poses);
  double pelvis = 0.0, knee = 0.0;
  const int kr = *model().find_dof("knee_flexion_r");
  for (int f = 0; f < r.frames(); ++f) {
    pelvis = std::max(pelvis, (r.track.poses[static_cast<std::size_t>(f)].root_position_W -
                               walk().truth.poses[static_cast<std::size_t>(f)].root_position_W)
                                  .norm());
    knee =
        std::max(knee, std::abs(r.track.poses[static_cast<std::size_t>(f)].q[kr] - walk().truth.poses[static_cast<std::size_t>(f)].q[kr]));
  }
  std::printf("head, hands, feet: mean |angle error| %.4f rad, worst %s %.3f rad RMS; pelvis within %.1f mm, knee within %.3f rad\n",
              e.mean_abs, e.worst_dof.c_str(), e.worst_dof_rms, pelvis * 1e3, knee);
  // The selected markers are followed; how close the rest of the pose stays is what the reduced-marker
  // experiment measures (the unmarked trunk sways between head and feet here). The marker RMS is that
  // of the forward kinematics of the angles written, so it includes the soft joints' separations along
  // the ten joints from the pelvis to a hand (6.2 mm; the ODE bodies themselves were within 5 mm).
  EXPECT_LT(r.marker_rms_m, 0.0075);
  EXPECT_LT(pelvis, 0.5);
}

TEST(PoseFitter, UnusableInputIsAClearError) {
  MarkerData md = walk().markers;
  md.rate_hz = 0;
  EXPECT_THAT([&] { (void)fit_poses(model(), md, Params{}, FitOptions{}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("frame rate")));
  md = walk().markers;
  for (auto& l : md.labels) l = "X" + l;
  EXPECT_THAT([&] { (void)fit_poses(model(), md, Params{}, FitOptions{}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("none of the model's markers is in the trial")));
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

bool same_pose(const Pose& a, const Pose& b) {
  return (a.q.array() == b.q.array()).all() && (a.root_position_W.array() == b.root_position_W.array()).all() &&
         (a.root_orientation_W.coeffs().array() == b.root_orientation_W.coeffs().array()).all();
}

// Frame by frame through the public solver, fed as a stream would feed it (its own column order, one
// frame at a time), the fit is the whole-trial call's bit for bit, released markers included, and a
// step allocates nothing.
TEST(PoseFitter, SteppingFrameByFrameIsTheWholeTrialBitForBitAndDoesNotAllocate) {
  MarkerData md = walk().markers;
  const int c7 = *md.find("C7");
  for (int f = 100; f < 110; ++f) md.at(f, c7) = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  md.at(200, *md.find("LFWT")) += Vec3(0.4, 0, 0);  // a jump
  const FitResult whole = fit_poses(model(), md, Params{}, FitOptions{});

  std::vector<int> order(static_cast<std::size_t>(md.markers()));
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = static_cast<int>(order.size() - 1 - j);
  std::vector<std::string> labels;
  for (int j : order) labels.push_back(md.labels[static_cast<std::size_t>(j)]);
  PoseFitter fitter(model(), Params{}, FitOptions{}, labels, md.rate_hz);
  ASSERT_EQ(fitter.marker_names(), whole.marker_names);
  std::vector<Vec3> frame(labels.size());
  auto fill = [&](int f) {
    for (std::size_t j = 0; j < order.size(); ++j) frame[j] = md.at(f, order[j]);
  };
  fill(0);
  EXPECT_TRUE(same_pose(fitter.start(frame).pose, whole.track.poses[0]));
  long allocations = 0;
  int differing = 0, distances_differing = 0;
  for (int f = 1; f < md.frames(); ++f) {
    fill(f);
    const FitFrame* out = nullptr;
    if (f <= 10) {  // the first steps may still grow the solver's memory
      out = &fitter.step(frame);
    } else {
      test::AllocationCounter counter;
      out = &fitter.step(frame);
      allocations += counter.count();
    }
    differing += !same_pose(out->pose, whole.track.poses[static_cast<std::size_t>(f)]);
    EXPECT_EQ(out->flags, whole.track.flags[static_cast<std::size_t>(f)]) << f;
    for (int i = 0; i < whole.markers(); ++i) {
      const double a = out->distance_m[static_cast<std::size_t>(i)], b = whole.marker_distance_m(f, i);
      distances_differing += !(a == b || (std::isnan(a) && std::isnan(b)));
    }
  }
  std::printf("pose fitter stepped alone: %d frames differ, %d distances differ, %ld allocations in %d steps\n", differing,
              distances_differing, allocations, md.frames() - 11);
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(distances_differing, 0);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(to_json(fitter.diagnostics()), to_json(whole.diagnostics));
}

}  // namespace
}  // namespace hdm
