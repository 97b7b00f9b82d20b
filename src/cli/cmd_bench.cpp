// hdm bench: frames per second of each stage, shipped configuration against the paper's plain one,
// measured in the same run on one thread.
#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/calibrate/calibrate.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/pose_filter.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"

namespace hdm::cli {

namespace {

double mean_angle_error(const FitResult& fit, const std::vector<Pose>& truth) {
  double sum = 0.0;
  long n = 0;
  for (int f = 0; f < fit.frames(); ++f)
    for (int i = 0; i < fit.poses[static_cast<std::size_t>(f)].q.size(); ++i) {
      sum += std::abs(fit.poses[static_cast<std::size_t>(f)].q[i] - truth[static_cast<std::size_t>(f)].q[i]);
      ++n;
    }
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

void register_bench_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    int repeats = 3;
    bool calibrate = true;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* bench =
      app.add_subcommand("bench",
                         "measure frames per second of pose fitting with the shipped configuration and with the paper's plain one "
                         "(dense dWorldStep) in the same run, on one thread, and what the shipped one trades in accuracy");
  bench->add_option("--trial", o->trial, "marker trial to fit (default: the CMU 02_01 walk from ../shared/data, else a synthetic walk)");
  bench->add_option("--repeats", o->repeats, "runs of each configuration; the fastest counts")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  bench->add_flag("!--no-calibrate", o->calibrate, "fit the default model as it is instead of calibrating it to the trial first");
  bench->add_flag("--json", o->json, "print JSON: ik_fps, ik_fps_plain, ik_speedup, id_fps, id_fps_plain, id_speedup, ...");
  bench->callback([o] {
    const BodyModel default_body = BodyModel::compile(default_model_spec());
    const Params params;
    std::string trial_name = o->trial.empty() ? find_shared_file("cmu-02_01-walk/examples/cooper-motion.c3d") : o->trial;
    MarkerData markers;
    bool calibrated = false;
    if (trial_name.empty()) {
      trial_name = "synthetic walk (shared data absent)";
      markers = synthesize_walk(default_body, WalkOptions{}).markers;
    } else {
      markers = read_trial(trial_name).markers;
    }
    // Real trials are fitted with the subject's calibrated body, as a user would.
    ModelSpec spec = default_model_spec();
    if (o->calibrate && !trial_name.starts_with("synthetic")) {
      if (!o->json) fmt::print("calibrating the body to {} first...\n", trial_name);
      spec = calibrate_subject(spec, markers, nullptr, params, CalibrationOptions{}).spec;
      calibrated = true;
    }
    const BodyModel model = BodyModel::compile(spec);
    const FitOptions shipped = kinematics_fit_options();  // hdm ik: QuickStep 50, pose springs where unmarked
    FitOptions plain;                                     // the paper: dense solver, force-limited motors on every DOF
    plain.solver_iterations = 0;
    plain.prior = PosePrior::kMotors;
    FitOptions dense;  // dense solver with the shipped prior: what calibration, id and analyze fit with
    dense.solver_iterations = 0;
    auto best_fps = [&](const FitOptions& fo, FitResult& last) {
      double best = 0.0;
      for (int i = 0; i < o->repeats; ++i) {
        last = fit_poses(model, markers, params, fo);
        best = std::max(best, last.fps);
      }
      return best;
    };
    FitResult fs, fp, fq;
    const double fps = best_fps(shipped, fs);
    const double fps_plain = best_fps(plain, fp);
    const double fps_dense = best_fps(dense, fq);
    // What the shipped solver trades: accuracy on the synthetic walk with known angles.
    const SyntheticTrial synth = synthesize_walk(model, WalkOptions{});
    const double err = mean_angle_error(fit_poses(model, synth.markers, params, shipped), synth.poses);
    const double err_plain = mean_angle_error(fit_poses(model, synth.markers, params, plain), synth.poses);
    const double err_dense = mean_angle_error(fit_poses(model, synth.markers, params, dense), synth.poses);
    // Inverse dynamics (contact mode) on the shipped fit: unlimited motors (shipped) against the
    // paper's force-limited ones, both with the dense solver (iterative solvers are never used for
    // torques). Without a torque at a limit both solve the same equations, but a foot's contact split need not be unique.
    std::vector<Pose> poses = lowpass_poses(fq.poses, fq.rate_hz, 6.0);  // the dense fit, as hdm id uses
    prepare_for_contact(model, poses, fq.rate_hz);
    IdOptions id_shipped, id_plain;
    id_shipped.step_check_every = id_plain.step_check_every = 0;
    id_plain.unlimited_motors = false;
    IdOptions id_distributed = id_shipped;
    id_distributed.distributed = true;
    IdResult is, ip;
    double id_fps = 0.0, id_fps_plain = 0.0, id_fps_distributed = 0.0;
    for (int i = 0; i < o->repeats; ++i) {
      is = inverse_dynamics(model, params, poses, fs.rate_hz, id_shipped);
      id_fps = std::max(id_fps, is.fps);
      ip = inverse_dynamics(model, params, poses, fs.rate_hz, id_plain);
      id_fps_plain = std::max(id_fps_plain, ip.fps);
      id_fps_distributed = std::max(id_fps_distributed, inverse_dynamics(model, params, poses, fs.rate_hz, id_distributed).fps);
    }
    const int id_steps_compared = std::min(is.steps(), ip.steps());
    const Eigen::MatrixXd id_diff = (is.tau_nm.topRows(id_steps_compared) - ip.tau_nm.topRows(id_steps_compared)).cwiseAbs();
    const double id_torque_diff = id_diff.maxCoeff();
    const double id_torque_diff_rms = std::sqrt(id_diff.array().square().mean());
    // Where a foot's several contacts can share its load in more than one way, the two solver set-ups
    // may pick different splits; the free pelvis then takes slightly different paths.
    int id_first_difference = -1;
    for (int k = 0; k < id_steps_compared && id_first_difference < 0; ++k)
      if (id_diff.row(k).maxCoeff() > 1.0) id_first_difference = k;
    const nlohmann::json j{{"trial", trial_name},
                           {"calibrated", calibrated},
                           {"id_fps", id_fps},
                           {"id_fps_plain", id_fps_plain},
                           {"id_speedup", id_fps / id_fps_plain},
                           {"id_fps_distributed", id_fps_distributed},
                           {"id_configuration", "dense dWorldStep, contact, tracking motors without force limit"},
                           {"id_configuration_distributed", "the distributed contact model: two dense passes and a least-squares split"},
                           {"id_configuration_plain", "dense dWorldStep, contact, force-limited tracking motors (the paper)"},
                           {"id_max_torque_difference_nm", id_torque_diff},
                           {"id_rms_torque_difference_nm", id_torque_diff_rms},
                           {"id_first_step_differing_by_1_nm", id_first_difference},
                           {"id_motor_over_limit_steps", is.motor_over_limit_steps},
                           {"frames", markers.frames()},
                           {"threads", 1},
                           {"ik_fps", fps},
                           {"ik_fps_plain", fps_plain},
                           {"ik_speedup", fps / fps_plain},
                           {"ik_configuration", fmt::format("dWorldQuickStep, {} iterations seeded every step, pose springs on unmarked "
                                                            "segments' joints (hdm ik)",
                                                            shipped.solver_iterations)},
                           {"ik_configuration_plain", "dense dWorldStep, force-limited pose motors on all 48 DOF (the paper)"},
                           {"ik_fps_dense", fps_dense},
                           {"ik_configuration_dense", "dense dWorldStep, pose springs (calibrate, id, analyze)"},
                           {"ik_marker_rms_m_dense", fq.marker_rms_m},
                           {"ik_synthetic_angle_error_rad_dense", err_dense},
                           {"ik_marker_rms_m", fs.marker_rms_m},
                           {"ik_marker_rms_m_plain", fp.marker_rms_m},
                           {"ik_synthetic_angle_error_rad", err},
                           {"ik_synthetic_angle_error_rad_plain", err_plain}};
    if (o->json) {
      print_json(j);
      return;
    }
    fmt::print("pose fitting on {} ({} frames), one thread, best of {}:\n", trial_name, markers.frames(), o->repeats);
    fmt::print(
        "  shipped (hdm ik: QuickStep {}, pose springs): {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
        shipped.solver_iterations, fps, fs.marker_rms_m * 1e3, err);
    fmt::print(
        "  plain   (dense, motors on all DOF, paper):    {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
        fps_plain, fp.marker_rms_m * 1e3, err_plain);
    fmt::print(
        "  dense   (dense, pose springs; for dynamics):  {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
        fps_dense, fq.marker_rms_m * 1e3, err_dense);
    fmt::print("  speed-up of the shipped configuration {:.2f}x\n", fps / fps_plain);
    fmt::print("inverse dynamics with contact, one thread, best of {}:\n", o->repeats);
    fmt::print("  shipped (dense, motors without force limit):  {:7.0f} frames/s\n", id_fps);
    fmt::print("  plain   (dense, force-limited motors, paper): {:7.0f} frames/s\n", id_fps_plain);
    fmt::print("  distributed contact model (--support distributed): {:7.0f} frames/s\n", id_fps_distributed);
    fmt::print(
        "  speed-up {:.2f}x; torque difference RMS {:.3g} N m, largest {:.3g} N m, first over 1 N m at step {} ({} steps needed more "
        "than the plain limit; the rest is the contact split, which need not be unique)\n",
        id_fps / id_fps_plain, id_torque_diff_rms, id_torque_diff, id_first_difference, is.motor_over_limit_steps);
  });
}

}  // namespace hdm::cli
