#pragma once
// What hdm view shows of an analysis (docs/view.md): a results folder of hdm analyze read back through
// the library (the subject model, the fitted angles, the measured markers of the trial it names, the
// ground forces, torques and powers), and laid out for the browser: a JSON description (the model's
// segments and shapes, marker names, DOF names, the plotted series) and one binary block of every
// frame's segment poses, model markers, measured markers and per-foot ground forces, as float32.
// Everything here is the library's own: the poses are forward kinematics of the written angles.
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"
#include "hdm/sim/params.h"

namespace hdm {

struct ViewSession {
  std::string results_dir;
  std::shared_ptr<const BodyModel> model;
  PoseTrack track;
  std::string trial_path;          // the analysed trial, from summary.json ("" when absent)
  MarkerData measured;             // its markers at the track's frames (empty when the trial is gone)
  std::vector<ForcePlate> feet;    // id/grf.mot per foot: right, left (empty when absent)
  TimeSeriesTable torques, power;  // id/joint_torques(_hdm).sto and power.sto (empty when absent)
  TimeSeriesTable residuals;       // id/residuals.sto (empty when absent)
  TimeSeriesTable marker_distances;  // ik/marker_distances.csv: per marker, m (empty when absent)
  // gait_cycle.csv: per quantity, its unit and per side the mean, SD and n at 0..100 % of the stride.
  nlohmann::json gait_cycle = nlohmann::json::object();
  nlohmann::json summary;          // summary.json

  // Re-fitting and runs from the page (refit_view_session, view_runs.h): the trial as read, the
  // analysis' parameters, the markers the fit ties.
  std::shared_ptr<const Trial> trial;
  Params params;
  std::vector<std::string> detached;     // model markers the last fit left untied
  std::vector<double> per_marker_rms_m;  // per model marker, from the last fit (NaN: untied or unseen)
  double marker_rms_m = 0.0;
  int run = 0;                        // 0: the analysis as written; then each re-fit
  bool kinetics_current = true;       // false once a re-fit has moved the poses from those the torques are of
  int model_edits = 0;                // edits of the model (view_edits.h) since its poses were fitted
  std::shared_ptr<const FitResult> fit;  // the last fit of this model to the trial (a run's or a re-fit's), for an ID run
  std::string static_path;            // the analysis' static trial ("" when none)
  std::string runs_dir;               // where runs from the page are written (<results>_view_runs)

  [[nodiscard]] int frames() const { return track.frames(); }
};

// Reads an hdm analyze folder. Throws hdm::Error naming the folder and what is missing (subject.toml,
// ik/angles.mot) or cannot be read; a trial, force or power file that is absent only leaves that part
// out (the description says which).
ViewSession load_view_session(const std::string& results_dir);

// The description the front end starts from; its "series" holds the names, by kind (angle_deg,
// torque_nm, power_w, grf_n), of the plottable series `series` (view_series of the same session) holds.
nlohmann::json view_description(const ViewSession& session, const nlohmann::json& series);
// Every plottable series, per frame: {"time_s": [...], "angle_deg": {dof: [...]}, "torque_nm": {column:
// [...]}, "power_w": {...}, "grf_n": {"right_vertical": [...], "left_vertical": [...]}, "residual_n" and
// "residual_nm": {the residual's force and moment columns}, "marker_error_mm": {marker: [...], "rms":
// [...]}} (null where a marker was not tied).
nlohmann::json view_series(const ViewSession& session);

// Every frame, float32 little-endian, frame after frame: per segment its position (m) and orientation
// quaternion (w x y z) in the world (z up), then each model marker (x y z), each measured marker
// (x y z, NaN where not seen), then per foot its ground force (N) and centre of pressure (m). The
// description's "layout" gives the counts.
std::string view_frames_blob(const ViewSession& session);

// The markers a fit of the session ties: the model's markers the trial has but `detached`. Throws
// hdm::Error when none would be left (the session's trial must be loaded).
std::vector<std::string> attached_view_markers(const ViewSession& session, const std::vector<std::string>& detached);

// Fits the poses again with the library's fit (fit_poses, the analysis' parameters) to the trial's
// markers but `detached` ones, as hdm ik would; the torques, powers
// and forces stay those of the analysis (kinetics_current false). Throws hdm::Error naming an unknown
// marker, or when the trial is gone or no marker would be left.
void refit_view_session(ViewSession& session, const std::vector<std::string>& detached);

}  // namespace hdm
