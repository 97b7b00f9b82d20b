// Gait analysis: resampling to the gait cycle against curves known in closed form, and the
// spatiotemporal parameters of synthetic walks and runs against the truth their plans and poses give
// (speed from the true pelvis, cadence from the plan's stride time or step frequency), through the
// whole analysis (markers, pose fitting, inverse dynamics, events found from the motion).
#include "hdm/gait/gait_analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/pipeline/synthesis.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

TEST(GaitStat, MeanAndSampleSdOfTheFiniteValues) {
  const GaitStat s = gait_stat({1.0, 2.0, 3.0, std::nan(""), 6.0});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.sd, std::sqrt((4.0 + 1.0 + 0.0 + 9.0) / 3.0), 1e-12);
  const GaitStat one = gait_stat({2.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_EQ(gait_stat({}).n, 0);
  EXPECT_TRUE(std::isnan(gait_stat({}).mean));
}

// A signal periodic in each stride: resampling recovers the same curve from strides of different
// durations, and a gap in one stride leaves n = 1 there.
TEST(GaitCycleCurve, ResamplesStridesOfDifferentDurations) {
  std::vector<double> t, v;
  const std::vector<Stride> strides{{"left", 0.0, 1.0, 0, 100}, {"left", 1.0, 2.2, 100, 220}, {"right", 0.5, 1.6, 50, 160}};
  // phase of the left strides: 0..1 over [0, 1] and [1, 2.2]
  for (int k = 0; k <= 220; ++k) {
    const double time = k * 0.01;
    const double phase = time < 1.0 ? time : (time - 1.0) / 1.2;
    t.push_back(time);
    v.push_back(std::sin(2 * std::numbers::pi * phase));
  }
  v[160] = std::nan("");  // inside the second stride at (1.6 - 1.0) / 1.2 = 50%
  const GaitCurve c = gait_cycle_curve("x", "left", "u", t, v, strides);
  ASSERT_EQ(c.strides.size(), 2u);
  ASSERT_EQ(c.mean.size(), static_cast<std::size_t>(kGaitCyclePoints));
  for (int p = 0; p < kGaitCyclePoints; ++p) {
    const auto i = static_cast<std::size_t>(p);
    if (p == 50) {
      EXPECT_EQ(c.n[i], 1);
      continue;
    }
    EXPECT_EQ(c.n[i], 2) << p;
    EXPECT_NEAR(c.mean[i], std::sin(2 * std::numbers::pi * p / 100.0), 2e-3) << p;
    EXPECT_LT(c.sd[i], 3e-3) << p;
  }
  EXPECT_THROW(gait_cycle_curve("x", "left", "u", t, {1.0}, strides), Error);
}

struct Truth {
  double speed_m_s, cadence_steps_per_min, step_length_m;
};

// The pelvis's mean horizontal speed over whole strides of the true poses.
double true_speed(const PoseTrack& truth, double stride_s) {
  const int per_stride = static_cast<int>(std::lround(stride_s * truth.rate_hz));
  const int strides = (truth.frames() - 1) / per_stride;
  const Vec3 a = truth.poses.front().root_position_W, b = truth.poses[static_cast<std::size_t>(strides * per_stride)].root_position_W;
  return Vec3(b.x() - a.x(), b.y() - a.y(), 0.0).norm() / (strides * per_stride / truth.rate_hz);
}

AnalysisResult analyze_synthetic(const SynthesisResult& s) {
  AnalysisOptions o;
  o.calibrate = false;  // the model that made the markers
  return analyze_trial(default_model_spec(), s.trial, nullptr, Params{}, o);
}

void expect_within(const GaitStat& got, double truth, double fraction, const char* what) {
  ASSERT_GT(got.n, 0) << what;
  std::printf("  %-22s %8.4f (sd %.4f, n %d), truth %8.4f: %+.2f%%\n", what, got.mean, got.sd, got.n, truth,
              100.0 * (got.mean - truth) / truth);
  EXPECT_NEAR(got.mean, truth, fraction * std::abs(truth)) << what;
}

// The built-in walk: 1.1 s strides (109.1 steps/min), the speed its placed poses travel at.
TEST(GaitAnalysis, SyntheticWalkRecoversSpeedCadenceAndStepLength) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  SynthesisOptions so;
  so.motion = "walk";
  so.walk.strides = 4;
  const SynthesisResult s = synthesize(model, so);
  const double speed = true_speed(s.truth, so.walk.stride_time_s);
  const Truth truth{speed, 120.0 / so.walk.stride_time_s, speed * so.walk.stride_time_s / 2.0};
  const AnalysisResult r = analyze_synthetic(s);
  const GaitAnalysis& g = r.gait;
  ASSERT_GE(g.strides.size(), 4u) << g.note;
  std::printf("synthetic walk, %zu strides:\n", g.strides.size());
  for (const char* side : {"left", "right", "both"}) {
    const Spatiotemporal& st = g.side(side);
    std::printf(" %s\n", side);
    expect_within(st.speed_m_s, truth.speed_m_s, 0.02, "speed (m/s)");
    expect_within(st.cadence_steps_per_min, truth.cadence_steps_per_min, 0.02, "cadence (steps/min)");
    expect_within(st.step_length_m, truth.step_length_m, 0.02, "step length (m)");
    expect_within(st.stride_length_m, 2.0 * truth.step_length_m, 0.02, "stride length (m)");
    std::printf("  stance %.1f%%, double support %.1f%%, step width %.3f m, foot progression %.1f deg\n", st.stance_percent.mean,
                st.double_support_percent.mean, st.step_width_m.mean, st.foot_progression_deg.mean);
    // A walk: stance over half the stride, two double supports.
    EXPECT_GT(st.stance_percent.mean, 50.0);
    EXPECT_LT(st.stance_percent.mean, 75.0);
    EXPECT_GT(st.double_support_percent.mean, 0.0);
  }
  // The walk plan is symmetric: the two sides' step lengths and curves agree.
  EXPECT_NEAR(g.left.step_length_m.mean, g.right.step_length_m.mean, 0.02 * truth.step_length_m);
  const GaitCurve* knee_l = g.find("knee_flexion_angle", "left");
  const GaitCurve* knee_r = g.find("knee_flexion_angle", "right");
  ASSERT_NE(knee_l, nullptr);
  ASSERT_NE(knee_r, nullptr);
  double se = 0.0;
  for (int p = 0; p < kGaitCyclePoints; ++p) se += std::pow(knee_l->mean[p] - knee_r->mean[p], 2);
  EXPECT_LT(std::sqrt(se / kGaitCyclePoints), 3.0);  // deg
  // Every kind of curve is there, per kg where it should be.
  for (const char* q : {"hip_flexion_angle", "pelvis_tilt_angle", "pelvis_rotation_angle", "lumbar_flexion_angle", "knee_flexion_moment",
                        "ankle_dorsiflexion_power", "ankle_joint_power", "grf_vertical", "grf_anterior", "grf_medial"})
    for (const char* side : {"left", "right"}) EXPECT_NE(g.find(q, side), nullptr) << q << " " << side;
  EXPECT_EQ(g.find("knee_flexion_moment", "left")->unit, "N m/kg");
  // The vertical ground force over a stride averages to body weight: 100% BW over the cycle.
  for (const char* side : {"left", "right"}) {
    const GaitCurve* l = g.find("grf_vertical", "left");
    const GaitCurve* rr = g.find("grf_vertical", "right");
    double sum = 0.0;
    for (int p = 0; p + 1 < kGaitCyclePoints; ++p) sum += l->mean[p] + rr->mean[(p + 50) % 100];
    (void)side;
    EXPECT_NEAR(sum / (kGaitCyclePoints - 1), 100.0, 8.0);
  }
}

