#include "hdm/calibrate/joint_centres.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "support/test_support.h"

namespace hdm {
namespace {

// A pelvis in the world frame's own axes (z up, facing +y, +x right): ASIS 0.24 m apart, the PSIS
// midpoint 0.15 m behind, so the regressions' pelvis frame is (+y, +z, +x) and the widths are round.
TEST(JointCentres, HarringtonAndBellInTheirPelvisFrame) {
  const Vec3 asis_l(-0.12, 0.0, 1.0), asis_r(0.12, 0.0, 1.0), psis(0.0, -0.15, 1.0);
  const double pw = 0.24, pd = 0.15;
  const Vec3 h = harrington_hip_centre(asis_l, asis_r, psis, 1.0);
  EXPECT_NEAR(h.x(), 0.33 * pw + 0.0073, 1e-12);  // lateral
  EXPECT_NEAR(h.y(), -0.24 * pd - 0.0099, 1e-12);  // posterior
  EXPECT_NEAR(h.z(), 1.0 - 0.30 * pw - 0.0109, 1e-12);  // inferior
  const Vec3 left = harrington_hip_centre(asis_l, asis_r, psis, -1.0);
  EXPECT_NEAR(left.x(), -h.x(), 1e-12);
  EXPECT_NEAR(left.y(), h.y(), 1e-12);
  const Vec3 b = bell_hip_centre(asis_l, asis_r, psis, 1.0);
  EXPECT_NEAR(b.x(), 0.36 * pw, 1e-12);
  EXPECT_NEAR(b.y(), -0.19 * pw, 1e-12);
  EXPECT_NEAR(b.z(), 1.0 - 0.30 * pw, 1e-12);
  // The regression moves with the pelvis: turned and shifted markers give the turned, shifted centre,
  // and a PSIS midpoint off the pelvis's mid-plane or height changes only the depth, not the axes.
  const Mat3 R = exp_so3(Vec3(0.3, -0.2, 1.1));
  const Vec3 t(0.5, -2.0, 0.1);
  const Vec3 moved = harrington_hip_centre(R * asis_l + t, R * asis_r + t, R * psis + t, 1.0);
  EXPECT_LT((moved - (R * h + t)).norm(), 1e-12);
}

TEST(JointCentres, LocatedFromATrialsMarkers) {
  MarkerData md;
  md.labels = {"R.Knee.Lat", "R.Knee.Med", "RFEO"};
  md.rate_hz = 100.0;
  md.resize(2, 3, false);
  md.at(0, 0) = Vec3(0.1, 0.0, 0.5);
  md.at(0, 1) = Vec3(0.0, 0.02, 0.5);
  md.at(0, 2) = Vec3(0.05, 0.01, 0.49);
  md.at(1, 0) = Vec3(0.1, 0.0, 0.5);  // frame 1: the medial marker is missing
  JointCentre mid;
  mid.rule = JointCentreRule::kMidpoint;
  mid.markers = {"R.Knee.Lat", "R.Knee.Med"};
  const auto p = locate_joint_centre(mid, md, 0);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - Vec3(0.05, 0.01, 0.5)).norm(), 1e-12);
  EXPECT_FALSE(locate_joint_centre(mid, md, 1).has_value());
  JointCentre virt;
  virt.rule = JointCentreRule::kMarker;
  virt.markers = {"RFEO"};
  EXPECT_LT((*locate_joint_centre(virt, md, 0) - Vec3(0.05, 0.01, 0.49)).norm(), 1e-12);
  virt.markers = {"LFEO"};  // not in the trial
  EXPECT_FALSE(locate_joint_centre(virt, md, 0).has_value());
}

// Plug-in Gait's own hip centre (LFEP/RFEP, the femur's proximal point in the BTK static trial,
// by Davis's regression with the leg length) against Harrington's from the same ASIS and PSIS:
// measured 18.0 mm apart on both sides; the two regressions are known to differ by 1-2 cm.
TEST(JointCentres, HarringtonAgainstPlugInGaitsHipCentre) {
  HDM_SHARED_FILE_OR_SKIP(path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const Trial still = read_trial(path);
  ModelSpec spec = default_model_spec();
  apply_markerset(spec, load_markerset("plug-in-gait"));
  const BodyModel m = BodyModel::compile(spec);
  for (const JointCentre& c : m.joint_centres()) {
    if (c.rule != JointCentreRule::kHarrington) continue;
    const std::string pig = c.side > 0 ? "RFEP" : "LFEP";
    const int col = *still.markers.find(pig);
    double worst = 0.0;
    for (int f = 0; f < still.markers.frames(); ++f) {
      const auto h = locate_joint_centre(c, still.markers, f);
      ASSERT_TRUE(h.has_value());
      worst = std::max(worst, (*h - still.markers.at(f, col)).norm());
    }
    std::printf("%s: Harrington's hip centre %.1f mm at most from Plug-in Gait's %s\n", m.joints()[static_cast<std::size_t>(c.joint)].name.c_str(),
                worst * 1e3, pig.c_str());
    EXPECT_LT(worst, 0.025);
  }
}

}  // namespace
}  // namespace hdm
