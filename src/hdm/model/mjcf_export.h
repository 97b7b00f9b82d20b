#pragma once
// The body model as MuJoCo MJCF (MuJoCo 2.x XML), for robotics users and for an independent check of
// hdm's kinematics and dynamics (tests/model/mjcf_export_test.cpp loads it in MuJoCo).
//
// The mapping is exact, not approximate:
//  - one <body> per segment, its frame the segment's (at the centre of mass; every segment frame is
//    aligned with its parent's in the reference pose, so no body has a quat), placed at
//    anchor_parent_S - anchor_child_S in its parent; the root carries a <freejoint> ("root") at the
//    reference pose's position;
//  - <inertial> at the frame's origin with the exact mass and full inertia tensor (inertiafromgeom is
//    off, so the shapes do not add mass);
//  - a ball joint (named as the joint) at anchor_child_S: MuJoCo's ball quaternion is R_PC itself,
//    since the body's reference frame is its parent's; hdm's three DOF are the components of that
//    rotation's rotation vector along the DOF axes (kinematics.h), so qpos = quat(exp([sum q_i a_i]x));
//  - a universal joint as two hinges (named as the DOF) in one body: MuJoCo applies a body's joints
//    in order, each axis in the frame the previous ones rotated, which is hdm's
//    R_PC = Rot(a1, q1) Rot(a2, q2) with a2 in the child; their ranges are the DOF's;
//  - a hinge joint as one hinge (named as the DOF), with its range;
//  - the shapes as capsule, box and sphere geoms that never collide (contype = conaffinity = 0); the
//    markers as sites ("marker_<name>").
// Units are SI, z up, angles in radians; gravity is the given vector (Params::world.gravity_m_s2).
#include <string>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

std::string mjcf_from_model(const BodyModel& model, const Vec3& gravity_m_s2 = Vec3(0.0, 0.0, -9.81));

// Writes it atomically; throws hdm::Error naming the path when it cannot.
void write_mjcf(const std::string& path, const BodyModel& model, const Vec3& gravity_m_s2 = Vec3(0.0, 0.0, -9.81));

// MuJoCo's qpos of a pose, in the exported model's order (the bodies depth first in segment order, a
// body's joints in DOF order): the root's position and quaternion (w, x, y, z), then per joint its
// ball quaternion or its hinge angles. dim 7 + 4 x (ball joints) + (other DOF).
std::vector<double> mjcf_qpos(const BodyModel& model, const Pose& pose);

}  // namespace hdm
