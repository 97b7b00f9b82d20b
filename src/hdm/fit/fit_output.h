#pragma once
// What `hdm ik` writes, as tables the library can also hand to other stages:
//   angles.mot / angles.csv   pelvis_tx/ty/tz (m), pelvis_tilt/list/rotation and the 48 DOF (degrees
//                             in the .mot, which says inDegrees=yes; radians in the CSV)
//   root_pose.csv             pelvis position (m) and orientation quaternion per frame
//   model_markers.trc         the model's marker points (OpenSim TRC, y up, mm)
//   marker_distances.csv      per marker and frame, model-to-measured distance (m), blank when released
//   ik_summary.json           the figures and the diagnostics
//
// Pelvis angles: R_W_pelvis = Rz(rotation) * Rx(tilt) * Ry(list) in the world frame (z up): rotation
// turns the pelvis to the left, tilt is posterior tilt (front up) and list lowers the right side; the
// rotation is unwrapped over time. The decomposition only breaks for a pelvis tilted 90 deg.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/opensim_coordinates.h"

namespace hdm {

// (tilt, list, rotation) in rad of one pelvis orientation, as documented above.
Vec3 pelvis_angles(const Quat& q_W_pelvis);
Quat pelvis_orientation(const Vec3& tilt_list_rotation);

// Angles of a pose track, at its times: 6 pelvis columns then the model's DOF.
TimeSeriesTable joint_angle_table(const BodyModel& model, const PoseTrack& track, bool degrees);
// The same poses in OpenSim's coordinates (model/opensim_coordinates.h): degrees, the pelvis
// translations in the y-up ground (m), pelvis_rotation unwrapped over time; inDegrees=yes.
TimeSeriesTable opensim_angle_table(const BodyModel& model, const PoseTrack& track);
// Back from such a table (degrees when table.in_degrees) to a track: its rate from the time column
// (rows - 1 over the time span), its start the first time; absent DOF columns are zero (a warning) and
// a table without pelvis columns leaves the root at the origin. A table in OpenSim's coordinates
// (opensim_angle_table's) is read through them (OpenSimCoordinates::pose), and needs the coordinates
// that complete hdm's body (an OpenSim model's own IK result lacks them: refused, naming them). Throws
// naming `name` for fewer than two rows, a time column that does not increase, no DOF column, or a
// non-finite value.
PoseTrack track_from_angle_table(const BodyModel& model, const TimeSeriesTable& table, const std::string& name, Diagnostics& diagnostics);

TimeSeriesTable root_pose_table(const FitResult& fit);
MarkerData model_marker_data(const FitResult& fit);  // numbered from the fit's first file frame
TimeSeriesTable marker_distance_table(const FitResult& fit);

// ik_summary.json: frames, frames_flagged, marker_rms_m, marker_max_m, per_marker_rms_m, settle_steps,
// fps and more, with the diagnostics.
nlohmann::json fit_summary_json(const BodyModel& model, const FitResult& fit, const std::string& trial_path);

// Writes every file listed above into `dir` (created if needed).
// `summary` (fit_summary_json and whatever the caller adds: its provenance) is written as ik_summary.json.
// With CoordinateConvention::kOpenSim, angles.mot holds OpenSim's coordinates and the hdm angles go to
// angles_hdm.mot (what `hdm id` reads: OpenSim's coordinates do not carry every hdm DOF).
void write_fit_outputs(const std::string& dir, const BodyModel& model, const FitResult& fit, const std::string& trial_path,
                       const nlohmann::json& summary, CoordinateConvention coordinates = CoordinateConvention::kHdm);

}  // namespace hdm
