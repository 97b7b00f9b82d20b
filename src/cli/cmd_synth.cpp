// hdm synth: synthetic trials with known ground truth.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/output_folder.h"
#include "hdm/pipeline/synthesis.h"

namespace hdm::cli {

void register_synth_command(CLI::App& app) {
  struct Opts {
    SynthesisOptions synth;
    std::string out;
    ModelOptions model;
    std::string strike = "rearfoot";
    bool json = false;
    std::string target = "0.45:1.1";
  };
  auto o = std::make_shared<Opts>();
  auto* synth = app.add_subcommand("synth",
                                   "make a synthetic marker trial by forward kinematics from a joint-angle sequence, with the true angles "
                                   "written beside it (<out>_true.mot in deg, <out>_true.csv in rad)");
  synth
      ->add_option(
          "--motion", o->synth.motion,
          "'walk' (the built-in plan of normal walking, stance foot kept on the floor), 'run' (the built-in plan of running with flight "
          "phases, its ground forces known: <out>_true_grf.mot and, for .c3d, the trial's force plates), 'weight-shift' (standing, the "
          "weight shifted over one foot and the other, paper Fig. 8, its ground forces per foot known likewise), 'reach' (standing, the right hand "
          "reaches to --target and back, with a step when it is too far, paper Fig. 9), 'rom' (a range-of-motion calibration trial: "
          "each joint group in turn), 'static' (standing still in the neutral pose) or an angle table (.mot/.sto with hdm DOF names, "
          "as hdm ik writes; without pelvis columns it is placed on the floor)")
      ->capture_default_str();
  synth->add_option("-o,--out", o->out, "output trial (.c3d, .trc or .csv)")->required();
  synth->add_option("--noise-mm", o->synth.noise_mm, "Gaussian marker noise, standard deviation per coordinate (mm)")
      ->check(CLI::Range(0.0, 100.0));
  synth->add_option("--seed", o->synth.seed, "noise seed (the same seed gives the same noise)")->capture_default_str();
  synth->add_option("--strides", o->synth.walk.strides, "walk, run: gait cycles")->check(CLI::Range(1, 100))->capture_default_str();
  synth->add_option("--stride-time", o->synth.walk.stride_time_s, "walk: duration of one gait cycle (s)")
      ->check(CLI::Range(0.4, 4.0))
      ->capture_default_str();
  synth->add_option("--speed", o->synth.run.speed_m_s, "run: mean forward speed (m/s)")->check(CLI::Range(1.0, 8.0))->capture_default_str();
  synth->add_option("--step-frequency", o->synth.run.step_frequency_hz, "run: steps per second (two per stride, 1/s)")
      ->check(CLI::Range(1.5, 4.5))
      ->capture_default_str();
  synth->add_option("--duty-factor", o->synth.run.duty_factor, "run: one foot's stance time over the stride time (below 0.5: flight)")
      ->check(CLI::Range(0.22, 0.42))
      ->capture_default_str();
  synth->add_option("--strike", o->strike, "run: foot strike, 'rearfoot' (heel first) or 'forefoot'")
      ->check(CLI::IsMember({"rearfoot", "forefoot"}))
      ->capture_default_str();
  synth->add_option("--rate", o->synth.walk.rate_hz, "frame rate (Hz)")->check(CLI::Range(10.0, 2000.0))->capture_default_str();
  auto* seconds = synth->add_option("--seconds", o->synth.static_seconds, "static, weight-shift: duration (s; default 2 for static, 6 for weight-shift)")
                      ->check(CLI::Range(0.05, 600.0));
  synth->add_option("--hip-angle", o->synth.shift.hip_angle_deg, "weight-shift: largest hip ab/adduction of the shift (deg)")
      ->check(CLI::Range(0.0, 20.0))
      ->capture_default_str();
  auto* target = synth->add_option("--target", o->target,
                                   "reach: the target, forward:height[:side] (m): forward of the feet's midpoint, above the floor, sideways "
                                   "from the right shoulder (+: right)")
                      ->capture_default_str();
  add_model_options(synth, o->model);
  synth
      ->add_option("--physics", o->synth.physics,
                   "dynamically consistent ground truth (paper Fig. 6): follow the motion with physics ('residual': the pelvis residual "
                   "carries the body, feet off the floor; 'contact': the feet and the weak residual, see docs/dynamics.md) and write the "
                   "markers, angles, torques (<out>_true_torques.sto) and ground forces (<out>_true_grf.mot) the model produced")
      ->check(CLI::IsMember({"residual", "contact"}));
  synth->add_flag("--json", o->json, "print a JSON summary");
  synth->callback([o, seconds, target] {
    if (o->synth.motion == "weight-shift" && seconds->count() > 0) o->synth.shift.seconds = o->synth.static_seconds;
    if (target->count() > 0 && o->synth.motion != "reach") fail("synth: --target is for --motion reach");
    o->synth.reach.target = parse_reach_target(o->target);
    check_output_files(synthesis_files(o->out, o->synth), input_files(o->model, {}, {o->synth.motion}));
    o->synth.run.strike = parse_foot_strike(o->strike);
    const BodyModel model = load_model(o->model);
    const SynthesisResult r = synthesize(model, o->synth);
    write_synthesis(o->out, model, r, o->synth);
    if (o->json)
      print_json(synthesis_json(r, o->synth, o->out));
    else
      fmt::print("{}", synthesis_text(r, o->synth, o->out));
  });
}

}  // namespace hdm::cli
