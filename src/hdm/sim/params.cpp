#include "hdm/sim/params.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/toml_reader_internal.h"

namespace hdm {

namespace {

enum class Kind { kNumber, kInteger, kBool, kVec3, kString };

struct Entry {
  ParamInfo info;
  Kind kind;
  void* (*ref)(Params&);
};

template <typename T>
void* vp(T& x) {
  return static_cast<void*>(&x);
}

#define HDM_PARAM(key, unit, help, kind, expr) \
  Entry { ParamInfo{key, unit, help}, kind, [](Params& p) -> void* { return vp(expr); } }

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    std::vector<Entry> t{
        HDM_PARAM("world.gravity_m_s2", "m/s^2", "gravity vector in the world frame (z up)", Kind::kVec3, p.world.gravity_m_s2),
        HDM_PARAM("world.erp", "", "error reduction of joints and markers per step (0..1)", Kind::kNumber, p.world.erp),
        HDM_PARAM("contact.cfm", "", "foot-ground contact softness (CFM)", Kind::kNumber, p.contact.cfm),
        HDM_PARAM("contact.erp", "", "foot-ground contact error reduction (0..1)", Kind::kNumber, p.contact.erp),
        HDM_PARAM("contact.friction", "", "Coulomb friction coefficient mu", Kind::kNumber, p.contact.friction),
        HDM_PARAM("contact.max_points_per_foot", "", "contact points kept per foot", Kind::kInteger, p.contact.max_points_per_foot),
        HDM_PARAM("contact.slip_m_s_per_n", "m/(s N)", "force-dependent slip of the feet (0: stick)", Kind::kNumber, p.contact.slip_m_s_per_n),
        HDM_PARAM("contact.rolling_friction_m", "m",
                  "dynamics: torque about the floor's tangent axes a contact holds per newton of its normal force (0: point contact)",
                  Kind::kNumber, p.contact.rolling_friction_m),
        HDM_PARAM("contact.spinning_friction_m", "m", "dynamics: free moment about the normal a contact holds per newton of its normal force",
                  Kind::kNumber, p.contact.spinning_friction_m),
        HDM_PARAM("contact.stiffness_n_per_m", "N/m",
                  "dynamics: each contact point a spring of this stiffness at zero depth (0: use contact.cfm/erp)", Kind::kNumber,
                  p.contact.stiffness_n_per_m),
        HDM_PARAM("contact.stiffening_n_per_m2", "N/m^2", "dynamics: the contact spring's stiffness grows by this per metre of depth",
                  Kind::kNumber, p.contact.stiffening_n_per_m2),
        HDM_PARAM("contact.damping_n_s_per_m", "N s/m", "dynamics: damping of each contact spring", Kind::kNumber, p.contact.damping_n_s_per_m),
        HDM_PARAM("contact.margin_m", "m", "dynamics: contacts start this far above the floor (touching, no push)", Kind::kNumber, p.contact.margin_m),
        HDM_PARAM("fit.joint_cfm", "", "pose fitting: internal joint softness", Kind::kNumber, p.fit.joint_cfm),
        HDM_PARAM("fit.marker_cfm", "", "pose fitting: marker link softness", Kind::kNumber, p.fit.marker_cfm),
        HDM_PARAM("fit.pose_motor_cfm", "", "pose fitting: softness of the motors pulling to the preferred pose", Kind::kNumber, p.fit.pose_motor_cfm),
        HDM_PARAM("fit.pose_motor_fmax_nm", "N m", "pose fitting: force limit of those motors", Kind::kNumber, p.fit.pose_motor_fmax_nm),
        HDM_PARAM("fit.pose_motor_time_s", "s", "pose fitting: time constant of the pose motors' pull (they damp faster motion)", Kind::kNumber, p.fit.pose_motor_time_s),
        HDM_PARAM("fit.contact_friction", "", "pose fitting: Coulomb mu of the foot contacts (0: the floor only stops penetration)", Kind::kNumber,
                  p.fit.contact_friction),
        HDM_PARAM("fit.pose_spring_nm_per_rad", "N m/rad", "pose fitting: stiffness of the pose springs (the shipped prior)", Kind::kNumber, p.fit.pose_spring_nm_per_rad),
        HDM_PARAM("fit.stop_cfm", "", "pose fitting: range-of-motion stop softness", Kind::kNumber, p.fit.stop_cfm),
        HDM_PARAM("dynamics.joint_cfm", "", "dynamics: internal joint softness", Kind::kNumber, p.dynamics.joint_cfm),
        HDM_PARAM("dynamics.motor_cfm", "", "dynamics: joint motor softness", Kind::kNumber, p.dynamics.motor_cfm),
        HDM_PARAM("dynamics.motor_fmax_nm", "N m", "dynamics: joint motor torque limit", Kind::kNumber, p.dynamics.motor_fmax_nm),
        HDM_PARAM("dynamics.stop_cfm", "", "dynamics: range-of-motion stop softness", Kind::kNumber, p.dynamics.stop_cfm),
        HDM_PARAM("dynamics.torque_bound_leg_nm_per_kg", "N m/kg",
                  "dynamics: a leg or trunk DOF torque above this per kg of body mass is a warning (not physiological)", Kind::kNumber,
                  p.dynamics.torque_bound_leg_nm_per_kg),
        HDM_PARAM("dynamics.torque_bound_arm_nm_per_kg", "N m/kg", "dynamics: the same for an arm DOF (clavicle, shoulder, elbow, wrist)",
                  Kind::kNumber, p.dynamics.torque_bound_arm_nm_per_kg),
        HDM_PARAM("dynamics.replay_servo_limit_nm", "N m",
                  "dynamics: the consistency replay's servo toward the recovered motion, at most this per DOF (0: open loop)",
                  Kind::kNumber, p.dynamics.replay_servo_limit_nm),
    };
    for (std::size_t i = 0; i < 6; ++i) {
      static const char* names[6] = {"tx", "ty", "tz", "pitch", "roll", "yaw"};
      static const char* units[6] = {"N", "N", "N", "N m", "N m", "N m"};
      static void* (*enabled[6])(Params&) = {
          [](Params& p) -> void* { return vp(p.residual.enabled[0]); }, [](Params& p) -> void* { return vp(p.residual.enabled[1]); },
          [](Params& p) -> void* { return vp(p.residual.enabled[2]); }, [](Params& p) -> void* { return vp(p.residual.enabled[3]); },
          [](Params& p) -> void* { return vp(p.residual.enabled[4]); }, [](Params& p) -> void* { return vp(p.residual.enabled[5]); }};
      static void* (*limit[6])(Params&) = {
          [](Params& p) -> void* { return vp(p.residual.limit[0]); }, [](Params& p) -> void* { return vp(p.residual.limit[1]); },
          [](Params& p) -> void* { return vp(p.residual.limit[2]); }, [](Params& p) -> void* { return vp(p.residual.limit[3]); },
          [](Params& p) -> void* { return vp(p.residual.limit[4]); }, [](Params& p) -> void* { return vp(p.residual.limit[5]); }};
      const std::string what = i < 3 ? fmt::format("force along world {}", "xyz"[i]) : fmt::format("torque about the pelvis {} axis", names[i]);
      t.push_back(Entry{ParamInfo{fmt::format("residual.{}_enabled", names[i]), "", "residual " + what + " on or off"}, Kind::kBool, enabled[i]});
      t.push_back(Entry{ParamInfo{fmt::format("residual.{}_limit", names[i]), units[i], "residual " + what + ": limit"}, Kind::kNumber, limit[i]});
    }
    t.push_back(HDM_PARAM("residual.cfm", "", "residual joint softness (servo mode, stiffness 0)", Kind::kNumber, p.residual.cfm));
    t.push_back(HDM_PARAM("residual.force_stiffness_n_per_m", "N/m", "residual tx/ty/tz as springs of this stiffness (0: servo)", Kind::kNumber,
                          p.residual.force_stiffness_n_per_m));
    t.push_back(HDM_PARAM("residual.torque_stiffness_nm_per_rad", "N m/rad", "residual pitch/roll/yaw as springs of this stiffness (0: servo)",
                          Kind::kNumber, p.residual.torque_stiffness_nm_per_rad));
    t.push_back(HDM_PARAM("residual.force_damping_n_s_per_m", "N s/m",
                          "damping of the residual force springs against the fitted pelvis velocity (with a stiffness > 0)", Kind::kNumber,
                          p.residual.force_damping_n_s_per_m));
    t.push_back(HDM_PARAM("residual.torque_damping_nm_s_per_rad", "N m s/rad",
                          "damping of the residual torque springs against the fitted pelvis angular velocity (with a stiffness > 0)",
                          Kind::kNumber, p.residual.torque_damping_nm_s_per_rad));
    t.push_back(HDM_PARAM("balance.strategy", "",
                          "contact mode: what keeps the body upright besides its feet: residual (the pelvis pitch/roll springs, the paper) "
                          "or ankle (the stance ankles turn the body toward its fitted tilt; the residual only beyond "
                          "balance.fallback_tilt_rad)",
                          Kind::kString, p.balance.strategy));
    t.push_back(HDM_PARAM("balance.time_constant_s", "s", "ankle strategy: time constant of the correction of the pelvis tilt error",
                          Kind::kNumber, p.balance.time_constant_s));
    t.push_back(HDM_PARAM("balance.release_s", "s", "ankle strategy: a foot off the ground lets its ankle correction fade with this time constant",
                          Kind::kNumber, p.balance.release_s));
    t.push_back(HDM_PARAM("balance.fallback_tilt_rad", "rad", "ankle strategy: the residual acts only on the tilt error beyond this",
                          Kind::kNumber, p.balance.fallback_tilt_rad));
    t.push_back(HDM_PARAM("balance.min_load_share", "", "ankle strategy: a foot with less of the ground force than this share does not balance (0..1)",
                          Kind::kNumber, p.balance.min_load_share));
    t.push_back(HDM_PARAM("quality.min_markers_matched", "", "quality gate: fewest model markers found among the trial's labels",
                          Kind::kInteger, p.quality.min_markers_matched));
    t.push_back(HDM_PARAM("quality.min_markers_matched_fraction", "", "quality gate: the same as a share of the marker set (0..1)",
                          Kind::kNumber, p.quality.min_markers_matched_fraction));
    t.push_back(HDM_PARAM("quality.max_marker_rms_mm", "mm", "quality gate: largest pose-fitting marker RMS", Kind::kNumber,
                          p.quality.max_marker_rms_mm));
    t.push_back(HDM_PARAM("quality.min_markers_present_fraction", "",
                          "quality gate: a frame with fewer of the matched markers present than this share is sparse (0..1)", Kind::kNumber,
                          p.quality.min_markers_present_fraction));
    t.push_back(HDM_PARAM("quality.max_sparse_frames_fraction", "", "quality gate: largest share of sparse frames (0..1)", Kind::kNumber,
                          p.quality.max_sparse_frames_fraction));
    t.push_back(HDM_PARAM("quality.max_residual_at_limit_fraction", "",
                          "quality gate: largest share of inverse-dynamics steps with a residual DOF at its limit (0..1)", Kind::kNumber,
                          p.quality.max_residual_at_limit_fraction));
    t.push_back(HDM_PARAM("quality.min_grf_over_weight", "",
                          "quality gate: smallest mean vertical ground force / weight (supports standing on the floor)", Kind::kNumber,
                          p.quality.min_grf_over_weight));
    t.push_back(HDM_PARAM("quality.max_grf_over_weight", "", "quality gate: largest mean vertical ground force / weight", Kind::kNumber,
                          p.quality.max_grf_over_weight));
    t.push_back(HDM_PARAM("quality.max_power_mismatch_fraction", "",
                          "quality gate: largest break of the joints' power identity, as a share of the peak joint power", Kind::kNumber,
                          p.quality.max_power_mismatch_fraction));
    t.push_back(HDM_PARAM("output.coordinates", "",
                          "angle and moment files: hdm (hdm's DOF) or opensim (OpenSim gait2392/Rajagopal names, signs and "
                          "sequences, y-up ground; --coordinates)",
                          Kind::kString, p.output.coordinates));
    return t;
  }();
  return table;
}

