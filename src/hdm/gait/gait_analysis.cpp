#include "hdm/gait/gait_analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/fit/fit_output.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kGravity = 9.81;

// "left"/"right" of a name ending in "_l"/"_r", "" for a midline name.
std::string side_of(const std::string& name) {
  if (name.ends_with("_l")) return "left";
  if (name.ends_with("_r")) return "right";
  return "";
}
std::string base_of(const std::string& name) {
  return side_of(name).empty() ? name : name.substr(0, name.size() - 2);
}

// Linear interpolation of (t, v) at time x; NaN outside [t.front(), t.back()] or next to a NaN.
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty() || !(x >= t.front()) || !(x <= t.back())) return kNaN;
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  if (it == t.end()) return v.back();
  const auto i = static_cast<std::size_t>(it - t.begin());
  if (i == 0) return v.front();
  const double a = t[i - 1], b = t[i];
  const double w = b > a ? (x - a) / (b - a) : 0.0;
  if (w <= 0.0) return v[i - 1];
  return (1.0 - w) * v[i - 1] + w * v[i];
}

bool is_event(const Event& e, const std::string& label, const std::string& side) {
  if (e.label != label) return false;
  std::string ctx = e.context;
  std::transform(ctx.begin(), ctx.end(), ctx.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ctx == side;
}

// The first (or, with last, the last) event of `label` and side strictly between after and before
// (times on the track's clock).
std::optional<double> event_between(const std::vector<Event>& events, const std::string& label, const std::string& side, double after,
                                    double before, bool last = false) {
  std::optional<double> best;
  for (const Event& e : events) {
    if (!is_event(e, label, side) || !(e.time_s > after && e.time_s < before)) continue;
    if (!best || (last ? e.time_s > *best : e.time_s < *best)) best = e.time_s;
  }
  return best;
}

struct Foot {
  int group = -1, heel = -1, toes = -1;
};

// Segment centres of the feet at every frame.
struct TrackGeometry {
  std::vector<double> t;
  std::vector<Vec3> heel[2], toes[2];  // [0] left, [1] right
};

int side_index(const std::string& side) {
  return side == "left" ? 0 : 1;
}
std::string other_side(const std::string& side) {
  return side == "left" ? "right" : "left";
}

Vec3 at_time(const std::vector<double>& t, const std::vector<Vec3>& p, double x) {
  std::vector<double> c(t.size());
  Vec3 out;
  for (int a = 0; a < 3; ++a) {
    for (std::size_t k = 0; k < t.size(); ++k) c[k] = p[k][a];
    out[a] = interpolate(t, c, x);
  }
  return out;
}

Vec3 horizontal(const Vec3& v) {
  return {v.x(), v.y(), 0.0};
}

// One stride of a signal at 0..100% of its duration.
std::vector<double> resample_stride(const std::vector<double>& t, const std::vector<double>& v, const Stride& s) {
  std::vector<double> y(kGaitCyclePoints);
  for (int p = 0; p < kGaitCyclePoints; ++p)
    y[static_cast<std::size_t>(p)] = interpolate(t, v, s.start_s + (s.end_s - s.start_s) * p / (kGaitCyclePoints - 1));
  return y;
}

// Every spatiotemporal parameter: its summary.json key, its summary and its per-stride value.
struct SpatiotemporalField {
  const char* key;
  GaitStat Spatiotemporal::*stat;
  double StrideParameters::*value;
};
constexpr SpatiotemporalField kSpatiotemporalFields[] = {
    {"speed_m_s", &Spatiotemporal::speed_m_s, &StrideParameters::speed_m_s},
    {"cadence_steps_per_min", &Spatiotemporal::cadence_steps_per_min, &StrideParameters::cadence_steps_per_min},
    {"stride_time_s", &Spatiotemporal::stride_time_s, &StrideParameters::stride_time_s},
    {"stride_length_m", &Spatiotemporal::stride_length_m, &StrideParameters::stride_length_m},
    {"step_length_m", &Spatiotemporal::step_length_m, &StrideParameters::step_length_m},
    {"step_width_m", &Spatiotemporal::step_width_m, &StrideParameters::step_width_m},
    {"foot_off_percent", &Spatiotemporal::foot_off_percent, &StrideParameters::foot_off_percent},
    {"stance_percent", &Spatiotemporal::stance_percent, &StrideParameters::stance_percent},
    {"swing_percent", &Spatiotemporal::swing_percent, &StrideParameters::swing_percent},
    {"double_support_percent", &Spatiotemporal::double_support_percent, &StrideParameters::double_support_percent},
    {"foot_progression_deg", &Spatiotemporal::foot_progression_deg, &StrideParameters::foot_progression_deg}};

void summarise(const std::vector<const StrideParameters*>& strides, Spatiotemporal& out) {
  for (const SpatiotemporalField& f : kSpatiotemporalFields) {
    std::vector<double> v;
    for (const StrideParameters* s : strides) v.push_back(s->*f.value);
    out.*f.stat = gait_stat(v);
  }
}

std::vector<double> to_vector(const Eigen::MatrixXd& m, Eigen::Index c, double scale) {
  std::vector<double> v(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) v[static_cast<std::size_t>(i)] = m(i, c) * scale;
  return v;
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
nlohmann::json stat_json(const GaitStat& s) {
  return {{"mean", number(s.mean)}, {"sd", number(s.sd)}, {"n", s.n}};
}

nlohmann::json spatiotemporal_json(const Spatiotemporal& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const SpatiotemporalField& f : kSpatiotemporalFields) j[f.key] = stat_json(s.*f.stat);
  return j;
}

std::string csv_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string();
}

}  // namespace

