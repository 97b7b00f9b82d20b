#pragma once
// The quality gate: plausibility checks on a result before it is presented as one. A check that fails
// means the numbers describe the software's trouble (a wrong marker set, a lost recording, a body that
// did not follow the markers), not the subject's movement. `hdm analyze`, `hdm calibrate`, `hdm ik`
// and `hdm id` exit with code 3 and write nothing when a check fails, unless `--accept-poor` is given;
// then the result is written marked as poor (summary.json "quality", the top of report.html).
//
// The limits are parameters ([quality] in the parameter file, `--set quality.max_marker_rms_mm=40`),
// so a lab can tighten or relax them and the choice is recorded in params.toml.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "hdm/dynamics/run_dynamics.h"
#include "hdm/energetics/energetics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/model_spec.h"
#include "hdm/sim/params.h"

namespace hdm {

// Checks at the door, before any computing, that name the real cause rather than a symptom later:
// some of the model's markers carry positions somewhere in the trial (not all gaps), and the matched
// markers of a frame span what a body spans (0.1-5 m; else the file's length unit is wrong). Throws
// hdm::Error naming `path`, the frame and what to do.
void check_marker_trial(const std::vector<MarkerSpec>& markers, const MarkerData& trial, const std::string& path);

struct QualityCheck {
  std::string code;     // stable: "quality.markers_matched", "quality.marker_rms", ...
  bool passed = true;
  double value = 0.0;   // what was measured, in the unit of `limit`
  std::string limit;    // the bound, in words ("<= 25 mm")
  std::string message;  // one line: what was found and what to do
};

struct QualityReport {
  std::vector<QualityCheck> checks;  // every check that was run, passed or not
  bool accepted_poor = false;        // written anyway (--accept-poor)

  [[nodiscard]] bool passed() const;
  [[nodiscard]] std::vector<const QualityCheck*> failures() const;
  void append(const QualityReport& other);
};

// The pose fit: markers matched of those expected (`markers_expected`: the model's, or the selected
// ones), marker RMS, frames where most of the matched markers are missing.
QualityReport check_fit_quality(const FitResult& fit, int markers_expected, const Params::Quality& limits);
// The markers a fit expects: the model's, or those `options.markers` selects.
int markers_expected(const BodyModel& model, const FitOptions& options);
// Inverse dynamics: a lost recording, the residual at its limit, the ground forces against the
// weight (the supports that stand on the floor), the replays aside.
QualityReport check_dynamics_quality(const DynamicsResult& dynamics, const Params::Quality& limits);
// Energetics: finite work, and the joints' power identity (sum of DOF powers = joint torque . rate).
QualityReport check_energetics_quality(const EnergeticsResult& energetics, const Params::Quality& limits);

// {"passed", "accepted_poor", "failed": [codes], "checks": [{"code", "passed", "value", "limit", "message"}]}
nlohmann::json quality_json(const QualityReport& report);
// The failed checks, one line each ("" when all passed).
std::string quality_text(const QualityReport& report);

// Exit code of a run whose result failed the gate (documented in --help and the README).
inline constexpr int kExitPoorQuality = 3;

}  // namespace hdm
