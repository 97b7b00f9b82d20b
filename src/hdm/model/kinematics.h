#pragma once
// Joint angles <-> segment orientations, and forward kinematics.
//
// The DOF parameterization (documented in docs/model.md):
//  - Ball joints: the three DOF are the components, along the joint's three orthonormal signed axes,
//    of the rotation vector of the child relative to the parent: R_PC = exp([sum_i q_i a_i]x). For a
//    motion in one anatomical plane each DOF equals the clinical angle; there is no gimbal lock
//    anywhere inside |rotation| < 180 deg, so shoulder abduction past 90 deg and hip flexion of 120 deg
//    are ordinary poses.
//  - Universal joints: R_PC = Rot(a1, q1) * Rot(a2, q2), a1 fixed in the parent, a2 in the child
//    (the ODE universal joint's axes). Well defined for all angles.
//  - Hinge joints: R_PC = Rot(a1, q1).
//  - The root (pelvis) pose is its world position and orientation.
#include <Eigen/Core>
#include <vector>

#include "hdm/core/rotation.h"
#include "hdm/model/body_model.h"

namespace hdm {

// A pose of the whole body: root pose plus all internal DOF (rad), in BodyModel::dofs() order.
struct Pose {
  Vec3 root_position_W = Vec3::Zero();
  Quat root_orientation_W = Quat::Identity();
  Eigen::VectorXd q;  // dim BodyModel::dof_count()
};

// World pose of every segment frame, in BodyModel::segments() order.
struct SegmentPoses {
  std::vector<Vec3> p_W;
  std::vector<Mat3> R_W;
};

// The reference pose (all DOF zero) standing on the floor.
Pose reference_pose(const BodyModel& model);
// The preferred pose (each DOF at its preferred angle), rooted where the reference pose is.
Pose preferred_pose(const BodyModel& model);

// Rotation of a joint's child relative to its parent, R_PC, from its DOF values q (dim joint.dof_count).
Mat3 joint_rotation(const BodyModel& model, const Joint& joint, const double* q);

// DOF values of a joint from R_PC (inverse of joint_rotation). For a rotation the joint cannot make
// exactly (a soft constraint that has stretched) the result is the nearest reachable in the joint's
// own decomposition.
void joint_angles(const BodyModel& model, const Joint& joint, const Mat3& R_PC, double* q);

// Columns a_i (parent frame) with omega_PC_P = sum_i a_i * dq_i: the map from DOF rates to the child's
// angular velocity relative to the parent. Generalized torque of DOF i is T_P . a_i.
// Only the first joint.dof_count columns are meaningful.
Mat3 joint_rate_axes(const BodyModel& model, const Joint& joint, const double* q);

// Place every segment from a pose.
void forward_kinematics(const BodyModel& model, const Pose& pose, SegmentPoses& out);

// Whole-body centre of mass (m, world frame): the segments' centres weighted by their masses (each
// segment's frame sits at its centre of mass).
Vec3 center_of_mass_W(const BodyModel& model, const SegmentPoses& segments);

// The whole body's angular momentum about its centre of mass (kg m^2/s, world frame) at each of a
// sequence of placed bodies `dt` apart: each segment's spin R I R^T omega and its mass moving about
// the centre, with velocities by central differences of the positions and orientations (one-sided at
// the two ends).
std::vector<Vec3> angular_momentum_W(const BodyModel& model, const std::vector<SegmentPoses>& sequence, double dt);

// Joint centres per joint, in the parent's and the child's frame (BodyModel::joints() order): the
// model's own, or trial values while a calibration varies segment sizes.
struct JointAnchors {
  std::vector<Vec3> parent_S;
  std::vector<Vec3> child_S;
};
JointAnchors model_anchors(const BodyModel& model);
// Forward kinematics with the given joint centres instead of the model's.
void forward_kinematics(const BodyModel& model, const JointAnchors& anchors, const Pose& pose, SegmentPoses& out);
SegmentPoses forward_kinematics(const BodyModel& model, const Pose& pose);

// Read a pose back from segment orientations (the root from the root segment's frame); the second form
// writes into `out`, reusing its memory.
Pose pose_from_segments(const BodyModel& model, const SegmentPoses& segments);
void pose_from_segments(const BodyModel& model, const SegmentPoses& segments, Pose& out);

// World positions of all model markers for placed segments.
std::vector<Vec3> marker_positions(const BodyModel& model, const SegmentPoses& segments);

// World position of a joint centre seen from its parent and from its child; their distance is the
// joint's separation (zero for a rigid joint).
Vec3 joint_anchor_from_parent_W(const Joint& joint, const SegmentPoses& segments);
Vec3 joint_anchor_from_child_W(const Joint& joint, const SegmentPoses& segments);

}  // namespace hdm
