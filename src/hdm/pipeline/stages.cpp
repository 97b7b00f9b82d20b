#include "hdm/pipeline/stages.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/calibrate/calibration_report.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/ground_loads.h"
#include "hdm/io/sto.h"
#include "hdm/model/model_file.h"

namespace hdm {

namespace {




// Calls `progress` for one stage.
std::function<void(int, int)> for_stage(const StageProgress& progress, const std::string& stage) {
  if (!progress) return {};
  return [progress, stage](int done, int total) { progress(stage, done, total); };
}

}  // namespace

CoordinateConvention output_coordinates(const BodyModel& model, const Params& params) {
  return coordinate_convention_for(model, params.output.coordinates, "output.coordinates");
}

bool is_angle_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".mot" || ext == ".sto";
}

MarkersetChoice choose_trial_markerset(ModelSpec& spec, const std::string& model_path, const Trial& trial, const Params& params) {
  const std::string own = model_path.empty() ? std::string("cmu41") : "the markers of " + model_path;
  // The default model's markers are the built-in cmu41 set: scored once, as that set.
  MarkersetChoice c = choose_markerset(trial.markers.labels, model_path.empty() ? std::vector<MarkerSpec>{} : spec.markers, own,
                                       params.quality.min_markers_matched, params.quality.min_markers_matched_fraction, trial.source_path);
  spec.markers = c.markers;
  if (c.builtin) spec.joint_centres = c.joint_centres;
  return c;
}

std::string markerset_choice_text(const MarkersetChoice& choice) {
  std::string others;
  for (const MarkersetScore& s : choice.candidates)
    if (s.name != choice.name) others += fmt::format("{}{} {}/{}", others.empty() ? "" : ", ", s.name, s.matched, s.size);
  return fmt::format("marker set {} (chosen from the trial's labels{}; --markerset NAME|FILE to choose)", choice.describe(),
                     others.empty() ? "" : "; others: " + others);
}

Provenance provenance_of(const Params& params, const std::vector<std::string>& inputs) {
  return make_provenance(format_params(params), inputs);
}

Support choose_support(const std::string& support, bool measured_forces) {
  if (measured_forces) return Support::MeasuredForces;
  const Support s = parse_support(support);
  if (s == Support::MeasuredForces) fail("--support measured-forces needs the forces: give --grf FILE.mot or --force-plates");
  return s;
}

// --- hdm calibrate ----------------------------------------------------------------------------------

CalibrateStageResult run_calibrate_stage(const ModelSpec& start, const Params& params, const CalibrateStageOptions& options,
                                         const StageProgress& progress) {
  Trial read;
  if (!options.motion) read = read_trial(options.trial, options.read);
  const Trial& motion = options.motion ? *options.motion : read;
  check_marker_trial(start.markers, motion.markers, options.trial);
  Trial read_still;
  const bool has_static = options.still || !options.static_trial.empty();
  if (has_static && !options.still) read_still = read_trial(options.static_trial, options.read);
  const Trial* still = options.still ? options.still : has_static ? &read_still : nullptr;
  CalibrateStageResult r;
  r.mass = choose_body_mass(options.calibration.mass_kg, motion, still, params.world.gravity_m_s2.norm());
  CalibrationOptions co = options.calibration;
  co.mass_kg = r.mass.mass_kg;
  r.calibration = calibrate_subject(start, motion.markers, still ? &still->markers : nullptr, params, co,
                                    [&](int round, int rounds, const std::string&) {
                                      if (progress) progress("calibration", round, rounds + 1);
                                    });
  report_body_mass(r.mass, r.calibration.mass_kg, r.mass_notes);
  r.quality = check_fit_quality(r.calibration.final_fit, static_cast<int>(start.markers.size()), params.quality);
  r.provenance = provenance_of(params, {options.trial, options.static_trial});
  return r;
}

nlohmann::json calibrate_stage_json(const CalibrateStageResult& r, const CalibrateStageOptions& options, const std::string& model_path) {
  nlohmann::json report = calibration_report_json(r.calibration, options.trial, options.static_trial, model_path);
  report["mass_source"] = r.mass.source;
  report["static_plates_mass_kg"] = r.mass.static_plates_kg ? nlohmann::json(*r.mass.static_plates_kg) : nlohmann::json(nullptr);
  report["quality"] = quality_json(r.quality);
  if (!r.markerset.empty()) report["markerset"] = r.markerset;
  add_provenance(report, r.provenance);
  return report;
}

std::vector<std::string> calibrate_stage_files(const std::string& model_path) {
  const std::filesystem::path out(model_path);
  return {model_path, (out.parent_path() / out.stem()).string() + "_calibration.json", (out.parent_path() / "params.toml").string()};
}

