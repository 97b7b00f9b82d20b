#include "hdm/model/kinematics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hdm {

namespace {

const Vec3& axis_of(const BodyModel& model, const Joint& joint, int k) {
  return model.dofs()[static_cast<std::size_t>(joint.first_dof + k)].axis;
}

// Any unit vector perpendicular to the unit vector a.
Vec3 perpendicular(const Vec3& a) {
  const Vec3 t = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return a.cross(t).normalized();
}

// Forward kinematics with the joint centres given by two functions of the joint index.
template <typename ParentAnchor, typename ChildAnchor>
void place_segments(const BodyModel& model, const Pose& pose, SegmentPoses& out, ParentAnchor parent_anchor, ChildAnchor child_anchor) {
  assert(pose.q.size() == model.dof_count());
  const std::size_t n = model.segments().size();
  out.p_W.resize(n);
  out.R_W.resize(n);
  const auto root = static_cast<std::size_t>(model.root_segment());
  out.p_W[root] = pose.root_position_W;
  out.R_W[root] = pose.root_orientation_W.normalized().toRotationMatrix();
  for (int j : model.joints_in_tree_order()) {
    const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    const auto p = static_cast<std::size_t>(joint.parent);
    const auto c = static_cast<std::size_t>(joint.child);
    out.R_W[c] = out.R_W[p] * joint_rotation(model, joint, pose.q.data() + joint.first_dof);
    out.p_W[c] = out.p_W[p] + out.R_W[p] * parent_anchor(j) - out.R_W[c] * child_anchor(j);
  }
}

}  // namespace

Pose reference_pose(const BodyModel& model) {
  Pose pose;
  pose.root_position_W = model.reference_root_position_W();
  pose.q = Eigen::VectorXd::Zero(model.dof_count());
  return pose;
}

Pose preferred_pose(const BodyModel& model) {
  Pose pose = reference_pose(model);
  for (int i = 0; i < model.dof_count(); ++i) pose.q[i] = model.dofs()[static_cast<std::size_t>(i)].preferred_rad;
  return pose;
}

Mat3 joint_rotation(const BodyModel& model, const Joint& joint, const double* q) {
  switch (joint.type) {
    case JointType::kBall: {
      Vec3 v = Vec3::Zero();
      for (int k = 0; k < 3; ++k) v += q[k] * axis_of(model, joint, k);
      return exp_so3(v);
    }
    case JointType::kUniversal:
      return axis_angle(axis_of(model, joint, 0), q[0]) * axis_angle(axis_of(model, joint, 1), q[1]);
    case JointType::kHinge:
      return axis_angle(axis_of(model, joint, 0), q[0]);
  }
  return Mat3::Identity();
}

void joint_angles(const BodyModel& model, const Joint& joint, const Mat3& R_PC, double* q) {
  switch (joint.type) {
    case JointType::kBall: {
      const Vec3 v = log_so3(R_PC);
      for (int k = 0; k < 3; ++k) q[k] = axis_of(model, joint, k).dot(v);
      return;
    }
    case JointType::kUniversal: {
      // R = Rot(a1,q1) Rot(a2,q2): R a2 = cos q1 a2 + sin q1 a3 and R^T a1 = cos q2 a1 + sin q2 a3,
      // with a3 = a1 x a2.
      const Vec3& a1 = axis_of(model, joint, 0);
      const Vec3& a2 = axis_of(model, joint, 1);
      const Vec3 a3 = a1.cross(a2);
      const Vec3 r2 = R_PC * a2;
      const Vec3 r1 = R_PC.transpose() * a1;
      q[0] = std::atan2(a3.dot(r2), a2.dot(r2));
      q[1] = std::atan2(a3.dot(r1), a1.dot(r1));
      return;
    }
    case JointType::kHinge: {
      const Vec3& a1 = axis_of(model, joint, 0);
      const Vec3 u = perpendicular(a1);
      const Vec3 ru = R_PC * u;
      q[0] = std::atan2(a1.cross(u).dot(ru), u.dot(ru));
      return;
    }
  }
}

Mat3 joint_rate_axes(const BodyModel& model, const Joint& joint, const double* q) {
  Mat3 A = Mat3::Zero();
  switch (joint.type) {
    case JointType::kBall: {
      Vec3 v = Vec3::Zero();
      for (int k = 0; k < 3; ++k) v += q[k] * axis_of(model, joint, k);
      const Mat3 J = left_jacobian(v);
      for (int k = 0; k < 3; ++k) A.col(k) = J * axis_of(model, joint, k);
      break;
    }
    case JointType::kUniversal: {
      const Vec3& a1 = axis_of(model, joint, 0);
      A.col(0) = a1;
      A.col(1) = axis_angle(a1, q[0]) * axis_of(model, joint, 1);
      break;
    }
    case JointType::kHinge:
      A.col(0) = axis_of(model, joint, 0);
      break;
  }
  return A;
}

