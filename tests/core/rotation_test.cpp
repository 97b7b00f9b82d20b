#include "hdm/core/rotation.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace hdm {
namespace {

TEST(Rotation, ExpLogRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    Vec3 v(u(rng), u(rng), u(rng));
    v *= (std::numbers::pi - 1e-6) * std::abs(u(rng)) / v.norm();
    EXPECT_LT((log_so3(exp_so3(v)) - v).norm(), 1e-12) << v.transpose();
  }
  EXPECT_LT(log_so3(Mat3::Identity()).norm(), 1e-15);
  const Vec3 tiny(1e-9, -2e-9, 3e-9);
  EXPECT_LT((log_so3(exp_so3(tiny)) - tiny).norm(), 1e-20);
}

TEST(Rotation, ExpMatchesAxisAngle) {
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  EXPECT_LT((exp_so3(0.7 * axis) - Eigen::AngleAxisd(0.7, axis).toRotationMatrix()).norm(), 1e-14);
}

// omega (left frame) = J_l(v) dv/dt, checked by finite differences of R(t) = exp(v(t)).
TEST(Rotation, LeftJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Vec3 v(u(rng), u(rng), u(rng));
    const Vec3 vdot(u(rng), u(rng), u(rng));
    const double h = 1e-6;
    const Mat3 Rp = exp_so3(v + h * vdot);
    const Mat3 Rm = exp_so3(v - h * vdot);
    const Mat3 Rdot = (Rp - Rm) / (2 * h);
    const Mat3 W = Rdot * exp_so3(v).transpose();  // [omega]x
    const Vec3 omega(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((omega - left_jacobian(v) * vdot).norm(), 1e-7);
    EXPECT_LT((left_jacobian_inverse(v) * left_jacobian(v) - Mat3::Identity()).norm(), 1e-10);
  }
  // Small-angle branch agrees with the closed form at the switch-over.
  const Vec3 s(0.9e-4, 0, 0), l(1.1e-4, 0, 0);
  EXPECT_LT((left_jacobian(s) - left_jacobian(l)).norm(), 1e-4);
}

TEST(Rotation, DistanceIsTheRelativeAngle) {
  const Mat3 a = exp_so3(Vec3(0.1, 0.2, 0.3));
  const Mat3 b = a * exp_so3(Vec3(0, 0, 0.25));
  EXPECT_NEAR(rotation_distance(a, b), 0.25, 1e-14);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

TEST(Rotation, WithHeadingOfKeepsTheTiltAndTakesTheHeading) {
  const Mat3 tilt = axis_angle(Vec3(1, 0.3, 0).normalized(), 0.2);
  const Mat3 target = axis_angle(Vec3::UnitZ(), 0.7) * tilt;
  const Mat3 now = axis_angle(Vec3::UnitZ(), -1.1) * axis_angle(Vec3::UnitX(), 0.05);
  const Mat3 turned = with_heading_of(target, now);
  // The tilt from vertical is the target's.
  EXPECT_NEAR(std::acos(turned.col(2).z()), std::acos(target.col(2).z()), 1e-12);
  // The forward axis points, on the floor, where now's does.
  const Eigen::Vector2d a = turned.col(1).head<2>().normalized(), b = now.col(1).head<2>().normalized();
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-12);
  // A target with the current heading already is left alone.
  EXPECT_NEAR((with_heading_of(now, now) - now).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace hdm
