#pragma once
// A pose track as BVH, for animation tools, and such a BVH back to the track (io/bvh.h is the format).
//
// The skeleton is the model's: the ROOT is the root segment (channels Xposition Yposition Zposition
// Zrotation Xrotation Yrotation, at the segment's frame origin), one JOINT per hdm joint, named as the
// joint and placed at its centre (channels Zrotation Xrotation Yrotation: R = Rz Rx Ry, the joint's
// R_PC), and an End Site at the far end of every segment without children. As BVH tools expect, the
// file is y up (the world turned by io/axes.h's y-up frame) and in centimetres; in the rest pose every
// joint frame is aligned with the file's axes, as hdm's segment frames are with the world.
#include <string>

#include "hdm/io/bvh.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

BvhMotion bvh_from_track(const BodyModel& model, const PoseTrack& track);

// The poses of a BVH whose skeleton is the model's (as bvh_from_track writes it): each joint's angles
// from its rotation (kinematics.h joint_angles), the root from its channels, the rate from the frame
// time. Throws hdm::Error naming `name` when a joint of the model is missing, hangs from another
// parent, or the root is not the model's root segment.
PoseTrack track_from_bvh(const BodyModel& model, const BvhMotion& bvh, const std::string& name);

}  // namespace hdm