JointAnchors model_anchors(const BodyModel& model) {
  JointAnchors a;
  for (const Joint& j : model.joints()) {
    a.parent_S.push_back(j.anchor_parent_S);
    a.child_S.push_back(j.anchor_child_S);
  }
  return a;
}

void forward_kinematics(const BodyModel& model, const Pose& pose, SegmentPoses& out) {
  place_segments(
      model, pose, out, [&](int j) -> const Vec3& { return model.joints()[static_cast<std::size_t>(j)].anchor_parent_S; },
      [&](int j) -> const Vec3& { return model.joints()[static_cast<std::size_t>(j)].anchor_child_S; });
}

void forward_kinematics(const BodyModel& model, const JointAnchors& anchors, const Pose& pose, SegmentPoses& out) {
  place_segments(
      model, pose, out, [&](int j) -> const Vec3& { return anchors.parent_S[static_cast<std::size_t>(j)]; },
      [&](int j) -> const Vec3& { return anchors.child_S[static_cast<std::size_t>(j)]; });
}

SegmentPoses forward_kinematics(const BodyModel& model, const Pose& pose) {
  SegmentPoses out;
  forward_kinematics(model, pose, out);
  return out;
}

void pose_from_segments(const BodyModel& model, const SegmentPoses& segments, Pose& pose) {
  const auto root = static_cast<std::size_t>(model.root_segment());
  pose.root_position_W = segments.p_W[root];
  pose.root_orientation_W = canonical(Quat(segments.R_W[root]));
  pose.q.resize(model.dof_count());
  for (const Joint& joint : model.joints()) {
    const Mat3 R_PC =
        segments.R_W[static_cast<std::size_t>(joint.parent)].transpose() * segments.R_W[static_cast<std::size_t>(joint.child)];
    joint_angles(model, joint, R_PC, pose.q.data() + joint.first_dof);
  }
}

Pose pose_from_segments(const BodyModel& model, const SegmentPoses& segments) {
  Pose pose;
  pose_from_segments(model, segments, pose);
  return pose;
}

std::vector<Vec3> marker_positions(const BodyModel& model, const SegmentPoses& segments) {
  std::vector<Vec3> out;
  out.reserve(model.markers().size());
  for (const Marker& mk : model.markers()) {
    const auto s = static_cast<std::size_t>(mk.segment);
    out.push_back(segments.p_W[s] + segments.R_W[s] * mk.offset_S);
  }
  return out;
}

Vec3 center_of_mass_W(const BodyModel& model, const SegmentPoses& segments) {
  Vec3 c = Vec3::Zero();
  for (std::size_t s = 0; s < model.segments().size(); ++s) c += model.segments()[s].mass.mass_kg * segments.p_W[s];
  return c / model.total_mass_kg();
}

std::vector<Vec3> angular_momentum_W(const BodyModel& model, const std::vector<SegmentPoses>& sequence, double dt) {
  const int n = static_cast<int>(sequence.size());
  std::vector<Vec3> out(sequence.size(), Vec3::Zero());
  if (n < 2) return out;
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    const double span = (b - a) * dt;
    const SegmentPoses &pa = sequence[static_cast<std::size_t>(a)], &pb = sequence[static_cast<std::size_t>(b)];
    const SegmentPoses& p = sequence[static_cast<std::size_t>(f)];
    const Vec3 c = center_of_mass_W(model, p);
    const Vec3 vc = (center_of_mass_W(model, pb) - center_of_mass_W(model, pa)) / span;
    Vec3 h = Vec3::Zero();
    for (std::size_t i = 0; i < model.segments().size(); ++i) {
      const MassProperties& m = model.segments()[i].mass;
      const Vec3 v = (pb.p_W[i] - pa.p_W[i]) / span;
      const Vec3 w = log_so3(pb.R_W[i] * pa.R_W[i].transpose()) / span;
      h += m.mass_kg * (p.p_W[i] - c).cross(v - vc) + p.R_W[i] * m.inertia_kg_m2 * p.R_W[i].transpose() * w;
    }
    out[static_cast<std::size_t>(f)] = h;
  }
  return out;
}

Vec3 joint_anchor_from_parent_W(const Joint& joint, const SegmentPoses& segments) {
  const auto p = static_cast<std::size_t>(joint.parent);
  return segments.p_W[p] + segments.R_W[p] * joint.anchor_parent_S;
}

Vec3 joint_anchor_from_child_W(const Joint& joint, const SegmentPoses& segments) {
  const auto c = static_cast<std::size_t>(joint.child);
  return segments.p_W[c] + segments.R_W[c] * joint.anchor_child_S;
}

}  // namespace hdm
