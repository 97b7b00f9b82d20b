#include "hdm/io/asf_amc.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/text_fields.h"

namespace hdm {

namespace {

constexpr int kLength = 6;  // the "l" DOF (bone stretch): read, not applied

double number(std::string_view field, const std::string& name, int line, const char* what) {
  double v = 0.0;
  if (parse_field(field, v) != FieldKind::kNumber) fail("{}:{}: {} '{}' is not a finite number", name, line, what, field);
  return v;
}

Vec3 three(const std::vector<std::string_view>& f, std::size_t from, const std::string& name, int line, const char* what) {
  if (f.size() < from + 3) fail("{}:{}: {} needs three numbers", name, line, what);
  return {number(f[from], name, line, what), number(f[from + 1], name, line, what), number(f[from + 2], name, line, what)};
}

int dof_index(std::string_view token, const std::string& name, int line) {
  static constexpr std::string_view kNames[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
  for (int i = 0; i < 7; ++i)
    if (iequals(token, kNames[i])) return i;
  fail("{}:{}: '{}' is not an ASF DOF (tx ty tz rx ry rz l)", name, line, token);
}

std::string axis_order(std::string_view token, const std::string& name, int line) {
  std::string o(token);
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (o.size() != 3 || o.find('X') == std::string::npos || o.find('Y') == std::string::npos || o.find('Z') == std::string::npos)
    fail("{}:{}: '{}' is not an axis order (a permutation of XYZ)", name, line, token);
  return o;
}

}  // namespace

Mat3 acclaim_rotation(const Vec3& a, std::string_view order) {
  Mat3 R = Mat3::Identity();
  for (char c : order) {
    const int k = c - 'X';
    R = Eigen::AngleAxisd(a[k], Vec3::Unit(k)).toRotationMatrix() * R;  // each about the fixed axes
  }
  return R;
}

int AsfSkeleton::find(std::string_view bone) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == bone) return static_cast<int>(i);
  return -1;
}