GaitStat gait_stat(const std::vector<double>& values) {
  GaitStat s;
  double sum = 0.0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++s.n;
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double ss = 0.0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / (s.n - 1));
  return s;
}

namespace {
// Each point's mean, SD and count over the curve's strides.
void summarise_points(GaitCurve& c) {
  c.mean.assign(kGaitCyclePoints, kNaN);
  c.sd.assign(kGaitCyclePoints, kNaN);
  c.n.assign(kGaitCyclePoints, 0);
  std::vector<double> column(c.strides.size());
  for (int p = 0; p < kGaitCyclePoints; ++p) {
    const auto i = static_cast<std::size_t>(p);
    for (std::size_t k = 0; k < c.strides.size(); ++k) column[k] = c.strides[k][i];
    const GaitStat st = gait_stat(column);
    c.mean[i] = st.mean;
    c.sd[i] = st.sd;
    c.n[i] = st.n;
  }
}
}  // namespace

const GaitCurve* GaitAnalysis::find(const std::string& quantity, const std::string& side_name) const {
  for (const GaitCurve& c : curves)
    if (c.quantity == quantity && c.side == side_name) return &c;
  return nullptr;
}

const Spatiotemporal& GaitAnalysis::side(const std::string& name) const {
  if (name == "left") return left;
  if (name == "right") return right;
  return both;
}

GaitCurve gait_cycle_curve(const std::string& quantity, const std::string& side, const std::string& unit, const std::vector<double>& time_s,
                           const std::vector<double>& values, const std::vector<Stride>& strides) {
  if (time_s.size() != values.size()) fail("gait cycle of {}: {} times but {} values", quantity, time_s.size(), values.size());
  GaitCurve c{quantity, side, unit, {}, {}, {}, {}};
  for (const Stride& s : strides)
    if (s.side == side) c.strides.push_back(resample_stride(time_s, values, s));
  summarise_points(c);
  return c;
}

