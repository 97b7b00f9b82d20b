#include "hdm/dynamics/plate_comparison.h"

#include <cmath>

#include "hdm/core/error.h"
#include "hdm/dynamics/plate_loads.h"

namespace hdm {

PlateComparison compare_with_plates(const BodyModel& model, const PoseTrack& track, const IdResult& id,
                                    const std::vector<ForcePlate>& plates, double min_force_n, const std::vector<std::uint8_t>* only_steps) {
  const int steps = id.steps();
  const std::vector<Pose>& poses = track.poses;
  if (static_cast<int>(poses.size()) < steps) fail("plate comparison: {} poses for {} steps", poses.size(), steps);
  PlateComparison c;
  const std::size_t feet = id.foot_names.size();
  c.measured_vertical_n.assign(feet, Eigen::VectorXd::Zero(steps));
  std::vector<Eigen::VectorXd> counted(feet, Eigen::VectorXd::Zero(steps));
  SegmentPoses sp;
  for (int k = 0; k < steps; ++k) {
    if (only_steps && (k >= static_cast<int>(only_steps->size()) || !(*only_steps)[static_cast<std::size_t>(k)])) continue;
    bool posed = false;
    for (const ForcePlate& plate : plates) {
      if (k >= plate.samples()) continue;
      const Vec3& f = plate.force_W[static_cast<std::size_t>(k)];
      const Vec3& p = plate.cop_W[static_cast<std::size_t>(k)];
      if (!f.allFinite() || !p.allFinite() || !(f.z() > min_force_n)) continue;
      if (!posed) {
        forward_kinematics(model, poses[static_cast<std::size_t>(k)], sp);
        posed = true;
      }
      const int foot = nearest_foot(model, sp, p).foot;
      if (foot < 0 || foot >= static_cast<int>(feet)) continue;
      c.measured_vertical_n[static_cast<std::size_t>(foot)][k] += f.z();
      counted[static_cast<std::size_t>(foot)][k] = 1.0;
    }
  }
  // One comparison per foot and step that a plate loaded.
  double se = 0.0, se_floor = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (int k = 0; k < steps; ++k) {
    double carried = 0.0, measured = 0.0;
    int loaded = 0;
    for (std::size_t g = 0; g < feet; ++g) {
      if (counted[g][k] == 0.0) continue;
      carried += id.grf_W[g](k, 2);
      measured += c.measured_vertical_n[g][k];
      ++loaded;
    }
    for (std::size_t g = 0; g < feet; ++g) {
      if (counted[g][k] == 0.0) continue;
      const double x = id.grf_W[g](k, 2), y = c.measured_vertical_n[g][k];
      const double e = x - y, best = (carried - measured) / loaded;
      se += e * e;
      se_floor += best * best;
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
      ++c.samples;
    }
  }
  if (c.samples > 0) {
    const double n = c.samples;
    c.vertical_rmse_n = std::sqrt(se / n);
    c.vertical_rmse_over_weight = id.weight_n > 0.0 ? c.vertical_rmse_n / id.weight_n : 0.0;
    c.floor_rmse_over_weight = id.weight_n > 0.0 ? std::sqrt(se_floor / n) / id.weight_n : 0.0;
    const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
    c.vertical_r = vx > 0.0 && vy > 0.0 ? (sxy - sx * sy / n) / std::sqrt(vx * vy) : 0.0;
  }
  return c;
}

}  // namespace hdm
