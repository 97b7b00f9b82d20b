#include "hdm/model/model_json.h"

#include <nlohmann/json.hpp>

#include <numbers>

namespace hdm {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

nlohmann::json model_to_json(const BodyModel& model) {
  nlohmann::json j;
  j["name"] = model.name();
  j["mass_kg"] = model.total_mass_kg();
  j["height_m"] = model.reference_height_m();
  j["dof"] = model.dof_count();
  j["root_dof"] = 6;
  j["mass_model"] = to_string(model.spec().mass_model);
  j["root_segment"] = model.segments()[static_cast<std::size_t>(model.root_segment())].name;
  auto& segs = j["segments"] = nlohmann::json::array();
  for (const Segment& s : model.segments()) {
    nlohmann::json o{{"name", s.name}, {"shape", to_string(s.shape.type)}, {"mass_kg", s.mass.mass_kg}};
    switch (s.shape.type) {
      case ShapeType::kSphere: o["radius_m"] = s.shape.radius_m; break;
      case ShapeType::kCapsule:
        o["radius_m"] = s.shape.radius_m;
        o["length_m"] = s.shape.length_m;
        o["axis"] = std::string(1, "xyz"[s.shape.axis]);
        break;
      case ShapeType::kBox: o["size_m"] = vec(s.shape.size_m); break;
    }
    const Mat3& I = s.mass.inertia_kg_m2;
    o["inertia_kg_m2"] = {vec(I.row(0).transpose()), vec(I.row(1).transpose()), vec(I.row(2).transpose())};
    o["parent_joint"] = s.parent_joint >= 0 ? nlohmann::json(model.joints()[static_cast<std::size_t>(s.parent_joint)].name) : nlohmann::json(nullptr);
    if (s.contact_group >= 0) o["contact_group"] = model.contact_groups()[static_cast<std::size_t>(s.contact_group)].name;
    segs.push_back(std::move(o));
  }
  auto& joints = j["joints"] = nlohmann::json::array();
  for (const Joint& jt : model.joints()) {
    nlohmann::json o{{"name", jt.name},
                     {"type", to_string(jt.type)},
                     {"parent", model.segments()[static_cast<std::size_t>(jt.parent)].name},
                     {"child", model.segments()[static_cast<std::size_t>(jt.child)].name},
                     {"anchor_parent_m", vec(jt.anchor_parent_S)},
                     {"anchor_child_m", vec(jt.anchor_child_S)}};
    auto& dofs = o["dofs"] = nlohmann::json::array();
    for (int k = 0; k < jt.dof_count; ++k) {
      const Dof& d = model.dofs()[static_cast<std::size_t>(jt.first_dof + k)];
      dofs.push_back({{"name", d.name},
                      {"axis", vec(d.axis)},
                      {"lo_deg", d.lo_rad * kRadToDeg},
                      {"hi_deg", d.hi_rad * kRadToDeg},
                      {"preferred_deg", d.preferred_rad * kRadToDeg}});
      if (d.stiffness_nm_per_rad != 0.0 || d.damping_nm_s_per_rad != 0.0) {
        dofs.back()["stiffness_nm_per_rad"] = d.stiffness_nm_per_rad;
        dofs.back()["damping_nm_s_per_rad"] = d.damping_nm_s_per_rad;
        if (!d.stiffness_profile.empty()) dofs.back()["stiffness_profile"] = d.stiffness_profile;
      }
    }
    joints.push_back(std::move(o));
  }
  auto& markers = j["markers"] = nlohmann::json::array();
  for (const Marker& m : model.markers())
    markers.push_back({{"name", m.name}, {"segment", model.segments()[static_cast<std::size_t>(m.segment)].name}, {"offset_m", vec(m.offset_S)}});
  return j;
}

}  // namespace hdm
