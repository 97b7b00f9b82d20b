#include "hdm/model/model_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "hdm/core/embedded.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/toml_reader_internal.h"

namespace hdm {

namespace {

using tomlio::TableReader;

// ---- reading -------------------------------------------------------------------------------------

void check_header(TableReader& r, const char* expected_format, int expected_version) {
  const std::string format = r.required_string("format");
  if (format != expected_format)
    r.fail_key("format", fmt::format("is '{}', but this reader expects '{}'", format, expected_format));
  const auto version = r.integer("version");
  if (!version) throw Error(r.where() + "missing required key 'version' (an integer)");
  if (*version != expected_version)
    r.fail_key("version", fmt::format("is {}, but this hdm reads version {}; convert the file or update hdm", *version, expected_version));
}

SourceLocation here(const TableReader& r) { return {r.file(), r.line()}; }

int parse_axis_name(TableReader& r, const std::string& value) {
  if (value == "x") return 0;
  if (value == "y") return 1;
  if (value == "z") return 2;
  r.fail_key("axis", fmt::format("must be \"x\", \"y\" or \"z\", got \"{}\"", value));
}

// "kind 'name'" when the table has a string name, else "kind N", for error messages.
std::string context_of(const toml::table& t, const char* kind, std::size_t index) {
  if (auto n = t["name"].value<std::string>()) return fmt::format("{} '{}'", kind, *n);
  return fmt::format("{} {}", kind, index + 1);
}

SegmentSpec read_segment(const toml::table& t, const std::string& file, std::size_t index) {
  TableReader r(t, file, context_of(t, "segment", index));
  SegmentSpec s;
  s.where = here(r);
  s.name = r.required_string("name");
  const std::string shape = r.required_string("shape");
  if (shape == "sphere") {
    s.shape.type = ShapeType::kSphere;
    s.shape.radius_m = r.required_number("radius_m");
  } else if (shape == "capsule") {
    s.shape.type = ShapeType::kCapsule;
    s.shape.radius_m = r.required_number("radius_m");
    s.shape.length_m = r.required_number("length_m");
    s.shape.axis = parse_axis_name(r, r.required_string("axis"));
  } else if (shape == "box") {
    s.shape.type = ShapeType::kBox;
    s.shape.size_m = r.required_vec3("size_m");
  } else {
    r.fail_key("shape", fmt::format("must be \"sphere\", \"capsule\" or \"box\", got \"{}\"", shape));
  }
  if (auto d = r.number("density_kg_m3")) s.density_kg_m3 = *d;
  s.mass_kg = r.number("mass_kg");
  s.mass_fraction = r.number("mass_fraction");
  if (auto g = r.string("contact_group")) s.contact_group = *g;
  r.finish();
  return s;
}

DofSpec read_dof(const toml::table& t, const std::string& file, const std::string& joint, std::size_t index) {
  TableReader r(t, file, fmt::format("joint '{}', {}", joint, context_of(t, "dof", index)));
  DofSpec d;
  d.where = here(r);
  d.name = r.required_string("name");
  d.axis = r.required_vec3("axis");
  const auto limits = r.pair("limits_deg");
  if (!limits) throw Error(r.where() + "missing required key 'limits_deg' ([lo, hi] in degrees)");
  d.lo_deg = (*limits)[0];
  d.hi_deg = (*limits)[1];
  if (d.lo_deg > d.hi_deg)
    r.fail_key("limits_deg", fmt::format("has lower limit {} above upper limit {}; write [lo, hi]", d.lo_deg, d.hi_deg));
  if (auto p = r.number("preferred_deg")) d.preferred_deg = *p;
  if (auto k = r.number("stiffness_nm_per_rad")) d.stiffness_nm_per_rad = *k;
  if (auto c = r.number("damping_nm_s_per_rad")) d.damping_nm_s_per_rad = *c;
  if (const toml::array* profile = r.array("stiffness_profile")) {
    for (std::size_t i = 0; i < profile->size(); ++i) {
      const toml::array* pair = profile->get(i)->as_array();
      std::array<double, 2> v{};
      bool ok = pair && pair->size() == 2;
      for (std::size_t k = 0; ok && k < 2; ++k) {
        const auto x = pair->get(k)->value<double>();
        ok = x.has_value();
        if (ok) v[k] = *x;
      }
      if (!ok) r.fail_key("stiffness_profile", fmt::format("entry {} must be [time_s, factor], two numbers", i + 1));
      d.stiffness_profile.push_back(v);
    }
  }
  r.finish();
  return d;
}

JointSpec read_joint(const toml::table& t, const std::string& file, std::size_t index) {
  TableReader r(t, file, context_of(t, "joint", index));
  JointSpec j;
  j.where = here(r);
  j.name = r.required_string("name");
  const std::string type = r.required_string("type");
  if (type == "ball") j.type = JointType::kBall;
  else if (type == "universal") j.type = JointType::kUniversal;
  else if (type == "hinge") j.type = JointType::kHinge;
  else r.fail_key("type", fmt::format("must be \"ball\", \"universal\" or \"hinge\", got \"{}\"", type));
  j.parent = r.required_string("parent");
  j.child = r.required_string("child");
  j.anchor_parent_m = r.required_vec3("anchor_parent_m");
  j.anchor_child_m = r.required_vec3("anchor_child_m");
  const toml::array* dofs = r.array("dofs");
  if (!dofs) throw Error(r.where() + "missing required key 'dofs' (an array of {name, axis, limits_deg} tables)");
  for (std::size_t i = 0; i < dofs->size(); ++i) {
    const toml::table* dt = dofs->get(i)->as_table();
    if (!dt) r.fail_key("dofs", fmt::format("entry {} must be a table like {{ name = \"...\", axis = [1, 0, 0], limits_deg = [-30, 45] }}", i + 1));
    j.dofs.push_back(read_dof(*dt, file, j.name, i));
  }
  r.finish();
  return j;
}

MarkerSpec read_marker(const toml::table& t, const std::string& file, std::size_t index) {
  TableReader r(t, file, context_of(t, "marker", index));
  MarkerSpec m;
  m.where = here(r);
  m.name = r.required_string("name");
  m.segment = r.required_string("segment");
  m.offset_m = r.required_vec3("offset_m");
  r.finish();
  return m;
}

JointCentreSpec read_joint_centre(const toml::table& t, const std::string& file, std::size_t index) {
  const auto j = t["joint"].value<std::string>();
  TableReader r(t, file, j ? fmt::format("joint centre '{}'", *j) : fmt::format("joint centre {}", index + 1));
  JointCentreSpec c;
  c.where = here(r);
  c.joint = r.required_string("joint");
  const std::string rule = r.required_string("rule");
  if (rule == "midpoint") c.rule = JointCentreRule::kMidpoint;
  else if (rule == "marker") c.rule = JointCentreRule::kMarker;
  else if (rule == "harrington") c.rule = JointCentreRule::kHarrington;
  else if (rule == "bell") c.rule = JointCentreRule::kBell;
  else r.fail_key("rule", fmt::format("must be \"midpoint\", \"marker\", \"harrington\" or \"bell\", got \"{}\"", rule));
  const toml::array* ms = r.array("markers");
  if (!ms) throw Error(r.where() + "missing required key 'markers' (an array of marker names)");
  for (std::size_t i = 0; i < ms->size(); ++i) {
    const auto name = ms->get(i)->value<std::string>();
    if (!name) r.fail_key("markers", fmt::format("entry {} must be a marker name (a string)", i + 1));
    c.markers.push_back(*name);
  }
  if (auto sg = r.number("sigma_m")) c.sigma_m = *sg;
  r.finish();
  return c;
}

template <typename Fn>
void for_each_table(TableReader& r, std::string_view key, Fn&& fn) {
  const toml::array* a = r.array(key);
  if (!a) return;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    if (!t) r.fail_key(key, fmt::format("entry {} must be a table ([[{}]])", i + 1, key));
    fn(*t, i);
  }
}

std::vector<MarkerSpec> read_markers(TableReader& r, const std::string& file) {
  std::vector<MarkerSpec> out;
  for_each_table(r, "markers", [&](const toml::table& t, std::size_t i) { out.push_back(read_marker(t, file, i)); });
  return out;
}

std::vector<JointCentreSpec> read_joint_centres(TableReader& r, const std::string& file) {
  std::vector<JointCentreSpec> out;
  for_each_table(r, "joint_centres", [&](const toml::table& t, std::size_t i) { out.push_back(read_joint_centre(t, file, i)); });
  return out;
}

// ---- writing -------------------------------------------------------------------------------------

std::string num(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep TOML floats floats
  return s;
}

std::string vec(const Vec3& v) { return fmt::format("[{}, {}, {}]", num(v.x()), num(v.y()), num(v.z())); }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void append_markers(std::string& out, const std::vector<MarkerSpec>& markers) {
  for (const auto& m : markers) {
    out += fmt::format("\n[[markers]]\nname = {}\nsegment = {}\noffset_m = {}\n", quoted(m.name), quoted(m.segment), vec(m.offset_m));
  }
}

void append_joint_centres(std::string& out, const std::vector<JointCentreSpec>& centres) {
  for (const auto& c : centres) {
    std::string names;
    for (const auto& m : c.markers) names += (names.empty() ? "" : ", ") + quoted(m);
    out += fmt::format("\n[[joint_centres]]\njoint = {}\nrule = \"{}\"\nmarkers = [{}]\n", quoted(c.joint), to_string(c.rule), names);
    if (c.sigma_m > 0.0) out += fmt::format("sigma_m = {}\n", num(c.sigma_m));
  }
}

const char* axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

ModelSpec parse_model_text(std::string_view text, const std::string& file_name) {
  const toml::table root = tomlio::parse_text(text, file_name);
  TableReader r(root, file_name, "");
  check_header(r, "hdm-model", kModelFormatVersion);
  ModelSpec spec;
  spec.where = {file_name, 0};
  spec.name = r.string("name").value_or(std::filesystem::path(file_name).stem().string());
  if (auto mm = r.string("mass_model")) {
    if (*mm == "shapes") spec.mass_model = MassModel::kShapes;
    else if (*mm == "deleva") spec.mass_model = MassModel::kDeLeva;
    else r.fail_key("mass_model", fmt::format("must be \"shapes\" or \"deleva\", got \"{}\"", *mm));
  }
  if (const toml::table* subject = r.table("subject")) {
    TableReader s(*subject, file_name, "[subject]");
    if (auto n = s.string("name")) spec.subject.name = *n;
    spec.subject.mass_kg = s.number("mass_kg");
    spec.subject.height_m = s.number("height_m");
    s.finish();
  }
  for_each_table(r, "segments", [&](const toml::table& t, std::size_t i) { spec.segments.push_back(read_segment(t, file_name, i)); });
  for_each_table(r, "joints", [&](const toml::table& t, std::size_t i) { spec.joints.push_back(read_joint(t, file_name, i)); });
  spec.markers = read_markers(r, file_name);
  spec.joint_centres = read_joint_centres(r, file_name);
  r.finish();
  if (spec.segments.empty()) throw Error(file_name + ": no [[segments]] entries; a model needs at least one segment");
  return spec;
}

}  // namespace

