// hdm analyze: the whole analysis in one command (calibration, pose fitting, inverse dynamics,
// replay, energetics), with every stage's files, summary.json and report.html.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/analysis/energetics.h"
#include "hdm/calibrate/calibration_report.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/dynamics/pose_filter.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/io/table_csv.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis.h"

namespace hdm::cli {

void register_analyze_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    std::string static_trial;
    std::string out = "analysis";
    std::string grf;
    bool force_plates = false;
    std::string support = "contact";
    double filter_hz = 6.0;
    bool replay = true;
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    FitOptions fit;
    std::string solver = "dense";
    bool json = false;
    std::string command_line;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "analyze",
      "the whole analysis: calibration (unless --model), pose fitting, inverse dynamics with foot contact (or "
      "measured forces), forward replay, joint power and work; writes every stage's files, summary.json and report.html");
  cmd->add_option("TRIAL", o->trial, "movement trial (.c3d, .trc or .csv)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--static", o->static_trial, "static trial for calibration")->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  auto* grf = cmd->add_option("--grf", o->grf, "measured ground forces: an OpenSim GRF .mot applied to the feet")->check(CLI::ExistingFile);
  cmd->add_flag("--force-plates", o->force_plates, "measured ground forces from the trial's C3D force plates")->excludes(grf);
  add_support_option(cmd, o->support);
  cmd->add_option("--filter-hz", o->filter_hz, "low-pass of the fitted angles before inverse dynamics (Hz; 0 = off)")
      ->capture_default_str();
  cmd->add_flag("!--no-replay", o->replay, "skip the forward-dynamics replay");
  add_model_options(cmd, o->model);
  add_param_options(cmd, o->params);
  add_trial_options(cmd, o->trial_options);
  add_fit_options(cmd, o->fit, o->solver);
  cmd->add_flag("--json", o->json, "print summary.json to stdout");
  cmd->callback([o] {
    finish_fit_options(o->fit, o->solver, o->trial_options.strict);
    const Params params = load_params(o->params);
    const ReadOptions ro = read_options(o->trial_options);
    const Trial trial = read_trial(o->trial, ro);
    Trial still;
    if (!o->static_trial.empty()) still = read_trial(o->static_trial, ro);

    AnalysisOptions ao;
    ao.calibrate = o->model.model_path.empty();
    ao.calibration.mass_kg = o->model.mass_kg;
    ao.calibration.height_m = o->model.height_m;
    ao.fit = o->fit;
    ao.filter_hz = o->filter_hz;
    ao.replay = o->replay;
    ao.id.contacts = o->fit.contacts;
    ModelOptions start = o->model;
    if (ao.calibrate) start.mass_kg.reset();  // calibration rescales to the mass at the end
    const ModelSpec spec = load_model_spec(start);

    const int frames = trial.markers.frames() - o->fit.first_frame;
    const double rate = trial.markers.rate_hz;
    const double first_time = o->fit.first_frame / rate;
    apply_support_options(ao.id, o->grf, o->force_plates, o->support, &trial, o->trial, ro, rate, frames, first_time);

    std::string current;
    std::unique_ptr<Progress> bar;
    const AnalysisResult r = analyze_trial(
        spec, trial, o->static_trial.empty() ? nullptr : &still, params, ao, [&](const std::string& stage, int done, int total) {
          if (stage != current) {
            if (bar) bar->done();
            bar = std::make_unique<Progress>(stage, !o->json);
            current = stage;
          }
          bar->update(total > 0 ? static_cast<double>(done) / total : 0.0, stage == "calibration" ? -1 : done);
        });
    if (bar) bar->done();

    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    if (ec) fail("{}: cannot create the output folder: {}", o->out, ec.message());
    const std::string d = o->out + "/";
    if (r.calibration) {
      write_model_file(r.spec, d + "subject.toml");
      write_text_file(d + "subject_calibration.json",
                      calibration_report_json(*r.calibration, o->trial, o->static_trial, d + "subject.toml").dump(2) + "\n");
    }
    write_fit_outputs(o->out + "/ik", *r.model, r.fit, o->trial, trial.markers.first_frame + o->fit.first_frame);
    write_id_outputs(o->out + "/id", *r.model, r.id, r.replay ? &*r.replay : nullptr, o->trial,
                     r.plate_comparison ? &*r.plate_comparison : nullptr);
    write_sto(d + "power.sto", power_table(r.energetics, r.power));
    const nlohmann::json summary = analysis_summary_json(r, o->trial);
    write_text_file(d + "summary.json", summary.dump(2) + "\n");
    write_analysis_report(d + "report.html", r, params, o->trial, o->command_line.empty() ? "hdm analyze " + o->trial : o->command_line);
    if (o->json) {
      print_json(summary);
      return;
    }
    fmt::print("{}: {} frames at {:g} Hz, {:.1f} kg{}\n", o->trial, r.fit.frames(), r.fit.rate_hz, r.model->total_mass_kg(),
               mass_source_note(r.body_mass));
    print_mass_checks(r.diagnostics);
    if (r.calibration)
      fmt::print("calibration: marker RMS {:.2f} mm -> {:.2f} mm\n", r.calibration->marker_rms_m_start * 1e3,
                 r.calibration->marker_rms_m * 1e3);
    fmt::print("pose fitting: marker RMS {:.2f} mm\n", r.fit.marker_rms_m * 1e3);
    fmt::print(
        "inverse dynamics: mean vertical ground force / weight {:.3f}, residual force RMS {:.1f} N, torque RMS {:.1f} N·m, at its "
        "limit {:.1f}% of steps\n",
        r.id.mean_vertical_grf_over_weight, r.id.residual_force_rms_n, r.id.residual_torque_rms_nm, 100.0 * r.id.residual_saturated_fraction);
    fmt::print("work: positive {:.1f} J, negative {:.1f} J over {} strides\n", r.energetics.total_work.positive_j,
               r.energetics.total_work.negative_j, r.energetics.strides.size());
    for (const StageTiming& s : r.stages)
      fmt::print("  {:<17} {:7.3f} s  {:8.0f} frames/s{}\n", s.name, s.seconds, s.fps(),
                 s.within_previous ? "  (within the previous stage)" : "");
    fmt::print("  {:<17} {:7.3f} s (wall)\n", "total", r.total_seconds);
    int warnings = 0;
    for (const auto& di : r.diagnostics.items()) warnings += di.severity == Severity::kWarning;
    if (warnings > 0) fmt::print("{} warnings (listed in the report)\n", warnings);
    fmt::print("report: {}\n", std::filesystem::absolute(d + "report.html").string());
  });
}

}  // namespace hdm::cli
