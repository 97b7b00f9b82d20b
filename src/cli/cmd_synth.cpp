// hdm synth: synthetic trials with known ground truth.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/io/table_csv.h"
#include "hdm/io/trial_io.h"
#include "hdm/synth/synthetic_trial.h"

namespace hdm::cli {

void register_synth_command(CLI::App& app) {
  struct Opts {
    std::string motion = "walk";
    std::string out;
    double noise_mm = 0.0;
    double static_seconds = 2.0;
    std::uint64_t seed = 1;
    WalkOptions walk;
    ModelOptions model;
    std::string physics;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* synth = app.add_subcommand("synth",
                                   "make a synthetic marker trial by forward kinematics from a joint-angle sequence, with the true angles "
                                   "written beside it (<out>_true.mot in deg, <out>_true.csv in rad)");
  synth
      ->add_option(
          "--motion", o->motion,
          "'walk' (the built-in plan of normal walking, stance foot kept on the floor), 'rom' (a range-of-motion calibration trial: "
          "each joint group in turn), 'static' (standing still in the neutral pose) or an angle table (.mot/.sto with hdm DOF names, "
          "as hdm ik writes; without pelvis columns it is placed on the floor)")
      ->capture_default_str();
  synth->add_option("-o,--out", o->out, "output trial (.c3d, .trc or .csv)")->required();
  synth->add_option("--noise-mm", o->noise_mm, "Gaussian marker noise, standard deviation per coordinate (mm)")
      ->check(CLI::Range(0.0, 100.0));
  synth->add_option("--seed", o->seed, "noise seed (the same seed gives the same noise)")->capture_default_str();
  synth->add_option("--strides", o->walk.strides, "walk: gait cycles")->check(CLI::Range(1, 100))->capture_default_str();
  synth->add_option("--stride-time", o->walk.stride_time_s, "walk: duration of one gait cycle (s)")
      ->check(CLI::Range(0.4, 4.0))
      ->capture_default_str();
  synth->add_option("--rate", o->walk.rate_hz, "frame rate (Hz)")->check(CLI::Range(10.0, 2000.0))->capture_default_str();
  synth->add_option("--seconds", o->static_seconds, "static: duration (s)")->check(CLI::Range(0.05, 600.0))->capture_default_str();
  add_model_options(synth, o->model);
  synth
      ->add_option("--physics", o->physics,
                   "dynamically consistent ground truth (paper Fig. 6): follow the motion with physics ('residual': the pelvis residual "
                   "carries the body, feet off the floor; 'contact': the feet and the weak residual, see docs/dynamics.md) and write the "
                   "markers, angles, torques (<out>_true_torques.sto) and ground forces (<out>_true_grf.mot) the model produced")
      ->check(CLI::IsMember({"residual", "contact"}));
  synth->add_flag("--json", o->json, "print a JSON summary");
  synth->callback([o] {
    const BodyModel model = load_model(o->model);
    std::vector<Pose> poses;
    double rate = o->walk.rate_hz;
    PlacementReport placement;
    Diagnostics diagnostics;
    if (o->motion == "walk") {
      poses = place_on_ground(model, walk_plan(model, o->walk), &placement);
    } else if (o->motion == "rom") {
      RomOptions ro;
      ro.rate_hz = o->walk.rate_hz;
      poses = place_on_ground(model, rom_plan(model, ro), &placement);
    } else if (o->motion == "static") {
      JointAngleSequence seq;
      seq.rate_hz = o->walk.rate_hz;
      const int n = std::max(2, static_cast<int>(std::lround(o->static_seconds * seq.rate_hz)));
      for (int i = 0; i < n; ++i) {
        seq.time_s.push_back(i / seq.rate_hz);
        seq.q.push_back(preferred_pose(model).q);
        seq.root_orientation_W.push_back(Quat::Identity());
      }
      poses = place_on_ground(model, seq, &placement);
    } else {
      const TimeSeriesTable table = read_sto(o->motion);
      if (table.rows() < 2) fail("{}: the motion needs at least two rows", o->motion);
      rate = (table.rows() - 1) / (table.time_s.back() - table.time_s.front());
      poses = poses_from_angle_table(model, table, diagnostics);
      if (!table.find("pelvis_tx")) {
        JointAngleSequence seq;
        seq.rate_hz = rate;
        seq.time_s = table.time_s;
        for (const Pose& p : poses) {
          seq.q.push_back(p.q);
          seq.root_orientation_W.push_back(p.root_orientation_W);
        }
        poses = place_on_ground(model, seq, &placement);
      }
    }
    std::optional<IdResult> physics;
    if (!o->physics.empty()) {
      IdOptions io;
      io.measured_forces = o->physics == "residual";  // no plates: the full residual carries the body
      io.step_check_every = 0;
      physics = inverse_dynamics(model, Params{}, poses, rate, io);
      poses = physics->achieved;  // the truth is what the model did
      for (const auto& d : physics->diagnostics.items()) diagnostics.warn(d.code, d.message);
    }
    Trial trial;
    trial.markers = markers_from_poses(model, poses, rate, o->noise_mm * 1e-3, o->seed);
    trial.metadata["generator"] = "hdm synth --motion " + o->motion;
    write_trial(o->out, trial);
    const std::filesystem::path out(o->out);
    const std::string stem = (out.parent_path() / out.stem()).string();
    std::vector<double> time_s;
    for (int f = 0; f < trial.markers.frames(); ++f) time_s.push_back(trial.markers.time_s(f));
    TimeSeriesTable truth = joint_angle_table(model, poses, time_s, true);
    truth.metadata["source"] = "hdm synth ground truth";
    write_sto(stem + "_true.mot", truth);
    write_table_csv(stem + "_true.csv", joint_angle_table(model, poses, time_s, false));
    if (physics) {
      write_sto(stem + "_true_torques.sto", joint_torque_table(*physics));
      write_sto(stem + "_true_grf.mot", grf_foot_table(*physics));
      write_sto(stem + "_true_residuals.sto", residual_table(*physics));
    }
    const double distance = (poses.back().root_position_W - poses.front().root_position_W).norm();
    if (o->json) {
      print_json({{"trial", o->out},
                  {"truth_mot", stem + "_true.mot"},
                  {"frames", trial.markers.frames()},
                  {"rate_hz", rate},
                  {"markers", trial.markers.markers()},
                  {"noise_mm", o->noise_mm},
                  {"seed", o->seed},
                  {"distance_m", distance},
                  {"max_penetration_m", placement.max_penetration_m},
                  {"max_float_m", placement.max_float_m},
                  {"physics", o->physics.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->physics)},
                  {"diagnostics", to_json(diagnostics)}});
      return;
    }
    fmt::print("wrote {} ({} frames at {:g} Hz, {} markers, noise {:g} mm) and {}_true.mot/.csv\n", o->out, trial.markers.frames(), rate,
               trial.markers.markers(), o->noise_mm, stem);
    if (physics)
      fmt::print("physics ({}): truth torques, ground forces and residuals in {}_true_torques.sto, _true_grf.mot, _true_residuals.sto\n",
                 o->physics, stem);
    fmt::print("pelvis travels {:.2f} m; lowest point {:.1e} m below / {:.1e} m above the floor at worst\n", distance,
               placement.max_penetration_m, placement.max_float_m);
    for (const auto& d : diagnostics.items()) fmt::print("  warning: {}\n", d.message);
  });
}

}  // namespace hdm::cli
