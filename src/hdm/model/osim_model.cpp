#include "hdm/model/osim_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/xml_tree.h"

namespace hdm {

namespace {

struct Reader {
  const std::string& file;

  [[noreturn]] void error(const XmlElement* e, const std::string& what) const {
    if (e != nullptr) fail("{}:{}: {}", file, e->line, what);
    fail("{}: {}", file, what);
  }

  std::vector<double> numbers(const XmlElement& e) const {
    std::vector<double> out;
    const char* p = e.text.c_str();
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (*p == '\0') break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v))
        error(&e, fmt::format("<{}> holds '{}', which is not a list of finite numbers", e.name, e.text));
      out.push_back(v);
      p = end;
    }
    return out;
  }
  std::vector<double> numbers_of(const XmlElement& parent, const char* key, std::size_t count) const {
    const XmlElement* e = parent.child(key);
    if (e == nullptr) error(&parent, fmt::format("<{} name=\"{}\"> has no <{}>", parent.name, parent.attribute("name"), key));
    std::vector<double> v = numbers(*e);
    if (count != 0 && v.size() != count) error(e, fmt::format("<{}> holds {} numbers; it needs {}", key, v.size(), count));
    return v;
  }
  double number_of(const XmlElement& parent, const char* key, double fallback) const {
    const XmlElement* e = parent.child(key);
    if (e == nullptr) return fallback;
    const std::vector<double> v = numbers(*e);
    if (v.size() != 1) error(e, fmt::format("<{}> holds {} numbers; it needs 1", key, v.size()));
    return v[0];
  }
  Vec3 vec3_of(const XmlElement& parent, const char* key, const Vec3& fallback) const {
    if (parent.child(key) == nullptr) return fallback;
    const std::vector<double> v = numbers_of(parent, key, 3);
    return {v[0], v[1], v[2]};
  }
};

