#include "hdm/calibrate/segment_scaling.h"

#include <cmath>

namespace hdm {

namespace {

std::string base_name(const std::string& segment) {
  if (segment.size() > 2 && (segment.ends_with("_r") || segment.ends_with("_l"))) return segment.substr(0, segment.size() - 2);
  return segment;
}

}  // namespace

SegmentScaling::SegmentScaling(const BodyModel& base, bool symmetric) : base_(base) {
  const std::size_t n = base.segments().size();
  index_.assign(n, {-1, -1, -1});
  // Which axes carry joint centres away from each segment's centre.
  std::vector<std::array<bool, 3>> active(n, {false, false, false});
  for (const Joint& j : base.joints()) {
    for (int a = 0; a < 3; ++a) {
      if (std::abs(j.anchor_parent_S[a]) > 1e-9) active[static_cast<std::size_t>(j.parent)][static_cast<std::size_t>(a)] = true;
      if (std::abs(j.anchor_child_S[a]) > 1e-9) active[static_cast<std::size_t>(j.child)][static_cast<std::size_t>(a)] = true;
    }
  }
  std::map<std::string, int> by_name;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& seg = base.segments()[i].name;
    const std::string group = symmetric ? base_name(seg) : seg;
    // Symmetric pairs only if the mirror segment exists.
    const bool paired = symmetric && group != seg &&
                        base.find_segment(group + (seg.ends_with("_r") ? "_l" : "_r")).has_value();
    const std::string key_base = paired ? group : seg;
    for (int a = 0; a < 3; ++a) {
      if (!active[i][static_cast<std::size_t>(a)]) continue;
      const std::string key = key_base + "." + "xyz"[a];
      auto it = by_name.find(key);
      if (it == by_name.end()) {
        it = by_name.emplace(key, static_cast<int>(parameters_.size())).first;
        parameters_.push_back({key, a, {}});
      }
      parameters_[static_cast<std::size_t>(it->second)].segments.push_back(static_cast<int>(i));
      index_[i][static_cast<std::size_t>(a)] = it->second;
    }
  }
}

Vec3 SegmentScaling::segment_factors(int segment, const Eigen::VectorXd& s) const {
  Vec3 f = Vec3::Ones();
  for (int a = 0; a < 3; ++a) {
    const int k = index_[static_cast<std::size_t>(segment)][static_cast<std::size_t>(a)];
    if (k >= 0) f[a] = s[k];
  }
  return f;
}

void SegmentScaling::anchors(const Eigen::VectorXd& s, JointAnchors& out) const {
  const auto& js = base_.joints();
  out.parent_S.resize(js.size());
  out.child_S.resize(js.size());
  for (std::size_t j = 0; j < js.size(); ++j) {
    out.parent_S[j] = js[j].anchor_parent_S.cwiseProduct(segment_factors(js[j].parent, s));
    out.child_S[j] = js[j].anchor_child_S.cwiseProduct(segment_factors(js[j].child, s));
  }
}

JointAnchors SegmentScaling::anchors(const Eigen::VectorXd& s) const {
  JointAnchors a;
  anchors(s, a);
  return a;
}

ModelSpec SegmentScaling::apply(const Eigen::VectorXd& s, const std::vector<Vec3>& marker_offsets_S) const {
  ModelSpec spec = base_.spec();
  for (std::size_t i = 0; i < spec.segments.size(); ++i) {
    const Vec3 f = segment_factors(static_cast<int>(i), s);
    ShapeSpec& sh = spec.segments[i].shape;
    switch (sh.type) {
      case ShapeType::kSphere:
        sh.radius_m *= std::cbrt(f.x() * f.y() * f.z());
        break;
      case ShapeType::kCapsule: {
        const int a = sh.axis;
        sh.length_m *= f[a];
        sh.radius_m *= std::sqrt(f[(a + 1) % 3] * f[(a + 2) % 3]);
        break;
      }
      case ShapeType::kBox:
        sh.size_m = sh.size_m.cwiseProduct(f);
        break;
    }
  }
  const JointAnchors a = anchors(s);
  for (std::size_t j = 0; j < spec.joints.size(); ++j) {
    spec.joints[j].anchor_parent_m = a.parent_S[j];
    spec.joints[j].anchor_child_m = a.child_S[j];
  }
  for (std::size_t i = 0; i < spec.markers.size() && i < marker_offsets_S.size(); ++i) spec.markers[i].offset_m = marker_offsets_S[i];
  return spec;
}

std::map<std::string, double> segment_lengths_m(const BodyModel& model) {
  std::vector<std::vector<Vec3>> centres(model.segments().size());
  for (const Joint& j : model.joints()) {
    centres[static_cast<std::size_t>(j.parent)].push_back(j.anchor_parent_S);
    centres[static_cast<std::size_t>(j.child)].push_back(j.anchor_child_S);
  }
  std::map<std::string, double> out;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (centres[i].size() < 2) continue;
    double best = 0.0;
    for (std::size_t a = 0; a < centres[i].size(); ++a)
      for (std::size_t b = a + 1; b < centres[i].size(); ++b) best = std::max(best, (centres[i][a] - centres[i][b]).norm());
    out[model.segments()[i].name] = best;
  }
  return out;
}

}  // namespace hdm
