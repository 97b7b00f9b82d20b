#include "hdm/calibrate/joint_centres.h"

#include <vector>

namespace hdm {

namespace {

// The pelvis frame of Harrington and Bell (columns x forward, y up, z right) and the two widths.
struct PelvisFrame {
  Vec3 origin;
  Mat3 axes;
  double width = 0.0;  // PW: ASIS to ASIS
  double depth = 0.0;  // PD: ASIS midpoint to PSIS midpoint
};

PelvisFrame pelvis_frame(const Vec3& asis_l, const Vec3& asis_r, const Vec3& psis_mid) {
  PelvisFrame f;
  f.origin = 0.5 * (asis_l + asis_r);
  const Vec3 z = (asis_r - asis_l).normalized();
  const Vec3 forward = f.origin - psis_mid;
  const Vec3 x = (forward - forward.dot(z) * z).normalized();
  f.axes.col(0) = x;
  f.axes.col(1) = z.cross(x);
  f.axes.col(2) = z;
  f.width = (asis_r - asis_l).norm();
  f.depth = forward.norm();
  return f;
}

}  // namespace

Vec3 harrington_hip_centre(const Vec3& asis_l_W, const Vec3& asis_r_W, const Vec3& psis_mid_W, double side) {
  const PelvisFrame f = pelvis_frame(asis_l_W, asis_r_W, psis_mid_W);
  const Vec3 local(-0.24 * f.depth - 0.0099, -0.30 * f.width - 0.0109, side * (0.33 * f.width + 0.0073));
  return f.origin + f.axes * local;
}

Vec3 bell_hip_centre(const Vec3& asis_l_W, const Vec3& asis_r_W, const Vec3& psis_mid_W, double side) {
  const PelvisFrame f = pelvis_frame(asis_l_W, asis_r_W, psis_mid_W);
  const Vec3 local(-0.19 * f.width, -0.30 * f.width, side * 0.36 * f.width);
  return f.origin + f.axes * local;
}

std::optional<Vec3> locate_joint_centre(const JointCentre& rule, const MarkerData& trial, int frame) {
  std::vector<Vec3> p;
  for (const std::string& name : rule.markers) {
    const auto col = trial.find(name);
    if (!col || !trial.valid(frame, *col)) return std::nullopt;
    p.push_back(trial.at(frame, *col));
  }
  switch (rule.rule) {
    case JointCentreRule::kMidpoint: return 0.5 * (p[0] + p[1]);
    case JointCentreRule::kMarker: return p[0];
    case JointCentreRule::kHarrington:
    case JointCentreRule::kBell: {
      const Vec3 back = p.size() == 4 ? Vec3(0.5 * (p[2] + p[3])) : p[2];
      return rule.rule == JointCentreRule::kHarrington ? harrington_hip_centre(p[0], p[1], back, rule.side)
                                                       : bell_hip_centre(p[0], p[1], back, rule.side);
    }
  }
  return std::nullopt;
}

}  // namespace hdm
