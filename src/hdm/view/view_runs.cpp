#include "hdm/view/view_runs.h"

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "hdm/core/error.h"
#include "hdm/io/trial_io.h"
#include "hdm/pipeline/analysis_output.h"

namespace hdm {

std::string_view to_string(ViewStage stage) {
  switch (stage) {
    case ViewStage::kCalibrate:
      return "calibrate";
    case ViewStage::kFit:
      return "fit";
    case ViewStage::kId:
      return "id";
  }
  return "?";
}

ViewStage parse_view_stage(std::string_view name) {
  for (ViewStage s : {ViewStage::kCalibrate, ViewStage::kFit, ViewStage::kId})
    if (to_string(s) == name) return s;
  fail("hdm view: '{}' is not a stage to run; give calibrate, fit or id", name);
}

std::string next_view_run_dir(const ViewSession& s) {
  return (std::filesystem::path(s.runs_dir) / fmt::format("run-{}", s.run + 1)).string();
}

ViewSession run_view_stage(const ViewSession& s, ViewStage stage, const std::string& dir, const std::string& support,
                           const std::function<void(const std::string&, int, int)>& progress) {
  if (s.trial == nullptr) fail("hdm view: the analysed trial ({}) is not readable here, so nothing can run again", s.trial_path);
  const BodyModel& model = *s.model;
  AnalysisOptions ao;
  ao.calibrate = stage == ViewStage::kCalibrate;
  // The calibration rescales to the analysis' mass; a fit or ID run keeps the model's own.
  if (ao.calibrate && s.summary.contains("mass_kg") && s.summary["mass_kg"].is_number())
    ao.calibration.mass_kg = s.summary["mass_kg"].get<double>();
  ao.fit.markers = attached_view_markers(s, s.detached);
  if (!support.empty())
    ao.dynamics.id.support = parse_support(support);
  else if (s.summary.contains("support") && s.summary["support"].is_string())
    ao.dynamics.id.support = parse_support(s.summary["support"].get<std::string>());
  if (stage == ViewStage::kId && s.fit != nullptr && s.fit->frames() == s.frames()) ao.given_fit = s.fit.get();
  std::optional<Trial> still;
  if (ao.calibrate && !s.static_path.empty()) still = read_trial(s.static_path);
  const AnalysisResult r = analyze_trial(model.spec(), *s.trial, still ? &*still : nullptr, s.params, ao, progress);
  const AnalysisContext context{s.trial_path, ao.calibrate ? s.static_path : std::string(), "hdm view (run from the page)"};
  write_analysis(dir, r, s.params, context);

  ViewSession next = load_view_session(dir);
  next.fit = std::make_shared<const FitResult>(r.fit);
  next.detached = s.detached;
  next.params = s.params;
  next.run = s.run + 1;
  next.runs_dir = s.runs_dir;
  next.static_path = s.static_path;
  return next;
}

}  // namespace hdm
