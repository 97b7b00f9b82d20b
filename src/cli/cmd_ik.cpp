// hdm ik: pose fitting of a marker trial (paper §2.3).
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/pipeline/stages.h"

namespace hdm::cli {

void register_ik_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    std::string out = "ik_out";
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    FitOptions fit;
    std::string solver = "dense";
    bool json = false;
    bool accept_poor = false;
  };
  auto o = std::make_shared<Opts>();
  auto* ik =
      app.add_subcommand("ik",
                         "pose fitting: drag the body along the markers and write joint angles (angles.mot in deg, angles.csv in rad), "
                         "the pelvis pose, the model's markers (model_markers.trc), per-marker distances (m) and ik_summary.json");
  ik->add_option("TRIAL", o->trial, "marker trial (.c3d, .trc or .csv)")->required()->check(CLI::ExistingPath);
  ik->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  add_model_options(ik, o->model);
  add_param_options(ik, o->params);
  add_coordinates_option(ik, o->params);
  add_trial_options(ik, o->trial_options);
  add_fit_options(ik, o->fit, o->solver);
  ik->add_flag("--json", o->json, "print ik_summary.json to stdout");
  add_accept_poor_option(ik, o->accept_poor);
  ik->callback([o] {
    OutputFolder out(o->out, input_files(o->model, o->params, {o->trial}), command_line());
    finish_fit_options(o->fit, o->solver, o->trial_options.strict);
    const Params params = load_params(o->params);
    const Trial trial = read_trial(o->trial, read_options(o->trial_options));
    std::string markerset;
    const BodyModel model = BodyModel::compile(load_model_spec(o->model, trial, params, markerset));
    StageBars bars(!o->json);
    IkStageResult r = run_ik_stage(model, params, trial, o->fit, std::ref(bars));
    bars.done();
    r.markerset = markerset;
    enforce_quality(r.quality, o->accept_poor, o->trial);
    write_ik_stage(out, model, r, o->trial);
    out.commit();
    if (o->json)
      print_json(ik_stage_json(model, r, o->trial));
    else
      fmt::print("{}", ik_stage_text(r, o->trial, o->out));
  });
}

}  // namespace hdm::cli
