#pragma once
// Segment sizes as scale factors of a base model: each segment has one factor per frame axis along
// which its joint centres lie apart from its centre (a thigh only along z, the pelvis along x and z).
// Joint centres and shape dimensions in the segment's frame are multiplied by the factors, so the
// segment grows about its centre. With symmetry on, a left and a right segment share their factors.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

struct ScaleParameter {
  std::string name;           // "thigh.z", "pelvis.x", ...
  int axis = 0;               // 0 x, 1 y, 2 z
  std::vector<int> segments;  // the segments it scales (one, or a left/right pair)
};

class SegmentScaling {
 public:
  SegmentScaling(const BodyModel& base, bool symmetric);

  [[nodiscard]] int size() const { return static_cast<int>(parameters_.size()); }
  [[nodiscard]] const std::vector<ScaleParameter>& parameters() const { return parameters_; }
  // Index of the parameter scaling `axis` of `segment`, -1 when that axis is not scaled.
  [[nodiscard]] int parameter_index(int segment, int axis) const {
    return index_[static_cast<std::size_t>(segment)][static_cast<std::size_t>(axis)];
  }
  // Factors (x, y, z) of one segment for parameter values s (dim size()).
  [[nodiscard]] Vec3 segment_factors(int segment, const Eigen::VectorXd& s) const;
  // The base model's joint centres scaled by s.
  [[nodiscard]] JointAnchors anchors(const Eigen::VectorXd& s) const;
  void anchors(const Eigen::VectorXd& s, JointAnchors& out) const;
  // The base spec with joint centres and shapes scaled by s and the given marker offsets (in the
  // order of the base model's markers).
  [[nodiscard]] ModelSpec apply(const Eigen::VectorXd& s, const std::vector<Vec3>& marker_offsets_S) const;

 private:
  const BodyModel& base_;
  std::vector<ScaleParameter> parameters_;
  std::vector<std::array<int, 3>> index_;  // per segment and axis: parameter index or -1
};

// Largest distance between two joint centres of each segment that has at least two joints (m):
// the segment lengths a calibration reports. Segments with a single joint have no length here.
std::map<std::string, double> segment_lengths_m(const BodyModel& model);

}  // namespace hdm
