// hdm calibrate: fit segment sizes and marker offsets to the subject.
#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/pipeline/stages.h"

namespace hdm::cli {

void register_calibrate_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    std::string static_trial;
    std::string out = "subject.toml";
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    CalibrationOptions calibration;
    std::string solver = "dense";
    bool no_symmetry = false;
    bool json = false;
    bool accept_poor = false;
    double static_free_angle_deg = 20.0;
  };
  auto o = std::make_shared<Opts>();
  auto* cal = app.add_subcommand("calibrate",
                                 "fit segment sizes (m) and marker offsets (m) to the subject from a movement trial and/or a static trial; "
                                 "writes the subject model and <model>_calibration.json");
  cal->add_option("TRIAL", o->trial, "movement trial (.c3d, .trc or .csv); a range-of-motion trial finds joint centres best")
      ->required()
      ->check(CLI::ExistingPath);
  cal->add_option("--static", o->static_trial,
                  "static trial: the subject standing in the neutral pose (arms may be out, as in a T- or A-pose); its markers "
                  "locate the joint centres the marker set's rules name")
      ->check(CLI::ExistingPath);
  cal->add_flag("!--no-joint-centres", o->calibration.joint_centres,
                "do not use the marker set's joint-centre rules (lateral/medial midpoints, virtual markers, hip regressions) in the "
                "static trial");
  cal->add_option("--static-free-angle", o->static_free_angle_deg,
                  "an arm the static trial swings farther than this (deg) from the neutral pose is fitted freely there, not pulled to "
                  "neutral")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  cal->add_option("-o,--out", o->out, "output subject model (.toml)")->capture_default_str();
  add_model_options(cal, o->model);
  add_param_options(cal, o->params);
  add_trial_options(cal, o->trial_options);
  add_fit_options(cal, o->calibration.fit, o->solver);
  cal->add_flag("--no-symmetry", o->no_symmetry, "fit left and right segments separately");
  cal->add_flag("!--no-sole-floor", o->calibration.sole_floor,
                "do not hold a standing foot's sole on the floor (z = 0) during the size update (for trials without a level floor)");
  cal->add_option("--frames", o->calibration.frames, "movement frames in each size update")
      ->check(CLI::Range(3, 5000))
      ->capture_default_str();
  cal->add_option("--rounds", o->calibration.max_rounds, "most pose-fit / update rounds")->check(CLI::Range(1, 50))->capture_default_str();
  cal->add_flag("--json", o->json, "print the calibration report as JSON");
  add_accept_poor_option(cal, o->accept_poor);
  cal->callback([o] {
    check_output_files(calibrate_stage_files(o->out), input_files(o->model, o->params, {o->trial, o->static_trial}));
    finish_fit_options(o->calibration.fit, o->solver, o->trial_options.strict);
    o->calibration.symmetric = !o->no_symmetry;
    o->calibration.static_free_angle_rad = o->static_free_angle_deg * M_PI / 180.0;
    o->calibration.height_m = o->model.height_m;
    o->calibration.mass_kg = o->model.mass_kg;
    ModelOptions start = o->model;
    start.mass_kg.reset();  // calibration rescales to the mass at the end
    CalibrateStageOptions stage{o->trial, o->static_trial, read_options(o->trial_options), o->calibration};
    const Params params = load_params(o->params);
    const Trial motion = read_trial(o->trial, stage.read);
    stage.motion = &motion;
    std::string markerset;
    const ModelSpec spec = load_model_spec(start, motion, params, markerset);
    StageBars bars(!o->json);
    CalibrateStageResult r = run_calibrate_stage(spec, params, stage, std::ref(bars));
    bars.done();
    r.markerset = markerset;
    enforce_quality(r.quality, o->accept_poor, o->trial);
    const std::string report_path = write_calibrate_stage(o->out, r, stage);
    if (o->json) {
      print_json(calibrate_stage_json(r, stage, o->out));
      return;
    }
    fmt::print("{}wrote {}, {} and params.toml\n", calibrate_stage_text(r, stage), o->out, report_path);
  });
}

}  // namespace hdm::cli