ModelSpec parse_model(std::string_view text, const std::string& file_name) {
  return rethrow_as<ModelError>([&] { return parse_model_text(text, file_name); });
}

ModelSpec read_model_file(const std::string& path) {
  return rethrow_as<ModelError>([&] { return parse_model(read_text_file(path), path); });
}

std::string format_model(const ModelSpec& spec) {
  std::string out;
  out += "# hdm body model. Format: docs/model-format.md. Units are in the key names; angles in degrees.\n";
  out += "# Segment frames sit at each shape's centre, parallel to the world in the reference pose\n";
  out += "# (z up, facing +y, +x to the subject's right).\n";
  out += fmt::format("format = \"hdm-model\"\nversion = {}\nname = {}\nmass_model = \"{}\"\n", kModelFormatVersion,
                     quoted(spec.name), to_string(spec.mass_model));
  out += "\n[subject]\n";
  if (!spec.subject.name.empty()) out += fmt::format("name = {}\n", quoted(spec.subject.name));
  if (spec.subject.mass_kg) out += fmt::format("mass_kg = {}\n", num(*spec.subject.mass_kg));
  if (spec.subject.height_m) out += fmt::format("height_m = {}\n", num(*spec.subject.height_m));
  for (const auto& s : spec.segments) {
    out += fmt::format("\n[[segments]]\nname = {}\nshape = \"{}\"\n", quoted(s.name), to_string(s.shape.type));
    switch (s.shape.type) {
      case ShapeType::kSphere:
        out += fmt::format("radius_m = {}\n", num(s.shape.radius_m));
        break;
      case ShapeType::kCapsule:
        out += fmt::format("radius_m = {}\nlength_m = {}\naxis = \"{}\"\n", num(s.shape.radius_m), num(s.shape.length_m), axis_name(s.shape.axis));
        break;
      case ShapeType::kBox:
        out += fmt::format("size_m = {}\n", vec(s.shape.size_m));
        break;
    }
    out += fmt::format("density_kg_m3 = {}\n", num(s.density_kg_m3));
    if (s.mass_kg) out += fmt::format("mass_kg = {}\n", num(*s.mass_kg));
    if (s.mass_fraction) out += fmt::format("mass_fraction = {}\n", num(*s.mass_fraction));
    if (!s.contact_group.empty()) out += fmt::format("contact_group = {}\n", quoted(s.contact_group));
  }
  for (const auto& j : spec.joints) {
    out += fmt::format("\n[[joints]]\nname = {}\ntype = \"{}\"\nparent = {}\nchild = {}\nanchor_parent_m = {}\nanchor_child_m = {}\ndofs = [\n",
                       quoted(j.name), to_string(j.type), quoted(j.parent), quoted(j.child), vec(j.anchor_parent_m), vec(j.anchor_child_m));
    for (const auto& d : j.dofs) {
      std::string spring;  // written only when set, so that a model without springs reads as before
      if (d.stiffness_nm_per_rad != 0.0) spring += fmt::format(", stiffness_nm_per_rad = {}", num(d.stiffness_nm_per_rad));
      if (d.damping_nm_s_per_rad != 0.0) spring += fmt::format(", damping_nm_s_per_rad = {}", num(d.damping_nm_s_per_rad));
      if (!d.stiffness_profile.empty()) {
        spring += ", stiffness_profile = [";
        for (std::size_t i = 0; i < d.stiffness_profile.size(); ++i)
          spring += fmt::format("{}[{}, {}]", i ? ", " : "", num(d.stiffness_profile[i][0]), num(d.stiffness_profile[i][1]));
        spring += "]";
      }
      out += fmt::format("  {{ name = {}, axis = {}, limits_deg = [{}, {}], preferred_deg = {}{} }},\n", quoted(d.name), vec(d.axis),
                         num(d.lo_deg), num(d.hi_deg), num(d.preferred_deg), spring);
    }
    out += "]\n";
  }
  append_markers(out, spec.markers);
  append_joint_centres(out, spec.joint_centres);
  return out;
}

