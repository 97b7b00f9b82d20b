#include "hdm/model/osim_export.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/version.h"
#include "hdm/io/axes.h"
#include "hdm/model/opensim_coordinates.h"
#include "hdm/model/xml_text_internal.h"

namespace hdm {

namespace {

using xml_text::attribute;
using xml_text::number;
using xml_text::vec;

// A segment-frame vector in OpenSim-style components (opensim_coordinates.h): C^T v.
Vec3 os(const Vec3& v_S) {
  return opensim_axes().transpose() * v_S;
}

// A unit vector perpendicular to a (and to b when b is not parallel to a).
Vec3 perpendicular(const Vec3& a, const Vec3& b) {
  Vec3 p = a.cross(b);
  if (p.norm() < 1e-9) p = a.cross(std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY());
  return p.normalized();
}

struct Axis {
  Vec3 axis;
  std::string coordinate;  // "" for a constant 0
};

std::string transform_axis(const std::string& name, const Axis& a, const std::string& indent) {
  std::string out = fmt::format("{}<TransformAxis name=\"{}\">\n{}  <coordinates>{}</coordinates>\n{}  <axis>{}</axis>\n", indent, name,
                                indent, attribute(a.coordinate), indent, vec(a.axis));
  if (a.coordinate.empty())
    out += fmt::format("{}  <Constant name=\"function\">\n{}    <value>0</value>\n{}  </Constant>\n", indent, indent, indent);
  else
    out += fmt::format("{}  <LinearFunction name=\"function\">\n{}    <coefficients>1 0</coefficients>\n{}  </LinearFunction>\n", indent,
                       indent, indent);
  return out + indent + "</TransformAxis>\n";
}

struct CoordinateOut {
  std::string name;
  double default_value = 0.0, lo = 0.0, hi = 0.0;
};

std::string coordinate_xml(const CoordinateOut& c, const std::string& indent) {
  return fmt::format(
      "{0}<Coordinate name=\"{1}\">\n{0}  <default_value>{2}</default_value>\n{0}  <default_speed_value>0</default_speed_value>\n"
      "{0}  <range>{3} {4}</range>\n{0}  <clamped>false</clamped>\n{0}  <locked>false</locked>\n{0}  <prescribed>false</prescribed>\n"
      "{0}</Coordinate>\n",
      indent, attribute(c.name), number(c.default_value), number(c.lo), number(c.hi));
}

std::string offset_frame(const std::string& name, const std::string& parent_path, const Vec3& translation, const std::string& indent) {
  return fmt::format(
      "{0}<PhysicalOffsetFrame name=\"{1}\">\n{0}  <socket_parent>{2}</socket_parent>\n{0}  <translation>{3}</translation>\n"
      "{0}  <orientation>0 0 0</orientation>\n{0}</PhysicalOffsetFrame>\n",
      indent, attribute(name), attribute(parent_path), vec(translation));
}

std::string geometry(const Segment& seg, const std::string& indent) {
  const ShapeSpec& s = seg.shape;
  const std::string head = fmt::format("{}  <socket_frame>..</socket_frame>\n", indent);
  const std::string look = fmt::format("{0}  <Appearance>\n{0}    <color>0.75 0.65 0.55</color>\n{0}  </Appearance>\n", indent);
  switch (s.type) {
    case ShapeType::kSphere:
      return fmt::format("{0}<Sphere name=\"{1}_geom\">\n{2}{3}{0}  <radius>{4}</radius>\n{0}</Sphere>\n", indent, attribute(seg.name),
                         head, look, number(s.radius_m));
    case ShapeType::kBox:
      return fmt::format("{0}<Brick name=\"{1}_geom\">\n{2}{3}{0}  <half_lengths>{4}</half_lengths>\n{0}</Brick>\n", indent,
                         attribute(seg.name), head, look, vec(os(0.5 * s.size_m).cwiseAbs()));
    case ShapeType::kCapsule: {
      Vec3 radii = Vec3::Constant(s.radius_m);
      radii[s.axis] += 0.5 * s.length_m;
      return fmt::format("{0}<Ellipsoid name=\"{1}_geom\">\n{2}{3}{0}  <radii>{4}</radii>\n{0}</Ellipsoid>\n", indent, attribute(seg.name),
                         head, look, vec(os(radii).cwiseAbs()));
    }
  }
  return "";
}

// The range of a Cardan coordinate: the range of the joint's DOF about the same OpenSim axis, its sign
// taken into account; a full turn when no DOF is about that axis.
std::pair<double, double> cardan_range(const BodyModel& model, const Joint& j, int component, double sign) {
  const int os_index = component == 0 ? 2 : component == 1 ? 0 : 1;  // Z, X, Y
  for (int d = j.first_dof; d < j.first_dof + j.dof_count; ++d) {
    const Dof& dof = model.dofs()[static_cast<std::size_t>(d)];
    const Vec3 a = os(dof.axis);
    Eigen::Index dominant = 0;
    a.cwiseAbs().maxCoeff(&dominant);
    if (dominant != os_index) continue;
    const double s = sign * (a[dominant] > 0 ? 1.0 : -1.0);
    return s > 0 ? std::pair{dof.lo_rad, dof.hi_rad} : std::pair{-dof.hi_rad, -dof.lo_rad};
  }
  return {-std::numbers::pi, std::numbers::pi};
}

}  // namespace

std::string osim_from_model(const BodyModel& model, const Vec3& gravity_m_s2) {
  const OpenSimCoordinates map(model);
  // Default values: the reference pose, facing the ground's +x at its origin.
  std::vector<double> defaults(static_cast<std::size_t>(map.size()));
  {
    const Pose ref = reference_pose(model);
    map.coordinates(ref, forward_kinematics(model, ref), defaults.data());
    for (int i = 0; i < map.size(); ++i) {
      const auto& it = map.item(i);
      if ((it.kind == OpenSimCoordinates::Kind::kPelvisRotation && it.component == 2) ||
          (it.kind == OpenSimCoordinates::Kind::kPelvisTranslation && it.component != 1))
        defaults[static_cast<std::size_t>(i)] = 0.0;
    }
  }
  auto out_coordinate = [&](int i, double lo, double hi) {
    return CoordinateOut{map.names()[static_cast<std::size_t>(i)], defaults[static_cast<std::size_t>(i)], lo, hi};
  };

  const std::string I3(12, ' ');
  std::string bodies;
  for (std::size_t s = 0; s < model.segments().size(); ++s) {
    const Segment& seg = model.segments()[s];
    const Mat3 I = opensim_axes().transpose() * seg.mass.inertia_kg_m2 * opensim_axes();
    bodies += fmt::format(
        "{0}<Body name=\"{1}\">\n{0}  <attached_geometry>\n{2}{0}  </attached_geometry>\n{0}  <mass>{3}</mass>\n"
        "{0}  <mass_center>0 0 0</mass_center>\n{0}  <inertia>{4} {5} {6} {7} {8} {9}</inertia>\n{0}</Body>\n",
        I3, attribute(seg.name), geometry(seg, I3 + "    "), number(seg.mass.mass_kg), number(I(0, 0)), number(I(1, 1)), number(I(2, 2)),
        number(I(0, 1)), number(I(0, 2)), number(I(1, 2)));
  }

  auto joint_xml = [&](const std::string& name, const std::string& parent_name, const std::string& parent_path, const Vec3& parent_at,
                       const std::string& child_name, const Vec3& child_at, const std::vector<CoordinateOut>& coordinates,
                       const std::array<Axis, 3>& rotations, const std::array<Axis, 3>& translations) {
    std::string out = fmt::format(
        "{0}<CustomJoint name=\"{1}\">\n{0}  <socket_parent_frame>{2}_offset</socket_parent_frame>\n"
        "{0}  <socket_child_frame>{3}_offset</socket_child_frame>\n{0}  <coordinates>\n",
        I3, attribute(name), attribute(parent_name), attribute(child_name));
    for (const CoordinateOut& c : coordinates) out += coordinate_xml(c, I3 + "    ");
    out += I3 + "  </coordinates>\n" + I3 + "  <frames>\n";
    out += offset_frame(parent_name + "_offset", parent_path, parent_at, I3 + "    ");
    out += offset_frame(child_name + "_offset", "/bodyset/" + child_name, child_at, I3 + "    ");
    out += I3 + "  </frames>\n" + I3 + "  <SpatialTransform>\n";
    for (int k = 0; k < 3; ++k)
      out += transform_axis(fmt::format("rotation{}", k + 1), rotations[static_cast<std::size_t>(k)], I3 + "    ");
    for (int k = 0; k < 3; ++k)
      out += transform_axis(fmt::format("translation{}", k + 1), translations[static_cast<std::size_t>(k)], I3 + "    ");
    return out + I3 + "  </SpatialTransform>\n" + I3 + "</CustomJoint>\n";
  };
  const std::array<Axis, 3> no_translation{Axis{Vec3::UnitX(), ""}, Axis{Vec3::UnitY(), ""}, Axis{Vec3::UnitZ(), ""}};

  // The pelvis from the ground.
  std::string joints;
  {
    std::vector<CoordinateOut> cs(6);
    std::array<Axis, 3> rot{Axis{Vec3::UnitZ(), ""}, Axis{Vec3::UnitX(), ""}, Axis{Vec3::UnitY(), ""}};
    std::array<Axis, 3> tra = no_translation;
    for (int i = 0; i < map.size(); ++i) {
      const auto& it = map.item(i);
      const auto k = static_cast<std::size_t>(it.component);
      if (it.kind == OpenSimCoordinates::Kind::kPelvisRotation) {
        cs[k] = out_coordinate(i, k == 2 ? -std::numbers::pi : -std::numbers::pi / 2, k == 2 ? std::numbers::pi : std::numbers::pi / 2);
        rot[k].coordinate = cs[k].name;
      } else if (it.kind == OpenSimCoordinates::Kind::kPelvisTranslation) {
        cs[3 + k] = out_coordinate(i, k == 1 ? -1.0 : -50.0, k == 1 ? 3.0 : 50.0);
        tra[k].coordinate = cs[3 + k].name;
      }
    }
    const std::string& pelvis = model.segments()[static_cast<std::size_t>(model.root_segment())].name;
    joints += joint_xml("ground_pelvis", "ground", "/ground", Vec3::Zero(), pelvis, Vec3::Zero(), cs, rot, tra);
  }
  for (int ji : model.joints_in_tree_order()) {
    const Joint& j = model.joints()[static_cast<std::size_t>(ji)];
    std::vector<CoordinateOut> cs;
    std::array<Axis, 3> rot;
    if (j.type == JointType::kBall) {
      rot = {Axis{Vec3::UnitZ(), ""}, Axis{Vec3::UnitX(), ""}, Axis{Vec3::UnitY(), ""}};
      int found = 0;
      for (int i = 0; i < map.size(); ++i) {
        const auto& it = map.item(i);
        if (it.kind != OpenSimCoordinates::Kind::kCardan || it.parent != j.parent || it.child != j.child) continue;
        const auto [lo, hi] = cardan_range(model, j, it.component, it.sign);
        cs.push_back(out_coordinate(i, lo, hi));
        auto& a = rot[static_cast<std::size_t>(it.component)];
        a.axis *= it.sign;
        a.coordinate = cs.back().name;
        ++found;
      }
      if (found != 3) fail("osim export: ball joint '{}' has {} Cardan coordinates, not 3", j.name, found);
    } else {
      std::vector<Vec3> axes;
      for (int d = j.first_dof; d < j.first_dof + j.dof_count; ++d) {
        int coordinate = -1;
        for (int i = 0; i < map.size(); ++i)
          if (map.item(i).kind == OpenSimCoordinates::Kind::kDof && map.item(i).dof == d) coordinate = i;
        if (coordinate < 0) fail("osim export: DOF '{}' has no coordinate", model.dofs()[static_cast<std::size_t>(d)].name);
        const Dof& dof = model.dofs()[static_cast<std::size_t>(d)];
        cs.push_back(out_coordinate(coordinate, dof.lo_rad, dof.hi_rad));
        axes.push_back(os(dof.axis).normalized());
        rot[axes.size() - 1] = Axis{axes.back(), cs.back().name};
      }
      // The unused rotation axes complete an independent set, as OpenSim requires.
      if (axes.size() == 1) {
        const Vec3 p = perpendicular(axes[0], axes[0]);
        rot[1] = Axis{p, ""};
        rot[2] = Axis{axes[0].cross(p).normalized(), ""};
      } else {
        rot[2] = Axis{perpendicular(axes[0], axes[1]), ""};
      }
    }
    const std::string& parent = model.segments()[static_cast<std::size_t>(j.parent)].name;
    const std::string& child = model.segments()[static_cast<std::size_t>(j.child)].name;
    joints += joint_xml(j.name, parent, "/bodyset/" + parent, os(j.anchor_parent_S), child, os(j.anchor_child_S), cs, rot, no_translation);
  }

  std::string markers;
  for (const Marker& m : model.markers())
    markers += fmt::format(
        "{0}<Marker name=\"{1}\">\n{0}  <socket_parent_frame>/bodyset/{2}</socket_parent_frame>\n{0}  <location>{3}</location>\n"
        "{0}  <fixed>false</fixed>\n{0}</Marker>\n",
        I3, attribute(m.name), attribute(model.segments()[static_cast<std::size_t>(m.segment)].name), vec(os(m.offset_S)));

  const Vec3 gravity_G = R_world_from_file(UpAxis::kY).transpose() * gravity_m_s2;
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
      "<OpenSimDocument Version=\"40000\">\n"
      "  <Model name=\"{0}\">\n"
      "    <!-- Exported by hdm {1}: {2} segments, {3} DOF and the pelvis' six. Body frames are the segments' at their centres of mass, "
      "axes x forward, y up, z right; the ground is y up. Replay it with the angles.mot that hdm ik, id or analyze write in OpenSim "
      "coordinates (docs/model.md). Shapes are for display only. -->\n"
      "    <Ground name=\"ground\">\n      <attached_geometry />\n    </Ground>\n"
      "    <gravity>{4}</gravity>\n"
      "    <credits>hdm {1}</credits>\n"
      "    <length_units>meters</length_units>\n"
      "    <force_units>N</force_units>\n"
      "    <BodySet name=\"bodyset\">\n      <objects>\n{5}      </objects>\n    </BodySet>\n"
      "    <JointSet name=\"jointset\">\n      <objects>\n{6}      </objects>\n    </JointSet>\n"
      "    <MarkerSet name=\"markerset\">\n      <objects>\n{7}      </objects>\n    </MarkerSet>\n"
      "  </Model>\n"
      "</OpenSimDocument>\n",
      attribute(model.name()), kVersion, model.segments().size(), model.dof_count(), vec(gravity_G), bodies, joints, markers);
}

void write_osim(const std::string& path, const BodyModel& model, const Vec3& gravity_m_s2) {
  write_text_file(path, osim_from_model(model, gravity_m_s2));
}

}  // namespace hdm
