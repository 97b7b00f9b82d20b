#pragma once
// The dynamics recipe every stage shares (hdm id, hdm analyze, the experiments, hdm bench): fitted
// poses low-passed, put on the floor when the support stands on it, inverse dynamics, the forward
// replay, and recorded force plates applied (Support::MeasuredForces) or compared with the estimate
// (the floor supports). One call, so that a stage run alone gives the numbers `hdm analyze` gives.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/dynamics/floor_alignment.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/plate_comparison.h"
#include "hdm/dynamics/plate_coverage.h"
#include "hdm/dynamics/replay.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"
#include "hdm/sim/params.h"

namespace hdm {

struct DynamicsOptions {
  IdOptions id;               // the support, motors and step checks (id.ground_loads is filled from `plates`)
  double filter_hz = 6.0;     // zero-lag low-pass of the fitted angles before inverse dynamics (Hz; 0: off)
  // The cutoff instead, with the floor supports, for a motion with flight phases (running, hopping:
  // Flight, found by snap_to_floor on the angles low-passed at filter_hz). Against known forces a
  // synthetic run's per-foot RMSE was 18.8% of body weight at 6 Hz and 11.8% at 10 Hz, on the real
  // walks 6 Hz is the best (docs/dynamics.md). Equal to filter_hz: one cutoff for every motion.
  double flight_filter_hz = 10.0;
  bool align_floor = true;    // floor supports: find the floor under the stance feet and move it to z = 0
  bool flatten_feet = false;  // floor supports: first turn each foot so that its sole lies flat in stance
  bool replay = true;         // the two forward replays of the recovered torques (replay.h)
  // Recorded plates: applied to the feet with Support::MeasuredForces; compared with the estimate (not
  // used) with the floor supports.
  RecordedPlates plates;
  // The trial's foot events (C3D EVENT), for the feet in stance under the plates; empty: the events
  // found from the motion (gait_events.h).
  std::vector<Event> events;
  // With plates: true (--window plates) compares them, and computes energetics when they are applied,
  // only over plates_cover_s, the longest window where every foot in stance stands on a plate; false
  // (--window all) over the whole trial.
  bool window_plates = true;
};

struct DynamicsResult {
  PoseTrack track;                          // what inverse dynamics ran on: filtered, on the floor
  std::optional<ContactPreparation> floor;  // the floor supports with align_floor
  IdOptions id_options;                     // as run: the plates at the frames, the ground velocity found
  IdResult id;
  std::optional<ReplayResult> replay;       // through the contacts, with the weak live residual (replay.h)
  std::optional<ReplayResult> consistency;  // every recovered load applied again, no contacts
  std::vector<ForcePlate> plates_at_frames;  // the recorded plates at the track's frames (applied or compared)
  std::optional<PlateComparison> plate_comparison;
  std::optional<PlateCoverage> plate_coverage;  // with plates: the feet in stance they carry (plates_cover_s)
  // Foot events: the trial's (options.events) or found from the motion (events_source "trial" or
  // "motion"; none for a motion that is not gait), the complete strides they make, and how many
  // double-support frames the motion's own events mark (the trial's when the motion is not gait) and
  // in what share of those both feet carry >= 5% of body weight.
  std::vector<Event> events;
  std::string events_source;
  std::vector<Stride> strides;
  int double_support_frames = 0;
  double both_feet_loaded_fraction = 0.0;
  double filter_hz = 0.0;       // the cutoff the angles were low-passed at (options.filter_hz or flight_filter_hz)
  std::vector<Flight> flights;  // the flight phases found (floor supports), in track frames
  double id_seconds = 0.0;      // wall time of filtering, floor and inverse dynamics
  double replay_seconds = 0.0;  // of the replay
  Diagnostics diagnostics;      // the floor, the plates, inverse dynamics and the replay
};

// Slowest capture inverse dynamics accepts: below it a step spans a large part of a heel strike and
// the accelerations are guesses.
inline constexpr double kMinDynamicsRateHz = 30.0;
// Throws hdm::Error naming `what` (a file, or the stage) when `rate_hz` is below kMinDynamicsRateHz.
void check_dynamics_rate(double rate_hz, const std::string& what);

// Throws hdm::Error for unusable input (fewer than 3 frames, non-finite angles, a floor tilted more than
// 5 degrees, MeasuredForces without plates); `progress` gets (steps done, steps total) of the inverse
// dynamics.
// The two replays in two lines of console text ("" without them).
std::string replay_text(const DynamicsResult& result);
// The ground forces, gait events and sagittal leg moments in console lines.
std::string ground_text(const DynamicsResult& result);
// One replay's figures as a phrase (the CLI's lines and the report's table).
std::string consistency_replay_text(const ReplayResult& consistency);
std::string contact_replay_text(const ReplayResult& through_contacts, double duration_s);

DynamicsResult run_dynamics(const BodyModel& model, const Params& params, const PoseTrack& fitted, const DynamicsOptions& options,
                            const std::function<void(int, int)>& progress = {});

}  // namespace hdm