// The last component of a component path ("/bodyset/femur_r" -> "femur_r", "../ground" -> "ground").
std::string last_component(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

Mat3 xyz_body_fixed(const Vec3& a) {
  return (Eigen::AngleAxisd(a.x(), Vec3::UnitX()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()) * Eigen::AngleAxisd(a.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

// Forsythe, Malcolm and Moler's cubic spline (the third derivative at each end from the cubic through
// the four nearest knots), as SIMM and OpenSim's SimmSpline compute it; two knots make a line.
void spline_coefficients(OsimFunction& f) {
  const auto n = f.x.size();
  f.b.assign(n, 0.0);
  f.c.assign(n, 0.0);
  f.d.assign(n, 0.0);
  const std::vector<double>& x = f.x;
  const std::vector<double>& y = f.y;
  auto& b = f.b;
  auto& c = f.c;
  auto& d = f.d;
  if (n < 3) {
    b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0]);
    return;
  }
  const std::size_t m = n - 1;
  d[0] = x[1] - x[0];
  c[1] = (y[1] - y[0]) / d[0];
  for (std::size_t i = 1; i < m; ++i) {
    d[i] = x[i + 1] - x[i];
    b[i] = 2.0 * (d[i - 1] + d[i]);
    c[i + 1] = (y[i + 1] - y[i]) / d[i];
    c[i] = c[i + 1] - c[i];
  }
  b[0] = -d[0];
  b[m] = -d[n - 2];
  c[0] = c[m] = 0.0;
  if (n > 3) {
    c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
    c[m] = c[n - 2] / (x[m] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
    c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
    c[m] = -c[m] * d[n - 2] * d[n - 2] / (x[m] - x[n - 4]);
  }
  for (std::size_t i = 1; i <= m; ++i) {
    const double t = d[i - 1] / b[i - 1];
    b[i] -= t * d[i - 1];
    c[i] -= t * c[i - 1];
  }
  c[m] /= b[m];
  for (std::size_t k = m; k-- > 0;) c[k] = (c[k] - d[k] * c[k + 1]) / b[k];
  b[m] = (y[m] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[m]);
  for (std::size_t i = 0; i < m; ++i) {
    b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
    d[i] = (c[i + 1] - c[i]) / d[i];
    c[i] *= 3.0;
  }
  c[m] *= 3.0;
  d[m] = d[n - 2];
}

OsimFunction read_function(const Reader& r, const XmlElement& e) {
  OsimFunction f;
  if (e.name == "Constant") {
    f.kind = OsimFunction::Kind::kConstant;
    f.value = r.number_of(e, "value", 0.0);
  } else if (e.name == "LinearFunction") {
    f.kind = OsimFunction::Kind::kLinear;
    const std::vector<double> c = r.numbers_of(e, "coefficients", 2);
    f.slope = c[0];
    f.offset = c[1];
  } else if (e.name == "SimmSpline" || e.name == "PiecewiseLinearFunction") {
    f.kind = e.name == "SimmSpline" ? OsimFunction::Kind::kSpline : OsimFunction::Kind::kPiecewiseLinear;
    f.x = r.numbers_of(e, "x", 0);
    f.y = r.numbers_of(e, "y", 0);
    if (f.x.size() != f.y.size() || f.x.size() < 2)
      r.error(&e, fmt::format("<{}> has {} x and {} y values; it needs the same number, at least 2", e.name, f.x.size(), f.y.size()));
    for (std::size_t i = 1; i < f.x.size(); ++i)
      if (!(f.x[i] > f.x[i - 1])) r.error(&e, fmt::format("<{}>'s x values do not increase (at knot {})", e.name, i));
    if (f.kind == OsimFunction::Kind::kSpline) spline_coefficients(f);
  } else if (e.name == "MultiplierFunction") {
    const XmlElement* inner = e.child("function");
    if (inner == nullptr || inner->children.empty()) r.error(&e, "<MultiplierFunction> has no <function>");
    f = read_function(r, *inner->children.front());
    f.scale *= r.number_of(e, "scale", 1.0);
  } else {
    r.error(&e, fmt::format("the function <{}> is not one hdm reads (Constant, LinearFunction, SimmSpline, PiecewiseLinearFunction, "
                            "MultiplierFunction)",
                            e.name));
  }
  return f;
}

}  // namespace

double OsimFunction::operator()(double q) const {
  double v = 0.0;
  switch (kind) {
    case Kind::kConstant:
      v = value;
      break;
    case Kind::kLinear:
      v = slope * q + offset;
      break;
    case Kind::kPiecewiseLinear:
    case Kind::kSpline: {
      const std::size_t n = x.size();
      if (q <= x.front() || q >= x.back()) {
        const std::size_t i = q <= x.front() ? 0 : n - 1;
        const double slope_end = kind == Kind::kSpline ? b[i]
                                 : i == 0              ? (y[1] - y[0]) / (x[1] - x[0])
                                                       : (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
        v = y[i] + (q - x[i]) * slope_end;
        break;
      }
      const auto it = std::upper_bound(x.begin(), x.end(), q);
      const std::size_t i = static_cast<std::size_t>(it - x.begin()) - 1;
      const double dx = q - x[i];
      if (kind == Kind::kSpline)
        v = y[i] + dx * (b[i] + dx * (c[i] + dx * d[i]));
      else
        v = y[i] + dx * (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
      break;
    }
  }
  return scale * v;
}

OsimModel OsimModel::parse(std::string_view text, const std::string& name) {
  const std::unique_ptr<XmlElement> doc = parse_xml(text, name);
  const Reader r{name};
  if (doc->name != "OpenSimDocument")
    r.error(doc.get(), fmt::format("the root element is <{}>, not <OpenSimDocument>; not an .osim file", doc->name));
  OsimModel m;
  {
    char* end = nullptr;
    const std::string v = doc->attribute("Version");
    m.version_ = static_cast<int>(std::strtol(v.c_str(), &end, 10));
    if (v.empty() || *end != '\0') r.error(doc.get(), fmt::format("<OpenSimDocument> has the Version '{}', not a number", v));
  }
  if (m.version_ < 40000)
    r.error(doc.get(), fmt::format("is an OpenSim {} model (Version {}); hdm reads OpenSim 4 models (Version 40000 and later): open "
                                   "and save it in OpenSim 4 first",
                                   m.version_ / 10000, m.version_));
  const XmlElement* model = doc->child("Model");
  if (model == nullptr) r.error(doc.get(), "<OpenSimDocument> has no <Model>");
  m.name_ = model->attribute("name");
  m.gravity_ = r.vec3_of(*model, "gravity", m.gravity_);

  auto objects = [&](const char* set) -> std::vector<const XmlElement*> {
    const XmlElement* s = model->child(set);
    if (s == nullptr) return {};
    const XmlElement* o = s->child("objects");
    if (o == nullptr) return {};
    std::vector<const XmlElement*> out;
    for (const auto& c : o->children) out.push_back(c.get());
    return out;
  };

  for (const XmlElement* b : objects("BodySet")) {
    if (b->name != "Body") r.error(b, fmt::format("<{}> in the BodySet is not a <Body>", b->name));
    OsimBody body;
    body.name = b->attribute("name");
    if (body.name.empty()) r.error(b, "a <Body> has no name");
    if (m.find_body(body.name) >= 0) r.error(b, fmt::format("two bodies are named '{}'", body.name));
    body.mass_kg = r.number_of(*b, "mass", 0.0);
    body.mass_center = r.vec3_of(*b, "mass_center", Vec3::Zero());
    if (b->child("inertia") != nullptr) {
      const std::vector<double> i = r.numbers_of(*b, "inertia", 6);
      body.inertia << i[0], i[3], i[4],  //
          i[3], i[1], i[5],              //
          i[4], i[5], i[2];
    }
    m.bodies_.push_back(std::move(body));
  }

  for (const XmlElement* j : objects("JointSet")) {
    OsimJoint joint;
    joint.name = j->attribute("name");
    if (j->name == "CustomJoint")
      joint.type = OsimJoint::Type::kCustom;
    else if (j->name == "PinJoint")
      joint.type = OsimJoint::Type::kPin;
    else if (j->name == "WeldJoint")
      joint.type = OsimJoint::Type::kWeld;
    else
      r.error(j, fmt::format("joint '{}' is a {}; hdm reads CustomJoint, PinJoint and WeldJoint", joint.name, j->name));
    // Frames: the joint's own offset frames, or bodies and the ground by path.
    std::map<std::string, OsimFrameRef> frames;
    auto body_ref = [&](const std::string& path, const XmlElement* where) {
      const std::string leaf = last_component(path);
      OsimFrameRef f;
      if (leaf == "ground") return f;
      f.body = m.find_body(leaf);
      if (f.body < 0) r.error(where, fmt::format("joint '{}' refers to '{}', which is neither a body nor the ground", joint.name, path));
      return f;
    };
    if (const XmlElement* fs = j->child("frames"))
      for (const XmlElement* f : fs->children_named("PhysicalOffsetFrame")) {
        const XmlElement* parent = f->child("socket_parent");
        if (parent == nullptr) r.error(f, fmt::format("frame '{}' of joint '{}' has no <socket_parent>", f->attribute("name"), joint.name));
        OsimFrameRef ref = body_ref(parent->text, f);
        ref.translation = r.vec3_of(*f, "translation", Vec3::Zero());
        ref.orientation = xyz_body_fixed(r.vec3_of(*f, "orientation", Vec3::Zero()));
        frames[f->attribute("name")] = ref;
      }
    auto frame = [&](const char* socket) {
      const XmlElement* s = j->child(socket);
      if (s == nullptr) r.error(j, fmt::format("joint '{}' has no <{}>", joint.name, socket));
      const auto it = frames.find(last_component(s->text));
      return it != frames.end() ? it->second : body_ref(s->text, s);
    };
    joint.parent = frame("socket_parent_frame");
    joint.child = frame("socket_child_frame");
    if (joint.child.body < 0) r.error(j, fmt::format("joint '{}' has the ground as its child", joint.name));
    if (m.bodies_[static_cast<std::size_t>(joint.child.body)].parent_joint >= 0)
      r.error(j, fmt::format("body '{}' is the child of two joints (closed loops are not read)",
                             m.bodies_[static_cast<std::size_t>(joint.child.body)].name));
    m.bodies_[static_cast<std::size_t>(joint.child.body)].parent_joint = static_cast<int>(m.joints_.size());

    if (const XmlElement* cs = j->child("coordinates"))
      for (const XmlElement* c : cs->children_named("Coordinate")) {
        OsimCoordinate coord;
        coord.name = c->attribute("name");
        if (m.find_coordinate(coord.name) >= 0) r.error(c, fmt::format("two coordinates are named '{}'", coord.name));
        coord.default_value = r.number_of(*c, "default_value", 0.0);
        if (c->child("range") != nullptr) {
          const std::vector<double> range = r.numbers_of(*c, "range", 2);
          coord.range_lo = range[0];
          coord.range_hi = range[1];
        }
        coord.rotational = joint.type == OsimJoint::Type::kPin;
        joint.coordinates.push_back(static_cast<int>(m.coordinates_.size()));
        m.coordinates_.push_back(std::move(coord));
      }
    if (joint.type == OsimJoint::Type::kPin && joint.coordinates.size() != 1)
      r.error(j, fmt::format("pin joint '{}' has {} coordinates; it needs 1", joint.name, joint.coordinates.size()));
    if (joint.type == OsimJoint::Type::kCustom) {
      const XmlElement* st = j->child("SpatialTransform");
      if (st == nullptr) r.error(j, fmt::format("custom joint '{}' has no <SpatialTransform>", joint.name));
      for (const XmlElement* a : st->children_named("TransformAxis")) {
        const std::string axis_name = a->attribute("name");
        OsimTransformAxis* slot = nullptr;
        for (int k = 0; k < 3; ++k) {
          if (axis_name == fmt::format("rotation{}", k + 1)) slot = &joint.rotations[k];
          if (axis_name == fmt::format("translation{}", k + 1)) slot = &joint.translations[k];
        }
        if (slot == nullptr) r.error(a, fmt::format("joint '{}' has a TransformAxis named '{}'", joint.name, axis_name));
        const Vec3 axis = r.vec3_of(*a, "axis", Vec3::Zero());
        if (axis.norm() < 1e-12) r.error(a, fmt::format("joint '{}' {} has no axis", joint.name, axis_name));
        slot->axis = axis.normalized();
        const XmlElement* names = a->child("coordinates");
        const std::string coordinate = names != nullptr ? names->text : "";
        if (coordinate.find_first_of(" \t\n") != std::string::npos)
          r.error(a, fmt::format("joint '{}' {} depends on several coordinates ('{}'); hdm reads one per axis", joint.name, axis_name,
                                 coordinate));
        if (!coordinate.empty()) {
          const auto it = std::find_if(joint.coordinates.begin(), joint.coordinates.end(),
                                       [&](int c) { return m.coordinates_[static_cast<std::size_t>(c)].name == coordinate; });
          if (it == joint.coordinates.end())
            r.error(a, fmt::format("joint '{}' {} uses the coordinate '{}', which is not one of the joint's", joint.name, axis_name,
                                   coordinate));
          slot->coordinate = *it;
          if (axis_name.starts_with("rotation")) m.coordinates_[static_cast<std::size_t>(*it)].rotational = true;
        }
        const XmlElement* fn = nullptr;
        for (const auto& c : a->children)
          if (c->name != "coordinates" && c->name != "axis") fn = c.get();
        if (fn != nullptr)
          slot->function = read_function(r, *fn);
        else if (slot->coordinate >= 0)
          r.error(a, fmt::format("joint '{}' {} has a coordinate but no function", joint.name, axis_name));
      }
    }
    m.joints_.push_back(std::move(joint));
  }

  for (const XmlElement* k : objects("MarkerSet")) {
    OsimMarker marker;
    marker.name = k->attribute("name");
    const XmlElement* parent = k->child("socket_parent_frame");
    if (parent == nullptr) r.error(k, fmt::format("marker '{}' has no <socket_parent_frame>", marker.name));
    const std::string leaf = last_component(parent->text);
    marker.body = leaf == "ground" ? -1 : m.find_body(leaf);
    if (leaf != "ground" && marker.body < 0)
      r.error(k, fmt::format("marker '{}' is on '{}', which is not a body", marker.name, parent->text));
    marker.location = r.vec3_of(*k, "location", Vec3::Zero());
    m.markers_.push_back(std::move(marker));
  }

  // Parents before children; every body hangs from a joint.
  std::vector<bool> placed(m.bodies_.size(), false);
  for (std::size_t b = 0; b < m.bodies_.size(); ++b)
    if (m.bodies_[b].parent_joint < 0) fail("{}: body '{}' is the child of no joint", name, m.bodies_[b].name);
  while (m.joint_order_.size() < m.joints_.size()) {
    bool progress = false;
    for (std::size_t j = 0; j < m.joints_.size(); ++j) {
      const OsimJoint& joint = m.joints_[j];
      const auto child = static_cast<std::size_t>(joint.child.body);
      if (placed[child]) continue;
      if (joint.parent.body >= 0 && !placed[static_cast<std::size_t>(joint.parent.body)]) continue;
      placed[child] = true;
      m.joint_order_.push_back(static_cast<int>(j));
      progress = true;
    }
    if (!progress) fail("{}: the joints do not form a tree from the ground", name);
  }
  return m;
}

OsimModel OsimModel::read(const std::string& path) {
  return parse(read_text_file(path), path);
}

int OsimModel::find_body(std::string_view body) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == body) return static_cast<int>(i);
  return -1;
}

int OsimModel::find_coordinate(std::string_view coordinate) const {
  for (std::size_t i = 0; i < coordinates_.size(); ++i)
    if (coordinates_[i].name == coordinate) return static_cast<int>(i);
  return -1;
}

std::vector<double> OsimModel::default_values() const {
  std::vector<double> v;
  for (const OsimCoordinate& c : coordinates_) v.push_back(c.default_value);
  return v;
}

OsimPlacement OsimModel::place(const std::vector<double>& values) const {
  if (values.size() != coordinates_.size())
    fail("OsimModel::place: {} values for the {} coordinates of model '{}'", values.size(), coordinates_.size(), name_);
  OsimPlacement out;
  out.p_G.assign(bodies_.size(), Vec3::Zero());
  out.R_G.assign(bodies_.size(), Mat3::Identity());
  auto eval = [&](const OsimTransformAxis& a) {
    return a.function(a.coordinate >= 0 ? values[static_cast<std::size_t>(a.coordinate)] : 0.0);
  };
  for (int ji : joint_order_) {
    const OsimJoint& j = joints_[static_cast<std::size_t>(ji)];
    // The parent frame P in the ground.
    Mat3 R_GP = j.parent.orientation;
    Vec3 p_GP = j.parent.translation;
    if (j.parent.body >= 0) {
      const auto pb = static_cast<std::size_t>(j.parent.body);
      p_GP = out.p_G[pb] + out.R_G[pb] * j.parent.translation;
      R_GP = out.R_G[pb] * j.parent.orientation;
    }
    // The child frame C relative to P.
    Mat3 R_PC = Mat3::Identity();
    Vec3 p_PC = Vec3::Zero();
    switch (j.type) {
      case OsimJoint::Type::kWeld:
        break;
      case OsimJoint::Type::kPin:
        R_PC = Eigen::AngleAxisd(values[static_cast<std::size_t>(j.coordinates[0])], Vec3::UnitZ()).toRotationMatrix();
        break;
      case OsimJoint::Type::kCustom:
        for (const OsimTransformAxis& t : j.translations) p_PC += eval(t) * t.axis;
        for (const OsimTransformAxis& r : j.rotations) R_PC = R_PC * Eigen::AngleAxisd(eval(r), r.axis).toRotationMatrix();
        break;
    }
    const Mat3 R_GC = R_GP * R_PC;
    const Vec3 p_GC = p_GP + R_GP * p_PC;
    // The child body B from C = B * X_BC.
    const auto cb = static_cast<std::size_t>(j.child.body);
    out.R_G[cb] = R_GC * j.child.orientation.transpose();
    out.p_G[cb] = p_GC - out.R_G[cb] * j.child.translation;
  }
  return out;
}

std::vector<Vec3> OsimModel::marker_positions(const OsimPlacement& placement) const {
  std::vector<Vec3> out;
  out.reserve(markers_.size());
  for (const OsimMarker& k : markers_) {
    if (k.body < 0) {
      out.push_back(k.location);
      continue;
    }
    const auto b = static_cast<std::size_t>(k.body);
    out.push_back(placement.p_G[b] + placement.R_G[b] * k.location);
  }
  return out;
}

}  // namespace hdm
