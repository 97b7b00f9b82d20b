#include "hdm/model/body_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <unordered_map>

#include "hdm/core/error.h"

namespace hdm {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string join_names(const std::vector<std::string>& names, std::size_t max_count = 30) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max_count; ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  if (names.size() > max_count) out += fmt::format(", ... ({} in all)", names.size());
  return out;
}

bool finite(const Vec3& v) { return v.allFinite(); }

void check_shape(const SegmentSpec& s) {
  const auto& sh = s.shape;
  const std::string at = s.where.describe();
  auto positive = [&](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0.0)) fail("{}segment '{}': {} must be a positive number of metres, got {}", at, s.name, what, v);
  };
  switch (sh.type) {
    case ShapeType::kSphere:
      positive(sh.radius_m, "radius_m");
      break;
    case ShapeType::kCapsule:
      positive(sh.radius_m, "radius_m");
      if (!(std::isfinite(sh.length_m) && sh.length_m >= 0.0))
        fail("{}segment '{}': length_m must be >= 0 m (cylinder length without the caps), got {}", at, s.name, sh.length_m);
      if (sh.axis < 0 || sh.axis > 2) fail("{}segment '{}': capsule axis must be x, y or z", at, s.name);
      break;
    case ShapeType::kBox:
      for (int i = 0; i < 3; ++i) positive(sh.size_m[i], "size_m");
      break;
  }
  if (!(std::isfinite(s.density_kg_m3) && s.density_kg_m3 > 0.0))
    fail("{}segment '{}': density_kg_m3 must be positive, got {}", at, s.name, s.density_kg_m3);
  if (s.mass_kg && !(std::isfinite(*s.mass_kg) && *s.mass_kg > 0.0))
    fail("{}segment '{}': mass_kg must be positive, got {}", at, s.name, *s.mass_kg);
  if (s.mass_fraction && !(std::isfinite(*s.mass_fraction) && *s.mass_fraction > 0.0 && *s.mass_fraction < 1.0))
    fail("{}segment '{}': mass_fraction must be in (0, 1), got {}", at, s.name, *s.mass_fraction);
}

Vec3 unit_axis(const DofSpec& d, const JointSpec& j) {
  if (!finite(d.axis) || d.axis.norm() < 1e-9)
    fail("{}joint '{}', dof '{}': axis must be a non-zero vector", d.where.describe(), j.name, d.name);
  return d.axis.normalized();
}

}  // namespace

BodyModel BodyModel::compile(ModelSpec spec) {
  return rethrow_as<ModelError>([&] { return compile_checked(std::move(spec)); });
}

