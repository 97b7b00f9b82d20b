#pragma once
// Small geometric fits shared by several stages.
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct RigidTransform {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();  // to = R * from + t
};

// Least-squares rotation and translation taking `from` onto `to` (Kabsch, proper rotation: never a
// mirror). Needs at least three points that are not all on one line; returns identity otherwise.
RigidTransform fit_rigid_transform(const std::vector<Vec3>& from, const std::vector<Vec3>& to);

}  // namespace hdm