#undef HDM_PARAM

const Entry* find_entry(std::string_view key) {
  for (const auto& e : entries())
    if (e.info.key == key) return &e;
  return nullptr;
}

std::string known_keys() {
  std::string out;
  for (const auto& e : entries()) out += (out.empty() ? "" : ", ") + e.info.key;
  return out;
}

std::string num(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

bool parse_double(std::string_view s, double& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

const std::vector<ParamInfo>& param_table() {
  static const std::vector<ParamInfo> infos = [] {
    std::vector<ParamInfo> v;
    for (const auto& e : entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

void load_params_text(Params& params, std::string_view text, const std::string& name) {
  const toml::table root = tomlio::parse_text(text, name);
  Params p = params;
  tomlio::TableReader top(root, name, "");
  std::map<std::string, std::vector<const Entry*>> sections;
  for (const auto& e : entries()) sections[e.info.key.substr(0, e.info.key.find('.'))].push_back(&e);
  for (const auto& [section, list] : sections) {
    const toml::table* t = top.table(section);
    if (!t) continue;
    tomlio::TableReader r(*t, name, "[" + section + "]");
    for (const Entry* e : list) {
      const std::string key = e->info.key.substr(section.size() + 1);
      void* ptr = e->ref(p);
      switch (e->kind) {
        case Kind::kNumber:
          if (auto v = r.number(key)) *static_cast<double*>(ptr) = *v;
          break;
        case Kind::kInteger:
          if (auto v = r.integer(key)) *static_cast<int*>(ptr) = static_cast<int>(*v);
          break;
        case Kind::kBool:
          if (auto v = r.boolean(key)) *static_cast<bool*>(ptr) = *v;
          break;
        case Kind::kVec3:
          if (auto v = r.vec3(key)) *static_cast<Vec3*>(ptr) = *v;
          break;
        case Kind::kString:
          if (auto v = r.string(key)) *static_cast<std::string*>(ptr) = *v;
          break;
      }
    }
    r.finish();
  }
  top.finish();
  validate(p);
  params = p;
}

void load_params_file(Params& params, const std::string& path) { load_params_text(params, read_text_file(path), path); }

void apply_param_override(Params& params, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos)
    fail("--set '{}': write section.key=value, e.g. --set contact.friction=0.8", assignment);
  const std::string key(assignment.substr(0, eq));
  const std::string_view value = assignment.substr(eq + 1);
  const Entry* e = find_entry(key);
  if (!e) fail("--set '{}': unknown parameter '{}' (known: {})", assignment, key, known_keys());
  Params p = params;
  void* ptr = e->ref(p);
  switch (e->kind) {
    case Kind::kNumber: {
      double v = 0;
      if (!parse_double(value, v)) fail("--set '{}': '{}' is not a finite number", assignment, value);
      *static_cast<double*>(ptr) = v;
      break;
    }
    case Kind::kInteger: {
      double v = 0;
      if (!parse_double(value, v) || v != std::floor(v)) fail("--set '{}': '{}' is not an integer", assignment, value);
      *static_cast<int*>(ptr) = static_cast<int>(v);
      break;
    }
    case Kind::kBool:
      if (value == "true" || value == "1" || value == "on") *static_cast<bool*>(ptr) = true;
      else if (value == "false" || value == "0" || value == "off") *static_cast<bool*>(ptr) = false;
      else fail("--set '{}': '{}' is not true or false", assignment, value);
      break;
    case Kind::kVec3: {
      Vec3 v;
      std::string_view rest = value;
      for (int i = 0; i < 3; ++i) {
        const auto comma = rest.find(',');
        const std::string_view part = rest.substr(0, comma);
        if (!parse_double(part, v[i]) || (i < 2 && comma == std::string_view::npos))
          fail("--set '{}': write three numbers separated by commas, e.g. 0,0,-9.81", assignment);
        rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
      }
      if (!rest.empty()) fail("--set '{}': write exactly three numbers separated by commas", assignment);
      *static_cast<Vec3*>(ptr) = v;
      break;
    }
    case Kind::kString: *static_cast<std::string*>(ptr) = std::string(value); break;
  }
  validate(p);
  params = p;
}

std::string format_params(const Params& params) {
  Params p = params;
  std::string out = "# hdm simulation parameters. Keys and units: `hdm params show`.\n";
  std::string section;
  for (const auto& e : entries()) {
    const std::string s = e.info.key.substr(0, e.info.key.find('.'));
    if (s != section) {
      out += fmt::format("{}[{}]\n", section.empty() ? "" : "\n", s);
      section = s;
    }
    const std::string key = e.info.key.substr(s.size() + 1);
    void* ptr = e.ref(p);
    std::string value;
    switch (e.kind) {
      case Kind::kNumber: value = num(*static_cast<double*>(ptr)); break;
      case Kind::kInteger: value = std::to_string(*static_cast<int*>(ptr)); break;
      case Kind::kBool: value = *static_cast<bool*>(ptr) ? "true" : "false"; break;
      case Kind::kVec3: {
        const Vec3& v = *static_cast<Vec3*>(ptr);
        value = fmt::format("[{}, {}, {}]", num(v.x()), num(v.y()), num(v.z()));
        break;
      }
      case Kind::kString: value = nlohmann::json(*static_cast<std::string*>(ptr)).dump(); break;
    }
    out += fmt::format("{} = {}  # {}{}\n", key, value, e.info.help, e.info.unit.empty() ? "" : " (" + e.info.unit + ")");
  }
  return out;
}

nlohmann::json params_to_json(const Params& params) {
  Params p = params;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& e : entries()) {
    const auto dot = e.info.key.find('.');
    const std::string s = e.info.key.substr(0, dot);
    const std::string key = e.info.key.substr(dot + 1);
    void* ptr = e.ref(p);
    switch (e.kind) {
      case Kind::kNumber: out[s][key] = *static_cast<double*>(ptr); break;
      case Kind::kInteger: out[s][key] = *static_cast<int*>(ptr); break;
      case Kind::kBool: out[s][key] = *static_cast<bool*>(ptr); break;
      case Kind::kVec3: {
        const Vec3& v = *static_cast<Vec3*>(ptr);
        out[s][key] = {v.x(), v.y(), v.z()};
        break;
      }
      case Kind::kString: out[s][key] = *static_cast<std::string*>(ptr); break;
    }
  }
  return out;
}

void validate(const Params& p) {
  auto cfm = [](double v, const char* key) {
    if (!(v >= 0.0 && v < 1.0)) fail("parameter {} = {}: a CFM must be in [0, 1)", key, v);
  };
  auto erp = [](double v, const char* key) {
    if (!(v > 0.0 && v <= 1.0)) fail("parameter {} = {}: an ERP must be in (0, 1]", key, v);
  };
  auto nonneg = [](double v, const char* key) {
    if (!(v >= 0.0)) fail("parameter {} = {}: must be >= 0", key, v);
  };
  if (!p.world.gravity_m_s2.allFinite()) fail("parameter world.gravity_m_s2 must be finite");
  erp(p.world.erp, "world.erp");
  cfm(p.contact.cfm, "contact.cfm");
  erp(p.contact.erp, "contact.erp");
  nonneg(p.contact.friction, "contact.friction");
  if (!(p.contact.slip_m_s_per_n >= 0.0)) fail("parameter contact.slip_m_s_per_n = {}: must be >= 0", p.contact.slip_m_s_per_n);
  if (!(p.contact.rolling_friction_m >= 0.0 && p.contact.rolling_friction_m <= 0.2) ||
      !(p.contact.spinning_friction_m >= 0.0 && p.contact.spinning_friction_m <= 0.2))
    fail("parameters contact.rolling_friction_m = {} and contact.spinning_friction_m = {}: must be in [0, 0.2] m", p.contact.rolling_friction_m,
         p.contact.spinning_friction_m);
  if (!(p.contact.stiffness_n_per_m >= 0.0) || !(p.contact.stiffening_n_per_m2 >= 0.0) || !(p.contact.damping_n_s_per_m >= 0.0))
    fail("parameters contact.stiffness_n_per_m, contact.stiffening_n_per_m2 and contact.damping_n_s_per_m must be >= 0");
  if (!(p.contact.margin_m >= 0.0 && p.contact.margin_m < 0.05)) fail("parameter contact.margin_m = {}: must be in [0, 0.05) m", p.contact.margin_m);
  if (p.contact.max_points_per_foot < 1 || p.contact.max_points_per_foot > 16)
    fail("parameter contact.max_points_per_foot = {}: must be between 1 and 16", p.contact.max_points_per_foot);
  cfm(p.fit.joint_cfm, "fit.joint_cfm");
  cfm(p.fit.marker_cfm, "fit.marker_cfm");
  cfm(p.fit.pose_motor_cfm, "fit.pose_motor_cfm");
  nonneg(p.fit.pose_motor_fmax_nm, "fit.pose_motor_fmax_nm");
  cfm(p.fit.stop_cfm, "fit.stop_cfm");
  nonneg(p.fit.pose_spring_nm_per_rad, "fit.pose_spring_nm_per_rad");
  nonneg(p.fit.contact_friction, "fit.contact_friction");
  if (!(p.fit.pose_motor_time_s >= 0.0 && p.fit.pose_motor_time_s <= 100.0))
    fail("parameter fit.pose_motor_time_s = {}: must be in [0, 100] s", p.fit.pose_motor_time_s);
  cfm(p.dynamics.joint_cfm, "dynamics.joint_cfm");
  cfm(p.dynamics.motor_cfm, "dynamics.motor_cfm");
  nonneg(p.dynamics.motor_fmax_nm, "dynamics.motor_fmax_nm");
  cfm(p.dynamics.stop_cfm, "dynamics.stop_cfm");
  nonneg(p.dynamics.torque_bound_leg_nm_per_kg, "dynamics.torque_bound_leg_nm_per_kg");
  nonneg(p.dynamics.torque_bound_arm_nm_per_kg, "dynamics.torque_bound_arm_nm_per_kg");
  nonneg(p.dynamics.replay_servo_limit_nm, "dynamics.replay_servo_limit_nm");
  for (std::size_t i = 0; i < 6; ++i) {
    if (!(p.residual.limit[i] >= 0.0))
      fail("parameter residual.{}_limit = {}: must be >= 0", kResidualDofNames[i], p.residual.limit[i]);
  }
  cfm(p.residual.cfm, "residual.cfm");
  if (!(p.residual.force_stiffness_n_per_m >= 0.0) || !(p.residual.torque_stiffness_nm_per_rad >= 0.0))
    fail("parameters residual.force_stiffness_n_per_m and residual.torque_stiffness_nm_per_rad must be >= 0");
  if (!(p.residual.force_damping_n_s_per_m >= 0.0) || !(p.residual.torque_damping_nm_s_per_rad >= 0.0))
    fail("parameters residual.force_damping_n_s_per_m and residual.torque_damping_nm_s_per_rad must be >= 0");
  const Params::Quality& q = p.quality;
  if (q.min_markers_matched < 1) fail("parameter quality.min_markers_matched = {}: must be >= 1", q.min_markers_matched);
  auto share = [](double v, const char* key) {
    if (!(v >= 0.0 && v <= 1.0)) fail("parameter {} = {}: must be in [0, 1]", key, v);
  };
  share(q.min_markers_matched_fraction, "quality.min_markers_matched_fraction");
  share(q.min_markers_present_fraction, "quality.min_markers_present_fraction");
  share(q.max_sparse_frames_fraction, "quality.max_sparse_frames_fraction");
  share(q.max_residual_at_limit_fraction, "quality.max_residual_at_limit_fraction");
  if (!(q.max_marker_rms_mm > 0.0)) fail("parameter quality.max_marker_rms_mm = {}: must be > 0", q.max_marker_rms_mm);
  if (!(q.min_grf_over_weight >= 0.0 && q.max_grf_over_weight > q.min_grf_over_weight))
    fail("parameters quality.min_grf_over_weight = {} and quality.max_grf_over_weight = {}: need 0 <= min < max", q.min_grf_over_weight,
         q.max_grf_over_weight);
  nonneg(q.max_power_mismatch_fraction, "quality.max_power_mismatch_fraction");
  if (p.balance.strategy != "residual" && p.balance.strategy != "ankle")
    fail("parameter balance.strategy = '{}': give residual or ankle", p.balance.strategy);
  if (!(p.balance.time_constant_s > 0.0)) fail("parameter balance.time_constant_s must be > 0 s, got {}", p.balance.time_constant_s);
  if (!(p.balance.release_s > 0.0)) fail("parameter balance.release_s must be > 0 s, got {}", p.balance.release_s);
  nonneg(p.balance.fallback_tilt_rad, "balance.fallback_tilt_rad");
  if (!(p.balance.min_load_share >= 0.0 && p.balance.min_load_share < 1.0))
    fail("parameter balance.min_load_share must be in [0, 1), got {}", p.balance.min_load_share);
  if (p.output.coordinates != "hdm" && p.output.coordinates != "opensim")
    fail("parameter output.coordinates = '{}': give hdm or opensim", p.output.coordinates);
}

}  // namespace hdm
