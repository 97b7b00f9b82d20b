#include "hdm/pipeline/benchmark.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/calibrate/calibrate.h"
#include "hdm/core/output_folder.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/pipeline/analysis_output.h"
#include "hdm/pipeline/stages.h"
#include "hdm/stream/stream_runner.h"
#include "hdm/synth/synthetic_trial.h"

namespace hdm {

namespace {

double mean_angle_error(const FitResult& fit, const std::vector<Pose>& truth) {
  double sum = 0.0;
  long n = 0;
  for (int f = 0; f < fit.frames(); ++f)
    for (int i = 0; i < fit.track.poses[static_cast<std::size_t>(f)].q.size(); ++i) {
      sum += std::abs(fit.track.poses[static_cast<std::size_t>(f)].q[i] - truth[static_cast<std::size_t>(f)].q[i]);
      ++n;
    }
  return n ? sum / static_cast<double>(n) : 0.0;
}

// Wall time (s) of the whole analysis as `hdm analyze TRIAL -o DIR` runs it with its defaults: read,
// choose the marker set, calibrate, fit, dynamics, replays, energetics, every output and the report.
double analyze_seconds(const std::string& trial_path, const Params& params, const AnalysisOptions& ao) {
  const std::string dir = (std::filesystem::temp_directory_path() / fmt::format("hdm-bench-analyze-{}", getpid())).string();
  const auto t0 = std::chrono::steady_clock::now();
  {
    OutputFolder out(dir, {trial_path});
    const Trial trial = read_trial(trial_path);
    ModelSpec spec = default_model_spec();
    const MarkersetChoice markerset = choose_trial_markerset(spec, "", trial, params);
    AnalysisResult r = analyze_trial(spec, trial, nullptr, params, ao);
    r.markerset = markerset.describe();
    const AnalysisContext context{trial_path, "", {}};
    write_analysis(out, r, params, context);
    out.commit();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return seconds;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux reports kB
}

}  // namespace

nlohmann::json run_benchmark(const BenchmarkOptions& o, const std::function<void(const std::string&)>& log) {
  const BodyModel default_body = BodyModel::compile(default_model_spec());
  const Params params;
  std::string trial_name = o.trial;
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
  if (o.calibrate && !trial_name.starts_with("synthetic")) {
    if (log) log(fmt::format("calibrating the body to {} first...", trial_name));
    spec = calibrate_subject(spec, markers, nullptr, params, CalibrationOptions{}).spec;
    calibrated = true;
  }
  const BodyModel model = BodyModel::compile(spec);
  const FitOptions shipped = kinematics_fit_options();  // every stage: dense, pose springs where unmarked
  FitOptions plain;                                     // the paper: dense solver, force-limited motors on every DOF,
  plain.solver_iterations = 0;                          // a ball joint per marker
  plain.prior = PosePrior::kMotors;
  plain.fold_marker_links = false;
  FitOptions rows = shipped;  // the shipped fit with the paper's ball-joint marker links: the same equations, 3 rows per marker
  rows.fold_marker_links = false;
  FitOptions quick = shipped;  // --solver quick: QuickStep, 50 iterations
  quick.solver_iterations = 50;
  auto best_fps = [&](const FitOptions& fo, FitResult& last) {
    double best = 0.0;
    for (int i = 0; i < o.repeats; ++i) {
      last = fit_poses(model, markers, params, fo);
      best = std::max(best, last.fps);
    }
    return best;
  };
  FitResult fs, fp, fq, fr;
  const double fps = best_fps(shipped, fs);
  const double fps_plain = best_fps(plain, fp);
  const double fps_quick = best_fps(quick, fq);
  const double fps_rows = best_fps(rows, fr);
  double fold_angle_rms = 0.0;  // the folded fit against the ball-joint one, all DOF and frames
  {
    double ss = 0.0;
    long n = 0;
    for (int f = 0; f < fs.frames() && f < fr.frames(); ++f) {
      ss += (fs.track.poses[static_cast<std::size_t>(f)].q - fr.track.poses[static_cast<std::size_t>(f)].q).squaredNorm();
      n += fs.track.poses[static_cast<std::size_t>(f)].q.size();
    }
    fold_angle_rms = n ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
  }
  // What the shipped solver trades: accuracy on the synthetic walk with known angles.
  const SyntheticTrial synth = synthesize_walk(model, WalkOptions{});
  const double err = mean_angle_error(fit_poses(model, synth.markers, params, shipped), synth.truth.poses);
  const double err_plain = mean_angle_error(fit_poses(model, synth.markers, params, plain), synth.truth.poses);
  const double err_quick = mean_angle_error(fit_poses(model, synth.markers, params, quick), synth.truth.poses);
  const double err_rows = mean_angle_error(fit_poses(model, synth.markers, params, rows), synth.truth.poses);
  // Inverse dynamics (contact mode) on the shipped fit: unlimited motors (shipped) against the
  // paper's force-limited ones, both with the dense solver (iterative solvers are never used for
  // torques). Without a torque at a limit both solve the same equations, but a foot's contact split need not be unique.
  // The dense fit through the recipe hdm id runs (filter, floor), without the checks and the replay.
  DynamicsOptions id_shipped;
  id_shipped.id.support = Support::Contact;  // the paper's support: the default is the distributed one (below)
  id_shipped.id.step_check_every = 0;
  id_shipped.replay = false;
  DynamicsOptions id_plain = id_shipped;
  id_plain.id.unlimited_motors = false;
  DynamicsOptions id_distributed = id_shipped;
  id_distributed.id.support = IdOptions{}.support;  // the default
  IdResult is, ip;
  DynamicsOptions id_two_pass = id_distributed;  // the distributed support's reference: a second dense pass
  id_two_pass.id.distributed_second_pass = true;
  double id_fps = 0.0, id_fps_plain = 0.0, id_fps_distributed = 0.0, id_fps_two_pass = 0.0;
  for (int i = 0; i < o.repeats; ++i) {
    is = run_dynamics(model, params, fs.track, id_shipped).id;
    id_fps = std::max(id_fps, is.fps);
    ip = run_dynamics(model, params, fs.track, id_plain).id;
    id_fps_plain = std::max(id_fps_plain, ip.fps);
    id_fps_distributed = std::max(id_fps_distributed, run_dynamics(model, params, fs.track, id_distributed).id.fps);
    id_fps_two_pass = std::max(id_fps_two_pass, run_dynamics(model, params, fs.track, id_two_pass).id.fps);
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
  // The whole analysis, as hdm analyze runs it on this trial (a file; the synthetic walk is written to
  // one first), best of the repeats.
  double analyze_s = 0.0, analyze_s_before = 0.0;
  {
    std::string path = trial_name;
    std::string made;
    if (trial_name.starts_with("synthetic")) {
      made = (std::filesystem::temp_directory_path() / fmt::format("hdm-bench-walk-{}.trc", getpid())).string();
      Trial walk;
      walk.source_path = made;
      walk.markers = markers;
      write_trial(made, walk);
      path = made;
    }
    if (log) log("the whole analysis (hdm analyze), and as it ran before the performance work...");
    // Before: a ball joint per marker, the distributed support's second dense pass, one core.
    AnalysisOptions before;
    before.fit.fold_marker_links = false;
    before.calibration.threads = 1;
    before.dynamics.id.distributed_second_pass = true;
    for (int i = 0; i < o.repeats; ++i) {
      const double t = analyze_seconds(path, params, AnalysisOptions{});
      analyze_s = i == 0 ? t : std::min(analyze_s, t);
      const double tb = analyze_seconds(path, params, before);
      analyze_s_before = i == 0 ? tb : std::min(analyze_s_before, tb);
    }
    if (!made.empty()) std::filesystem::remove(made);
  }
  // The live stream: the trial replayed in real time at 120, 240 and 480 Hz through hdm stream's loop
  // (live analysis with the default support, every record serialized to JSON), 4 s at each rate.
  nlohmann::json stream = nlohmann::json::object();
  {
    Trial replayed;
    replayed.source_path = trial_name;
    replayed.markers = markers;
    for (const int rate : {120, 240, 480}) {
      if (log) log(fmt::format("live stream at {} Hz...", rate));
      auto source = replay_source(replayed, rate, true, false);
      NullSink sink;
      StreamOptions so;
      so.max_frames = 4 * rate;
      const StreamStats st = run_stream(model, params, so, *source, sink);
      const std::string suffix = rate == 120 ? "" : fmt::format("_{}", rate);
      stream["stream_p50_ms" + suffix] = st.percentile_ms(0.5);
      stream["stream_p99_ms" + suffix] = st.percentile_ms(0.99);
      stream["stream_max_ms" + suffix] = st.percentile_ms(1.0);
      stream["stream_drops" + suffix] = st.dropped_queue + st.dropped_late;
      stream["stream_start_drops" + suffix] = st.dropped_start;
    }
  }
  nlohmann::json figures{
      {"trial", trial_name},
      {"calibrated", calibrated},
      {"id_fps", id_fps},
      {"id_fps_plain", id_fps_plain},
      {"id_speedup", id_fps / id_fps_plain},
      {"id_fps_distributed", id_fps_distributed},
      {"id_configuration", "dense dWorldStep, contact, tracking motors without force limit"},
      {"id_configuration_distributed", "the distributed contact model (the default): the pelvis held in one dense pass, its wrench shared over the soles by least squares, the loads added to that pass"},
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
      {"ik_configuration", "dense dWorldStep, pose springs on unmarked segments' joints (hdm ik and every stage)"},
      {"ik_configuration_plain", "dense dWorldStep, force-limited pose motors on all 48 DOF (the paper)"},
      {"ik_fps_dense", fps},  // the shipped configuration is the dense one
      {"ik_configuration_dense", "the shipped configuration"},
      {"ik_marker_rms_m_dense", fs.marker_rms_m},
      {"ik_synthetic_angle_error_rad_dense", err},
      {"ik_fps_quick", fps_quick},
      {"ik_quick_speedup", fps_quick / fps},
      {"ik_configuration_quick",
       fmt::format("dWorldQuickStep, {} iterations seeded every step, pose springs (--solver quick)", quick.solver_iterations)},
      {"ik_marker_rms_m_quick", fq.marker_rms_m},
      {"ik_synthetic_angle_error_rad_quick", err_quick},
      {"ik_marker_rms_m", fs.marker_rms_m},
      {"ik_marker_rms_m_plain", fp.marker_rms_m},
      {"ik_synthetic_angle_error_rad", err},
      {"ik_synthetic_angle_error_rad_plain", err_plain},
      // The performance issue's names: the accurate fit every stage uses, the paper's as the baseline,
      // the default inverse dynamics and the whole analysis.
      {"fit_fps", fps},
      {"fit_fps_plain", fps_plain},
      {"fit_speedup", fps / fps_plain},
      {"fit_configuration", "the shipped fit: dense dWorldStep, marker links folded into the segments, pose springs where unmarked"},
      {"fit_configuration_plain", "the paper: dense dWorldStep, a ball joint per marker, force-limited pose motors on all 48 DOF"},
      {"fit_fps_ball_joints", fps_rows},
      {"fit_configuration_ball_joints", "the shipped fit with a ball joint per marker (before folding)"},
      {"fit_folding_speedup", fps / fps_rows},
      {"fit_folded_vs_ball_joints_angle_rms_rad", fold_angle_rms},
      {"fit_marker_rms_m", fs.marker_rms_m},
      {"fit_synthetic_angle_error_rad", err},
      {"fit_synthetic_angle_error_rad_ball_joints", err_rows},
      {"id_fps_default", id_fps_distributed},
      {"id_configuration_default", "the default support (distributed)"},
      {"id_default_speedup", id_fps_distributed / id_fps_plain},
      {"id_fps_default_two_pass", id_fps_two_pass},
      {"id_one_pass_speedup", id_fps_distributed / id_fps_two_pass},
      {"analyze_s", analyze_s},
      {"analyze_s_before", analyze_s_before},
      {"analyze_configuration_before", "ball-joint marker links, the distributed support's second dense pass, calibration on one core"},
      {"analyze_speedup", analyze_s_before / analyze_s},
      {"peak_rss_mb", peak_rss_mb()}};
  figures.update(stream);
  return figures;
}

std::string benchmark_text(const nlohmann::json& j, int repeats) {
  std::string out = fmt::format("pose fitting on {} ({} frames), one thread, best of {}:\n", j["trial"].get<std::string>(),
                                j["frames"].get<int>(), repeats);
  out += fmt::format(
      "  shipped (dense, pose springs; every stage):   {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
      j["ik_fps"].get<double>(), j["ik_marker_rms_m"].get<double>() * 1e3, j["ik_synthetic_angle_error_rad"].get<double>());
  out += fmt::format(
      "  plain   (dense, motors on all DOF, paper):    {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
      j["ik_fps_plain"].get<double>(), j["ik_marker_rms_m_plain"].get<double>() * 1e3,
      j["ik_synthetic_angle_error_rad_plain"].get<double>());
  out += fmt::format(
      "  quick   (QuickStep 50, pose springs):         {:7.0f} frames/s, marker RMS {:.2f} mm, synthetic walk angle error {:.4f} rad\n",
      j["ik_fps_quick"].get<double>(), j["ik_marker_rms_m_quick"].get<double>() * 1e3,
      j["ik_synthetic_angle_error_rad_quick"].get<double>());
  out += fmt::format(
      "  ball-joint links (shipped, a ball joint per marker): {:7.0f} frames/s, synthetic walk angle error {:.4f} rad; folding is "
      "{:.2f}x faster, angles {:.2g} rad RMS apart\n",
      j["fit_fps_ball_joints"].get<double>(), j["fit_synthetic_angle_error_rad_ball_joints"].get<double>(),
      j["fit_folding_speedup"].get<double>(), j["fit_folded_vs_ball_joints_angle_rms_rad"].get<double>());
  out += fmt::format("  speed-up of the shipped configuration over the paper's {:.2f}x; --solver quick {:.2f}x the shipped\n",
                     j["ik_speedup"].get<double>(), j["ik_quick_speedup"].get<double>());
  out += fmt::format("inverse dynamics with contact, one thread, best of {}:\n", repeats);
  out += fmt::format("  shipped (dense, motors without force limit):  {:7.0f} frames/s\n", j["id_fps"].get<double>());
  out += fmt::format("  plain   (dense, force-limited motors, paper): {:7.0f} frames/s\n", j["id_fps_plain"].get<double>());
  out += fmt::format("  distributed contact model (the default, one pass): {:7.0f} frames/s; with its second dense pass {:7.0f} ({:.2f}x)\n",
                     j["id_fps_distributed"].get<double>(), j["id_fps_default_two_pass"].get<double>(), j["id_one_pass_speedup"].get<double>());
  out += fmt::format(
      "  speed-up {:.2f}x; torque difference RMS {:.3g} N m, largest {:.3g} N m, first over 1 N m at step {} ({} steps needed more "
      "than the plain limit; the rest is the contact split, which need not be unique)\n",
      j["id_speedup"].get<double>(), j["id_rms_torque_difference_nm"].get<double>(), j["id_max_torque_difference_nm"].get<double>(),
      j["id_first_step_differing_by_1_nm"].get<int>(), j["id_motor_over_limit_steps"].get<int>());
  out += fmt::format(
      "whole analysis (hdm analyze: calibration, fit, dynamics, replays, outputs), best of {}: {:.3f} s; before the performance work "
      "(ball-joint links, two passes, one core) {:.3f} s ({:.2f}x); peak RSS {:.0f} MB\n",
      repeats, j["analyze_s"].get<double>(), j["analyze_s_before"].get<double>(), j["analyze_speedup"].get<double>(),
      j["peak_rss_mb"].get<double>());
  if (j.contains("stream_p50_ms"))
    for (const char* suffix : {"", "_240", "_480"}) {
      const std::string s(suffix);
      const int rate = s.empty() ? 120 : std::stoi(s.substr(1));
      out += fmt::format(
          "live stream at {} Hz (replayed in real time, default support, JSON out): receive->publish p50 {:.3f} ms, p99 "
          "{:.3f} ms, max {:.3f} ms; {} frames dropped after the start ({} during it)\n",
          rate, j["stream_p50_ms" + s].get<double>(), j["stream_p99_ms" + s].get<double>(), j["stream_max_ms" + s].get<double>(),
          j["stream_drops" + s].get<long>(), j["stream_start_drops" + s].get<long>());
    }
  return out;
}

}  // namespace hdm
