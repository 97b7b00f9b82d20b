#pragma once
// Virtual markers on an animation skeleton, so that hdm's pipeline (calibrate -> fit -> inverse
// dynamics) runs on motions stored as joint rotations: CMU's ASF/AMC (io/asf_amc.h) and BVH (io/bvh.h)
// from any tool, CMU's BVH conversions included. read_trial reads .amc and .bvh files through it.
//
// A skeleton motion is a set of bones, each with a start point and a rotation from its rest pose per
// frame (an ASF bone from its parent's end; a BVH joint from its position to its child's). Each of the
// body model's segments is matched to a bone by name (the tables in skeleton_markers.cpp: CMU's ASF
// names, hdm's own BVH joint names, and the CMU-BVH/Mixamo names Hips, LeftUpLeg, Spine1, ...), and
// each model marker on a matched segment (the marker set's template, e.g. cmu41 on the built-in body)
// is put on the bone as the template puts it on the segment: its position along the segment, from the
// segment's proximal joint towards its distal one, is scaled to the bone's length; its offset across
// the segment is kept in metres, turned as the bone's rest direction is turned from the segment's in
// hdm's reference pose, in the skeleton's own anatomical axes (up from the pelvis to the head, right
// from the left hip to the right). The pelvis' markers are placed from the middle of the two hips. The
// markers then move rigidly with their bones. They are a protocol, not a measurement: calibration fits
// the body and the marker offsets to them as it does to a lab's markers.
//
// The file's frame is y up as CMU's and BVH's convention is (ReadOptions::up overrides it), in m.
#include <string>
#include <vector>

#include "hdm/io/asf_amc.h"
#include "hdm/io/axes.h"
#include "hdm/io/bvh.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"

namespace hdm {

struct SkeletonBone {
  std::string name;
  int parent = -1;
  Vec3 rest_start = Vec3::Zero(), rest_end = Vec3::Zero();  // file frame, m
};

struct SkeletonMotion {
  std::vector<SkeletonBone> bones;
  double rate_hz = 0.0;
  std::vector<std::vector<Vec3>> start;  // frames x bones, file frame, m
  std::vector<std::vector<Mat3>> R;      // frames x bones, rotation from the rest pose

  [[nodiscard]] int frames() const { return static_cast<int>(start.size()); }
  [[nodiscard]] int find(std::string_view bone) const;  // -1 when absent
};

// ASF/AMC: one bone per ASF bone and a bone "root" (the root's position and rotation, no length).
SkeletonMotion skeleton_motion(const AsfSkeleton& skeleton, const AmcMotion& motion, double rate_hz);
// BVH: one bone per joint (End Sites are the ends, not bones), from the joint's position to its first
// child's (or End Site's); `length_to_m` converts the file's lengths (0.01 for centimetres).
SkeletonMotion skeleton_motion(const BvhMotion& bvh, double length_to_m);
// A BVH's length unit in m: of m, cm, mm, inches and CMU's Acclaim unit (1/0.45 inch, which CMU's BVH
// conversions keep), the one that makes the rest skeleton's extent (height or arm span) nearest 1.7 m.
// A guess, said in the trial's metadata.
double guess_bvh_length_to_m(const BvhMotion& bvh);

// Which bone carries each of the model's segments (-1: none), by the name tables; throws hdm::Error
// naming `name` and the segments without a bone when the pelvis, a thigh, a shank or a foot has none.
std::vector<int> match_segments_to_bones(const BodyModel& model, const SkeletonMotion& motion, const std::string& name);

// The model's markers on the skeleton, as a trial (labels = the model's marker names on matched
// segments, world frame z up, m). `source` names the files in the trial's metadata and messages.
Trial virtual_marker_trial(const BodyModel& model, const SkeletonMotion& motion, UpAxis up, const std::string& source);

// read_trial's .amc and .bvh: the AMC's skeleton is `skeleton_path`, or else found beside it
// (<stem>.asf, the stem before its last '_' as in CMU's 02_01.amc -> 02.asf, or the folder's only
// .asf); AMC files have no rate, so `amc_rate_hz` (CMU's 120 Hz) is it. The markers are the built-in
// body's cmu41 set.
Trial read_amc_trial(const std::string& amc_path, const std::string& skeleton_path, double amc_rate_hz, UpAxis up);
Trial read_bvh_trial(const std::string& bvh_path, UpAxis up);

}  // namespace hdm
