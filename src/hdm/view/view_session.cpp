#include "hdm/view/view_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>

#include "hdm/calibrate/segment_scaling.h"
#include "hdm/core/diagnostics.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/fit/fit_output.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/sto.h"
#include "hdm/io/table_csv.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"

namespace hdm {

namespace {

namespace fs = std::filesystem;

std::string first_existing(const fs::path& dir, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (fs::exists(dir / n)) return (dir / n).string();
  return {};
}

// gait_cycle.csv (quantity,side,percent,mean,sd,n,unit; gait/gait_analysis.h) as
// {quantity: {"unit": u, side: {"percent": [...], "mean": [...], "sd": [...], "n": [...]}}}.
nlohmann::json read_gait_cycle(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::string line;
  nlohmann::json out = nlohmann::json::object();
  std::getline(in, line);
  if (line.rfind("quantity,side,percent,mean,sd,n,unit", 0) != 0) fail("{}: not a gait_cycle.csv (its header is '{}')", path, line);
  while (std::getline(in, line)) {
    const auto c = split_csv_fields(line);
    if (c.size() < 7) continue;
    nlohmann::json& q = out[c[0]];
    q["unit"] = c[6];
    nlohmann::json& side = q[c[1]];
    auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    side["percent"].push_back(finite(csv_number(c[2])));
    side["mean"].push_back(finite(csv_number(c[3])));
    side["sd"].push_back(finite(csv_number(c[4])));
    side["n"].push_back(finite(csv_number(c[5])));
  }
  return out;
}

}  // namespace

ViewSession load_view_session(const std::string& results_dir) {
  const fs::path dir(results_dir);
  if (!fs::is_directory(dir)) fail("hdm view: {} is not a folder; give an hdm analyze results folder", results_dir);
  ViewSession s;
  s.results_dir = results_dir;
  const fs::path subject = dir / "subject.toml";
  if (!fs::exists(subject)) fail("hdm view: {} has no subject.toml; is it an hdm analyze results folder?", results_dir);
  s.model = std::make_shared<const BodyModel>(BodyModel::compile(read_model_file(subject.string())));
  const std::string angles = first_existing(dir, {"ik/angles_hdm.mot", "ik/angles.mot"});
  if (angles.empty()) fail("hdm view: {} has no ik/angles.mot; is it an hdm analyze results folder?", results_dir);
  Diagnostics diagnostics;
  s.track = track_from_angle_table(*s.model, read_sto(angles), angles, diagnostics);
  if (fs::exists(dir / "summary.json")) s.summary = nlohmann::json::parse(read_text_file((dir / "summary.json").string()));
  if (s.summary.contains("trial") && s.summary["trial"].is_string()) s.trial_path = s.summary["trial"].get<std::string>();
  if (fs::exists(dir / "params.toml")) load_params_file(s.params, (dir / "params.toml").string());
  if (fs::exists(dir / "subject_calibration.json")) {
    const nlohmann::json cal = nlohmann::json::parse(read_text_file((dir / "subject_calibration.json").string()));
    if (cal.contains("static_trial") && cal["static_trial"].is_string()) s.static_path = cal["static_trial"].get<std::string>();
  }
  {
    fs::path d = fs::absolute(dir).lexically_normal();
    if (!d.has_filename()) d = d.parent_path();
    s.runs_dir = (d.parent_path() / (d.filename().string() + "_view_runs")).string();
  }
  if (!s.trial_path.empty() && fs::exists(s.trial_path)) {
    // The trial's markers at the track's frames (frame k of the file is at k / rate, the first at 0).
    s.trial = std::make_shared<const Trial>(read_trial(s.trial_path));
    const MarkerData& m = s.trial->markers;
    s.measured.labels = m.labels;
    s.measured.rate_hz = s.track.rate_hz;
    const auto nan = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    for (int f = 0; f < s.frames(); ++f) {
      const double t = s.track.start_s + f * s.track.dt();
      const auto k = static_cast<int>(std::lround(t * m.rate_hz));
      for (int j = 0; j < m.markers(); ++j) s.measured.positions_W.push_back(k >= 0 && k < m.frames() ? m.at(k, j) : nan);
    }
  }
  if (s.summary.contains("marker_rms_m") && s.summary["marker_rms_m"].is_number()) s.marker_rms_m = s.summary["marker_rms_m"].get<double>();
  s.per_marker_rms_m.assign(s.model->markers().size(), std::numeric_limits<double>::quiet_NaN());
  if (fs::exists(dir / "ik/ik_summary.json")) {
    const nlohmann::json ik = nlohmann::json::parse(read_text_file((dir / "ik/ik_summary.json").string()));
    if (ik.contains("per_marker_rms_m") && ik["per_marker_rms_m"].is_object())
      for (const auto& [name, v] : ik["per_marker_rms_m"].items())
        if (const auto k = s.model->find_marker(name); k && v.is_number())
          s.per_marker_rms_m[static_cast<std::size_t>(*k)] = v.get<double>();
  }
  if (fs::exists(dir / "id/grf.mot")) s.feet = read_trial((dir / "id/grf.mot").string()).force_plates;
  if (const std::string t = first_existing(dir, {"id/joint_torques_hdm.sto", "id/joint_torques.sto"}); !t.empty()) s.torques = read_sto(t);
  if (fs::exists(dir / "power.sto")) s.power = read_sto((dir / "power.sto").string());
  if (fs::exists(dir / "id/residuals.sto")) s.residuals = read_sto((dir / "id/residuals.sto").string());
  if (fs::exists(dir / "ik/marker_distances.csv")) s.marker_distances = read_table_csv((dir / "ik/marker_distances.csv").string());
  if (fs::exists(dir / "gait_cycle.csv")) s.gait_cycle = read_gait_cycle((dir / "gait_cycle.csv").string());
  return s;
}

nlohmann::json view_series(const ViewSession& s) {
  const BodyModel& model = *s.model;
  // The plotted series, per frame: angles (deg), torques (N m), powers (W).
  nlohmann::json series;
  series["time_s"] = s.track.times_s();
  for (int d = 0; d < model.dof_count(); ++d) {
    std::vector<double> v;
    for (const Pose& p : s.track.poses) v.push_back(p.q[d] * 180 / std::numbers::pi);
    series["angle_deg"][model.dofs()[static_cast<std::size_t>(d)].name] = v;
  }
  // A column per frame; null at the frames it has no row for (inverse dynamics has a step fewer than
  // the poses), and where it is not a number.
  auto column = [&](const TimeSeriesTable& t, int c) {
    nlohmann::json v = nlohmann::json::array();
    for (int r = 0; r < s.frames(); ++r) {
      const double x = r < t.rows() ? t.values(r, c) : std::numeric_limits<double>::quiet_NaN();
      v.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json());
    }
    return v;
  };
  auto table_series = [&](const TimeSeriesTable& t, const char* key) {
    for (int c = 0; c < t.cols(); ++c) series[key][t.columns[static_cast<std::size_t>(c)]] = column(t, c);
  };
  table_series(s.torques, "torque_nm");
  table_series(s.power, "power_w");
  // The residual wrench's force (N) and moment (N m) columns, not its saturation flags.
  for (int c = 0; c < s.residuals.cols(); ++c) {
    const std::string& name = s.residuals.columns[static_cast<std::size_t>(c)];
    const bool force = name.ends_with("_force"), moment = name.ends_with("_moment");
    if (!force && !moment) continue;
    series[force ? "residual_n" : "residual_nm"][name] = column(s.residuals, c);
  }
  // Each marker's distance from its model point (mm; null where untied), and their RMS per frame.
  if (s.marker_distances.cols() > 0 && s.marker_distances.rows() == s.frames()) {
    std::vector<double> sum(static_cast<std::size_t>(s.frames()), 0.0);
    std::vector<int> count(static_cast<std::size_t>(s.frames()), 0);
    for (int c = 0; c < s.marker_distances.cols(); ++c) {
      std::string name = s.marker_distances.columns[static_cast<std::size_t>(c)];
      if (name.ends_with("_distance_m")) name.resize(name.size() - std::string_view("_distance_m").size());
      nlohmann::json v = nlohmann::json::array();
      for (int r = 0; r < s.frames(); ++r) {
        const double d = s.marker_distances.values(r, c);
        v.push_back(std::isfinite(d) ? nlohmann::json(d * 1000.0) : nlohmann::json());
        if (std::isfinite(d)) sum[static_cast<std::size_t>(r)] += d * d, ++count[static_cast<std::size_t>(r)];
      }
      series["marker_error_mm"][name] = v;
    }
    nlohmann::json rms = nlohmann::json::array();
    for (int r = 0; r < s.frames(); ++r) {
      const auto k = static_cast<std::size_t>(r);
      rms.push_back(count[k] > 0 ? nlohmann::json(1000.0 * std::sqrt(sum[k] / count[k])) : nlohmann::json());
    }
    series["marker_error_mm"]["rms"] = rms;
  }
  for (std::size_t f = 0; f < s.feet.size(); ++f) {
    nlohmann::json v = nlohmann::json::array();
    for (int r = 0; r < s.frames(); ++r)
      v.push_back(r < s.feet[f].samples() ? nlohmann::json(s.feet[f].force_W[static_cast<std::size_t>(r)].z()) : nlohmann::json());
    series["grf_n"][f == 0 ? "right_vertical" : "left_vertical"] = v;
  }
  return series;
}

