#pragma once
// What `hdm analyze` writes, as one library call, and what it says:
//   subject.toml                             the subject model used (calibrated, or as given)
//   subject_calibration.json                 the calibration's report (when calibrated)
//   ik/                                      the pose fit (fit_output.h)
//   id/                                      inverse dynamics and the replay (id_output.h)
//   power.sto                                joint power (W) per DOF and joint
//   summary.json                             the figures, the stages' timing and the diagnostics
//   report.html                              everything on one self-contained page
//   manifest.json                            every file above with its size and SHA-256 (manifest.h)
// Every summary JSON carries hdm_version, params_sha256 and inputs, and params.toml sits beside it.
// The folder is written whole or not at all (core/output_folder.h): a rerun replaces it, never mixes.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "hdm/core/output_folder.h"
#include "hdm/pipeline/analysis.h"

namespace hdm {

struct AnalysisContext {
  std::string trial_path;
  std::string static_path;   // "" when none
  std::string command_line;  // for the report's footer
};

// summary.json: analysis_summary_json with the provenance.
nlohmann::json analysis_summary(const AnalysisResult& result, const AnalysisContext& context);
// Writes every file into out.staging(), naming out.target() where a result gives a path; the caller
// commits `out` (made before computing, so a bad output path fails at once).
void write_analysis(OutputFolder& out, const AnalysisResult& result, const Params& params, const AnalysisContext& context);
// The same into `dir` through an OutputFolder of its own (the trial and static trial are its inputs),
// committed at the end.
void write_analysis(const std::string& dir, const AnalysisResult& result, const Params& params, const AnalysisContext& context);
// The console summary: mass, marker fit, ground forces, work, the stages' timing, the report's path.
std::string analysis_text(const AnalysisResult& result, const AnalysisContext& context, const std::string& dir);

}  // namespace hdm
