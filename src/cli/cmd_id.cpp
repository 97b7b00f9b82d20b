// hdm id: physics-based inverse dynamics with foot contact (paper §2.4), or with measured forces.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/pipeline/stages.h"

namespace hdm::cli {

void register_id_command(CLI::App& app) {
  struct Opts {
    IdStageOptions stage;
    std::string out = "id_out";
    std::string support = "distributed";
    bool plain = false;
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    std::string solver = "dense";
    bool json = false;
    bool accept_poor = false;
  };
  auto o = std::make_shared<Opts>();
  DynamicsOptions& dyn = o->stage.dynamics;
  auto* cmd = app.add_subcommand(
      "id",
      "inverse dynamics: joint torques (joint_torques.sto, N·m), ground reaction forces per foot from contact (grf.mot, OpenSim layout), "
      "joint reaction forces (joint_reactions.sto), residuals (residuals.sto), forward replay drift (replay.sto) and id_summary.json");
  cmd->add_option("TRIAL_OR_ANGLES", o->stage.input,
                  "a marker trial (.c3d, .trc, .csv: pose fitting runs first) or joint angles from hdm ik (angles.mot / .sto)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  auto* grf =
      cmd->add_option("--grf", o->stage.grf, "measured-force mode: an OpenSim GRF .mot (per-foot or per-plate columns) applied to the feet")
          ->check(CLI::ExistingFile);
  auto* plates = cmd->add_flag("--force-plates", o->stage.force_plates, "measured-force mode with the trial's own C3D force plates")->excludes(grf);
  cmd->add_option("--compare-grf", o->stage.compare_grf,
                  "measured ground forces (OpenSim GRF .mot) compared with the estimate, not applied (contact_vs_plates)")
      ->check(CLI::ExistingFile)
      ->excludes(grf)
      ->excludes(plates);
  add_support_option(cmd, o->support);
  add_window_option(cmd, dyn.window_plates);
  auto* filter = cmd->add_option("--filter-hz", dyn.filter_hz,
                                 "zero-lag low-pass of the angles before differentiation (Hz; 0 = off); alone, for every motion")
                     ->check(CLI::NonNegativeNumber)
                     ->capture_default_str();
  auto* flight = add_flight_filter_option(cmd, dyn.flight_filter_hz);
  cmd->add_option("--check-every", dyn.id.step_check_every, "rewind-and-replay check of every n-th step (0 = off)")->capture_default_str();
  cmd->add_flag("!--no-replay", dyn.replay, "skip the forward-dynamics replay");
  cmd->add_flag("--flatten-feet", dyn.flatten_feet,
                "contact mode: turn each foot about its ankle by the constant angle that puts its sole flat on the floor in stance "
                "(for a model calibrated without a static trial)");
  cmd->add_flag("--plain", o->plain, "the paper's force-limited motors (dynamics.motor_fmax_nm) instead of unlimited ones");
  add_model_options(cmd, o->model);
  add_param_options(cmd, o->params);
  add_coordinates_option(cmd, o->params);
  add_trial_options(cmd, o->trial_options);
  add_fit_options(cmd, o->stage.fit, o->solver);
  cmd->add_flag("--json", o->json, "print id_summary.json to stdout");
  add_accept_poor_option(cmd, o->accept_poor);
  cmd->callback([o, filter, flight] {
    if (filter->count() > 0 && flight->count() == 0) o->stage.dynamics.flight_filter_hz = o->stage.dynamics.filter_hz;
    OutputFolder out(o->out, input_files(o->model, o->params, {o->stage.input, o->stage.grf, o->stage.compare_grf}), command_line());
    finish_fit_options(o->stage.fit, o->solver, o->trial_options.strict);
    o->stage.read = read_options(o->trial_options);
    o->stage.dynamics.id.unlimited_motors = !o->plain;
    o->stage.dynamics.id.support = choose_support(o->support, !o->stage.grf.empty() || o->stage.force_plates);
    const Params params = load_params(o->params);
    Trial trial;
    std::string markerset;
    ModelSpec spec;
    if (is_angle_file(o->stage.input)) {
      spec = load_model_spec(o->model);
    } else {
      trial = read_trial(o->stage.input, o->stage.read);
      o->stage.trial = &trial;
      spec = load_model_spec(o->model, trial, params, markerset);
    }
    const BodyModel model = BodyModel::compile(spec);
    StageBars bars(!o->json);
    IdStageResult r = run_id_stage(model, params, o->stage, std::ref(bars));
    bars.done();
    o->stage.trial = nullptr;
    r.markerset = markerset;
    enforce_quality(r.quality, o->accept_poor, o->stage.input);
    write_id_stage(out, model, r, o->stage);
    out.commit();
    if (o->json)
      print_json(id_stage_json(r, o->stage));
    else
      fmt::print("{}", id_stage_text(r, o->stage, o->out));
  });
}

}  // namespace hdm::cli