nlohmann::json view_description(const ViewSession& s, const nlohmann::json& series) {
  const BodyModel& model = *s.model;
  nlohmann::json j;
  nlohmann::json segments = nlohmann::json::array();
  const auto lengths = segment_lengths_m(model);  // null for a segment with one joint
  for (const Segment& seg : model.segments()) {
    const ShapeSpec& sh = seg.shape;
    nlohmann::json shape{{"type", to_string(sh.type)},
                         {"radius_m", sh.radius_m},
                         {"length_m", sh.length_m},
                         {"axis", sh.axis},
                         {"size_m", {sh.size_m.x(), sh.size_m.y(), sh.size_m.z()}}};
    segments.push_back(
        {{"name", seg.name},
         {"parent",
          seg.parent_joint < 0
              ? std::string()
              : model.segments()[static_cast<std::size_t>(model.joints()[static_cast<std::size_t>(seg.parent_joint)].parent)].name},
         {"mass_kg", seg.mass.mass_kg},
         {"length_m", lengths.contains(seg.name) ? nlohmann::json(lengths.at(seg.name)) : nlohmann::json()},
         {"shape", shape}});
  }
  nlohmann::json markers = nlohmann::json::array();
  for (const Marker& m : model.markers())
    markers.push_back({{"name", m.name},
                       {"segment", model.segments()[static_cast<std::size_t>(m.segment)].name},
                       {"offset_m", {m.offset_S.x(), m.offset_S.y(), m.offset_S.z()}}});
  nlohmann::json dofs = nlohmann::json::array();
  for (const Dof& d : model.dofs())
    dofs.push_back({{"name", d.name}, {"lo_deg", d.lo_rad * 180 / std::numbers::pi}, {"hi_deg", d.hi_rad * 180 / std::numbers::pi}});
  j["model"] = {{"name", model.name()}, {"mass_kg", model.total_mass_kg()}, {"segments", segments}, {"markers", markers}, {"dofs", dofs}};
  j["results_dir"] = s.results_dir;
  j["trial"] = s.trial_path;
  j["frames"] = s.frames();
  j["rate_hz"] = s.track.rate_hz;
  j["start_s"] = s.track.start_s;
  j["measured_labels"] = s.measured.labels;
  nlohmann::json links = nlohmann::json::array();
  for (const std::string& label : s.measured.labels) {
    const auto k = model.find_marker(label);
    links.push_back(k ? *k : -1);
  }
  j["links"] = links;  // per measured marker, the model marker it is linked to (-1: none)
  j["run"] = s.run;
  j["kinetics_current"] = s.kinetics_current;
  j["can_refit"] = s.trial != nullptr;
  j["model_edits"] = s.model_edits;  // model changes since the poses were fitted (a fit run applies them)
  j["runs_dir"] = s.runs_dir;
  j["marker_rms_m"] = s.marker_rms_m;
  j["detached"] = s.detached;
  nlohmann::json rms = nlohmann::json::array();
  for (double v : s.per_marker_rms_m) rms.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json());
  j["per_marker_rms_m"] = rms;  // per model marker, null where the fit did not tie it
  j["feet"] = s.feet.size() == 2 ? nlohmann::json::array({"right", "left"}) : nlohmann::json::array();
  // The plotted series' names, by kind (view_series holds their values).
  nlohmann::json names;
  for (const auto& [kind, group] : series.items())
    if (kind != "time_s")
      for (const auto& [name, values] : group.items()) names[kind].push_back(name);
  j["series"] = names;
  nlohmann::json cycle = nlohmann::json::array();
  for (const auto& [quantity, q] : s.gait_cycle.items()) cycle.push_back(quantity);
  j["gait_cycle"] = cycle;  // the quantities of gait_cycle.csv (their curves: ViewSession::gait_cycle)
  const int per_frame = 7 * static_cast<int>(model.segments().size()) + 3 * static_cast<int>(model.markers().size()) +
                        3 * s.measured.markers() + 6 * static_cast<int>(s.feet.size());
  j["layout"] = {{"segments", model.segments().size()},
                 {"model_markers", model.markers().size()},
                 {"measured_markers", s.measured.markers()},
                 {"feet", s.feet.size()},
                 {"floats_per_frame", per_frame}};
  for (const char* key : {"marker_rms_m", "mass_kg", "spatiotemporal", "support", "hdm_version"})
    if (s.summary.contains(key)) j["summary"][key] = s.summary[key];
  return j;
}

