#pragma once
// What `hdm id` writes (all SI; tables are OpenSim .sto/.mot, y up where OpenSim expects it):
//   joint_torques.sto     generalized torque per DOF, `<dof>_moment` (N·m); with --coordinates opensim,
//                         OpenSim's `<coordinate>_moment` (N·m) and `pelvis_t*_force` (N, y-up ground),
//                         and the hdm DOF's in joint_torques_hdm.sto
//   grf.mot               ground reaction per foot in OpenSim's per-foot layout (y up): r_ground_force_vx..,
//                         r_ground_force_px.. (COP, m), r_ground_torque_x.. (free moment, N·m), then l_...
//   joint_reactions.sto   per joint, the force (N) and torque (N·m, about the joint centre) the parent
//                         exerts on the child, world frame z up: `<joint>_on_<child>_fx` .. `_mz`
//   residuals.sto         residual along tx ty tz (N) and pitch roll yaw (N·m), 0/1 saturation flags, and
//                         the pelvis position (m) and orientation (rad) error at the end of each step
//   replay.sto            forward replay through the contacts: drift RMS over DOF (rad), pelvis drift (m), per DOF drift
//   replay_consistency.sto  the consistency replay (every recovered load applied again), the same columns
//   id_summary.json       the figures and the diagnostics
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/plate_comparison.h"
#include "hdm/dynamics/replay.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/energetics/energetics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/opensim_coordinates.h"

namespace hdm {

// The energetics stage's input from an inverse-dynamics result: torques and rates per DOF, each
// joint's torque and relative angular velocity, the residual wrench and the pelvis twist.
PowerInput power_input(const IdResult& id, double body_mass_kg);

TimeSeriesTable joint_torque_table(const IdResult& id);
// The generalized forces of OpenSim's coordinates (model/opensim_coordinates.h) per step, each at the
// pose the step starts from (the low-passed track the dynamics ran on).
TimeSeriesTable opensim_moment_table(const BodyModel& model, const DynamicsResult& dynamics);
TimeSeriesTable grf_foot_table(const IdResult& id);
TimeSeriesTable joint_reaction_table(const BodyModel& model, const IdResult& id);
TimeSeriesTable residual_table(const IdResult& id);
TimeSeriesTable replay_table(const BodyModel& model, const ReplayResult& replay);

// id_summary.json: frames, mean_vertical_grf_over_weight, residual_force_rms_n, residual_torque_rms_nm,
// residual_saturated_fraction, replay_drift_rad, fps and more, with the diagnostics.
// `plates`: contact mode against the trial's unused force plates (compare_with_plates), if any.
// With the dynamics recipe's replays and plate comparison: support, peak_vertical_grf_over_weight,
// replay_consistency_drift_rad (the largest RMS drift of the consistency replay), replay_contact_followed_s
// (how long the replay through the contacts stayed within 0.1 rad), the stops' and the bounds' figures.
nlohmann::json id_summary_json(const DynamicsResult& dynamics, const std::string& source);
// The keys id_summary.json and summary.json share (null where not known): the replays'
// (replay_drift_rad, replay_contact_followed_s, replay_consistency_drift_rad,
// replay_consistency_servo_max_nm, replay_consistency_open_loop_followed_s), the gait events'
// (events_source, strides: complete strides, 0 for a motion that is not gait;
// both_feet_loaded_fraction: of the double-support frames, the share where both feet carry >= 5% of
// body weight) and the plates' (plates_cover_s: [start, end] s or null).
nlohmann::json dynamics_summary_json(const DynamicsResult& dynamics);

// Writes every file listed above into `dir` (created if needed), with `summary` (id_summary_json and
// whatever the caller adds: its provenance) as id_summary.json.
void write_id_outputs(const std::string& dir, const BodyModel& model, const DynamicsResult& dynamics, const nlohmann::json& summary,
                      CoordinateConvention coordinates = CoordinateConvention::kHdm);

}  // namespace hdm
