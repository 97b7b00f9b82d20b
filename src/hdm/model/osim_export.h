#pragma once
// The body model as an OpenSim 4 model (.osim, OpenSimDocument Version 40000), for OpenSim users: open
// it in the OpenSim GUI and load the angles.mot that hdm ik, id and analyze write with
// --coordinates opensim, and the body replays the motion hdm fitted.
//
// The mapping is exact, not approximate (tests/model/osim_export_test.cpp places it with hdm's own
// reader, model/osim_model.h):
//  - one Body per segment, its frame the segment's with the axes relabelled to OpenSim's (x forward,
//    y up, z right; model/opensim_coordinates.h), at the centre of mass, with the exact mass and full
//    inertia; its shape as an analytic Sphere, Brick or, for a capsule (OpenSim has none), an Ellipsoid
//    of the capsule's extent, for display only;
//  - one CustomJoint per hdm joint, named as the joint, between offset frames at the joint centre on
//    each side, and ground_pelvis from OpenSim's ground (the y-up file frame) to the pelvis, all with
//    the coordinates of model/opensim_coordinates.h: the pelvis' tilt, list and rotation and its three
//    translations; a ball joint's Z-X-Y Cardan angles (hip_flexion_r ..., or the <joint>_rz/_rx/_ry
//    that complete hdm's body); a universal or hinge joint's DOF about its own axes (knee_angle_r,
//    knee_rotation_r, ankle_angle_r, subtalar_angle_r, mtp_angle_r, elbow_flex_r, ...);
//  - coordinate ranges from the DOF ranges (mapped by axis and sign for Cardan coordinates), never
//    clamped; default values that stand the model on the floor facing the ground's +x;
//  - the markers on their segments.
// OpenSim's lumbar_* and arm_* coordinates span two hdm joints each, so they are not coordinates of
// this model: angles.mot carries them for comparison with OpenSim's models, beside the <joint>_r*
// coordinates that drive it.
#include <string>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

// Throws hdm::Error when the model lacks what OpenSim's coordinates need (OpenSimCoordinates).
std::string osim_from_model(const BodyModel& model, const Vec3& gravity_m_s2 = Vec3(0.0, 0.0, -9.81));

// Writes it atomically; throws hdm::Error naming the path when it cannot.
void write_osim(const std::string& path, const BodyModel& model, const Vec3& gravity_m_s2 = Vec3(0.0, 0.0, -9.81));

}  // namespace hdm