AsfSkeleton read_asf_text(std::string_view text, const std::string& name) {
  AsfSkeleton s;
  double length_unit = 1.0;
  std::string section;
  AsfBone bone;
  bool in_bone = false, in_limits = false, in_hierarchy = false, hierarchy_seen = false;
  Vec3 axis_angles = Vec3::Zero(), root_orientation = Vec3::Zero(), root_position = Vec3::Zero();
  std::vector<Vec3> bone_axis;
  std::vector<bool> placed;
  std::vector<std::string> root_children;
  for (const TextLine& tl : split_lines(text)) {
    const std::string_view line = trim_view(tl.text);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string_view> f = split_whitespace(line);
    if (line[0] == ':') {
      if (in_bone) fail("{}:{}: a section starts inside a bone's begin ... end (a missing 'end')", name, tl.number);
      section = std::string(f[0]);
      if (section == ":name" && f.size() > 1) s.name = std::string(f[1]);
      if (section != ":version" && section != ":name" && section != ":units" && section != ":documentation" && section != ":root" &&
          section != ":bonedata" && section != ":hierarchy")
        fail("{}:{}: unknown section '{}' (an ASF file has :version :name :units :documentation :root :bonedata :hierarchy)", name,
             tl.number, section);
      continue;
    }
    const std::string_view key = f[0];
    if (section == ":documentation" || section == ":version" || section == ":name") continue;
    if (section == ":units") {
      if (f.size() < 2) fail("{}:{}: '{}' has no value", name, tl.number, key);
      if (key == "length") {
        length_unit = number(f[1], name, tl.number, "length unit");
        if (!(length_unit > 0)) fail("{}:{}: the length unit must be positive", name, tl.number);
      } else if (key == "angle") {
        if (iequals(f[1], "deg"))
          s.degrees = true;
        else if (iequals(f[1], "rad"))
          s.degrees = false;
        else
          fail("{}:{}: angle unit '{}' is neither deg nor rad", name, tl.number, f[1]);
      }
      continue;
    }
    if (section == ":root") {
      if (key == "order") {
        for (std::size_t i = 1; i < f.size(); ++i) s.root_channels.push_back(dof_index(f[i], name, tl.number));
        if (s.root_channels.size() != 6)
          fail("{}:{}: the root's order has {} channels; it needs 6 (TX TY TZ RX RY RZ)", name, tl.number, s.root_channels.size());
      } else if (key == "axis") {
        if (f.size() != 2) fail("{}:{}: the root's axis needs an order (XYZ)", name, tl.number);
        s.root_axis_order = axis_order(f[1], name, tl.number);
      } else if (key == "position") {
        root_position = three(f, 1, name, tl.number, "the root position");
      } else if (key == "orientation") {
        root_orientation = three(f, 1, name, tl.number, "the root orientation");
      } else {
        fail("{}:{}: unknown root keyword '{}'", name, tl.number, key);
      }
      continue;
    }
    if (section == ":bonedata") {
      if (key == "begin") {
        if (in_bone) fail("{}:{}: 'begin' inside a bone (a missing 'end')", name, tl.number);
        in_bone = true;
        in_limits = false;
        bone = AsfBone{};
        axis_angles = Vec3::Zero();
        continue;
      }
      if (!in_bone) fail("{}:{}: '{}' outside a bone's begin ... end", name, tl.number, key);
      if (key == "end") {
        if (bone.name.empty()) fail("{}:{}: a bone has no name", name, tl.number);
        if (s.find(bone.name) >= 0 || bone.name == "root") fail("{}:{}: two bones are named '{}'", name, tl.number, bone.name);
        if (bone.direction.norm() < 1e-12) fail("{}:{}: bone '{}' has no direction", name, tl.number, bone.name);
        bone.direction.normalize();
        s.bones.push_back(bone);
        bone_axis.push_back(axis_angles);
        in_bone = false;
        continue;
      }
      if (in_limits && key.front() == '(') continue;  // further limits lines
      in_limits = false;
      if (key == "id" || key == "bodymass" || key == "cofmass") continue;
      if (key == "name") {
        if (f.size() != 2) fail("{}:{}: a bone name is one word", name, tl.number);
        bone.name = std::string(f[1]);
      } else if (key == "direction") {
        bone.direction = three(f, 1, name, tl.number, "the direction");
      } else if (key == "length") {
        if (f.size() != 2) fail("{}:{}: a length is one number", name, tl.number);
        bone.length_m = number(f[1], name, tl.number, "the length");
        if (bone.length_m < 0) fail("{}:{}: bone length {} is negative", name, tl.number, bone.length_m);
      } else if (key == "axis") {
        axis_angles = three(f, 1, name, tl.number, "the axis");
        bone.axis_order = f.size() > 4 ? axis_order(f[4], name, tl.number) : "XYZ";
      } else if (key == "dof") {
        for (std::size_t i = 1; i < f.size(); ++i) bone.dofs.push_back(dof_index(f[i], name, tl.number));
      } else if (key == "limits") {
        in_limits = true;
      } else {
        fail("{}:{}: unknown bone keyword '{}'", name, tl.number, key);
      }
      continue;
    }
    if (section == ":hierarchy") {
      if (key == "begin") {
        in_hierarchy = true;
        hierarchy_seen = true;
        placed.assign(s.bones.size(), false);
        continue;
      }
      if (key == "end") {
        in_hierarchy = false;
        continue;
      }
      if (!in_hierarchy) fail("{}:{}: '{}' outside the hierarchy's begin ... end", name, tl.number, key);
      const int parent = key == "root" ? -1 : s.find(key);
      if (key != "root" && parent < 0) fail("{}:{}: the hierarchy names '{}', which is not a bone", name, tl.number, key);
      for (std::size_t i = 1; i < f.size(); ++i) {
        const int child = s.find(f[i]);
        if (child < 0) fail("{}:{}: the hierarchy names '{}', which is not a bone", name, tl.number, f[i]);
        if (placed[static_cast<std::size_t>(child)]) fail("{}:{}: bone '{}' has two parents", name, tl.number, f[i]);
        placed[static_cast<std::size_t>(child)] = true;
        s.bones[static_cast<std::size_t>(child)].parent = parent;
      }
      continue;
    }
    fail("{}:{}: '{}' comes before any section", name, tl.number, key);
  }
  if (in_bone) fail("{}: the file ends inside a bone (a missing 'end'); the file is truncated", name);
  if (!hierarchy_seen) fail("{}: no :hierarchy section; the file is truncated or not an ASF skeleton", name);
  if (s.bones.empty()) fail("{}: no bones", name);
  if (s.root_channels.empty()) s.root_channels = {0, 1, 2, 3, 4, 5};
  for (std::size_t b = 0; b < s.bones.size(); ++b)
    if (!placed[b]) fail("{}: bone '{}' is not in the hierarchy", name, s.bones[b].name);
  // Units and axes.
  s.length_unit_m = 0.0254 / length_unit;
  const double angle = s.degrees ? std::numbers::pi / 180.0 : 1.0;
  s.root_position_m = root_position * s.length_unit_m;
  s.root_C = acclaim_rotation(root_orientation * angle, s.root_axis_order);
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    s.bones[b].length_m *= s.length_unit_m;
    s.bones[b].C = acclaim_rotation(bone_axis[b] * angle, s.bones[b].axis_order);
  }
  // Parents before children (the hierarchy is a tree: every bone has one parent, found above).
  std::vector<bool> done(s.bones.size(), false);
  while (s.order.size() < s.bones.size()) {
    bool progress = false;
    for (std::size_t b = 0; b < s.bones.size(); ++b) {
      const int p = s.bones[b].parent;
      if (done[b] || (p >= 0 && !done[static_cast<std::size_t>(p)])) continue;
      done[b] = true;
      s.order.push_back(static_cast<int>(b));
      progress = true;
    }
    if (!progress) fail("{}: the hierarchy has a loop", name);
  }
  return s;
}

