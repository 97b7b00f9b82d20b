#pragma once
// Rotation helpers used everywhere angles meet orientations.
//
// Conventions (written down once, used by every module):
//  - R_AB maps coordinates in frame B to frame A; p_A = R_AB * p_B.
//  - A rotation vector v (axis * angle, rad) maps to R = exp([v]x); log is its inverse for |v| <= pi.
//  - If R(t) = exp([v(t)]x) maps child to parent, the child's angular velocity relative to the parent,
//    in parent coordinates, is omega_P = left_jacobian(v) * dv/dt.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hdm {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// [v]x, the matrix with [v]x * w = v.cross(w).
Mat3 skew(const Vec3& v);

// exp([v]x) (Rodrigues). Exact for any v.
Mat3 exp_so3(const Vec3& v);

// The rotation vector of R with |v| <= pi. For angles at exactly pi the sign of the axis is arbitrary.
Vec3 log_so3(const Mat3& R);

// Rotation by `angle` (rad) about the unit vector `axis`.
Mat3 axis_angle(const Vec3& axis, double angle);

// Left Jacobian of SO(3): omega = J_l(v) * v_dot for R = exp([v]x), omega in the left (parent) frame.
// Invertible for |v| < 2*pi.
Mat3 left_jacobian(const Vec3& v);
Mat3 left_jacobian_inverse(const Vec3& v);

// Quaternion helpers that keep w >= 0 (a canonical hemisphere) for continuity-free comparisons.
Quat canonical(const Quat& q);

// Angle of the rotation R_a^T R_b (rad, in [0, pi]).
double rotation_distance(const Mat3& R_a, const Mat3& R_b);

// R_target turned about the world vertical (z) so that its forward axis (body y, projected on the
// floor) points where R_now's does: the same tilt, R_now's heading.
Mat3 with_heading_of(const Mat3& R_target, const Mat3& R_now);

}  // namespace hdm
