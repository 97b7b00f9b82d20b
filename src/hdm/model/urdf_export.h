#pragma once
// The body model as URDF (ROS's Unified Robot Description Format), for robotics tools.
//
// URDF has only one-axis joints, so, as is conventional, a ball joint becomes three revolute joints
// about its three DOF axes in sequence with two massless links between them ("<joint>_link1",
// "<joint>_link2"), and a universal joint two revolutes with one massless link. The three revolute
// angles of a ball are then Euler angles about the DOF axes, not hdm's rotation-vector DOF (the two
// agree for a motion in one anatomical plane); universal and hinge joints are exact. Each revolute is
// named as its DOF, with the DOF's range; the effort and velocity limits URDF requires are given as
// 1000 N m and 100 rad/s (no limit hdm knows). A URDF joint turns its child about the child frame's
// origin, so each segment's link frame sits at the centre of its parent joint (aligned with the
// segment frame), with the inertial and visual origins at the segment's centre of mass; the root link's
// frame is the pelvis frame itself. Shapes: box and sphere as they are, a capsule as a cylinder with a
// sphere at each end. Units SI, z up; markers are not part of URDF and are left out.
#include <string>

#include "hdm/model/body_model.h"

namespace hdm {

std::string urdf_from_model(const BodyModel& model);
// Writes it atomically; throws hdm::Error naming the path when it cannot.
void write_urdf(const std::string& path, const BodyModel& model);

}  // namespace hdm
