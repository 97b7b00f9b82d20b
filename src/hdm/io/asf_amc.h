#pragma once
// Acclaim ASF/AMC, the CMU motion-capture database's native format: an ASF file is a skeleton (bones
// with a rest direction, length, local axis and rotational DOF, in a hierarchy from the root) and an
// AMC file its motion (per frame, the root's translation and rotation and each bone's DOF values).
// model/skeleton_markers.h turns one into virtual markers, so that hdm's pipeline runs on an AMC file.
//
// Units: ":units length L" means a file length x is x / L inches (CMU's skeletons have L = 0.45), so
// it is x / L * 0.0254 m here; angles are degrees unless ":units angle rad". Frames are the file's,
// y up as CMU's. Rotations follow the Acclaim convention: a bone's local axis C is the Euler rotation of
// its "axis" angles in its axis order (order XYZ: C = Rz Ry Rx, each about the fixed axes), a frame's
// DOF values make M the same way (absent DOF are 0), and the bone's rotation from the rest pose is
// L = L_parent C M C^-1; the bone starts at its parent's end (the root's position for the root's
// children) and ends at start + L * direction * length. In the rest pose (every value 0) every L is I.
//
// Errors name the file and line: an unknown section or keyword, a bone named twice, a hierarchy naming
// an unknown bone or leaving one out, a DOF or limits line that does not parse, an AMC bone the ASF
// lacks or a line with the wrong number of values, a non-finite value, frames out of order.
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct AsfBone {
  std::string name;
  int parent = -1;                 // index into AsfSkeleton::bones, -1: hangs from the root
  Vec3 direction = Vec3::UnitY();  // unit, in the file's frame at rest
  double length_m = 0.0;
  Mat3 C = Mat3::Identity();  // the bone's local axes in the file's frame
  std::vector<int> dofs;      // 0..5 = tx ty tz rx ry rz, in the file's order
  std::string axis_order = "XYZ";
};

struct AsfSkeleton {
  std::string name;
  std::vector<AsfBone> bones;      // in file order; parents may come later
  std::vector<int> order;          // parents before children
  std::vector<int> root_channels;  // 0..5 = tx ty tz rx ry rz, the AMC root line's order
  std::string root_axis_order = "XYZ";
  Vec3 root_position_m = Vec3::Zero();
  Mat3 root_C = Mat3::Identity();
  double length_unit_m = 0.0254;  // one file length unit, in m
  bool degrees = true;

  [[nodiscard]] int find(std::string_view bone) const;  // -1 when absent
};

struct AmcMotion {
  // frames x (6 root values: tx ty tz in m, rx ry rz in the file's angle unit) and per bone its DOF in
  // its ASF order, concatenated in bone order.
  std::vector<std::vector<double>> frames;
  std::vector<int> first_value;  // per bone, index of its first DOF value in a frame (after the root's 6)
};

AsfSkeleton read_asf_text(std::string_view text, const std::string& name);
AsfSkeleton read_asf(const std::string& path);
AmcMotion read_amc_text(std::string_view text, const AsfSkeleton& skeleton, const std::string& name);
AmcMotion read_amc(const std::string& path, const AsfSkeleton& skeleton);

// The root's and every bone's placement for one AMC frame (or the rest pose when `frame` is null): the
// root's position and rotation, each bone's start and its rotation L from the rest pose (file frame, m).
struct AsfPose {
  Vec3 root_position = Vec3::Zero();
  Mat3 root_R = Mat3::Identity();
  std::vector<Vec3> start;
  std::vector<Mat3> R;
  std::vector<Vec3> end;
};
AsfPose asf_pose(const AsfSkeleton& skeleton, const AmcMotion* motion, int frame);

// The Euler rotation of three angles (rad) about the fixed axes in `order` ("XYZ": Rz Ry Rx).
Mat3 acclaim_rotation(const Vec3& xyz_rad, std::string_view order);

}  // namespace hdm