AsfSkeleton read_asf(const std::string& path) {
  return read_asf_text(read_text_file(path), path);
}

AmcMotion read_amc_text(std::string_view text, const AsfSkeleton& s, const std::string& name) {
  AmcMotion m;
  int values = 6;
  for (const AsfBone& b : s.bones) {
    m.first_value.push_back(values);
    values += static_cast<int>(b.dofs.size());
  }
  std::vector<bool> seen(s.bones.size(), false);
  bool root_seen = false;
  long long last_frame = 0;
  auto check_frame_complete = [&](int line) {
    if (m.frames.empty()) return;
    if (!root_seen) fail("{}:{}: frame {} has no root line", name, line, last_frame);
    for (std::size_t b = 0; b < s.bones.size(); ++b)
      if (!seen[b] && !s.bones[b].dofs.empty())
        fail("{}:{}: frame {} has no line for bone '{}' (a truncated file?)", name, line, last_frame, s.bones[b].name);
  };
  int last_line = 0;
  for (const TextLine& tl : split_lines(text)) {
    const std::string_view line = trim_view(tl.text);
    last_line = tl.number;
    if (line.empty() || line[0] == '#' || line[0] == ':') continue;
    const std::vector<std::string_view> f = split_whitespace(line);
    if (f.size() == 1) {
      const auto n = parse_integer(f[0]);
      if (!n) fail("{}:{}: '{}' is neither a frame number nor a bone line", name, tl.number, f[0]);
      check_frame_complete(tl.number);
      if (!m.frames.empty() && *n != last_frame + 1)
        fail("{}:{}: frame {} follows frame {}; AMC frames count up by one", name, tl.number, *n, last_frame);
      last_frame = *n;
      m.frames.emplace_back(static_cast<std::size_t>(values), 0.0);
      seen.assign(s.bones.size(), false);
      root_seen = false;
      continue;
    }
    if (m.frames.empty()) fail("{}:{}: a bone line before the first frame number", name, tl.number);
    std::vector<double>& frame = m.frames.back();
    if (f[0] == "root") {
      if (f.size() != 7) fail("{}:{}: the root line has {} values; the skeleton's root has 6", name, tl.number, f.size() - 1);
      for (std::size_t i = 0; i < 6; ++i) {
        const int channel = s.root_channels[i];
        const double v = number(f[i + 1], name, tl.number, "a root value");
        frame[static_cast<std::size_t>(channel)] = channel < 3 ? v * s.length_unit_m : v;
      }
      root_seen = true;
      continue;
    }
    const int b = s.find(f[0]);
    if (b < 0) fail("{}:{}: bone '{}' is not in the skeleton {}; is this AMC file for another ASF?", name, tl.number, f[0], s.name);
    const AsfBone& bone = s.bones[static_cast<std::size_t>(b)];
    if (f.size() != bone.dofs.size() + 1)
      fail("{}:{}: bone '{}' has {} values; its ASF DOF are {}", name, tl.number, f[0], f.size() - 1, bone.dofs.size());
    for (std::size_t i = 0; i < bone.dofs.size(); ++i) {
      const double v = number(f[i + 1], name, tl.number, "a value");
      frame[static_cast<std::size_t>(m.first_value[static_cast<std::size_t>(b)]) + i] = bone.dofs[i] < 3 ? v * s.length_unit_m : v;
    }
    seen[static_cast<std::size_t>(b)] = true;
  }
  check_frame_complete(last_line);
  if (m.frames.empty()) fail("{}: no frames; not an AMC motion, or empty", name);
  return m;
}