GaitAnalysis analyze_gait(const GaitInput& in) {
  if (in.model == nullptr || in.track == nullptr) fail("gait analysis: no model or no pose track given");
  const BodyModel& model = *in.model;
  const PoseTrack& track = *in.track;
  GaitAnalysis g;
  g.body_mass_kg = in.body_mass_kg;
  if (track.frames() < 2) {
    g.note = "fewer than two frames";
    return g;
  }
  // The feet: contact groups named ..._l and ..._r, heel first and toes last.
  Foot feet[2];
  for (std::size_t gi = 0; gi < model.contact_groups().size(); ++gi) {
    const ContactGroup& cg = model.contact_groups()[gi];
    const std::string s = side_of(cg.name);
    if (s.empty() || cg.segments.empty()) continue;
    feet[side_index(s)] = {static_cast<int>(gi), cg.segments.front(), cg.segments.back()};
  }
  if (feet[0].group < 0 || feet[1].group < 0) {
    g.note = "the model has no left and right foot (contact groups named ..._l and ..._r)";
    return g;
  }
  const double t_first = track.time_s(0), t_last = track.time_s(track.frames() - 1);
  const double slack = 0.5 * track.dt();
  for (const Stride& s : in.strides)
    if (s.start_s < t_first - slack || s.end_s > t_last + slack || !(s.end_s > s.start_s))
      fail("gait analysis: the {} stride {:.3f}-{:.3f} s lies outside the poses' {:.3f}-{:.3f} s", s.side, s.start_s, s.end_s, t_first,
           t_last);
  if (in.strides.empty()) {
    g.note = "no complete stride (a strike followed by the next strike of the same foot)";
    return g;
  }

  // Geometry of every frame.
  TrackGeometry geo;
  geo.t = track.times_s();
  SegmentPoses sp;
  for (const Pose& q : track.poses) {
    forward_kinematics(model, q, sp);
    for (int s = 0; s < 2; ++s) {
      geo.heel[s].push_back(sp.p_W[static_cast<std::size_t>(feet[s].heel)]);
      geo.toes[s].push_back(sp.p_W[static_cast<std::size_t>(feet[s].toes)]);
    }
  }

  // Spatiotemporal parameters of each stride.
  for (const Stride& s : in.strides) {
    StrideParameters p;
    p.stride = s;
    const int si = side_index(s.side);
    const std::string o = other_side(s.side);
    const int oi = side_index(o);
    const double t0 = s.start_s, t1 = s.end_s, T = t1 - t0;
    p.stride_time_s = T;
    p.cadence_steps_per_min = 120.0 / T;
    const Vec3 f0 = horizontal(at_time(geo.t, geo.heel[si], t0)), f1 = horizontal(at_time(geo.t, geo.heel[si], t1));
    const Vec3 disp = f1 - f0;
    p.stride_length_m = disp.norm();
    p.speed_m_s = p.stride_length_m / T;
    if (p.stride_length_m > 1e-6) p.progression_W = disp / p.stride_length_m;
    const Vec3 d = p.progression_W;
    const Vec3 left_dir = Vec3::UnitZ().cross(d);  // to the walker's left
    if (const auto t_ostrike = event_between(in.events, "Foot Strike", o, t0, t1)) {
      const Vec3 fo = horizontal(at_time(geo.t, geo.heel[oi], *t_ostrike));
      p.step_length_m = (f1 - fo).dot(d);
      p.step_width_m = std::abs((f1 - fo).dot(left_dir));
    }
    if (const auto t_off = event_between(in.events, "Foot Off", s.side, t0, t1)) {
      p.foot_off_percent = 100.0 * (*t_off - t0) / T;
      p.stance_percent = p.foot_off_percent;
      p.swing_percent = 100.0 - p.stance_percent;
      // Double support: the other foot's last off before its strike in this stride, and that strike.
      const auto t_ostrike = event_between(in.events, "Foot Strike", o, t0, t1);
      if (t_ostrike) {
        const auto t_ooff = event_between(in.events, "Foot Off", o, t0 - T, *t_ostrike, true);
        if (t_ooff) {
          const double initial = *t_ooff > t0 ? std::min(*t_ooff, *t_off) - t0 : 0.0;
          const double terminal = *t_ostrike < *t_off ? *t_off - *t_ostrike : 0.0;
          p.double_support_percent = 100.0 * (initial + terminal) / T;
        }
      }
      // Foot progression over the middle half of stance.
      const double a = t0 + 0.25 * (*t_off - t0), b = t0 + 0.75 * (*t_off - t0);
      const Vec3 outward = s.side == "left" ? left_dir : Vec3(-left_dir);
      double sum = 0.0;
      int n = 0;
      for (std::size_t k = 0; k < geo.t.size(); ++k) {
        if (geo.t[k] < a || geo.t[k] > b) continue;
        const Vec3 axis = horizontal(geo.toes[si][k] - geo.heel[si][k]);
        if (axis.norm() < 1e-6) continue;
        sum += std::atan2(axis.dot(outward), axis.dot(d));
        ++n;
      }
      if (n > 0) p.foot_progression_deg = kDeg * sum / n;
    }
    g.strides.push_back(p);
  }
  std::vector<const StrideParameters*> left, right, both;
  for (const StrideParameters& p : g.strides) {
    (p.stride.side == "left" ? left : right).push_back(&p);
    both.push_back(&p);
  }
  summarise(left, g.left);
  summarise(right, g.right);
  summarise(both, g.both);

  // Curves.
  auto add = [&](const std::string& quantity, const std::string& side, const std::string& unit, const std::vector<double>& t,
                 const std::vector<double>& v) {
    GaitCurve c = gait_cycle_curve(quantity, side, unit, t, v, in.strides);
    if (!c.strides.empty()) g.curves.push_back(std::move(c));
  };
  auto add_sided = [&](const std::string& name, const std::string& suffix, const std::string& unit, const std::vector<double>& t,
                       const std::vector<double>& v) {
    const std::string s = side_of(name);
    if (s.empty()) {
      add(name + suffix, "left", unit, t, v);
      add(name + suffix, "right", unit, t, v);
    } else {
      add(base_of(name) + suffix, s, unit, t, v);
    }
  };
  // The angles of angles.mot (fit_output.h): pelvis tilt, list and rotation (unwrapped), then every DOF.
  const TimeSeriesTable angles = joint_angle_table(model, track, false);
  const auto column = [&](int c, double scale) { return to_vector(angles.values, c, scale); };
  add_sided("pelvis_tilt", "_angle", "deg", geo.t, column(3, kDeg));
  add_sided("pelvis_list", "_angle", "deg", geo.t, column(4, kDeg));
  {
    const std::vector<double> rot = column(5, 1.0);
    // The pelvis rotation against each stride's direction: heading 0 faces +y (docs/model.md).
    for (const char* side : {"left", "right"}) {
      GaitCurve c{"pelvis_rotation_angle", side, "deg", {}, {}, {}, {}};
      for (const StrideParameters& p : g.strides) {
        if (p.stride.side != side) continue;
        const double heading = std::atan2(-p.progression_W.x(), p.progression_W.y());
        std::vector<double> rel(rot.size());
        for (std::size_t k = 0; k < rot.size(); ++k) rel[k] = kDeg * std::remainder(rot[k] - heading, 2.0 * std::numbers::pi);
        c.strides.push_back(resample_stride(geo.t, rel, p.stride));
      }
      if (c.strides.empty()) continue;
      summarise_points(c);
      g.curves.push_back(std::move(c));
    }
  }
  for (int i = 0; i < model.dof_count(); ++i)
    add_sided(model.dofs()[static_cast<std::size_t>(i)].name, "_angle", "deg", geo.t, column(6 + i, kDeg));
  const double mass = in.body_mass_kg;
  if (in.id != nullptr && mass > 0) {
    const IdResult& id = *in.id;
    for (std::size_t i = 0; i < id.dof_names.size(); ++i)
      add_sided(id.dof_names[i], "_moment", "N m/kg", id.time_s, to_vector(id.tau_nm, static_cast<Eigen::Index>(i), 1.0 / mass));
    const double weight = mass * kGravity;
    for (std::size_t f = 0; f < id.foot_names.size() && f < id.grf_W.size(); ++f) {
      const std::string s = side_of(id.foot_names[f]);
      if (s.empty()) continue;
      // Components along each stride's own direction: one stride at a time.
      for (const char* comp : {"grf_vertical", "grf_anterior", "grf_medial"}) {
        GaitCurve c{comp, s, "%BW", {}, {}, {}, {}};
        for (const StrideParameters& p : g.strides) {
          if (p.stride.side != s) continue;
          const Vec3 d = p.progression_W, left_dir = Vec3::UnitZ().cross(d);
          const Vec3 medial = s == "left" ? Vec3(-left_dir) : left_dir;
          const Vec3 axis = std::string(comp) == "grf_vertical" ? Vec3::UnitZ() : std::string(comp) == "grf_anterior" ? d : medial;
          std::vector<double> v(static_cast<std::size_t>(id.grf_W[f].rows()));
          for (Eigen::Index k = 0; k < id.grf_W[f].rows(); ++k)
            v[static_cast<std::size_t>(k)] = 100.0 * id.grf_W[f].row(k).dot(axis) / weight;
          c.strides.push_back(resample_stride(id.time_s, v, p.stride));
        }
        if (c.strides.empty()) continue;
        summarise_points(c);
        g.curves.push_back(std::move(c));
      }
    }
  }
  if (in.power != nullptr && in.energetics != nullptr && mass > 0) {
    const PowerInput& pw = *in.power;
    const EnergeticsResult& e = *in.energetics;
    for (std::size_t i = 0; i < pw.dof_names.size() && static_cast<Eigen::Index>(i) < e.dof_power_w.cols(); ++i)
      add_sided(pw.dof_names[i], "_power", "W/kg", pw.time_s, to_vector(e.dof_power_w, static_cast<Eigen::Index>(i), 1.0 / mass));
    for (std::size_t j = 0; j < pw.joint_names.size() && static_cast<Eigen::Index>(j) < e.joint_power_w.cols(); ++j)
      add_sided(pw.joint_names[j], "_joint_power", "W/kg", pw.time_s, to_vector(e.joint_power_w, static_cast<Eigen::Index>(j), 1.0 / mass));
  }

  // Peaks, per stride over a part of the cycle, then across the side's strides.
  struct PeakRule {
    const char* name;
    const char* quantity;
    double sign;  // +1: maximum; -1: the maximum of the negated curve (e.g. an extension)
    int phase;    // 0 whole stride, 1 stance, 2 swing, 3 first half of stance
  };
  const PeakRule rules[] = {{"peak_knee_flexion_swing_deg", "knee_flexion_angle", 1, 2},
                            {"peak_knee_flexion_stance_deg", "knee_flexion_angle", 1, 3},
                            {"peak_hip_flexion_deg", "hip_flexion_angle", 1, 0},
                            {"peak_hip_extension_deg", "hip_flexion_angle", -1, 0},
                            {"peak_ankle_dorsiflexion_stance_deg", "ankle_dorsiflexion_angle", 1, 1},
                            {"peak_ankle_plantarflexion_deg", "ankle_dorsiflexion_angle", -1, 0},
                            {"peak_hip_extensor_moment_nm_per_kg", "hip_flexion_moment", -1, 3},
                            {"peak_knee_extensor_moment_nm_per_kg", "knee_flexion_moment", -1, 3},
                            {"peak_ankle_plantarflexor_moment_nm_per_kg", "ankle_dorsiflexion_moment", -1, 1},
                            {"peak_ankle_power_w_per_kg", "ankle_joint_power", 1, 0},
                            {"peak_vertical_grf_percent_bw", "grf_vertical", 1, 1}};
  for (const char* side : {"left", "right"}) {
    std::vector<const StrideParameters*> mine;
    for (const StrideParameters& p : g.strides)
      if (p.stride.side == side) mine.push_back(&p);
    for (const PeakRule& rule : rules) {
      const GaitCurve* c = g.find(rule.quantity, side);
      if (c == nullptr || c->strides.size() != mine.size()) continue;
      std::vector<double> values;
      for (std::size_t i = 0; i < mine.size(); ++i) {
        const double off = mine[i]->foot_off_percent;
        double from = 0, to = 100;
        if (rule.phase != 0 && !std::isfinite(off)) {
          values.push_back(kNaN);
          continue;
        }
        if (rule.phase == 1) to = off;
        if (rule.phase == 2) from = off;
        if (rule.phase == 3) to = 0.5 * off;
        double best = kNaN;
        for (int pt = 0; pt < kGaitCyclePoints; ++pt) {
          if (pt < from || pt > to) continue;
          const double v = rule.sign * c->strides[i][static_cast<std::size_t>(pt)];
          if (std::isfinite(v) && !(v <= best)) best = v;
        }
        values.push_back(best);
      }
      g.peaks.push_back({rule.name, side, gait_stat(values)});
    }
  }
  return g;
}