std::string view_frames_blob(const ViewSession& s) {
  const BodyModel& model = *s.model;
  std::vector<float> out;
  SegmentPoses sp;
  for (int f = 0; f < s.frames(); ++f) {
    forward_kinematics(model, s.track.poses[static_cast<std::size_t>(f)], sp);
    for (std::size_t k = 0; k < sp.p_W.size(); ++k) {
      const Quat q(sp.R_W[k]);
      for (double v : {sp.p_W[k].x(), sp.p_W[k].y(), sp.p_W[k].z(), q.w(), q.x(), q.y(), q.z()}) out.push_back(static_cast<float>(v));
    }
    for (const Vec3& m : marker_positions(model, sp))
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(m[i]));
    for (int j = 0; j < s.measured.markers(); ++j)
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(s.measured.at(f, j)[i]));
    for (const ForcePlate& foot : s.feet) {
      const bool have = f < foot.samples();
      const Vec3 F = have ? foot.force_W[static_cast<std::size_t>(f)] : Vec3::Zero();
      const Vec3 c = have ? foot.cop_W[static_cast<std::size_t>(f)] : Vec3::Zero();
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(F[i]));
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(std::isfinite(c[i]) ? c[i] : 0.0));
    }
  }
  std::string blob(out.size() * sizeof(float), '\0');
  std::memcpy(blob.data(), out.data(), blob.size());
  return blob;
}