void write_model_file(const ModelSpec& spec, const std::string& path) { write_text_file(path, format_model(spec)); }

namespace {
MarkerSet parse_markerset_text(std::string_view text, const std::string& file_name) {
  const toml::table root = tomlio::parse_text(text, file_name);
  TableReader r(root, file_name, "");
  check_header(r, "hdm-markerset", kMarkerSetFormatVersion);
  MarkerSet set;
  set.name = r.string("name").value_or(std::filesystem::path(file_name).stem().string());
  set.description = r.string("description").value_or("");
  set.markers = read_markers(r, file_name);
  set.joint_centres = read_joint_centres(r, file_name);
  r.finish();
  if (set.markers.empty()) throw Error(file_name + ": a marker set needs at least one [[markers]] entry");
  // The joints are the model's (checked when the model compiles); the markers are the set's own.
  for (const JointCentreSpec& c : set.joint_centres) {
    if (c.rule == JointCentreRule::kMarker) continue;  // a virtual marker need not be one of the set's
    for (const std::string& name : c.markers)
      if (std::none_of(set.markers.begin(), set.markers.end(), [&](const MarkerSpec& m) { return m.name == name; }))
        fail("{}joint centre '{}' ({}): marker '{}' is not in this set's [[markers]]", c.where.describe(), c.joint, to_string(c.rule), name);
  }
  return set;
}

}  // namespace