// The built-in run: 3.5 m/s at 2.9 steps/s (174 steps/min).
TEST(GaitAnalysis, SyntheticRunRecoversSpeedCadenceAndStepLength) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  SynthesisOptions so;
  so.motion = "run";
  so.walk.strides = 4;
  const SynthesisResult s = synthesize(model, so);
  ASSERT_TRUE(s.run.has_value());
  const double stride_s = 2.0 / so.run.step_frequency_hz;
  const double speed = true_speed(s.truth, stride_s);
  const AnalysisResult r = analyze_synthetic(s);
  const GaitAnalysis& g = r.gait;
  ASSERT_GE(g.strides.size(), 3u) << g.note;
  std::printf("synthetic run (plan %.2f m/s, poses %.3f m/s), %zu strides:\n", so.run.speed_m_s, speed, g.strides.size());
  const Spatiotemporal& st = g.both;
  expect_within(st.speed_m_s, speed, 0.02, "speed (m/s)");
  expect_within(st.speed_m_s, so.run.speed_m_s, 0.02, "speed vs plan (m/s)");
  expect_within(st.cadence_steps_per_min, 60.0 * so.run.step_frequency_hz, 0.02, "cadence (steps/min)");
  expect_within(st.step_length_m, speed / so.run.step_frequency_hz, 0.02, "step length (m)");
  // Not guarded: the stance is not recovered in running. The kinematic foot off (Zeni's toes farthest
  // behind the pelvis) comes in flight, 0.11 s after the planned toe-off, because the hip goes on
  // extending (stance 50.8% against the plan's 35%, and so 1.4% double support where there is none).
  // Moving each off back to the sole's lift broke the walking offs instead (12.8 frames early on
  // the built-in walk), so it was not kept.
  std::printf("  stance %.1f%% (plan %.1f%%), double support %.1f%% (none planned)\n", st.stance_percent.mean,
              100.0 * so.run.duty_factor, st.double_support_percent.mean);
}

