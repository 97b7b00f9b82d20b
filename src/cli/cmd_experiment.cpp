// hdm experiment noise|weight-shift|reaching|stiff-arm|reduced-markers|stiffness: the paper's experiments (Fig. 6, 8, 9, 10, 11/12) and its future work.
#include <fmt/format.h>

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/fit/marker_selection.h"
#include "hdm/io/trial_io.h"
#include "hdm/pipeline/experiments.h"

namespace hdm::cli {

namespace {

struct Common {
  std::string trial;
  std::string out;
  ModelOptions model;
  ParamOptions params;
  TrialOptions trial_options;
  FitOptions fit;
  std::string solver = "dense";
  bool json = false;
};

void add_common(CLI::App* cmd, Common& c, const std::string& default_out) {
  c.out = default_out;
  cmd->add_option("TRIAL", c.trial, "marker trial (.c3d, .trc or .csv)")->required()->check(CLI::ExistingPath);
  cmd->add_option("-o,--out", c.out, "output folder (the SVG plot and the JSON summary)")->capture_default_str();
  add_model_options(cmd, c.model);
  add_param_options(cmd, c.params);
  add_trial_options(cmd, c.trial_options);
  add_fit_options(cmd, c.fit, c.solver);
  cmd->add_flag("--json", c.json, "print the JSON summary to stdout");
}

// The subject's body: the given model, or the default one calibrated to the trial.
BodyModel subject_model(Common& c, const Trial& trial, const Params& params) {
  finish_fit_options(c.fit, c.solver, c.trial_options.strict);
  if (!c.model.model_path.empty()) return load_model(c.model);
  if (!c.json) fmt::print("calibrating the body to the trial (give --model to skip)...\n");
  ModelOptions start = c.model;
  start.mass_kg.reset();
  FitOptions calibration_fit = c.fit;  // the full set, without a learned prior: the experiments compare against it
  calibration_fit.subspace.reset();
  return calibrated_body(load_model_spec(start), trial, params, c.model.mass_kg, c.model.height_m, calibration_fit);
}

// The experiment's output folder, checked before computing: no input in it, writable.
OutputFolder output_folder(const Common& c) {
  return OutputFolder(c.out, input_files(c.model, c.params, {c.trial}), command_line());
}

// What an experiment verb gives: its summary, its plot and what it says on the console.
struct ExperimentOutput {
  nlohmann::json summary;
  std::string svg, text;
};

// <name>.json and <name>.svg written whole into `out` (the folder `dir`), then the JSON or the text printed.
void finish_experiment(OutputFolder& out, const std::string& dir, const std::string& name, const ExperimentOutput& r, bool json) {
  write_experiment(out, name, r.summary, r.svg);
  out.commit();
  if (json) {
    print_json(r.summary);
    return;
  }
  fmt::print("{}", r.text);
  fmt::print("wrote {}/{}.svg and {}.json\n", dir, name, name);
}

// The run every experiment verb shares: the output folder checked first, the parameters and the trial
// read, the subject's body, then `compute`; <name>.json and <name>.svg written whole, and the JSON or
// the text printed.
void run_experiment(Common& c, const std::string& name,
                    const std::function<ExperimentOutput(const BodyModel&, const Trial&, const Params&)>& compute) {
  OutputFolder out = output_folder(c);
  const Params params = load_params(c.params);
  const Trial trial = read_trial(c.trial, read_options(c.trial_options));
  const BodyModel model = subject_model(c, trial, params);
  finish_experiment(out, c.out, name, compute(model, trial, params), c.json);
}

}  // namespace

void register_experiment_command(CLI::App& app) {
  auto* exp =
      app.add_subcommand("experiment", "the paper's experiments: noise (Fig. 6), weight-shift (Fig. 8), reaching (Fig. 9), stiff-arm (Fig. 10), reduced-markers (Fig. 11/12), and stiffness (its future work)");
  exp->require_subcommand(1);

  auto noise = std::make_shared<Common>();
  auto sigmas = std::make_shared<std::vector<double>>(NoiseOptions{}.sigmas_mm);
  auto seeds = std::make_shared<int>(5);
  auto* n = exp->add_subcommand(
      "noise",
      "Fig. 6: ground truth made by physics from the fitted trial, Gaussian marker noise of each sigma (mm) with "
      "several seeds, recovered by pose fitting and inverse dynamics; prints mean joint-angle (rad) and torque (N·m) errors");
  add_common(n, *noise, "experiment_noise");
  n->add_option("--sigmas", *sigmas, "noise levels (mm)")->delimiter(',')->capture_default_str();
  n->add_option("--seeds", *seeds, "noise seeds per level")->check(CLI::Range(1, 100))->capture_default_str();
  n->callback([noise, sigmas, seeds] {
    run_experiment(*noise, "noise", [&](const BodyModel& model, const Trial& trial, const Params& params) {
      NoiseOptions o;
      o.sigmas_mm = *sigmas;
      o.seeds = *seeds;
      o.fit = noise->fit;
      const NoiseResult r = run_noise_experiment(model, trial.markers, params, o);
      return ExperimentOutput{noise_to_json(r), noise_svg(r), noise_text(r, noise->trial, o.seeds)};
    });
  });

  auto stiff = std::make_shared<Common>();
  auto* s =
      exp->add_subcommand("stiff-arm",
                          "Fig. 10: the walk with the arms held by markers that move with the trunk but do not swing, against the normal "
                          "walk, a walk with the arms bound to the sides and one with the arms held by stiff joints (--arm-stiffness); prints a table of cost measures (work per kg, torque-time "
                          "integrals, free moment, angular momentum) and their changes (%); fails when a walk loses the recording");
  add_common(s, *stiff, "experiment_stiff_arm");
  auto stiff_support = std::make_shared<std::string>("distributed");
  add_support_option(s, *stiff_support);
  auto arm_stiffness = std::make_shared<double>(1000.0);
  s->add_option("--arm-stiffness", *arm_stiffness,
                "the stiff-joints walk: the arm DOFs' joint stiffness about their mean angle, the arm markers left out (N m/rad)")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  s->callback([stiff, stiff_support, arm_stiffness] {
    run_experiment(*stiff, "stiff_arm", [&](const BodyModel& model, const Trial& trial, const Params& params) {
      const StiffArmResult r = run_stiff_arm(model, trial.markers, params, stiff->fit, 6.0, parse_support(*stiff_support), *arm_stiffness);
      return ExperimentOutput{stiff_arm_to_json(r), stiff_arm_svg(r), stiff_arm_text(r, stiff->trial)};
    });
  });

  auto shift = std::make_shared<Common>();
  auto* ws = exp->add_subcommand("weight-shift",
                                 "Fig. 8: a subject standing on two plates shifts the weight between the feet; the per-foot vertical forces "
                                 "inverse dynamics finds from the markers alone against the plates (or the known forces of hdm synth --motion "
                                 "weight-shift), and the pelvis residual's moment (N m)");
  add_common(ws, *shift, "experiment_weight_shift");
  auto shift_support = std::make_shared<std::string>("distributed");
  add_support_option(ws, *shift_support);
  ws->callback([shift, shift_support] {
    run_experiment(*shift, "weight_shift", [&](const BodyModel& model, const Trial& trial, const Params& params) {
      const WeightShiftResult r = run_weight_shift(model, trial, params, shift->fit, 6.0, parse_support(*shift_support));
      return ExperimentOutput{weight_shift_to_json(r), weight_shift_svg(r), weight_shift_text(r, shift->trial)};
    });
  });

  auto stiffness = std::make_shared<Common>();
  auto stiffness_dofs = std::make_shared<std::string>("hip_flexion,knee_flexion,ankle_dorsiflexion");
  auto stiffness_list = std::make_shared<std::string>("0,50,100,200,400,800");
  auto* sn = exp->add_subcommand("stiffness",
                                 "joint stiffness by co-contraction (the paper's future work): springs of each stiffness (N m/rad) on the given "
                                 "DOFs; the net torques stay, the muscles' torque-time integral (N m s) with the co-contraction's cost and "
                                 "the springs' share are reported per stiffness");
  add_common(sn, *stiffness, "experiment_stiffness");
  sn->add_option("--dofs", *stiffness_dofs, "the DOFs with springs: name starts, comma separated")->capture_default_str();
  sn->add_option("--stiffness", *stiffness_list, "the stiffnesses to sweep (N m/rad), comma separated")->capture_default_str();
  auto stiffness_support = std::make_shared<std::string>("distributed");
  add_support_option(sn, *stiffness_support);
  sn->callback([stiffness, stiffness_dofs, stiffness_list, stiffness_support] {
    std::vector<double> ks;
    for (const std::string& k : split_list(*stiffness_list)) {
      try {
        std::size_t used = 0;
        ks.push_back(std::stod(k, &used));
        if (used != k.size()) throw std::invalid_argument(k);
      } catch (const std::exception&) {
        fail("--stiffness: '{}' is not a number of N m/rad", k);
      }
    }
    run_experiment(*stiffness, "stiffness", [&](const BodyModel& model, const Trial& trial, const Params& params) {
      const StiffnessResult r = run_stiffness(model, trial.markers, params, stiffness->fit, split_list(*stiffness_dofs), ks, 6.0,
                                              parse_support(*stiffness_support));
      return ExperimentOutput{stiffness_to_json(r), stiffness_svg(r), stiffness_text(r, stiffness->trial)};
    });
  });

  struct Reaching {
    std::string out = "experiment_reaching";
    ModelOptions model;
    ParamOptions params;
    FitOptions fit;
    std::string solver = "dense";
    std::string targets;
    std::string support = "distributed";
    bool json = false;
  };
  auto reach = std::make_shared<Reaching>();
  for (const ReachTarget& t : default_reach_targets()) {
    if (!reach->targets.empty()) reach->targets += ',';
    reach->targets += fmt::format("{:g}:{:g}", t.forward_m, t.height_m);
  }
  auto* rc = exp->add_subcommand("reaching",
                                 "Fig. 9: whole-body reaching with the right hand to targets at several distances and heights, some needing "
                                 "a step (synthetic reaches, hdm synth --motion reach), each fitted from its markers; prints each target's "
                                 "torque-time integral (N m s) and positive work (J) and whether the ranking follows distance and height");
  rc->add_option("-o,--out", reach->out, "output folder (the SVG plot and the JSON summary)")->capture_default_str();
  rc->add_option("--targets", reach->targets,
                 "the targets, forward:height[:side] (m) comma separated: forward of the feet's midpoint, above the floor, sideways from "
                 "the right shoulder")
      ->capture_default_str();
  add_model_options(rc, reach->model);
  add_param_options(rc, reach->params);
  add_fit_options(rc, reach->fit, reach->solver);
  add_support_option(rc, reach->support);
  rc->add_flag("--json", reach->json, "print the JSON summary to stdout");
  rc->callback([reach] {
    std::vector<ReachTarget> targets;
    for (const std::string& t : split_list(reach->targets)) targets.push_back(parse_reach_target(t));
    finish_fit_options(reach->fit, reach->solver, false);
    OutputFolder out(reach->out, input_files(reach->model, reach->params, {}), command_line());
    const Params params = load_params(reach->params);
    const BodyModel model = load_model(reach->model);
    const ReachingResult r = run_reaching(model, params, reach->fit, targets, 6.0, parse_support(reach->support));
    finish_experiment(out, reach->out, "reaching", {reaching_to_json(r), reaching_svg(r), reaching_text(r)}, reach->json);
  });

  auto reduced = std::make_shared<Common>();
  auto markers = std::make_shared<std::string>("head,hands,feet");
  auto* rm =
      exp->add_subcommand("reduced-markers", "Fig. 11/12: per-DOF angle RMS difference (deg) between a reduced marker set (and VR trackers: head, hands and feet, three markers each) and all markers, without and with a learned pose prior (--prior FILE or --leave-one-stride-out)");
  add_common(rm, *reduced, "experiment_reduced_markers");
  rm->remove_option(rm->get_option("--markers"));
  rm->add_option("--markers", *markers, "the reduced set: marker names or groups, comma separated")->capture_default_str();
  auto loso = std::make_shared<bool>(false);
  auto prior_variance = std::make_shared<double>(PoseSubspaceOptions{}.variance_fraction);
  rm->add_flag("--leave-one-stride-out", *loso,
               "a pose prior per complete stride, learned from the full-marker fit's other frames, and the differences taken on that "
               "stride (with --prior: a prior built from other trials instead)")
      ->excludes(rm->get_option("--prior"));
  rm->add_option("--prior-variance", *prior_variance, "--leave-one-stride-out: the variance fraction the priors keep")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  rm->callback([reduced, markers, loso, prior_variance] {
    run_experiment(*reduced, "reduced_markers", [&](const BodyModel& model, const Trial& trial, const Params& params) {
      ReducedMarkersOptions ro;
      ro.markers = split_list(*markers);
      ro.prior = reduced->fit.subspace;
      ro.prior_mode = *loso ? ReducedPrior::kLeaveOneStrideOut : ro.prior ? ReducedPrior::kGiven : ReducedPrior::kNone;
      ro.prior_options.variance_fraction = *prior_variance;
      const ReducedMarkersResult r = run_reduced_markers(model, trial.markers, params, reduced->fit, ro);
      return ExperimentOutput{reduced_markers_to_json(r), reduced_markers_svg(r), reduced_markers_text(r, reduced->trial, *markers)};
    });
  });
}

}  // namespace hdm::cli