MarkerSet parse_markerset(std::string_view text, const std::string& file_name) {
  return rethrow_as<ModelError>([&] { return parse_markerset_text(text, file_name); });
}

MarkerSet read_markerset_file(const std::string& path) {
  return rethrow_as<ModelError>([&] { return parse_markerset(read_text_file(path), path); });
}

std::string format_markerset(const MarkerSet& set) {
  std::string out = "# hdm marker set: marker name -> segment and offset in the segment frame (m).\n";
  out += fmt::format("format = \"hdm-markerset\"\nversion = {}\nname = {}\ndescription = {}\n", kMarkerSetFormatVersion,
                     quoted(set.name), quoted(set.description));
  append_markers(out, set.markers);
  append_joint_centres(out, set.joint_centres);
  return out;
}

void apply_markerset(ModelSpec& spec, const MarkerSet& set) {
  spec.markers = set.markers;
  spec.joint_centres = set.joint_centres;
}

MarkerSet load_markerset(const std::string& name_or_path) {
  if (auto text = embedded::find(name_or_path + ".toml")) return parse_markerset(*text, "builtin:" + name_or_path);
  if (!std::filesystem::exists(name_or_path)) {
    std::string known;
    for (const auto& n : builtin_markersets()) known += (known.empty() ? "" : ", ") + n;
    throw ModelError(fmt::format("{}: no such marker-set file, and no built-in marker set of that name (built-in: {})", name_or_path, known));
  }
  return read_markerset_file(name_or_path);
}

std::vector<std::string> builtin_markersets() {
  std::vector<std::string> out;
  for (auto n : embedded::names()) {
    if (n.ends_with(".toml")) out.emplace_back(n.substr(0, n.size() - 5));
  }
  return out;
}

}  // namespace hdm