std::vector<std::string> attached_view_markers(const ViewSession& s, const std::vector<std::string>& detached) {
  std::vector<std::string> out;
  for (const Marker& m : s.model->markers())
    if (std::find(detached.begin(), detached.end(), m.name) == detached.end() && s.trial->markers.find(m.name)) out.push_back(m.name);
  if (out.empty()) fail("hdm view: with {} detached no marker of the trial is left to fit", detached.size());
  return out;
}

void refit_view_session(ViewSession& s, const std::vector<std::string>& detached) {
  if (s.trial == nullptr) fail("hdm view: the analysed trial ({}) is not readable here, so the fit cannot run again", s.trial_path);
  const BodyModel& model = *s.model;
  for (const std::string& name : detached)
    if (!model.find_marker(name)) fail("hdm view: '{}' is not a marker of model '{}'", name, model.name());
  FitOptions options;
  options.markers = attached_view_markers(s, detached);
  const FitResult fit = fit_poses(model, s.trial->markers, s.params, options);
  if (fit.frames() != s.frames())
    fail("hdm view: the re-fit has {} frames where the analysis has {}; the trial changed since it was analysed", fit.frames(), s.frames());
  s.track = fit.track;
  s.detached = detached;
  s.marker_rms_m = fit.marker_rms_m;
  s.per_marker_rms_m.assign(model.markers().size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < fit.model_marker.size(); ++k)
    s.per_marker_rms_m[static_cast<std::size_t>(fit.model_marker[k])] = fit.per_marker_rms_m[k];
  // The marker errors are the new fit's.
  s.marker_distances = TimeSeriesTable{};
  for (const std::string& name : fit.marker_names) s.marker_distances.columns.push_back(name + "_distance_m");
  s.marker_distances.time_s = fit.track.times_s();
  s.marker_distances.values = fit.marker_distance_m;
  s.kinetics_current = false;
  s.fit = std::make_shared<const FitResult>(fit);
  s.model_edits = 0;
  ++s.run;
}

}  // namespace hdm