std::string write_calibrate_stage(const std::string& model_path, const CalibrateStageResult& r, const CalibrateStageOptions& options) {
  const std::vector<std::string> files = calibrate_stage_files(model_path);
  check_output_files(files, {options.trial, options.static_trial});
  const std::filesystem::path out(model_path);
  write_model_file(r.calibration.spec, model_path);
  write_text_file(files[1], calibrate_stage_json(r, options, model_path).dump(2) + "\n");
  write_params_file(out.parent_path().empty() ? "." : out.parent_path().string(), r.provenance);
  return files[1];
}

std::string calibrate_stage_text(const CalibrateStageResult& r, const CalibrateStageOptions& options) {
  const CalibrationResult& c = r.calibration;
  std::string out = fmt::format("{}: marker RMS {:.2f} mm with the starting model, {:.2f} mm calibrated ({} rounds, {:.1f} s)\n",
                                options.trial, c.marker_rms_m_start * 1e3, c.marker_rms_m * 1e3, c.iterations, c.seconds);
  out += fmt::format("subject: height {:.3f} m, mass {:.1f} kg{}\n", c.height_m, c.mass_kg, mass_source_note(r.mass));
  out += mass_check_text(r.mass_notes);
  out += "segment lengths (m, joint centre to joint centre):\n";
  for (const auto& [name, len] : c.segment_lengths_m) {
    const auto it = c.segment_lengths_m_start.find(name);
    out += fmt::format("  {:<14} {:.3f}  (start {:.3f})\n", name, len, it == c.segment_lengths_m_start.end() ? 0.0 : it->second);
  }
  out += warnings_digest(c.diagnostics, 6, "the calibration report (JSON)");
  return out;
}

// --- hdm ik -----------------------------------------------------------------------------------------

IkStageResult run_ik_stage(const BodyModel& model, const Params& params, const std::string& trial_path, const ReadOptions& read,
                           const FitOptions& fit, const StageProgress& progress) {
  return run_ik_stage(model, params, read_trial(trial_path, read), fit, progress);
}

IkStageResult run_ik_stage(const BodyModel& model, const Params& params, const Trial& trial, const FitOptions& fit,
                           const StageProgress& progress) {
  IkStageResult r;
  r.coordinates = output_coordinates(model, params);
  check_marker_trial(model.spec().markers, trial.markers, trial.source_path);
  r.fit = fit_poses(model, trial.markers, params, fit, for_stage(progress, "pose fitting"));
  r.quality = check_fit_quality(r.fit, markers_expected(model, fit), params.quality);
  r.provenance = provenance_of(params, {trial.source_path});
  return r;
}

nlohmann::json ik_stage_json(const BodyModel& model, const IkStageResult& r, const std::string& trial_path) {
  nlohmann::json j = fit_summary_json(model, r.fit, trial_path);
  j["quality"] = quality_json(r.quality);
  if (!r.markerset.empty()) j["markerset"] = r.markerset;
  add_provenance(j, r.provenance);
  return j;
}

void write_ik_stage(OutputFolder& out, const BodyModel& model, const IkStageResult& r, const std::string& trial_path) {
  write_fit_outputs(out.staging(), model, r.fit, trial_path, ik_stage_json(model, r, trial_path), r.coordinates);
  write_params_file(out.staging(), r.provenance);
}

void write_ik_stage(const std::string& dir, const BodyModel& model, const IkStageResult& r, const std::string& trial_path) {
  OutputFolder out(dir, {trial_path});
  write_ik_stage(out, model, r, trial_path);
  out.commit();
}

std::string ik_stage_text(const IkStageResult& r, const std::string& trial_path, const std::string& dir) {
  const FitResult& fit = r.fit;
  std::string out = fmt::format("{}: {} frames at {:g} Hz, {} markers, settled in {} steps\n", trial_path, fit.frames(), fit.track.rate_hz,
                                fit.markers(), fit.settle_steps);
  out += fmt::format("marker RMS {:.2f} mm, max {:.2f} mm; {} frames flagged; {:.0f} frames/s\n", fit.marker_rms_m * 1e3,
                     fit.marker_max_m * 1e3, fit.frames_flagged, fit.fps);
  out += warnings_digest(fit.diagnostics, 6, dir + "/ik_summary.json");
  out += fmt::format(
      "wrote {}/angles.mot, angles.csv, root_pose.csv, model_markers.trc, marker_distances.csv, ik_summary.json, params.toml\n", dir);
  return out;
}

// --- hdm id -----------------------------------------------------------------------------------------