BodyModel BodyModel::compile_checked(ModelSpec spec) {
  BodyModel m;
  const std::string file_at = spec.where.describe();

  if (spec.segments.empty()) fail("{}model '{}' has no segments", file_at, spec.name);

  // Segments.
  std::unordered_map<std::string, int> seg_index;
  std::vector<std::string> seg_names;
  std::unordered_map<std::string, int> group_index;
  for (const auto& s : spec.segments) {
    if (s.name.empty()) fail("{}a segment has an empty name", s.where.describe());
    if (!seg_index.emplace(s.name, static_cast<int>(m.segments_.size())).second)
      fail("{}segment '{}' is defined twice", s.where.describe(), s.name);
    check_shape(s);
    Segment seg;
    seg.name = s.name;
    seg.shape = s.shape;
    seg.mass = shape_mass_properties(s.shape, s.density_kg_m3);
    if (s.mass_kg) seg.mass = scaled_to_mass(seg.mass, *s.mass_kg);
    if (!s.contact_group.empty()) {
      auto [it, inserted] = group_index.emplace(s.contact_group, static_cast<int>(m.contact_groups_.size()));
      if (inserted) m.contact_groups_.push_back({s.contact_group, {}});
      seg.contact_group = it->second;
      m.contact_groups_[static_cast<std::size_t>(it->second)].segments.push_back(static_cast<int>(m.segments_.size()));
    }
    m.segments_.push_back(std::move(seg));
    seg_names.push_back(s.name);
  }

  // Subject data.
  if (spec.subject.mass_kg && !(std::isfinite(*spec.subject.mass_kg) && *spec.subject.mass_kg > 0.0))
    fail("{}subject mass_kg must be a positive number of kilograms, got {}", file_at, *spec.subject.mass_kg);
  if (spec.subject.height_m && !(std::isfinite(*spec.subject.height_m) && *spec.subject.height_m > 0.3 && *spec.subject.height_m < 3.0))
    fail("{}subject height_m must be between 0.3 and 3 metres, got {}", file_at, *spec.subject.height_m);

  // Mass model.
  if (spec.mass_model == MassModel::kDeLeva) {
    if (!spec.subject.mass_kg)
      fail("{}the de Leva mass model needs the subject's body mass (subject.mass_kg or --mass KG)", file_at);
    double sum = 0.0;
    for (std::size_t i = 0; i < spec.segments.size(); ++i) {
      const auto& s = spec.segments[i];
      if (!s.mass_fraction)
        fail("{}segment '{}' has no mass_fraction, which the de Leva mass model needs for every segment", s.where.describe(), s.name);
      sum += *s.mass_fraction;
    }
    if (std::abs(sum - 1.0) > 1e-3)
      fail("{}segment mass fractions sum to {:.5f}, not 1; fix the mass_fraction values", file_at, sum);
    for (std::size_t i = 0; i < spec.segments.size(); ++i) {
      const double mass = *spec.segments[i].mass_fraction / sum * *spec.subject.mass_kg;
      m.segments_[i].mass = scaled_to_mass(m.segments_[i].mass, mass);
    }
  } else if (spec.subject.mass_kg) {
    double shape_total = 0.0;
    for (const auto& s : m.segments_) shape_total += s.mass.mass_kg;
    const double k = *spec.subject.mass_kg / shape_total;
    for (auto& s : m.segments_) s.mass = scaled_to_mass(s.mass, s.mass.mass_kg * k);
  }
  for (const auto& s : m.segments_) m.total_mass_kg_ += s.mass.mass_kg;

  // Joints and DOF.
  std::set<std::string> joint_names;
  std::unordered_map<std::string, int> dof_index;
  for (const auto& js : spec.joints) {
    const std::string at = js.where.describe();
    if (js.name.empty()) fail("{}a joint has an empty name", at);
    if (!joint_names.insert(js.name).second) fail("{}joint '{}' is defined twice", at, js.name);
    auto find = [&](const std::string& name, const char* role) {
      auto it = seg_index.find(name);
      if (it == seg_index.end())
        fail("{}joint '{}' names {} segment '{}', which is not defined (segments: {})", at, js.name, role, name, join_names(seg_names));
      return it->second;
    };
    Joint j;
    j.name = js.name;
    j.type = js.type;
    j.parent = find(js.parent, "parent");
    j.child = find(js.child, "child");
    if (j.parent == j.child) fail("{}joint '{}' connects segment '{}' to itself", at, js.name, js.parent);
    if (!finite(js.anchor_parent_m) || !finite(js.anchor_child_m)) fail("{}joint '{}': anchors must be finite", at, js.name);
    j.anchor_parent_S = js.anchor_parent_m;
    j.anchor_child_S = js.anchor_child_m;
    const int expected = hdm::dof_count(js.type);
    if (static_cast<int>(js.dofs.size()) != expected)
      fail("{}joint '{}' is a {} joint and needs {} dof entries, found {}", at, js.name, to_string(js.type), expected, js.dofs.size());
    j.first_dof = static_cast<int>(m.dofs_.size());
    j.dof_count = expected;
    auto& child_seg = m.segments_[static_cast<std::size_t>(j.child)];
    if (child_seg.parent_joint >= 0)
      fail("{}segment '{}' is the child of two joints ('{}' and '{}'); a body model is a tree", at, js.child,
           spec.joints[static_cast<std::size_t>(child_seg.parent_joint)].name, js.name);
    const int joint_id = static_cast<int>(m.joints_.size());
    child_seg.parent_joint = joint_id;
    m.segments_[static_cast<std::size_t>(j.parent)].child_joints.push_back(joint_id);

    std::vector<Vec3> axes;
    for (std::size_t k = 0; k < js.dofs.size(); ++k) {
      const auto& ds = js.dofs[k];
      const std::string dat = ds.where.line ? ds.where.describe() : at;
      if (ds.name.empty()) fail("{}joint '{}': dof {} has an empty name", dat, js.name, k + 1);
      if (!dof_index.emplace(ds.name, static_cast<int>(m.dofs_.size())).second)
        fail("{}dof '{}' is defined twice", dat, ds.name);
      if (!(std::isfinite(ds.lo_deg) && std::isfinite(ds.hi_deg)))
        fail("{}dof '{}': limits must be finite degrees", dat, ds.name);
      if (ds.lo_deg > ds.hi_deg)
        fail("{}dof '{}': lower limit {} deg is above upper limit {} deg; write limits_deg = [lo, hi]", dat, ds.name, ds.lo_deg, ds.hi_deg);
      if (ds.lo_deg < -180.0 || ds.hi_deg > 180.0)
        fail("{}dof '{}': limits must lie within [-180, 180] deg, got [{}, {}]", dat, ds.name, ds.lo_deg, ds.hi_deg);
      if (ds.preferred_deg < ds.lo_deg || ds.preferred_deg > ds.hi_deg)
        fail("{}dof '{}': preferred angle {} deg lies outside its limits [{}, {}]", dat, ds.name, ds.preferred_deg, ds.lo_deg, ds.hi_deg);
      if (!(std::isfinite(ds.stiffness_nm_per_rad) && ds.stiffness_nm_per_rad >= 0.0 && std::isfinite(ds.damping_nm_s_per_rad) &&
            ds.damping_nm_s_per_rad >= 0.0))
        fail("{}dof '{}': stiffness_nm_per_rad and damping_nm_s_per_rad must be finite and not negative, got {} and {}", dat, ds.name,
             ds.stiffness_nm_per_rad, ds.damping_nm_s_per_rad);
      for (std::size_t i = 0; i < ds.stiffness_profile.size(); ++i) {
        const auto& [t, f] = ds.stiffness_profile[i];
        if (!(std::isfinite(t) && std::isfinite(f) && f >= 0.0))
          fail("{}dof '{}': stiffness_profile entry {} must be [time_s, factor] with a finite time and a factor >= 0, got [{}, {}]", dat,
               ds.name, i + 1, t, f);
        if (i > 0 && !(t > ds.stiffness_profile[i - 1][0]))
          fail("{}dof '{}': stiffness_profile times must increase; entry {} ({} s) is not after entry {} ({} s)", dat, ds.name, i + 1, t,
               i, ds.stiffness_profile[i - 1][0]);
      }
      if (!ds.stiffness_profile.empty() && ds.stiffness_nm_per_rad == 0.0 && ds.damping_nm_s_per_rad == 0.0)
        fail("{}dof '{}': a stiffness_profile scales the DOF's stiffness_nm_per_rad and damping_nm_s_per_rad; give one of them", dat,
             ds.name);
      Dof d;
      d.name = ds.name;
      d.joint = joint_id;
      d.index_in_joint = static_cast<int>(k);
      d.axis = unit_axis(ds, js);
      d.lo_rad = ds.lo_deg * kDegToRad;
      d.hi_rad = ds.hi_deg * kDegToRad;
      d.preferred_rad = ds.preferred_deg * kDegToRad;
      d.stiffness_nm_per_rad = ds.stiffness_nm_per_rad;
      d.damping_nm_s_per_rad = ds.damping_nm_s_per_rad;
      d.stiffness_profile = ds.stiffness_profile;
      axes.push_back(d.axis);
      m.dofs_.push_back(std::move(d));
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (std::size_t b = a + 1; b < axes.size(); ++b) {
        if (std::abs(axes[a].dot(axes[b])) > 1e-6)
          fail("{}joint '{}': the axes of dof '{}' and '{}' must be perpendicular (dot product {:.3g})", at, js.name,
               js.dofs[a].name, js.dofs[b].name, axes[a].dot(axes[b]));
      }
    }
    m.joints_.push_back(std::move(j));
  }

  // Exactly one root, everything reachable from it.
  std::vector<int> roots;
  for (std::size_t i = 0; i < m.segments_.size(); ++i)
    if (m.segments_[i].parent_joint < 0) roots.push_back(static_cast<int>(i));
  if (roots.size() != 1) {
    std::vector<std::string> names;
    for (int r : roots) names.push_back(m.segments_[static_cast<std::size_t>(r)].name);
    fail("{}model '{}' must have exactly one root segment (one that is no joint's child); found {}: {}", file_at, spec.name,
         roots.size(), roots.empty() ? std::string("none, the joints form a loop") : join_names(names));
  }
  m.root_ = roots[0];
  std::vector<int> stack{m.root_};
  std::vector<bool> seen(m.segments_.size(), false);
  seen[static_cast<std::size_t>(m.root_)] = true;
  while (!stack.empty()) {
    const int s = stack.back();
    stack.pop_back();
    for (int j : m.segments_[static_cast<std::size_t>(s)].child_joints) {
      m.tree_order_.push_back(j);
      const int c = m.joints_[static_cast<std::size_t>(j)].child;
      if (seen[static_cast<std::size_t>(c)]) fail("{}model '{}': joints form a loop through segment '{}'", file_at, spec.name, m.segments_[static_cast<std::size_t>(c)].name);
      seen[static_cast<std::size_t>(c)] = true;
      stack.push_back(c);
    }
  }
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (!seen[i]) fail("{}segment '{}' is not connected to the root segment '{}' (joints form a loop)", spec.segments[i].where.describe(), m.segments_[i].name, m.segments_[static_cast<std::size_t>(m.root_)].name);
  }

  // Markers.
  std::set<std::string> marker_names;
  for (const auto& ms : spec.markers) {
    const std::string at = ms.where.describe();
    if (ms.name.empty()) fail("{}a marker has an empty name", at);
    if (!marker_names.insert(ms.name).second) fail("{}marker '{}' is defined twice", at, ms.name);
    auto it = seg_index.find(ms.segment);
    if (it == seg_index.end())
      fail("{}marker '{}' sits on segment '{}', which is not defined (segments: {})", at, ms.name, ms.segment, join_names(seg_names));
    if (!finite(ms.offset_m) || ms.offset_m.norm() > 1.0)
      fail("{}marker '{}': offset_m must be finite and within 1 m of the segment centre", at, ms.name);
    m.markers_.push_back({ms.name, it->second, ms.offset_m});
  }

  // Joint-centre rules.
  std::set<std::string> ruled;
  for (const JointCentreSpec& js : spec.joint_centres) {
    const std::string at = js.where.describe();
    const char* rule = to_string(js.rule);
    auto jt = std::find_if(m.joints_.begin(), m.joints_.end(), [&](const Joint& j) { return j.name == js.joint; });
    if (jt == m.joints_.end()) {
      std::vector<std::string> names;
      for (const Joint& j : m.joints_) names.push_back(j.name);
      fail("{}joint centre '{}' ({}): the model has no joint '{}' (joints: {})", at, js.joint, rule, js.joint, join_names(names));
    }
    if (!ruled.insert(js.joint).second) fail("{}joint centre '{}': the joint has two joint-centre rules; keep one", at, js.joint);
    const std::size_t n = js.markers.size();
    const bool hip = js.rule == JointCentreRule::kHarrington || js.rule == JointCentreRule::kBell;
    if (js.rule == JointCentreRule::kMidpoint && n != 2)
      fail("{}joint centre '{}' (midpoint): name two markers (lateral and medial), got {}", at, js.joint, n);
    if (js.rule == JointCentreRule::kMarker && n != 1)
      fail("{}joint centre '{}' (marker): name one virtual marker at the joint centre, got {}", at, js.joint, n);
    if (hip && n != 3 && n != 4)
      fail("{}joint centre '{}' ({}): name the left and right ASIS, then the left and right PSIS or one sacral marker (3 or 4 "
           "markers), got {}",
           at, js.joint, rule, n);
    for (const std::string& name : js.markers) {
      if (name.empty()) fail("{}joint centre '{}': a marker name is empty", at, js.joint);
      if (js.rule == JointCentreRule::kMarker) continue;  // a virtual marker: a trial label, not a skin marker of the set
      const auto mk = std::find_if(m.markers_.begin(), m.markers_.end(), [&](const Marker& x) { return x.name == name; });
      if (mk == m.markers_.end())
        fail("{}joint centre '{}' ({}): marker '{}' is not a marker of the model or marker set; add it to [[markers]]", at, js.joint, rule,
             name);
      if (hip && mk->segment != jt->parent)
        fail("{}joint centre '{}' ({}): marker '{}' sits on segment '{}', not on the joint's parent '{}' (the pelvis markers)", at,
             js.joint, rule, name, m.segments_[static_cast<std::size_t>(mk->segment)].name,
             m.segments_[static_cast<std::size_t>(jt->parent)].name);
    }
    if (!(std::isfinite(js.sigma_m) && js.sigma_m >= 0.0))
      fail("{}joint centre '{}': sigma_m must be a non-negative number of metres (0: the rule's default), got {}", at, js.joint, js.sigma_m);
    JointCentre jc;
    jc.joint = static_cast<int>(jt - m.joints_.begin());
    jc.rule = js.rule;
    jc.markers = js.markers;
    jc.sigma_m = js.sigma_m > 0.0 ? js.sigma_m : default_sigma_m(js.rule);
    if (hip) {
      if (std::abs(jt->anchor_parent_S.x()) < 1e-6)
        fail("{}joint centre '{}' ({}): the joint sits on the parent's mid-plane (x = 0), so it is no hip of a side", at, js.joint, rule);
      jc.side = jt->anchor_parent_S.x() > 0 ? 1.0 : -1.0;
    }
    m.joint_centres_.push_back(std::move(jc));
  }

  // Reference pose: every segment parallel to the world, the lowest point on the floor.
  std::vector<Vec3> p(m.segments_.size(), Vec3::Zero());
  for (int j : m.tree_order_) {
    const auto& jt = m.joints_[static_cast<std::size_t>(j)];
    p[static_cast<std::size_t>(jt.child)] = p[static_cast<std::size_t>(jt.parent)] + jt.anchor_parent_S - jt.anchor_child_S;
  }
  double lowest = 1e300;
  double highest = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& sh = m.segments_[i].shape;
    lowest = std::min(lowest, shape_lowest_z(sh, p[i], Mat3::Identity()));
    highest = std::max(highest, -shape_lowest_z(sh, -p[i], Mat3::Identity()));
  }
  m.reference_root_position_W_ = Vec3(0.0, 0.0, -lowest);
  m.reference_height_m_ = highest - lowest;

  m.spec_ = std::move(spec);
  return m;
}

