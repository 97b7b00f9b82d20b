#pragma once
// The whole analysis of one trial (what `hdm analyze` runs): subject calibration (unless a model is
// given), pose fitting, inverse dynamics (foot contact, or measured forces), forward replay and
// energetics, each stage timed. Every stage is the library function the single-stage verbs call.
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/calibrate/calibrate.h"
#include "hdm/core/provenance.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/energetics/energetics.h"
#include "hdm/gait/gait_analysis.h"
#include "hdm/gait/vendor_outputs.h"
#include "hdm/model/opensim_coordinates.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/pipeline/body_mass.h"
#include "hdm/pipeline/quality.h"
#include "hdm/sim/params.h"

namespace hdm {

struct AnalysisOptions {
  bool calibrate = true;           // false: use the starting model as it is (a subject model)
  CalibrationOptions calibration;  // mass_kg (unset: the C3D's recorded mass, else the fitted volumes), height_m, ...
  FitOptions fit;
  // The dynamics recipe (run_dynamics.h): support, filter, floor, replay. Its plates, when empty, are
  // the trial's own (applied with Support::MeasuredForces, else compared).
  DynamicsOptions dynamics;
  // A fit of the starting model to this trial already made (calibrate false): pose fitting is skipped
  // and this fit is used, as hdm view's ID run does. nullptr: the poses are fitted.
  const FitResult* given_fit = nullptr;
};

struct StageTiming {
  std::string name;
  double seconds = 0.0;
  int frames = 0;
  bool within_previous = false;  // done inside the previous stage (its time is counted there)
  [[nodiscard]] double fps() const { return seconds > 0.0 ? frames / seconds : 0.0; }
};

struct AnalysisResult {
  ModelSpec spec;  // the subject model used
  std::shared_ptr<const BodyModel> model;
  std::optional<CalibrationResult> calibration;
  FitResult fit;
  DynamicsResult dynamics;  // the poses given to inverse dynamics, its result, the replay, the plates
  PowerInput power;
  EnergeticsResult energetics;
  BodyMass body_mass;     // where the mass came from; the static trial's plates as a scale
  CoordinateConvention coordinates = CoordinateConvention::kHdm;  // of ik/angles.mot and id/joint_torques.sto
  Provenance provenance;  // this version, the parameters, the trial files
  std::vector<StageTiming> stages;
  double total_seconds = 0.0;  // wall time of the whole analysis
  Diagnostics diagnostics;
  GaitAnalysis gait;      // spatiotemporal parameters and gait-cycle curves (gait/gait_analysis.h)
  std::optional<VendorComparison> vendor;  // the C3D's Plug-in Gait outputs beside ours (gait/vendor_outputs.h)
  QualityReport quality;  // the gate's checks of the fit, the dynamics and the energetics (quality.h)
  std::string markerset;  // the marker set used, when hdm chose it from the trial's labels ("" = as given)
};

// `progress` gets (stage name, done, total).
AnalysisResult analyze_trial(const ModelSpec& start, const Trial& trial, const Trial* static_trial, const Params& params,
                             const AnalysisOptions& options, const std::function<void(const std::string&, int, int)>& progress = {});

// summary.json: marker_rms_m, mean_vertical_grf_over_weight, total_positive_work_j,
// total_negative_work_j, work_by_joint (object), stages (object of per-stage fps and seconds), and more.
nlohmann::json analysis_summary_json(const AnalysisResult& result, const std::string& trial_path);

// report.html: one self-contained page with every figure of the analysis.
void write_analysis_report(const std::string& path, const AnalysisResult& result, const Params& params, const std::string& trial_path,
                           const std::string& command_line);

}  // namespace hdm