AmcMotion read_amc(const std::string& path, const AsfSkeleton& skeleton) {
  return read_amc_text(read_text_file(path), skeleton, path);
}

AsfPose asf_pose(const AsfSkeleton& s, const AmcMotion* motion, int frame) {
  AsfPose p;
  p.start.assign(s.bones.size(), Vec3::Zero());
  p.end.assign(s.bones.size(), Vec3::Zero());
  p.R.assign(s.bones.size(), Mat3::Identity());
  const double angle = s.degrees ? std::numbers::pi / 180.0 : 1.0;
  const std::vector<double>* values = motion != nullptr ? &motion->frames.at(static_cast<std::size_t>(frame)) : nullptr;
  p.root_position = s.root_position_m;
  if (values != nullptr) {
    const std::vector<double>& v = *values;
    p.root_position = Vec3(v[0], v[1], v[2]);
    p.root_R = s.root_C * acclaim_rotation(Vec3(v[3], v[4], v[5]) * angle, s.root_axis_order) * s.root_C.transpose();
  }
  for (int bi : s.order) {
    const auto b = static_cast<std::size_t>(bi);
    const AsfBone& bone = s.bones[b];
    const int parent = bone.parent;
    const Mat3& parent_R = parent < 0 ? p.root_R : p.R[static_cast<std::size_t>(parent)];
    p.start[b] = parent < 0 ? p.root_position : p.end[static_cast<std::size_t>(parent)];
    Vec3 rotation = Vec3::Zero(), translation = Vec3::Zero();
    if (values != nullptr)
      for (std::size_t i = 0; i < bone.dofs.size(); ++i) {
        const double v = (*values)[static_cast<std::size_t>(motion->first_value[b]) + i];
        const int d = bone.dofs[i];
        if (d < 3) translation[d] = v;
        if (d >= 3 && d < kLength) rotation[d - 3] = v * angle;
      }
    p.R[b] = parent_R * bone.C * acclaim_rotation(rotation, bone.axis_order) * bone.C.transpose();
    p.start[b] += parent_R * translation;
    p.end[b] = p.start[b] + p.R[b] * bone.direction * bone.length_m;
  }
  return p;
}

}  // namespace hdm
