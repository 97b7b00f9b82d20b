#pragma once
// hdm view's runs (docs/view.md): calibration, pose fitting or inverse dynamics run again from the page,
// with the session's model (as edited), markers and parameters, through hdm analyze's own analysis
// (analyze_trial) and its writer (write_analysis), into a folder of their own; the result is loaded
// back as the next session, so the page shows it as it shows any analysis.
#include <functional>
#include <string>
#include <string_view>

#include "hdm/view/view_session.h"

namespace hdm {

// Where a run starts; every later stage follows it, so torques, powers and forces are always those of
// the poses shown:
//   kCalibrate  the subject calibration from the session's model (the trial and its static trial), then
//               the fit, inverse dynamics, energetics and gait, as hdm analyze;
//   kFit        the poses fitted again to the attached markers, then inverse dynamics and the rest, as
//               hdm analyze --model;
//   kId         inverse dynamics and the rest on the session's fit (fitted first, once, when the
//               session was loaded from a folder, which holds angles and not the fit itself, or its
//               model was edited since).
enum class ViewStage { kCalibrate, kFit, kId };
std::string_view to_string(ViewStage stage);
// "calibrate", "fit" or "id"; throws hdm::Error naming the three.
ViewStage parse_view_stage(std::string_view name);

// Runs from `stage`, writes the analysis into `dir` (a folder of its own, replaced whole) and returns it
// loaded as a session: run one more than the session's, its detached markers and parameters
// kept. `progress` gets (stage name, done, total) and may throw (e.g.
// Cancelled) to stop the run, which then writes nothing. Throws hdm::Error when the trial is not
// readable here or the analysis fails.
// `support` is the ground-contact model of inverse dynamics (support_name: contact, distributed,
// residual, measured-forces, the last from the trial's plates); "" keeps the analysis'.
ViewSession run_view_stage(const ViewSession& session, ViewStage stage, const std::string& dir, const std::string& support = {},
                           const std::function<void(const std::string&, int, int)>& progress = {});

// The folder of the session's next run: <runs_dir>/run-<n>.
std::string next_view_run_dir(const ViewSession& session);

}  // namespace hdm
