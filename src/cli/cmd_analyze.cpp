// hdm analyze: the whole analysis in one command (calibration, pose fitting, inverse dynamics,
// replay, energetics), with every stage's files, summary.json and report.html.
#include <fmt/format.h>

#include <memory>

#include "cli/analyze_run.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/io/ground_loads.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/pipeline/analysis_output.h"
#include "hdm/pipeline/stages.h"

namespace hdm::cli {

void run_analyze(AnalyzeRun& o) {
  OutputFolder out(o.out, input_files(o.model, o.params, {o.trial, o.static_trial, o.grf, o.compare_grf}), command_line());
  AnalysisOptions& ao = o.analysis;
  finish_fit_options(ao.fit, o.solver, o.trial_options.strict);
  const Params params = load_params(o.params);
  const ReadOptions ro = read_options(o.trial_options);
  const Trial trial = read_trial(o.trial, ro);
  Trial still;
  if (!o.static_trial.empty()) still = read_trial(o.static_trial, ro);
  ao.calibrate = o.model.model_path.empty();
  ao.calibration.mass_kg = o.model.mass_kg;
  ao.calibration.height_m = o.model.height_m;
  ao.dynamics.id.support = choose_support(o.support, !o.grf.empty() || o.force_plates);
  if (!o.grf.empty()) ao.dynamics.plates = read_grf_plates(o.grf, ro);
  if (!o.compare_grf.empty()) ao.dynamics.plates = read_grf_plates(o.compare_grf, ro);
  ModelOptions start = o.model;
  if (ao.calibrate) start.mass_kg.reset();  // calibration rescales to the mass at the end
  std::string markerset;
  const ModelSpec spec = load_model_spec(start, trial, params, markerset);
  StageBars bars(!o.json);
  AnalysisResult r = analyze_trial(spec, trial, o.static_trial.empty() ? nullptr : &still, params, ao, std::ref(bars));
  bars.done();
  r.markerset = markerset;
  enforce_quality(r.quality, o.accept_poor, o.trial);
  const AnalysisContext context{o.trial, o.static_trial, {}};
  write_analysis(out, r, params, context);
  out.commit();
  if (o.json)
    print_json(analysis_summary(r, context));
  else
    fmt::print("{}", analysis_text(r, context, o.out));
}

void register_analyze_command(CLI::App& app) {
  using Opts = AnalyzeRun;
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "analyze",
      "the whole analysis: calibration (unless --model), pose fitting, inverse dynamics with foot contact (or "
      "measured forces), forward replay, joint power and work; writes every stage's files, summary.json and report.html");
  cmd->add_option("TRIAL", o->trial, "movement trial (.c3d, .trc or .csv)")->required()->check(CLI::ExistingPath);
  cmd->add_option("--static", o->static_trial, "static trial for calibration")->check(CLI::ExistingPath);
  cmd->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  auto* grf = cmd->add_option("--grf", o->grf, "measured ground forces: an OpenSim GRF .mot applied to the feet")->check(CLI::ExistingFile);
  auto* plates =
      cmd->add_flag("--force-plates", o->force_plates, "measured ground forces from the trial's C3D force plates")->excludes(grf);
  cmd->add_option("--compare-grf", o->compare_grf,
                  "measured ground forces (OpenSim GRF .mot) compared with the estimate, not applied (contact_vs_plates)")
      ->check(CLI::ExistingFile)
      ->excludes(grf)
      ->excludes(plates);
  add_support_option(cmd, o->support);
  add_window_option(cmd, o->analysis.dynamics.window_plates);
  auto* filter = cmd->add_option("--filter-hz", o->analysis.dynamics.filter_hz,
                                 "low-pass of the fitted angles before inverse dynamics (Hz; 0 = off); alone, for every motion")
                     ->check(CLI::NonNegativeNumber)
                     ->capture_default_str();
  auto* flight = add_flight_filter_option(cmd, o->analysis.dynamics.flight_filter_hz);
  cmd->add_flag("!--no-replay", o->analysis.dynamics.replay, "skip the forward-dynamics replay");
  add_model_options(cmd, o->model);
  add_param_options(cmd, o->params);
  add_coordinates_option(cmd, o->params);
  add_trial_options(cmd, o->trial_options);
  add_fit_options(cmd, o->analysis.fit, o->solver);
  cmd->add_flag("--json", o->json, "print summary.json to stdout");
  add_accept_poor_option(cmd, o->accept_poor);
  cmd->callback([o, filter, flight] {
    if (filter->count() > 0 && flight->count() == 0) o->analysis.dynamics.flight_filter_hz = o->analysis.dynamics.filter_hz;
    run_analyze(*o);
  });
}

}  // namespace hdm::cli
