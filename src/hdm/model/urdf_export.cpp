#include "hdm/model/urdf_export.h"

#include <fmt/format.h>

#include "hdm/core/file_util.h"
#include "hdm/core/version.h"
#include "hdm/model/xml_text_internal.h"

namespace hdm {

namespace {

std::string visuals(const ShapeSpec& s, const Vec3& centre) {
  const auto visual = [&](const Vec3& at, const std::string& rpy, const std::string& geometry) {
    return fmt::format("    <visual><origin xyz=\"{}\" rpy=\"{}\"/><geometry>{}</geometry></visual>\n", xml_text::vec(at), rpy, geometry);
  };
  switch (s.type) {
    case ShapeType::kSphere:
      return visual(centre, "0 0 0", fmt::format("<sphere radius=\"{}\"/>", xml_text::number(s.radius_m)));
    case ShapeType::kBox:
      return visual(centre, "0 0 0", fmt::format("<box size=\"{}\"/>", xml_text::vec(s.size_m)));
    case ShapeType::kCapsule: {
      // URDF's cylinder lies along its z axis: turn it onto the capsule's axis.
      const std::string rpy = s.axis == 0 ? "0 1.5707963267948966 0" : s.axis == 1 ? "1.5707963267948966 0 0" : "0 0 0";
      Vec3 half = Vec3::Zero();
      half[s.axis] = 0.5 * s.length_m;
      return visual(centre, rpy,
                    fmt::format("<cylinder radius=\"{}\" length=\"{}\"/>", xml_text::number(s.radius_m), xml_text::number(s.length_m))) +
             visual(centre + half, "0 0 0", fmt::format("<sphere radius=\"{}\"/>", xml_text::number(s.radius_m))) +
             visual(centre - half, "0 0 0", fmt::format("<sphere radius=\"{}\"/>", xml_text::number(s.radius_m)));
    }
  }
  return "";
}

}  // namespace

std::string urdf_from_model(const BodyModel& model) {
  std::string out = fmt::format(
      "<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n"
      "  <!-- Exported by hdm {} from the body model '{}'. SI units, z up. Ball joints are three revolutes about their DOF axes in "
      "sequence (Euler angles, not hdm's rotation-vector DOF); universal and hinge joints are exact. src/hdm/model/urdf_export.h -->\n",
      xml_text::attribute(model.name()), kVersion, xml_text::attribute(model.name()));
  for (std::size_t si = 0; si < model.segments().size(); ++si) {
    const Segment& s = model.segments()[si];
    // The link frame sits at the parent joint's centre; the centre of mass is -anchor_child_S from it.
    const Vec3 com = s.parent_joint >= 0 ? Vec3(-model.joints()[static_cast<std::size_t>(s.parent_joint)].anchor_child_S) : Vec3::Zero();
    const Mat3& I = s.mass.inertia_kg_m2;
    out += fmt::format("  <link name=\"{}\">\n", xml_text::attribute(s.name));
    out += fmt::format(
        "    <inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" "
        "iyz=\"{}\" "
        "izz=\"{}\"/></inertial>\n",
        xml_text::vec(com), xml_text::number(s.mass.mass_kg), xml_text::number(I(0, 0)), xml_text::number(I(0, 1)),
        xml_text::number(I(0, 2)), xml_text::number(I(1, 1)), xml_text::number(I(1, 2)), xml_text::number(I(2, 2)));
    out += visuals(s.shape, com);
    out += "  </link>\n";
  }
  for (const Joint& j : model.joints()) {
    const Segment& parent = model.segments()[static_cast<std::size_t>(j.parent)];
    const Vec3 parent_origin =
        parent.parent_joint >= 0 ? model.joints()[static_cast<std::size_t>(parent.parent_joint)].anchor_child_S : Vec3::Zero();
    std::string from = parent.name;
    for (int d = 0; d < j.dof_count; ++d) {
      const Dof& dof = model.dofs()[static_cast<std::size_t>(j.first_dof + d)];
      const bool last = d + 1 == j.dof_count;
      const std::string to = last ? model.segments()[static_cast<std::size_t>(j.child)].name : fmt::format("{}_link{}", j.name, d + 1);
      if (!last) out += fmt::format("  <link name=\"{}\"/>\n", xml_text::attribute(to));
      out += fmt::format(
          "  <joint name=\"{}\" type=\"revolute\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n"
          "    <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n    <axis xyz=\"{}\"/>\n"
          "    <limit lower=\"{}\" upper=\"{}\" effort=\"1000\" velocity=\"100\"/>\n  </joint>\n",
          xml_text::attribute(dof.name), xml_text::attribute(from), xml_text::attribute(to),
          xml_text::vec(d == 0 ? Vec3(j.anchor_parent_S - parent_origin) : Vec3::Zero()), xml_text::vec(dof.axis),
          xml_text::number(dof.lo_rad), xml_text::number(dof.hi_rad));
      from = to;
    }
  }
  return out + "</robot>\n";
}

void write_urdf(const std::string& path, const BodyModel& model) {
  write_text_file(path, urdf_from_model(model));
}

}  // namespace hdm
