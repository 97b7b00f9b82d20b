// hdm id: physics-based inverse dynamics with foot contact (paper §2.4), or with measured forces.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/pose_filter.h"
#include "hdm/fit/fit_output.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"

namespace hdm::cli {

namespace {

bool is_angle_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".mot" || ext == ".sto";
}

}  // namespace

void register_id_command(CLI::App& app) {
  struct Opts {
    std::string input;
    std::string out = "id_out";
    std::string grf;
    bool force_plates = false;
    std::string support = "contact";
    double filter_hz = 6.0;
    int check_every = 10;
    bool replay = true;
    bool plain = false;
    bool flatten_feet = false;
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    FitOptions fit;
    std::string solver = "dense";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "id",
      "inverse dynamics: joint torques (joint_torques.sto, N·m), ground reaction forces per foot from contact (grf.mot, OpenSim layout), "
      "joint reaction forces (joint_reactions.sto), residuals (residuals.sto), forward replay drift (replay.sto) and id_summary.json");
  cmd->add_option("TRIAL_OR_ANGLES", o->input,
                  "a marker trial (.c3d, .trc, .csv: pose fitting runs first) or joint angles from hdm ik (angles.mot / .sto)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  auto* grf =
      cmd->add_option("--grf", o->grf, "measured-force mode: an OpenSim GRF .mot (per-foot or per-plate columns) applied to the feet")
          ->check(CLI::ExistingFile);
  cmd->add_flag("--force-plates", o->force_plates, "measured-force mode with the trial's own C3D force plates")->excludes(grf);
  add_support_option(cmd, o->support);
  cmd->add_option("--filter-hz", o->filter_hz, "zero-lag low-pass of the angles before differentiation (Hz; 0 = off)")
      ->capture_default_str();
  cmd->add_option("--check-every", o->check_every, "rewind-and-replay check of every n-th step (0 = off)")->capture_default_str();
  cmd->add_flag("!--no-replay", o->replay, "skip the forward-dynamics replay");
  cmd->add_flag("--flatten-feet", o->flatten_feet,
                "contact mode: turn each foot about its ankle by the constant angle that puts its sole flat on the floor in stance "
                "(for a model calibrated without a static trial)");
  cmd->add_flag("--plain", o->plain, "the paper's force-limited motors (dynamics.motor_fmax_nm) instead of unlimited ones");
  add_model_options(cmd, o->model);
  add_param_options(cmd, o->params);
  add_trial_options(cmd, o->trial_options);
  add_fit_options(cmd, o->fit, o->solver);
  cmd->add_flag("--json", o->json, "print id_summary.json to stdout");
  cmd->callback([o] {
    finish_fit_options(o->fit, o->solver, o->trial_options.strict);
    const BodyModel model = load_model(o->model);
    const Params params = load_params(o->params);
    std::vector<Pose> poses;
    double rate = 0.0, first_time = 0.0;
    Trial trial;
    Diagnostics diagnostics;
    if (is_angle_file(o->input)) {
      const TimeSeriesTable table = read_sto(o->input);
      poses = poses_from_angle_table(model, table, diagnostics);
      if (table.time_s.size() < 3) fail("{}: needs at least 3 rows of joint angles", o->input);
      rate = (table.time_s.size() - 1) / (table.time_s.back() - table.time_s.front());
      first_time = table.time_s.front();
    } else {
      trial = read_trial(o->input, read_options(o->trial_options));
      Progress progress("pose fitting", !o->json);
      const FitResult fit = fit_poses(model, trial.markers, params, o->fit,
                                      [&](int done, int total) { progress.update(static_cast<double>(done) / total, done); });
      progress.done();
      poses = fit.poses;
      rate = fit.rate_hz;
      first_time = fit.time_s.front();
      diagnostics.append(fit.diagnostics);
      if (!o->json)
        fmt::print("pose fitting: {} frames, marker RMS {:.2f} mm, {:.0f} frames/s\n", fit.frames(), fit.marker_rms_m * 1e3, fit.fps);
    }
    poses = lowpass_poses(poses, rate, o->filter_hz);
    if (o->fit.contacts && o->grf.empty() && !o->force_plates && o->support != "residual") {
      const ContactPreparation prep = prepare_for_contact(model, poses, rate, o->flatten_feet);
      const FloorAlignment& floor = prep.floor;
      const double snap = prep.snap_rms_m;
      for (const FootFlattening& f : prep.feet)
        if (!o->json)
          fmt::print(
              "{}: sole tilted {:+.1f} deg along, {:+.1f} deg across over {} stance frames; foot turned {:+.1f} / {:+.1f} deg at the "
              "ankle\n",
              f.foot, f.tilt_before_rad * 180.0 / M_PI, f.roll_before_rad * 180.0 / M_PI, f.stance_frames, f.offset_rad * 180.0 / M_PI,
              f.roll_offset_rad * 180.0 / M_PI);
      if (!o->json)
        fmt::print(
            "floor: the stance feet lie {:.1f} mm from z = 0 under the pelvis, tilted {:.2f} deg, scatter {:.1f} mm RMS; aligned, "
            "lower foot kept on the floor ({:.1f} mm RMS correction)\n",
            floor.height_m * 1e3, floor.tilt_rad * 180.0 / M_PI, floor.rms_m * 1e3, snap * 1e3);
    }

    IdOptions id_options;
    id_options.contacts = o->fit.contacts;
    id_options.unlimited_motors = !o->plain;
    id_options.step_check_every = o->check_every;
    apply_support_options(id_options, o->grf, o->force_plates, o->support, is_angle_file(o->input) ? nullptr : &trial, o->input,
                          read_options(o->trial_options), rate, static_cast<int>(poses.size()), first_time);

    Progress progress("inverse dynamics", !o->json);
    IdResult id = inverse_dynamics(model, params, poses, rate, id_options,
                                   [&](int done, int total) { progress.update(static_cast<double>(done) / total, done); });
    progress.done();
    for (std::size_t k = 0; k < id.time_s.size(); ++k) id.time_s[k] += first_time;
    id.diagnostics.append(diagnostics);
    ReplayResult replay;
    if (o->replay) {
      replay = replay_forward(model, params, poses, rate, id_options, id);
      for (double& t : replay.time_s) t += first_time;
    }
    // Contact mode on a trial that has force plates: they are not used, but compared.
    std::optional<PlateComparison> plates;
    if (!id_options.measured_forces && id_options.contacts && !trial.force_plates.empty())
      plates = compare_with_plates(model, poses, id,
                                   plates_at_frames(trial.force_plates, 0.0, rate, static_cast<int>(poses.size()), first_time));
    const PlateComparison* cmp = plates ? &*plates : nullptr;
    write_id_outputs(o->out, model, id, o->replay ? &replay : nullptr, o->input, cmp);
    if (o->json) {
      print_json(id_summary_json(id, o->replay ? &replay : nullptr, o->input, cmp));
      return;
    }
    fmt::print("{}: {} frames at {:g} Hz, {} mode\n", o->input, poses.size(), rate,
               !id_options.force_plates.empty() ? "measured-force"
               : id_options.measured_forces     ? "residual-support"
               : id_options.distributed         ? "contact (distributed)"
                                                : "contact");
    fmt::print(
        "mean vertical ground force / weight {:.3f}; residual force RMS {:.1f} N, torque RMS {:.1f} N·m, saturated in {:.1f}% of steps\n",
        id.mean_vertical_grf_over_weight, id.residual_force_rms_n, id.residual_torque_rms_nm, 100.0 * id.residual_saturated_fraction);
    fmt::print("step check: {} steps, median {:.1e} rad, worst {:.1e} rad (ground forces applied)", id.steps_checked,
               id.step_check_median_rad, id.step_check_max_rad);
    if (id.step_check_contact_max_rad > 0.0)
      fmt::print("; contacts solved again: median {:.1e} rad, worst {:.1e} rad", id.step_check_contact_median_rad,
                 id.step_check_contact_max_rad);
    fmt::print("\n");
    if (cmp)
      fmt::print("against the trial's force plates (not used): per-foot vertical force RMSE {:.0f} N = {:.1f}% of body weight over {} "
                 "samples\n",
                 cmp->vertical_rmse_n, 100.0 * cmp->vertical_rmse_over_weight, cmp->samples);
    if (o->replay)
      fmt::print("forward replay: drift {:.3f} rad RMS at the end of {} frames{}\n", replay.replay_drift_rad, replay.frames_replayed,
                 replay.fell_at_s >= 0 ? fmt::format(", fell at {:.2f} s", replay.fell_at_s) : std::string());
    fmt::print("{:.0f} steps/s\n", id.fps);
    for (const auto& d : id.diagnostics.items()) fmt::print("  {}: {}\n", d.severity == Severity::kWarning ? "warning" : "note", d.message);
    fmt::print("wrote {}/joint_torques.sto, grf.mot, joint_reactions.sto, residuals.sto{}, id_summary.json\n", o->out,
               o->replay ? ", replay.sto" : "");
  });
}

}  // namespace hdm::cli
