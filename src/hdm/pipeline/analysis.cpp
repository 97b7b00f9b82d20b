#include "hdm/pipeline/analysis.h"

#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/contact_geometry.h"

namespace hdm {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string side_of(const std::string& foot) {
  if (foot.ends_with("_r")) return "right";
  if (foot.ends_with("_l")) return "left";
  return foot;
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
    const bool reuse = r.calibration && options.fit.first_frame == 0 && options.fit.last_frame < 0;
    r.fit = reuse ? r.calibration->final_fit : fit_poses(model, trial.markers, params, options.fit, report("pose fitting"));
    r.diagnostics.append(r.fit.diagnostics);
    r.stages.push_back({"pose fitting", r.fit.fit_seconds + r.fit.settle_seconds, r.fit.frames(), reuse});
  }

  // 3. Inverse dynamics, the replay and the plates: the recipe every stage shares.
  {
    DynamicsOptions dyn = options.dynamics;
    if (dyn.plates.empty()) dyn.plates = trial_plates(trial);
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
    const PowerInput& p = r.power;
    std::vector<Stride> strides;
    const bool has_events = std::any_of(trial.events.begin(), trial.events.end(), [](const Event& e) {
      std::string l = e.label;
      std::transform(l.begin(), l.end(), l.begin(), ::tolower);
      return l == "foot strike";
    });
    if (has_events) {
      strides = strides_from_events(p.time_s, trial.events, &r.diagnostics);
    } else if (r.dynamics.plates_at_frames.empty()) {
      // No plates, no events: the markers' kinematics (Zeni et al.); a motion that is not gait has none.
      const KinematicEvents kinematic = kinematic_gait_events(model, r.fit.track);
      r.diagnostics.append(kinematic.diagnostics);
      strides = strides_from_events(p.time_s, kinematic.events, &r.diagnostics);
    } else {
      // Without foot forces (the residual carried the body) the feet's heights tell the contacts: a
      // foot whose lowest point is within 2 cm of the floor counts as loaded.
      const bool no_foot_forces = std::all_of(r.dynamics.id.grf_W.begin(), r.dynamics.id.grf_W.end(),
                                              [](const Eigen::MatrixXd& g) { return g.col(2).cwiseAbs().maxCoeff() < 1e-6; });
      std::vector<Eigen::VectorXd> loaded(r.dynamics.id.foot_names.size(), Eigen::VectorXd::Zero(r.dynamics.id.steps()));
      if (no_foot_forces) {
        SegmentPoses sp;
        for (int k = 0; k < r.dynamics.id.steps(); ++k) {
          forward_kinematics(model, r.dynamics.track.poses[static_cast<std::size_t>(k)], sp);
          for (std::size_t g = 0; g < loaded.size(); ++g)
            loaded[g][k] = lowest_contact_point(model, sp, static_cast<int>(g)).point_W.z() < 0.02 ? r.dynamics.id.weight_n : 0.0;
        }
        r.diagnostics.info("strides",
                           "no foot forces (residual support): foot strikes found from the feet's heights (within 2 cm of the floor)");
      }
      for (std::size_t g = 0; g < r.dynamics.id.foot_names.size(); ++g) {
        const Eigen::VectorXd fz = no_foot_forces ? loaded[g] : Eigen::VectorXd(r.dynamics.id.grf_W[g].col(2));
        const auto strikes = foot_strikes_from_force(p.time_s, fz, options.strike_threshold_fraction * r.dynamics.id.weight_n);
        const auto s = strides_from_strikes(p.time_s, side_of(r.dynamics.id.foot_names[g]), strikes);
        strides.insert(strides.end(), s.begin(), s.end());
      }
      std::sort(strides.begin(), strides.end(), [](const Stride& a, const Stride& b) { return a.start_s < b.start_s; });
    }
    // The joints' own check: the power identity holds for ball joints; a universal or hinge joint's
    // constraint drift shows as a small mismatch the energetics stage reports.
    r.energetics = compute_energetics(p, strides, &r.diagnostics);
    r.stages.push_back({"energetics", since(t0), r.dynamics.id.steps()});
  }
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
      {"replay_drift_rad", r.dynamics.replay ? nlohmann::json(r.dynamics.replay->replay_drift_rad) : nlohmann::json(nullptr)},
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
      {"diagnostics", to_json(r.diagnostics)}};
  if (r.calibration) j["marker_rms_m_before_calibration"] = r.calibration->marker_rms_m_start;
  j["lost_track_frame"] = r.dynamics.id.lost_track_frame >= 0 ? nlohmann::json(r.dynamics.id.lost_track_frame) : nlohmann::json(nullptr);
  if (r.dynamics.plate_comparison)
    j["contact_vs_plates"] = {{"vertical_rmse_n", r.dynamics.plate_comparison->vertical_rmse_n},
                              {"vertical_rmse_over_weight", r.dynamics.plate_comparison->vertical_rmse_over_weight},
                              {"samples", r.dynamics.plate_comparison->samples}};
  return j;
}

}  // namespace hdm