TEST(GaitAnalysis, NoStridesSaysWhy) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  SynthesisOptions so;
  so.motion = "static";
  const SynthesisResult s = synthesize(model, so);
  GaitInput in;
  in.model = &model;
  in.track = &s.truth;
  const GaitAnalysis g = analyze_gait(in);
  EXPECT_TRUE(g.strides.empty());
  EXPECT_THAT(g.note, HasSubstr("no complete stride"));
  EXPECT_EQ(g.both.speed_m_s.n, 0);
  const nlohmann::json j = gait_summary_json(g);
  EXPECT_TRUE(j["spatiotemporal"]["both"]["speed_m_s"]["mean"].is_null());
  in.strides = {{"left", -5.0, 1.0, 0, 10}};
  EXPECT_THAT([&] { analyze_gait(in); }, testing::ThrowsMessage<Error>(HasSubstr("outside the poses")));
  in.track = nullptr;
  EXPECT_THROW(analyze_gait(in), Error);
}

// gait_cycle.csv: the long format, one row per curve and point, blank for NaN.
TEST(GaitAnalysis, GaitCycleCsvIsLongFormat) {
  GaitAnalysis g;
  GaitCurve c{"knee_flexion_angle", "left", "deg", std::vector<double>(kGaitCyclePoints, 1.5), std::vector<double>(kGaitCyclePoints, std::nan("")),
              std::vector<int>(kGaitCyclePoints, 1), {}};
  g.curves.push_back(c);
  const std::string dir = test::temp_dir("gait_csv");
  write_gait_cycle_csv(dir + "/gait_cycle.csv", g);
  std::ifstream f(dir + "/gait_cycle.csv");
  std::string header, first;
  std::getline(f, header);
  std::getline(f, first);
  EXPECT_EQ(header, "quantity,side,percent,mean,sd,n,unit");
  EXPECT_EQ(first, "knee_flexion_angle,left,0,1.5,,1,deg");
  int rows = 1;
  for (std::string line; std::getline(f, line);) ++rows;
  EXPECT_EQ(rows, kGaitCyclePoints);
}

}  // namespace
}  // namespace hdm
