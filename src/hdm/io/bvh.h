#pragma once
// BVH (Biovision hierarchy) files: a skeleton of named joints with offsets and rotation/position
// channels, and one line of channel values per frame. The generic reader and writer; model/bvh_motion.h
// turns an hdm pose track into one and back.
//
// Reading accepts what tools write: any whitespace, CRLF or LF, "End Site" leaves, channels in any order
// and of any count per joint (positions and rotations, rotations in degrees), "Frame Time" of any
// positive value. Joints nested more than 256 deep, a missing brace, an unknown keyword, a channel
// count that disagrees with the names, a non-numeric value or a frame line with the wrong number of
// values is an hdm::Error naming the file and line.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct BvhJoint {
  std::string name;  // "End Site" leaves are kept as joints named "<parent>_end" with no channels
  int parent = -1;   // index into BvhMotion::joints, -1 for the root
  Vec3 offset = Vec3::Zero();  // from the parent joint, in the file's units
  std::vector<std::string> channels;  // e.g. "Xposition", "Zrotation"
  bool end_site = false;
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // depth first, as in the file; channel values follow this order
  double frame_time_s = 0.0;
  Eigen::MatrixXd values;  // frames x channels (rotations in degrees, positions in the file's units)

  [[nodiscard]] int frames() const { return static_cast<int>(values.rows()); }
  [[nodiscard]] int channel_count() const;
  // Index of a joint's first channel in a frame's values.
  [[nodiscard]] int first_channel(int joint) const;
  [[nodiscard]] int find(std::string_view name) const;  // -1 when absent
};

BvhMotion read_bvh_text(std::string_view text, const std::string& name);
BvhMotion read_bvh(const std::string& path);
std::string bvh_text(const BvhMotion& motion);  // numbers with 10 significant digits
void write_bvh(const std::string& path, const BvhMotion& motion);

// The rotation of a joint's rotation channels, applied in their order (R = R_first R_second R_third,
// angles in degrees), e.g. "Zrotation Xrotation Yrotation" gives Rz Rx Ry.
Mat3 bvh_rotation(const std::vector<std::string>& channels, const double* values);

}  // namespace hdm
