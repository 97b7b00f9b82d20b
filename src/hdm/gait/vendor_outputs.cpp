#include "hdm/gait/vendor_outputs.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

namespace hdm {

namespace {

struct Mapping {
  const char* vendor;  // without the side letter
  int component;
  double sign;
  double scale;  // the reader's SI value to our curve's unit
  const char* quantity;
};

constexpr double kDeg = 180.0 / std::numbers::pi;
const Mapping kPlugInGait[] = {{"HipAngles", 0, 1.0, kDeg, "hip_flexion_angle"},
                               {"KneeAngles", 0, 1.0, kDeg, "knee_flexion_angle"},
                               {"AnkleAngles", 0, 1.0, kDeg, "ankle_dorsiflexion_angle"},
                               {"HipMoment", 0, -1.0, 1.0, "hip_flexion_moment"},
                               {"KneeMoment", 0, -1.0, 1.0, "knee_flexion_moment"},
                               {"AnkleMoment", 0, -1.0, 1.0, "ankle_dorsiflexion_moment"},
                               {"HipPower", 2, 1.0, 1.0, "hip_joint_power"},
                               {"KneePower", 2, 1.0, 1.0, "knee_joint_power"},
                               {"AnklePower", 2, 1.0, 1.0, "ankle_joint_power"}};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Pearson r and RMSE of ours against theirs over the (stride, point) pairs where both are finite.
void agreement(const GaitCurve& ours, VendorCurve& v) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, se = 0;
  int n = 0;
  for (std::size_t s = 0; s < ours.strides.size() && s < v.curve.strides.size(); ++s)
    for (int p = 0; p < kGaitCyclePoints; ++p) {
      const double x = ours.strides[s][static_cast<std::size_t>(p)], y = v.curve.strides[s][static_cast<std::size_t>(p)];
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, se += (x - y) * (x - y);
      ++n;
    }
  v.pairs = n;
  if (n < 3) return;
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  v.rmse = std::sqrt(se / n);
  if (vx > 0 && vy > 0) v.r = cov / std::sqrt(vx * vy);
}

}  // namespace

const VendorCurve* VendorComparison::find(const std::string& quantity, const std::string& side) const {
  for (const VendorCurve& c : curves)
    if (c.quantity == quantity && c.side == side) return &c;
  return nullptr;
}

std::optional<VendorComparison> compare_with_vendor(const Trial& trial, const PoseTrack& track, const GaitAnalysis& ours) {
  const DerivedPoints& dp = trial.derived_points;
  if (dp.points() == 0) return std::nullopt;
  std::vector<Stride> strides;
  for (const StrideParameters& s : ours.strides) strides.push_back(s.stride);
  VendorComparison out;
  out.vendor = "Vicon Plug-in Gait";
  out.convention =
      "Plug-in Gait's sagittal components (X of the angles and moments, Z of the powers, which holds the joint's total power), "
      "resampled over our strides. Angles: flexion and dorsiflexion positive in both. Moments: Plug-in Gait's internal moments are "
      "extensor and plantarflexor positive, in N·mm/kg in the file; ours are the generalized torques of the flexion and dorsiflexion "
      "DOF, flexion positive, so theirs are shown in N·m/kg with the sign flipped. The file records no internal/external choice; an "
      "external export would show as a negative r on the moments. Powers: W/kg, generation positive in both. The two models place "
      "their joint centres and axes differently, so the curves differ by more than noise.";
  const auto frames = static_cast<std::size_t>(dp.values.size() / std::max(1, dp.points()));
  const std::vector<double> t = track.times_s();
  for (const Mapping& m : kPlugInGait) {
    for (const char* side : {"left", "right"}) {
      const std::string label = std::string(side[0] == 'l' ? "L" : "R") + m.vendor;
      const auto index = dp.find(label);
      if (!index) continue;
      const GaitCurve* mine = ours.find(m.quantity, side);
      if (mine == nullptr) continue;
      std::vector<double> v(t.size(), std::nan(""));
      for (int k = 0; k < track.frames(); ++k) {
        const int f = track.trial_frame(k);
        if (f < 0 || static_cast<std::size_t>(f) >= frames) continue;
        const Vec3& x = dp.values[static_cast<std::size_t>(f) * static_cast<std::size_t>(dp.points()) + static_cast<std::size_t>(*index)];
        v[static_cast<std::size_t>(k)] = m.sign * m.scale * x[m.component];
      }
      VendorCurve c;
      c.label = label;
      c.component = m.component;
      c.sign = m.sign;
      c.quantity = m.quantity;
      c.side = side;
      c.curve = gait_cycle_curve(m.quantity, side, mine->unit, t, v, strides);
      agreement(*mine, c);
      if (c.pairs > 0) out.curves.push_back(std::move(c));
    }
  }
  if (out.curves.empty()) return std::nullopt;
  return out;
}

nlohmann::json vendor_comparison_json(const VendorComparison& c) {
  nlohmann::json curves = nlohmann::json::array();
  for (const VendorCurve& v : c.curves)
    curves.push_back({{"label", v.label},
                      {"component", std::string(1, static_cast<char>('X' + v.component))},
                      {"sign", v.sign},
                      {"quantity", v.quantity},
                      {"side", v.side},
                      {"unit", v.curve.unit},
                      {"r", number(v.r)},
                      {"rmse", number(v.rmse)},
                      {"pairs", v.pairs}});
  return {{"vendor", c.vendor}, {"convention", c.convention}, {"curves", curves}};
}

}  // namespace hdm
