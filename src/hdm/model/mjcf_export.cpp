#include "hdm/model/mjcf_export.h"

#include <fmt/format.h>

#include <cmath>

#include "hdm/core/file_util.h"
#include "hdm/core/rotation.h"
#include "hdm/core/version.h"
#include "hdm/model/xml_text_internal.h"

namespace hdm {

namespace {

// Segments depth first from the root, children in the order of their joints: MuJoCo's body order.
void depth_first(const BodyModel& model, int segment, std::vector<int>& out) {
  out.push_back(segment);
  for (int j : model.segments()[static_cast<std::size_t>(segment)].child_joints)
    depth_first(model, model.joints()[static_cast<std::size_t>(j)].child, out);
}

std::string geom(const ShapeSpec& s) {
  switch (s.type) {
    case ShapeType::kSphere:
      return fmt::format(R"(<geom type="sphere" size="{}"/>)", xml_text::number(s.radius_m));
    case ShapeType::kBox:
      return fmt::format(R"(<geom type="box" size="{}"/>)", xml_text::vec(0.5 * s.size_m));
    case ShapeType::kCapsule: {
      Vec3 half = Vec3::Zero();
      half[s.axis] = 0.5 * s.length_m;
      return fmt::format(R"(<geom type="capsule" size="{}" fromto="{} {}"/>)", xml_text::number(s.radius_m), xml_text::vec(-half),
                         xml_text::vec(half));
    }
  }
  return "";
}

void write_body(const BodyModel& model, int segment, int depth, std::string& out) {
  const Segment& seg = model.segments()[static_cast<std::size_t>(segment)];
  const std::string indent(static_cast<std::size_t>(2 * depth + 4), ' ');
  Vec3 pos = model.reference_root_position_W();
  if (seg.parent_joint >= 0) {
    const Joint& j = model.joints()[static_cast<std::size_t>(seg.parent_joint)];
    pos = j.anchor_parent_S - j.anchor_child_S;
  }
  out += fmt::format("{}<body name=\"{}\" pos=\"{}\">\n", indent, xml_text::attribute(seg.name), xml_text::vec(pos));
  if (seg.parent_joint < 0) {
    out += indent + "  <freejoint name=\"root\"/>\n";
  } else {
    const Joint& j = model.joints()[static_cast<std::size_t>(seg.parent_joint)];
    if (j.type == JointType::kBall) {
      out += fmt::format("{}  <joint name=\"{}\" type=\"ball\" pos=\"{}\"/>\n", indent, xml_text::attribute(j.name),
                         xml_text::vec(j.anchor_child_S));
    } else {
      for (int d = 0; d < j.dof_count; ++d) {
        const Dof& dof = model.dofs()[static_cast<std::size_t>(j.first_dof + d)];
        out += fmt::format("{}  <joint name=\"{}\" type=\"hinge\" pos=\"{}\" axis=\"{}\" range=\"{} {}\"/>\n", indent,
                           xml_text::attribute(dof.name), xml_text::vec(j.anchor_child_S), xml_text::vec(dof.axis),
                           xml_text::number(dof.lo_rad), xml_text::number(dof.hi_rad));
      }
    }
  }
  const Mat3& I = seg.mass.inertia_kg_m2;
  out += fmt::format("{}  <inertial pos=\"0 0 0\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n", indent,
                     xml_text::number(seg.mass.mass_kg), xml_text::number(I(0, 0)), xml_text::number(I(1, 1)), xml_text::number(I(2, 2)),
                     xml_text::number(I(0, 1)), xml_text::number(I(0, 2)), xml_text::number(I(1, 2)));
  out += indent + "  " + geom(seg.shape) + "\n";
  for (const Marker& m : model.markers())
    if (m.segment == segment)
      out += fmt::format("{}  <site name=\"marker_{}\" pos=\"{}\" size=\"0.008\"/>\n", indent, xml_text::attribute(m.name),
                         xml_text::vec(m.offset_S));
  for (int j : seg.child_joints) write_body(model, model.joints()[static_cast<std::size_t>(j)].child, depth + 1, out);
  out += indent + "</body>\n";
}

}  // namespace

std::string mjcf_from_model(const BodyModel& model, const Vec3& gravity_m_s2) {
  std::string out = fmt::format(
      "<mujoco model=\"{}\">\n"
      "  <!-- Exported by hdm {} from the body model '{}': {} segments, {} DOF. SI units, z up, radians. Each body's frame is the "
      "segment's, at its centre of mass; exact masses and inertias (the geoms add none). docs/model.md gives the DOF. -->\n"
      "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n"
      "  <option gravity=\"{}\"/>\n"
      "  <default>\n    <geom contype=\"0\" conaffinity=\"0\" rgba=\"0.75 0.65 0.55 1\"/>\n  </default>\n"
      "  <worldbody>\n",
      xml_text::attribute(model.name()), kVersion, xml_text::attribute(model.name()), model.segments().size(), model.dof_count(),
      xml_text::vec(gravity_m_s2));
  write_body(model, model.root_segment(), 0, out);
  out += "  </worldbody>\n</mujoco>\n";
  return out;
}

void write_mjcf(const std::string& path, const BodyModel& model, const Vec3& gravity_m_s2) {
  write_text_file(path, mjcf_from_model(model, gravity_m_s2));
}

std::vector<double> mjcf_qpos(const BodyModel& model, const Pose& pose) {
  std::vector<int> order;
  depth_first(model, model.root_segment(), order);
  std::vector<double> q;
  const Quat r = pose.root_orientation_W.normalized();
  for (double v : {pose.root_position_W.x(), pose.root_position_W.y(), pose.root_position_W.z(), r.w(), r.x(), r.y(), r.z()})
    q.push_back(v);
  for (int s : order) {
    const int ji = model.segments()[static_cast<std::size_t>(s)].parent_joint;
    if (ji < 0) continue;
    const Joint& j = model.joints()[static_cast<std::size_t>(ji)];
    const double* angles = pose.q.data() + j.first_dof;
    if (j.type == JointType::kBall) {
      const Quat b(joint_rotation(model, j, angles));
      for (double v : {b.w(), b.x(), b.y(), b.z()}) q.push_back(v);
    } else {
      for (int d = 0; d < j.dof_count; ++d) q.push_back(angles[d]);
    }
  }
  return q;
}

}  // namespace hdm
