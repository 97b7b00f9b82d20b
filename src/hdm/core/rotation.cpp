#include "hdm/core/rotation.h"

#include <cmath>

namespace hdm {

Mat3 skew(const Vec3& v) {
  Mat3 k;
  k << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return k;
}

Mat3 exp_so3(const Vec3& v) {
  const double theta = v.norm();
  if (theta < 1e-12) return Mat3::Identity() + skew(v);
  return Eigen::AngleAxisd(theta, v / theta).toRotationMatrix();
}

Vec3 log_so3(const Mat3& R) {
  Quat q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 u = q.vec();
  const double s = u.norm();
  if (s < 1e-300) return Vec3::Zero();
  const double theta = 2.0 * std::atan2(s, q.w());
  return u * (theta / s);
}

Mat3 axis_angle(const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

Mat3 left_jacobian(const Vec3& v) {
  const double theta2 = v.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Mat3 K = skew(v);
  double a = 0.0;  // (1 - cos t) / t^2
  double b = 0.0;  // (t - sin t) / t^3
  if (theta < 1e-4) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Mat3::Identity() + a * K + b * K * K;
}

Mat3 left_jacobian_inverse(const Vec3& v) {
  const double theta2 = v.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Mat3 K = skew(v);
  double c = 0.0;  // 1/t^2 - (1 + cos t) / (2 t sin t)
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    c = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Mat3::Identity() - 0.5 * K + c * K * K;
}

Quat canonical(const Quat& q) {
  Quat out = q.normalized();
  if (out.w() < 0.0) out.coeffs() = -out.coeffs();
  return out;
}

double rotation_distance(const Mat3& R_a, const Mat3& R_b) { return log_so3(R_a.transpose() * R_b).norm(); }

Mat3 with_heading_of(const Mat3& R_target, const Mat3& R_now) {
  const Vec3 f_now = R_now.col(1), f_target = R_target.col(1);
  const double yaw = std::atan2(f_target.x() * f_now.y() - f_target.y() * f_now.x(), f_target.x() * f_now.x() + f_target.y() * f_now.y());
  return axis_angle(Vec3::UnitZ(), yaw) * R_target;
}

}  // namespace hdm