GaitInput gait_input(const BodyModel& model, const DynamicsResult& dynamics) {
  GaitInput in;
  in.model = &model;
  in.track = &dynamics.track;
  in.events = dynamics.events;
  in.strides = dynamics.strides;
  in.id = &dynamics.id;
  in.body_mass_kg = model.total_mass_kg();
  return in;
}

void write_gait_cycle_csv(const std::string& path, const GaitAnalysis& gait) {
  std::string out = "quantity,side,percent,mean,sd,n,unit\n";
  for (const GaitCurve& c : gait.curves)
    for (int p = 0; p < kGaitCyclePoints; ++p) {
      const auto i = static_cast<std::size_t>(p);
      out += fmt::format("{},{},{},{},{},{},{}\n", c.quantity, c.side, p, csv_number(c.mean[i]), csv_number(c.sd[i]), c.n[i], c.unit);
    }
  write_text_file(path, out);
}

nlohmann::json gait_summary_json(const GaitAnalysis& g) {
  nlohmann::json peaks = {{"left", nlohmann::json::object()}, {"right", nlohmann::json::object()}};
  for (const GaitPeak& p : g.peaks) peaks[p.side][p.name] = stat_json(p.value);
  nlohmann::json strides = nlohmann::json::array();
  for (const StrideParameters& s : g.strides)
    strides.push_back({{"side", s.stride.side},
                       {"start_s", s.stride.start_s},
                       {"end_s", s.stride.end_s},
                       {"stride_time_s", number(s.stride_time_s)},
                       {"speed_m_s", number(s.speed_m_s)},
                       {"stride_length_m", number(s.stride_length_m)},
                       {"step_length_m", number(s.step_length_m)},
                       {"step_width_m", number(s.step_width_m)},
                       {"foot_off_percent", number(s.foot_off_percent)},
                       {"double_support_percent", number(s.double_support_percent)},
                       {"foot_progression_deg", number(s.foot_progression_deg)}});
  nlohmann::json j = {
      {"spatiotemporal",
       {{"left", spatiotemporal_json(g.left)}, {"right", spatiotemporal_json(g.right)}, {"both", spatiotemporal_json(g.both)}}},
      {"peaks", peaks},
      {"gait_strides", strides}};
  if (!g.note.empty()) j["gait_note"] = g.note;
  return j;
}

std::string spatiotemporal_text(const GaitAnalysis& g) {
  if (g.strides.empty()) return fmt::format("gait: {}\n", g.note);
  const Spatiotemporal& b = g.both;
  auto f = [](const GaitStat& s, const char* spec) { return std::isfinite(s.mean) ? fmt::format(fmt::runtime(spec), s.mean) : "n/a"; };
  return fmt::format(
      "gait ({} strides: {} left, {} right): speed {} m/s, cadence {} steps/min, stride {} m, step {} m, width {} m, stance {}% "
      "(L {}%, R {}%), double support {}%\n",
      g.strides.size(), g.left.stride_time_s.n, g.right.stride_time_s.n, f(b.speed_m_s, "{:.2f}"), f(b.cadence_steps_per_min, "{:.1f}"),
      f(b.stride_length_m, "{:.2f}"), f(b.step_length_m, "{:.2f}"), f(b.step_width_m, "{:.2f}"), f(b.stance_percent, "{:.1f}"),
      f(g.left.stance_percent, "{:.1f}"), f(g.right.stance_percent, "{:.1f}"), f(b.double_support_percent, "{:.1f}"));
}

}  // namespace hdm