IdStageResult run_id_stage(const BodyModel& model, const Params& params, const IdStageOptions& o, const StageProgress& progress) {
  IdStageResult r;
  r.coordinates = output_coordinates(model, params);
  PoseTrack track;
  DynamicsOptions dyn = o.dynamics;
  std::vector<std::string> inputs{o.input};
  if (is_angle_file(o.input)) {
    if (o.force_plates) fail("--force-plates needs a C3D trial, not an angle file; give the plates with --grf FILE.mot");
    track = track_from_angle_table(model, read_sto(o.input), o.input, r.diagnostics);
  } else {
    Trial read;
    if (!o.trial) read = read_trial(o.input, o.read);
    const Trial& trial = o.trial ? *o.trial : read;
    check_marker_trial(model.spec().markers, trial.markers, o.input);
    r.fit = fit_poses(model, trial.markers, params, o.fit, for_stage(progress, "pose fitting"));
    r.quality = check_fit_quality(*r.fit, markers_expected(model, o.fit), params.quality);
    r.diagnostics.append(r.fit->diagnostics);
    track = r.fit->track;
    if (o.force_plates && trial.force_plates.empty()) fail("{}: the trial has no force plates (--force-plates)", o.input);
    if (o.grf.empty()) dyn.plates = trial_plates(trial);  // applied with --force-plates, else compared
    if (dyn.events.empty()) dyn.events = trial.events;
  }
  for (const std::string& file : {o.grf, o.compare_grf}) {
    if (file.empty()) continue;
    dyn.plates = read_grf_plates(file, o.read);
    inputs.push_back(file);
  }
  if (dyn.id.support != Support::MeasuredForces && !stands_on_floor(dyn.id.support)) dyn.plates = {};
  r.dynamics = run_dynamics(model, params, track, dyn, for_stage(progress, "inverse dynamics"));
  r.diagnostics.append(r.dynamics.diagnostics);
  r.quality.append(check_dynamics_quality(r.dynamics, params.quality));
  r.gait = analyze_gait(gait_input(model, r.dynamics));
  r.provenance = provenance_of(params, inputs);
  return r;
}

nlohmann::json id_stage_json(const IdStageResult& r, const IdStageOptions& o) {
  const DynamicsResult& d = r.dynamics;
  nlohmann::json j = id_summary_json(d, o.input);
  j.update(gait_summary_json(r.gait));
  j["diagnostics"] = to_json(r.diagnostics);
  j["quality"] = quality_json(r.quality);
  if (!r.markerset.empty()) j["markerset"] = r.markerset;
  add_provenance(j, r.provenance);
  return j;
}

void write_id_stage(OutputFolder& out, const BodyModel& model, const IdStageResult& r, const IdStageOptions& o) {
  write_id_outputs(out.staging(), model, r.dynamics, id_stage_json(r, o), r.coordinates);
  write_gait_cycle_csv(out.staging() + "/gait_cycle.csv", r.gait);
  write_params_file(out.staging(), r.provenance);
}

void write_id_stage(const std::string& dir, const BodyModel& model, const IdStageResult& r, const IdStageOptions& o) {
  OutputFolder out(dir, {o.input, o.grf, o.compare_grf});
  write_id_stage(out, model, r, o);
  out.commit();
}

std::string id_stage_text(const IdStageResult& r, const IdStageOptions& o, const std::string& dir) {
  const IdResult& id = r.dynamics.id;
  std::string out;
  if (r.fit)
    out += fmt::format("pose fitting: {} frames, marker RMS {:.2f} mm, {:.0f} frames/s\n", r.fit->frames(), r.fit->marker_rms_m * 1e3,
                       r.fit->fps);
  const Support s = id.support;
  out += fmt::format("{}: {} frames at {:g} Hz, {} mode\n", o.input, r.dynamics.track.frames(), r.dynamics.track.rate_hz,
                     s == Support::MeasuredForces ? "measured-force"
                     : s == Support::Residual     ? "residual-support"
                     : s == Support::Distributed  ? "contact (distributed)"
                                                  : "contact");
  out += fmt::format(
      "mean vertical ground force / weight {:.3f}; residual force RMS {:.1f} N, torque RMS {:.1f} N·m, saturated in {:.1f}% of steps\n",
      id.mean_vertical_grf_over_weight, id.residual_force_rms_n, id.residual_torque_rms_nm, 100.0 * id.residual_saturated_fraction);
  out += fmt::format("step check: {} steps, median {:.1e} rad, worst {:.1e} rad (ground forces applied)", id.steps_checked,
                     id.step_check_median_rad, id.step_check_max_rad);
  if (id.step_check_contact_max_rad > 0.0)
    out += fmt::format("; contacts solved again: median {:.1e} rad, worst {:.1e} rad", id.step_check_contact_median_rad,
                       id.step_check_contact_max_rad);
  out += "\n";
  out += ground_text(r.dynamics);
  out += replay_text(r.dynamics);
  out += fmt::format("{:.0f} steps/s\n", id.fps);
  out += warnings_digest(r.diagnostics, 6, dir + "/id_summary.json");
  out += spatiotemporal_text(r.gait);
  out += fmt::format("wrote {}/joint_torques.sto, grf.mot, joint_reactions.sto, residuals.sto{}, gait_cycle.csv, id_summary.json, "
                     "params.toml\n",
                     dir, r.dynamics.replay ? ", replay.sto, replay_consistency.sto" : "");
  return out;
}

}  // namespace hdm
