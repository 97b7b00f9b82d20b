#pragma once
// The single stages as library calls, each as `hdm calibrate`, `hdm ik` and `hdm id` run it: read the
// input, run the stage, write its files (with the provenance every summary carries: hdm_version,
// params_sha256 of params.toml written beside it, and the inputs' SHA-256), and say what it found in a
// few lines of text. The CLI verbs parse options, call these and print; a GUI, a batch runner or the
// Python module call the same.
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/calibrate/calibrate.h"
#include "hdm/core/diagnostics.h"
#include "hdm/core/output_folder.h"
#include "hdm/core/provenance.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/gait/gait_analysis.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/model/opensim_coordinates.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/body_model.h"
#include "hdm/model/markerset_match.h"
#include "hdm/model/model_spec.h"
#include "hdm/pipeline/body_mass.h"
#include "hdm/pipeline/quality.h"
#include "hdm/sim/params.h"

namespace hdm {

// Progress of a stage: (stage name, done, total).
using StageProgress = std::function<void(const std::string&, int, int)>;

// The provenance of a result: this version, the effective parameters and the files read.
Provenance provenance_of(const Params& params, const std::vector<std::string>& inputs);

// What holds the body in inverse dynamics, from the command line's choices: recorded forces (a GRF
// file or the trial's plates) make it Support::MeasuredForces; else `support` names it (contact,
// distributed, residual).
Support choose_support(const std::string& support, bool measured_forces);

// Without a marker set given: the one whose names match the trial's labels best (model/markerset_match.h),
// put into `spec` (its markers, and a built-in set's joint-centre rules). `model_path` names the file
// `spec` came from ("" for the built-in default model, whose own markers are the cmu41 set and are scored
// once, as that set). Throws hdm::Error naming the trial when no set matches well.
MarkersetChoice choose_trial_markerset(ModelSpec& spec, const std::string& model_path, const Trial& trial, const Params& params);
// The line the CLI prints about the choice: the set, and the others scored.
std::string markerset_choice_text(const MarkersetChoice& choice);

// True for the joint-angle tables `hdm id` takes instead of a marker trial (.mot, .sto).
bool is_angle_file(const std::string& path);
// The convention of the angle and moment files (params.output.coordinates, set by --coordinates);
// throws hdm::Error before any computing when the model lacks what OpenSim's coordinates need.
CoordinateConvention output_coordinates(const BodyModel& model, const Params& params);

// --- hdm calibrate ----------------------------------------------------------------------------------
struct CalibrateStageOptions {
  std::string trial;         // movement trial
  std::string static_trial;  // "" for none
  ReadOptions read;
  CalibrationOptions calibration;  // mass_kg: the given mass (unset: the file's record, else the volumes)
  const Trial* motion = nullptr;   // the movement trial already read (its path is `trial`); nullptr: read it
  const Trial* still = nullptr;    // the static trial already read (its path is `static_trial`); nullptr: read it
};
struct CalibrateStageResult {
  CalibrationResult calibration;
  BodyMass mass;
  Diagnostics mass_notes;  // the static trial's plates as a scale
  Provenance provenance;
  QualityReport quality;  // the final fit's checks (quality.h)
  std::string markerset;  // chosen from the trial's labels ("" = as given)
};
CalibrateStageResult run_calibrate_stage(const ModelSpec& start, const Params& params, const CalibrateStageOptions& options,
                                         const StageProgress& progress = {});
// The files write_calibrate_stage writes for `model_path`: the model, <stem>_calibration.json and
// params.toml beside it, so a caller can check them (check_output_files) before calibrating.
std::vector<std::string> calibrate_stage_files(const std::string& model_path);
// Writes the subject model to `model_path` and <stem>_calibration.json (with params.toml) beside it,
// each file whole, none over an input (checked first); returns the report's path.
std::string write_calibrate_stage(const std::string& model_path, const CalibrateStageResult& result, const CalibrateStageOptions& options);
nlohmann::json calibrate_stage_json(const CalibrateStageResult& result, const CalibrateStageOptions& options,
                                    const std::string& model_path);
std::string calibrate_stage_text(const CalibrateStageResult& result, const CalibrateStageOptions& options);

// --- hdm ik -----------------------------------------------------------------------------------------
struct IkStageResult {
  FitResult fit;
  CoordinateConvention coordinates = CoordinateConvention::kHdm;  // of angles.mot (params.output.coordinates)
  Provenance provenance;
  QualityReport quality;  // the fit's checks (quality.h)
  std::string markerset;  // chosen from the trial's labels ("" = as given)
};
IkStageResult run_ik_stage(const BodyModel& model, const Params& params, const std::string& trial_path, const ReadOptions& read,
                           const FitOptions& fit, const StageProgress& progress = {});
// The same on a trial already read (read_trial's source_path names the input).
IkStageResult run_ik_stage(const BodyModel& model, const Params& params, const Trial& trial, const FitOptions& fit,
                           const StageProgress& progress = {});
// angles.mot/.csv, root_pose.csv, model_markers.trc, marker_distances.csv, ik_summary.json, params.toml,
// into out.staging(); the caller commits `out` (made before fitting, so a bad -o fails at once).
void write_ik_stage(OutputFolder& out, const BodyModel& model, const IkStageResult& result, const std::string& trial_path);
// The same into `dir` through an OutputFolder of its own (the trial is its input), committed.
void write_ik_stage(const std::string& dir, const BodyModel& model, const IkStageResult& result, const std::string& trial_path);
nlohmann::json ik_stage_json(const BodyModel& model, const IkStageResult& result, const std::string& trial_path);
std::string ik_stage_text(const IkStageResult& result, const std::string& trial_path, const std::string& dir);

// --- hdm id -----------------------------------------------------------------------------------------
struct IdStageOptions {
  std::string input;  // a marker trial (.c3d, .trc, .csv: pose fitting runs first) or joint angles (.mot, .sto)
  ReadOptions read;
  FitOptions fit;             // for a marker trial
  DynamicsOptions dynamics;   // support, filter, floor, replay (plates are filled from the two below)
  std::string grf;            // measured forces from an OpenSim GRF .mot
  std::string compare_grf;    // the same, compared with the estimate and not applied
  bool force_plates = false;  // measured forces from the trial's own C3D plates
  const Trial* trial = nullptr;  // the marker trial already read (its path is `input`); nullptr: read it
};
struct IdStageResult {
  std::optional<FitResult> fit;  // when the input was a marker trial
  DynamicsResult dynamics;
  GaitAnalysis gait;  // the strides' parameters and curves as hdm analyze gives them, without the powers
  CoordinateConvention coordinates = CoordinateConvention::kHdm;  // of joint_torques.sto (params.output.coordinates)
  Diagnostics diagnostics;  // the fit's, the angle table's and the dynamics'
  Provenance provenance;
  QualityReport quality;  // the fit's (for a marker trial) and the dynamics' checks (quality.h)
  std::string markerset;  // chosen from the trial's labels ("" = as given)
};
// Throws hdm::Error for unusable input (an angle file with --force-plates, a trial without plates, ...).
IdStageResult run_id_stage(const BodyModel& model, const Params& params, const IdStageOptions& options, const StageProgress& progress = {});
// joint_torques.sto, grf.mot, joint_reactions.sto, residuals.sto, replay.sto, gait_cycle.csv,
// id_summary.json, params.toml, into out.staging(); the caller commits `out`.
void write_id_stage(OutputFolder& out, const BodyModel& model, const IdStageResult& result, const IdStageOptions& options);
// The same into `dir` through an OutputFolder of its own (the input and GRF files are its inputs), committed.
void write_id_stage(const std::string& dir, const BodyModel& model, const IdStageResult& result, const IdStageOptions& options);
nlohmann::json id_stage_json(const IdStageResult& result, const IdStageOptions& options);
std::string id_stage_text(const IdStageResult& result, const IdStageOptions& options, const std::string& dir);

}  // namespace hdm