std::optional<int> BodyModel::find_segment(std::string_view name) const {
  for (std::size_t i = 0; i < segments_.size(); ++i)
    if (segments_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> BodyModel::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> BodyModel::find_dof(std::string_view name) const {
  for (std::size_t i = 0; i < dofs_.size(); ++i)
    if (dofs_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> BodyModel::find_marker(std::string_view name) const {
  for (std::size_t i = 0; i < markers_.size(); ++i)
    if (markers_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

int BodyModel::segment_index(std::string_view name) const {
  if (auto i = find_segment(name)) return *i;
  std::vector<std::string> names;
  for (const auto& s : segments_) names.push_back(s.name);
  fail("model '{}' has no segment '{}' (segments: {})", spec_.name, name, join_names(names));
}

ModelSpec with_markers(ModelSpec spec, std::vector<MarkerSpec> markers) {
  spec.markers = std::move(markers);
  return spec;
}

std::string SourceLocation::describe() const {
  if (file.empty() && line == 0) return {};
  if (line == 0) return file + ": ";
  return fmt::format("{}:{}: ", file.empty() ? std::string("<model>") : file, line);
}

const char* to_string(ShapeType type) {
  switch (type) {
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kCapsule: return "capsule";
    case ShapeType::kBox: return "box";
  }
  return "?";
}

const char* to_string(JointType type) {
  switch (type) {
    case JointType::kBall: return "ball";
    case JointType::kUniversal: return "universal";
    case JointType::kHinge: return "hinge";
  }
  return "?";
}

const char* to_string(MassModel model) {
  switch (model) {
    case MassModel::kShapes: return "shapes";
    case MassModel::kDeLeva: return "deleva";
  }
  return "?";
}

const char* to_string(JointCentreRule rule) {
  switch (rule) {
    case JointCentreRule::kMidpoint: return "midpoint";
    case JointCentreRule::kMarker: return "marker";
    case JointCentreRule::kHarrington: return "harrington";
    case JointCentreRule::kBell: return "bell";
  }
  return "?";
}

double default_sigma_m(JointCentreRule rule) {
  switch (rule) {
    case JointCentreRule::kMidpoint: return 0.001;  // the epicondyles' or malleoli's midpoint is the centre's definition
    case JointCentreRule::kMarker: return 0.003;
    case JointCentreRule::kHarrington: return 0.010;
    case JointCentreRule::kBell: return 0.015;
  }
  return 0.01;
}

int dof_count(JointType type) {
  switch (type) {
    case JointType::kBall: return 3;
    case JointType::kUniversal: return 2;
    case JointType::kHinge: return 1;
  }
  return 0;
}

}  // namespace hdm
