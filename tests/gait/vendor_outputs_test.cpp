// A vendor's outputs beside ours: the mapping on a made-up trial whose Plug-in Gait points are our own
// curves in Plug-in Gait's units and signs (so it must agree exactly), and on the BTK Plug-in Gait walk
// against what Vicon computed from the same markers and plates.
#include "hdm/gait/vendor_outputs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis.h"
#include "support/test_support.h"

namespace hdm {
namespace {

TEST(VendorOutputs, PlugInGaitPointsMapOntoOurCurves) {
  const int frames = 300;
  const double rate = 100.0;
  PoseTrack track;
  track.rate_hz = rate;
  track.poses.resize(frames);
  track.first_frame = 20;  // the poses start at the trial's 21st stored frame
  std::vector<double> t, knee_deg, moment, power;
  for (int k = 0; k < frames; ++k) {
    t.push_back(track.time_s(k));
    knee_deg.push_back(30 + 30 * std::sin(2 * std::numbers::pi * t.back()));
    moment.push_back(0.5 * std::cos(2 * std::numbers::pi * t.back()));
    power.push_back(std::sin(4 * std::numbers::pi * t.back()));
  }
  GaitAnalysis ours;
  for (double start : {0.2, 1.2}) ours.strides.push_back({Stride{"left", start, start + 1.0, 0, 0}});
  std::vector<Stride> strides;
  for (const StrideParameters& s : ours.strides) strides.push_back(s.stride);
  ours.curves.push_back(gait_cycle_curve("knee_flexion_angle", "left", "deg", t, knee_deg, strides));
  ours.curves.push_back(gait_cycle_curve("knee_flexion_moment", "left", "N m/kg", t, moment, strides));
  ours.curves.push_back(gait_cycle_curve("knee_joint_power", "left", "W/kg", t, power, strides));

  Trial trial;
  DerivedPoints& dp = trial.derived_points;
  dp.labels = {"LKneeAngles", "LKneeMoment", "LKneePower", "RKneeAngles"};
  dp.kinds = {"angle", "moment", "power", "angle"};
  dp.units = {"rad", "N.m", "W", "rad"};
  const int stored = frames + 20;
  dp.values.assign(static_cast<std::size_t>(stored * dp.points()), Vec3::Constant(std::nan("")));
  for (int k = 0; k < frames; ++k) {
    const auto f = static_cast<std::size_t>(k + 20) * 4;
    dp.values[f + 0] = Vec3(knee_deg[k] * std::numbers::pi / 180, 0.1, 0.2);  // X flexion, in rad after reading
    dp.values[f + 1] = Vec3(-moment[k], 9.0, 9.0);                             // X extensor positive
    dp.values[f + 2] = Vec3(0.0, 0.0, power[k]);                               // Z the total power
  }
  const auto c = compare_with_vendor(trial, track, ours);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->vendor, "Vicon Plug-in Gait");
  ASSERT_EQ(c->curves.size(), 3u);  // RKneeAngles has no curve of ours to stand beside
  for (const char* q : {"knee_flexion_angle", "knee_flexion_moment", "knee_joint_power"}) {
    const VendorCurve* v = c->find(q, "left");
    ASSERT_NE(v, nullptr) << q;
    EXPECT_NEAR(v->r, 1.0, 1e-9) << q;
    EXPECT_NEAR(v->rmse, 0.0, 1e-9) << q;
    EXPECT_EQ(v->pairs, 2 * kGaitCyclePoints) << q;
  }
  EXPECT_EQ(c->find("knee_flexion_moment", "left")->sign, -1.0);
  const nlohmann::json j = vendor_comparison_json(*c);
  EXPECT_EQ(j["curves"][0]["label"], "LKneeAngles");
  EXPECT_EQ(j["curves"][0]["component"], "X");
  EXPECT_EQ(j["curves"][2]["component"], "Z");

  EXPECT_FALSE(compare_with_vendor(Trial{}, track, ours).has_value());  // no derived points
}

// The BTK walk, analysed as a user would (its static trial, the default support, the C3D's events):
// our sagittal curves against Plug-in Gait's, r per curve. Plug-in Gait is a different model (its own
// joint centres and a pelvis tilted about 10 degrees from ours, so hip angles are offset) and its
// kinetics use the plates, ours the ground forces estimated from the motion.
TEST(VendorOutputs, BtkWalkBesidePlugInGait) {
  const std::string dir = "btk-plug-in-gait/Input/C3DSamples/PiG/";
  HDM_SHARED_FILE_OR_SKIP(motion_path, dir + "PiG_Motion-FlatFoot-Full.c3d");
  HDM_SHARED_FILE_OR_SKIP(static_path, dir + "PiG_Calibration-FlatFoot-Full.c3d");
  const Trial motion = read_trial(motion_path);
  const Trial standing = read_trial(static_path);
  ModelSpec spec = default_model_spec();
  apply_markerset(spec, load_markerset("plug-in-gait"));  // what hdm analyze picks from the labels
  const AnalysisResult r = analyze_trial(spec, motion, &standing, Params{}, AnalysisOptions{});
  ASSERT_TRUE(r.vendor.has_value());
  ASSERT_EQ(r.vendor->curves.size(), 18u);  // 9 quantities x 2 sides
  // Guards at the values measured when this was written, less a margin of 0.05 (the ankle angle's
  // right side is the weakest: 0.76).
  const struct {
    const char* quantity;
    double min_r;
  } guards[] = {{"hip_flexion_angle", 0.95},        {"knee_flexion_angle", 0.94},        {"ankle_dorsiflexion_angle", 0.70},
                {"hip_flexion_moment", 0.50},       {"knee_flexion_moment", 0.58},       {"ankle_dorsiflexion_moment", 0.89},
                {"hip_joint_power", 0.10},          {"knee_joint_power", 0.53},          {"ankle_joint_power", 0.84}};
  std::printf("BTK Plug-in Gait walk, ours beside Vicon's (default support, %zu strides):\n", r.gait.strides.size());
  for (const auto& g : guards)
    for (const char* side : {"left", "right"}) {
      const VendorCurve* v = r.vendor->find(g.quantity, side);
      ASSERT_NE(v, nullptr) << g.quantity << " " << side;
      std::printf("  %-26s %-5s %-13s r %.3f  RMSE %.3f %s (%d pairs)\n", g.quantity, side, v->label.c_str(), v->r, v->rmse,
                  v->curve.unit.c_str(), v->pairs);
      EXPECT_GE(v->r, g.min_r) << g.quantity << " " << side;
    }
}

}  // namespace
}  // namespace hdm
