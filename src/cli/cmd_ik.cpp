// hdm ik: pose fitting of a marker trial (paper §2.3).
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/fit/fit_output.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"

namespace hdm::cli {

void register_ik_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    std::string out = "ik_out";
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    FitOptions fit;
    std::string solver = "quick";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* ik = app.add_subcommand("ik",
                                "pose fitting: drag the body along the markers and write joint angles (angles.mot in deg, angles.csv in rad), "
                                "the pelvis pose, the model's markers (model_markers.trc), per-marker distances (m) and ik_summary.json");
  ik->add_option("TRIAL", o->trial, "marker trial (.c3d, .trc or .csv)")->required()->check(CLI::ExistingFile);
  ik->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  add_model_options(ik, o->model);
  add_param_options(ik, o->params);
  add_trial_options(ik, o->trial_options);
  add_fit_options(ik, o->fit, o->solver);
  ik->add_flag("--json", o->json, "print ik_summary.json to stdout");
  ik->callback([o] {
    finish_fit_options(o->fit, o->solver, o->trial_options.strict);
    const BodyModel model = load_model(o->model);
    const Params params = load_params(o->params);
    const Trial trial = read_trial(o->trial, read_options(o->trial_options));
    Progress progress("pose fitting", !o->json);
    const FitResult fit = fit_poses(model, trial.markers, params, o->fit, [&](int done, int total) {
      progress.update(static_cast<double>(done) / total, done);
    });
    progress.done();
    const std::int64_t first = trial.markers.first_frame + o->fit.first_frame;
    write_fit_outputs(o->out, model, fit, o->trial, first);
    if (o->json) {
      print_json(fit_summary_json(model, fit, o->trial));
      return;
    }
    fmt::print("{}: {} frames at {:g} Hz, {} markers, settled in {} steps\n", o->trial, fit.frames(), fit.rate_hz, fit.markers(), fit.settle_steps);
    fmt::print("marker RMS {:.2f} mm, max {:.2f} mm; {} frames flagged; {:.0f} frames/s\n", fit.marker_rms_m * 1e3, fit.marker_max_m * 1e3,
               fit.frames_flagged, fit.fps);
    for (const auto& d : fit.diagnostics.items()) fmt::print("  {}: {}\n", d.severity == Severity::kWarning ? "warning" : "note", d.message);
    fmt::print("wrote {}/angles.mot, angles.csv, root_pose.csv, model_markers.trc, marker_distances.csv, ik_summary.json\n", o->out);
  });
}

}  // namespace hdm::cli
