#pragma once
// A vendor's own model outputs stored in the C3D, beside ours: Vicon Plug-in Gait's joint angles,
// moments and powers (POINT:ANGLES, MOMENTS, POWERS; DerivedPoints of motion_data.h) mapped onto the
// quantities of gait_analysis.h, resampled over the same strides, with the agreement of each curve.
//
// The mapping (Plug-in Gait's sagittal components; its documentation: X is flexion/extension about
// the distal segment's medio-lateral axis):
//   L/RHipAngles X, L/RKneeAngles X, L/RAnkleAngles X (deg)  -> hip_flexion_angle, knee_flexion_angle,
//       ankle_dorsiflexion_angle: flexion and dorsiflexion positive in both, same sign;
//   L/RHipMoment X, L/RKneeMoment X, L/RAnkleMoment X (N mm/kg in the file, N m/kg after reading)
//       -> <dof>_moment with the sign flipped: Plug-in Gait reports internal moments with extensor
//       and plantarflexor positive, hdm the generalized torque of the flexion and dorsiflexion DOF
//       (flexion positive). The file records no convention; when its moments were exported as
//       external moments (a Nexus option) the flip is already in the data, and the r of the moments
//       turns negative, which the report shows;
//   L/RHipPower Z, L/RKneePower Z, L/RAnklePower Z (W/kg; Plug-in Gait writes the joint's total power
//       in Z) -> <joint>_joint_power, same sign (T . omega_rel over body mass).
#include <optional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "hdm/gait/gait_analysis.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/pose_track.h"

namespace hdm {

struct VendorCurve {
  std::string label;     // the vendor's point, e.g. "LKneeAngles"
  int component = 0;     // 0 X, 1 Y, 2 Z
  double sign = 1.0;     // ours = sign x the vendor's (in our units)
  std::string quantity;  // ours, e.g. "knee_flexion_angle"
  std::string side;
  GaitCurve curve;  // the vendor's values, mapped, over the same strides as ours
  // Agreement with our curve over every (stride, percent) where both have a value.
  double r = std::numeric_limits<double>::quiet_NaN();
  double rmse = std::numeric_limits<double>::quiet_NaN();  // in the curve's unit
  int pairs = 0;
};

struct VendorComparison {
  std::string vendor;      // "Vicon Plug-in Gait"
  std::string convention;  // how signs and units were mapped, one paragraph
  std::vector<VendorCurve> curves;
  [[nodiscard]] const VendorCurve* find(const std::string& quantity, const std::string& side) const;
};

// The comparison when the trial holds Plug-in Gait's outputs (at least one mapped label), else
// nothing. track: the poses the gait analysis ran on (its trial_frame numbering maps the vendor's
// frames); strides: the gait analysis's strides.
std::optional<VendorComparison> compare_with_vendor(const Trial& trial, const PoseTrack& track, const GaitAnalysis& ours);

// summary.json's "vendor_comparison": vendor, convention, and per curve label, quantity, side, r,
// rmse, unit, pairs (null for NaN).
nlohmann::json vendor_comparison_json(const VendorComparison& comparison);

}  // namespace hdm
