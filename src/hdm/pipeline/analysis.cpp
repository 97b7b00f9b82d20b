#include "hdm/pipeline/analysis.h"

#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/pipeline/stages.h"

namespace hdm {

namespace {

// The samples first..last of a power input.
PowerInput power_window(const PowerInput& p, int first, int last) {
  PowerInput w = p;
  const int n = last - first + 1;
  w.time_s.assign(p.time_s.begin() + first, p.time_s.begin() + last + 1);
  auto rows = [&](const Eigen::MatrixXd& m) { return m.rows() ? Eigen::MatrixXd(m.middleRows(first, n)) : m; };
  w.tau_nm = rows(p.tau_nm);
  w.qdot_rad_s = rows(p.qdot_rad_s);
  w.joint_torque_W = rows(p.joint_torque_W);
  w.omega_rel_W = rows(p.omega_rel_W);
  w.residual_wrench = rows(p.residual_wrench);
  w.pelvis_twist = rows(p.pelvis_twist);
  return w;
}

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

AnalysisResult analyze_trial(const ModelSpec& start, const Trial& trial, const Trial* static_trial, const Params& params,
                             const AnalysisOptions& options, const std::function<void(const std::string&, int, int)>& progress) {
  AnalysisResult r;
  const auto t_start = Clock::now();
  auto report = [&](const std::string& stage) {
    return [&progress, stage](int done, int total) {
      if (progress) progress(stage, done, total);
    };
  };

  check_marker_trial(start.markers, trial.markers, trial.source_path);
  check_dynamics_rate(trial.markers.rate_hz, trial.source_path);
  // Before calibrating: the body has what the files need (calibration keeps its segments and joints).
  r.coordinates = output_coordinates(BodyModel::compile(start), params);
  // 1. Calibration, to the given mass or the one the file records.
  r.body_mass = choose_body_mass(options.calibration.mass_kg, trial, static_trial, params.world.gravity_m_s2.norm());
  if (!options.calibrate && !options.calibration.mass_kg) {  // a subject model keeps its own mass; the file's is not applied
    r.body_mass.mass_kg.reset();
    r.body_mass.source = "model";
  }
  if (options.calibrate) {
    const auto t0 = Clock::now();
    CalibrationOptions co = options.calibration;
    co.mass_kg = r.body_mass.mass_kg;
    co.fit = options.fit;
    co.fit.first_frame = 0;
    co.fit.last_frame = -1;
    r.calibration = calibrate_subject(start, trial.markers, static_trial ? &static_trial->markers : nullptr, params, co,
                                      [&](int round, int rounds, const std::string&) {
                                        if (progress) progress("calibration", round, rounds + 1);
                                      });
    r.spec = r.calibration->spec;
    r.diagnostics.append(r.calibration->diagnostics);
    r.stages.push_back({"calibration", since(t0), trial.markers.frames()});
  } else {
    r.spec = start;
  }
  r.model = std::make_shared<const BodyModel>(BodyModel::compile(r.spec));
  const BodyModel& model = *r.model;
  report_body_mass(r.body_mass, model.total_mass_kg(), r.diagnostics);

  // 2. Pose fitting (the calibration's last fit is this very fit when it covered the same frames).
  {
    // A given fit was made before this analysis (no time of its own here); the calibration's last fit
    // is inside the calibration's time.
    const bool given = options.given_fit != nullptr && !options.calibrate;
    const bool reuse = !given && r.calibration && options.fit.first_frame == 0 && options.fit.last_frame < 0;
    if (given)
      r.fit = *options.given_fit;
    else
      r.fit = reuse ? r.calibration->final_fit : fit_poses(model, trial.markers, params, options.fit, report("pose fitting"));
    r.diagnostics.append(r.fit.diagnostics);
    r.stages.push_back({"pose fitting", given ? 0.0 : r.fit.fit_seconds + r.fit.settle_seconds, r.fit.frames(), reuse || given});
  }

  // 3. Inverse dynamics, the replay and the plates: the recipe every stage shares.
  {
    DynamicsOptions dyn = options.dynamics;
    if (dyn.plates.empty()) dyn.plates = trial_plates(trial);
    if (dyn.events.empty()) dyn.events = trial.events;
    if (dyn.id.support == Support::MeasuredForces && dyn.plates.empty())
      fail("{}: the trial has no force plates (--force-plates); give the plates with --grf FILE.mot", trial.source_path);
    r.dynamics = run_dynamics(model, params, r.fit.track, dyn, report("inverse dynamics"));
    r.diagnostics.append(r.dynamics.diagnostics);
    r.stages.push_back({"inverse dynamics", r.dynamics.id_seconds, r.dynamics.id.steps()});
    if (r.dynamics.replay) r.stages.push_back({"forward replay", r.dynamics.replay_seconds, r.dynamics.replay->frames_replayed});
  }

  // 4. Energetics.
  {
    const auto t0 = Clock::now();
    r.power = power_input(r.dynamics.id, model.total_mass_kg());
    // Strides: the trial's foot events, else those found from the motion (none when it is not gait);
    // the same in hdm id (run_dynamics).
    std::vector<Stride> strides = r.dynamics.strides;
    // Plates applied where they miss a foot in stance: the energetics of the window they cover.
    const auto& cover = r.dynamics.plate_coverage;
    if (r.dynamics.id.support == Support::MeasuredForces && options.dynamics.window_plates && cover && cover->window_s &&
        (cover->window_first > 0 || cover->window_last + 1 < r.dynamics.id.steps())) {
      r.power = power_window(r.power, cover->window_first, cover->window_last);
      std::erase_if(strides, [&](const Stride& s) { return s.start_index < cover->window_first || s.end_index > cover->window_last; });
      for (Stride& s : strides) s.start_index -= cover->window_first, s.end_index -= cover->window_first;
      r.diagnostics.info("energetics_window", fmt::format("energetics over {:.2f}-{:.2f} s, where every foot in stance is on a plate "
                                                          "(--window all: the whole trial)",
                                                          (*cover->window_s)[0], (*cover->window_s)[1]));
    }
    // The joints' own check: the power identity holds for ball joints; a universal or hinge joint's
    // constraint drift shows as a small mismatch the energetics stage reports.
    r.energetics = compute_energetics(r.power, strides, &r.diagnostics);
    r.stages.push_back({"energetics", since(t0), r.dynamics.id.steps()});
  }
  // 5. Gait: the strides' spatiotemporal parameters and every curve over the gait cycle.
  {
    const auto t0 = Clock::now();
    GaitInput gi = gait_input(model, r.dynamics);  // as hdm id, with the powers
    gi.power = &r.power;
    gi.energetics = &r.energetics;
    r.gait = analyze_gait(gi);
    r.vendor = compare_with_vendor(trial, r.dynamics.track, r.gait);
    r.stages.push_back({"gait cycle", since(t0), r.dynamics.track.frames()});
  }
  r.quality = check_fit_quality(r.fit, markers_expected(model, options.fit), params.quality);
  r.quality.append(check_dynamics_quality(r.dynamics, params.quality));
  r.quality.append(check_energetics_quality(r.energetics, params.quality));
  r.provenance = make_provenance(
      format_params(params), {trial.source_path, static_trial ? static_trial->source_path : std::string(), options.dynamics.plates.source});
  r.total_seconds = since(t_start);
  return r;
}

nlohmann::json analysis_summary_json(const AnalysisResult& r, const std::string& trial_path) {
  nlohmann::json work_by_joint = nlohmann::json::object();
  for (std::size_t j = 0; j < r.power.joint_names.size(); ++j) {
    const Work& w = r.energetics.joint_work[j];
    work_by_joint[r.power.joint_names[j]] = {
        {"positive_j", w.positive_j}, {"negative_j", w.negative_j}, {"net_j", w.net_j}, {"absolute_j", w.absolute_j}};
  }
  nlohmann::json stages = nlohmann::json::object();
  for (const StageTiming& s : r.stages) {
    stages[s.name] = {{"fps", s.fps()}, {"seconds", s.seconds}, {"frames", s.frames}};
    if (s.within_previous) stages[s.name]["within_previous_stage"] = true;
  }
  const double total_s = r.total_seconds;
  const double mass = r.model->total_mass_kg();
  nlohmann::json j = {
      {"trial", trial_path},
      {"frames", r.fit.frames()},
      {"rate_hz", r.fit.track.rate_hz},
      {"mass_kg", mass},
      {"mass_source", r.body_mass.source},
      {"static_plates_mass_kg", r.body_mass.static_plates_kg ? nlohmann::json(*r.body_mass.static_plates_kg) : nlohmann::json(nullptr)},
      {"marker_rms_m", r.fit.marker_rms_m},
      {"marker_max_m", r.fit.marker_max_m},
      {"mean_vertical_grf_over_weight", r.dynamics.id.mean_vertical_grf_over_weight},
      {"residual_force_rms_n", r.dynamics.id.residual_force_rms_n},
      {"residual_torque_rms_nm", r.dynamics.id.residual_torque_rms_nm},
      {"residual_saturated_fraction", r.dynamics.id.residual_saturated_fraction},
      {"support", support_name(r.dynamics.id.support)},
      {"peak_vertical_grf_over_weight", peak_vertical_grf_over_weight(r.dynamics.id)},
      {"total_positive_work_j", r.energetics.total_work.positive_j},
      {"total_negative_work_j", r.energetics.total_work.negative_j},
      {"total_net_work_j", r.energetics.total_work.net_j},
      {"total_absolute_work_j", r.energetics.total_work.absolute_j},
      {"total_positive_work_j_per_kg", mass > 0 ? r.energetics.total_work.positive_j / mass : 0.0},
      {"residual_work_j", {{"positive_j", r.energetics.residual_work.positive_j}, {"negative_j", r.energetics.residual_work.negative_j}}},
      {"strides", r.energetics.strides.size()},
      {"work_by_joint", work_by_joint},
      {"stages", stages},
      {"total_seconds", total_s},
      {"energetics", energetics_to_json(r.energetics, r.power)},
      {"diagnostics", to_json(r.diagnostics)},
      {"quality", quality_json(r.quality)}};
  if (!r.markerset.empty()) j["markerset"] = r.markerset;
  j.update(gait_summary_json(r.gait));
  if (r.vendor) j["vendor_comparison"] = vendor_comparison_json(*r.vendor);
  j.update(dynamics_summary_json(r.dynamics));
  if (r.calibration) j["marker_rms_m_before_calibration"] = r.calibration->marker_rms_m_start;
  j["lost_track_frame"] = r.dynamics.id.lost_track_frame >= 0 ? nlohmann::json(r.dynamics.id.lost_track_frame) : nlohmann::json(nullptr);
  return j;
}

}  // namespace hdm
