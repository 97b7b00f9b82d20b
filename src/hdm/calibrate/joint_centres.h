#pragma once
// Joint centres located from the markers of a static trial (ModelSpec::joint_centres, docs/model-format.md):
// the midpoint of a lateral and a medial marker (knee, ankle, elbow, wrist), a virtual marker at the
// centre (one the lab's software wrote), or a hip-centre regression from the pelvis markers. Calibration
// (calibrate.h) draws the model joint's centre toward the located point in each static frame.
#include <optional>

#include "hdm/core/rotation.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"

namespace hdm {

// Hip joint centre (world, m) by Harrington et al. (2007), J Biomech 40:595, from the ASIS and the
// midpoint of the PSIS (or a sacral marker), all in world (m). In the pelvis frame (origin midway
// between the ASIS, z from the left ASIS to the right one, x forward from the PSIS toward the ASIS
// made perpendicular to z, y up) with PW the ASIS distance and PD the distance from the ASIS midpoint
// to the PSIS midpoint: x = -0.24 PD - 9.9 mm, y = -0.30 PW - 10.9 mm, z = side (0.33 PW + 7.3 mm).
// `side` is +1 for the right hip, -1 for the left.
Vec3 harrington_hip_centre(const Vec3& asis_l_W, const Vec3& asis_r_W, const Vec3& psis_mid_W, double side);
// Hip joint centre by Bell, Pedersen and Brand (1990), J Biomech 23:617, in the same frame:
// x = -0.19 PW, y = -0.30 PW, z = side 0.36 PW.
Vec3 bell_hip_centre(const Vec3& asis_l_W, const Vec3& asis_r_W, const Vec3& psis_mid_W, double side);

// The centre `rule` locates in frame `frame` of `trial` (world, m); nullopt when one of its markers is
// not in the trial or not seen in that frame.
std::optional<Vec3> locate_joint_centre(const JointCentre& rule, const MarkerData& trial, int frame);

}  // namespace hdm
