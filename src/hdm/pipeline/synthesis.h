#pragma once
// `hdm synth` as a library call: a synthetic marker trial with known ground truth from the built-in walk,
// run or range-of-motion plans, standing still, or an angle table; optionally made dynamically
// consistent by following it with physics (paper Fig. 6), the truth then being what the model did. The
// run plan is dynamically consistent by construction and carries its known ground forces (run_plan.h).
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"
#include "hdm/synth/reach_plan.h"
#include "hdm/synth/run_plan.h"
#include "hdm/synth/synthetic_trial.h"
#include "hdm/synth/weight_shift_plan.h"

namespace hdm {

struct SynthesisOptions {
  std::string motion = "walk";  // walk | run | weight-shift | reach | rom | static | an angle table (.mot/.sto, hdm DOF names)
  double noise_mm = 0.0;        // Gaussian marker noise, standard deviation per coordinate (mm)
  std::uint64_t seed = 1;
  WalkOptions walk;             // walk: stride time; walk and run: strides; every motion: rate_hz
  RunOptions run;               // run: speed, step frequency, duty factor, foot strike (strides and rate from `walk`)
  double static_seconds = 2.0;  // static: duration (s)
  WeightShiftOptions shift;     // weight-shift: duration, hip angle (its rate from `walk`)
  ReachOptions reach;           // reach: the target (its rate from `walk`)
  std::string physics;          // "" (kinematic), "residual" or "contact"; not with run, which has its forces
};

struct SynthesisResult {
  Trial trial;                      // the markers; run: also the known forces as force plates
  PoseTrack truth;                  // the true poses
  std::optional<IdResult> physics;  // with physics: the torques, ground forces and residuals the model produced
  std::optional<RunPlan> run;       // run: the plan, with its known ground forces and stance times
  std::optional<WeightShiftPlan> shift;  // weight-shift: the plan, with its known ground forces per foot
  std::optional<ReachPlan> reach;        // reach: the plan, its target and step
  PlacementReport placement;
  double distance_m = 0.0;  // pelvis travel
  Diagnostics diagnostics;
};

// Throws hdm::Error for an unknown --physics word, --physics with run (its forces are known already) and
// whatever the motion's plan or table reader throws.
SynthesisResult synthesize(const BodyModel& model, const SynthesisOptions& options);
// The run's known ground forces per foot in OpenSim's per-foot layout (y up, as grf.mot of hdm id):
// r_ground_force_vx/vy/vz (N), r_ground_force_px/py/pz (centre of pressure, m), r_ground_torque_x/y/z
// (the free moment about the vertical through it, N m), then l_...; zeros while a foot is in the air.
TimeSeriesTable known_grf_table(const BodyModel& model, const RunPlan& plan);
// The same for any known loads per contact group at the frames of `track`.
TimeSeriesTable known_grf_table(const BodyModel& model, const std::vector<ForcePlate>& ground, const PoseTrack& track,
                                const std::string& source);
// The trial at `out_path` (.c3d, .trc, .csv) and beside it <stem>_true.mot (deg) and _true.csv (rad);
// with physics also _true_torques.sto, _true_grf.mot and _true_residuals.sto; for run and weight-shift _true_grf.mot
// (known_grf_table), and a .c3d trial carries the same forces as one type-2 force plate per foot
// (covering the runway), which hdm analyze compares with its estimates (contact_vs_plates) unless
// --force-plates makes it use them.
// Each file is written whole (a temporary file renamed over it); none may be an input (the motion
// table), checked first (check_output_files, core/output_folder.h).
void write_synthesis(const std::string& out_path, const BodyModel& model, const SynthesisResult& result, const SynthesisOptions& options);
// Every file write_synthesis may write for `out_path` and `options`, the trial first, so a caller can
// check them (check_output_files) before synthesizing.
std::vector<std::string> synthesis_files(const std::string& out_path, const SynthesisOptions& options);
nlohmann::json synthesis_json(const SynthesisResult& result, const SynthesisOptions& options, const std::string& out_path);
std::string synthesis_text(const SynthesisResult& result, const SynthesisOptions& options, const std::string& out_path);

}  // namespace hdm
