#include "hdm/view/view_edits.h"

#include <algorithm>
#include <cmath>

#include "hdm/calibrate/segment_scaling.h"
#include "hdm/core/error.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

// Compiles the edited spec (its checks are the model file's) and puts it in the session.
void adopt(ViewSession& s, ModelSpec spec) {
  s.model = std::make_shared<const BodyModel>(BodyModel::compile(std::move(spec)));
  s.fit.reset();  // a fit of the model before
  ++s.model_edits;
}

void check_frame(const ViewSession& s, int frame) {
  if (frame < 0 || frame >= s.frames()) fail("hdm view: frame {} is not one of the trial's {} frames (0 to {})", frame, s.frames(), s.frames() - 1);
}

MarkerSpec& spec_marker(ModelSpec& spec, const std::string& name, const std::string& model_name) {
  for (MarkerSpec& m : spec.markers)
    if (m.name == name) return m;
  fail("hdm view: '{}' is not a marker of model '{}'", name, model_name);
}

}  // namespace

void set_view_marker(ViewSession& s, const std::string& marker, const std::string& segment, const std::optional<Vec3>& offset_m, int frame) {
  const BodyModel& model = *s.model;
  const auto k = model.find_marker(marker);
  if (!k) fail("hdm view: '{}' is not a marker of model '{}'", marker, model.name());
  const int seg = model.segment_index(segment);  // throws listing the segments
  ModelSpec spec = model.spec();
  MarkerSpec& m = spec_marker(spec, marker, model.name());
  m.segment = segment;
  if (offset_m) {
    if (!offset_m->allFinite()) fail("hdm view: marker {}'s offset must be three finite numbers (m)", marker);
    m.offset_m = *offset_m;
  } else {
    check_frame(s, frame);
    SegmentPoses sp;
    forward_kinematics(model, s.track.poses[static_cast<std::size_t>(frame)], sp);
    const Vec3 world = marker_positions(model, sp)[static_cast<std::size_t>(*k)];
    m.offset_m = sp.R_W[static_cast<std::size_t>(seg)].transpose() * (world - sp.p_W[static_cast<std::size_t>(seg)]);
  }
  adopt(s, std::move(spec));
}

std::vector<std::string> anchor_view_markers(ViewSession& s, const std::vector<std::string>& markers, int frame) {
  const BodyModel& model = *s.model;
  check_frame(s, frame);
  if (s.measured.markers() == 0) fail("hdm view: the analysed trial ({}) is not readable here, so no marker can be anchored", s.trial_path);
  for (const std::string& name : markers)
    if (!model.find_marker(name)) fail("hdm view: '{}' is not a marker of model '{}'", name, model.name());
  SegmentPoses sp;
  forward_kinematics(model, s.track.poses[static_cast<std::size_t>(frame)], sp);
  ModelSpec spec = model.spec();
  std::vector<std::string> moved;
  for (const Marker& mk : model.markers()) {
    const bool asked = std::find(markers.begin(), markers.end(), mk.name) != markers.end();
    if (!markers.empty() && !asked) continue;
    const auto j = s.measured.find(mk.name);
    const Vec3 seen = j ? s.measured.at(frame, *j) : Vec3::Constant(NAN);
    if (!seen.allFinite()) {
      if (asked) fail("hdm view: the trial did not see marker {} at frame {}; anchor it at a frame where it is seen", mk.name, frame);
      continue;
    }
    const auto seg = static_cast<std::size_t>(mk.segment);
    spec_marker(spec, mk.name, model.name()).offset_m = sp.R_W[seg].transpose() * (seen - sp.p_W[seg]);
    moved.push_back(mk.name);
  }
  if (moved.empty()) fail("hdm view: no model marker was seen at frame {}", frame);
  adopt(s, std::move(spec));
  return moved;
}

void set_view_dof_range(ViewSession& s, const std::string& dof, double lo_deg, double hi_deg) {
  const BodyModel& model = *s.model;
  if (!std::isfinite(lo_deg) || !std::isfinite(hi_deg)) fail("hdm view: {}'s range must be two finite angles (deg)", dof);
  ModelSpec spec = model.spec();
  for (JointSpec& j : spec.joints)
    for (DofSpec& d : j.dofs)
      if (d.name == dof) {
        d.lo_deg = lo_deg;
        d.hi_deg = hi_deg;
        adopt(s, std::move(spec));
        return;
      }
  fail("hdm view: '{}' is not a DOF of model '{}'", dof, model.name());
}

void set_view_segment_length(ViewSession& s, const std::string& segment, double length_m) {
  const BodyModel& model = *s.model;
  const int seg = model.segment_index(segment);
  const auto lengths = segment_lengths_m(model);
  const auto it = lengths.find(segment);
  if (it == lengths.end() || it->second <= 0.0)
    fail("hdm view: segment {} has fewer than two joint centres, so it has no length to set; edit its shape in the model file", segment);
  if (!std::isfinite(length_m) || length_m <= 0.0) fail("hdm view: {}'s length must be a positive number of metres, not {}", segment, length_m);
  const SegmentScaling scaling(model, /*symmetric=*/false);
  Eigen::VectorXd factors = Eigen::VectorXd::Ones(scaling.size());
  for (int axis = 0; axis < 3; ++axis)
    if (const int p = scaling.parameter_index(seg, axis); p >= 0) factors[p] = length_m / it->second;
  std::vector<Vec3> offsets;
  for (const Marker& m : model.markers())
    offsets.push_back(m.segment == seg ? Vec3(m.offset_S.cwiseProduct(scaling.segment_factors(seg, factors))) : m.offset_S);
  adopt(s, scaling.apply(factors, offsets));
}

}  // namespace hdm
