#pragma once
// Foot strikes and strides: from each foot's vertical ground force, from the C3D events a lab
// recorded, or from the motion itself (the feet's excursions against the pelvis). A stride runs from
// one foot strike to the next strike of the same foot.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

// One stride of one side: from the strike at sample start_index (time start_s) to the next strike of
// the same side at end_index (end_s). Work over a stride integrates [start_s, end_s].
struct Stride {
  std::string side;  // "left", "right"
  double start_s = 0;
  double end_s = 0;
  int start_index = 0;
  int end_index = 0;
};

// Sample indices of foot strikes in one foot's vertical ground force fz_n (N, dim time_s.size()).
// A strike is the first sample where fz rises to threshold_n or above after a swing: a swing starts
// at the sample where the force falls below threshold_n / 2 (the hysteresis), and counts only when at
// least min_swing_s (s) pass from there before the force reaches threshold_n again; an earlier rise
// ends it without a strike (a bounce, or noise near the threshold). A trial that starts in stance has
// no strike at its first sample; one that starts in swing (below threshold_n / 2) counts that swing
// as long enough, since it began before the recording. Non-finite samples are skipped.
// Throws hdm::Error when the sizes differ, the threshold is not positive or min_swing_s is negative.
std::vector<int> foot_strikes_from_force(const std::vector<double>& time_s, const Eigen::Ref<const Eigen::VectorXd>& fz_n,
                                         double threshold_n, double min_swing_s = 0.1);

// Sample indices of the "Foot Strike" events of one side ("left" or "right", matched to the event's
// context without regard to case): each event snaps to the nearest sample of time_s. Events more than
// half a sample interval outside time_s are left out with a diagnostic. Sorted, without duplicates.
std::vector<int> foot_strikes_from_events(const std::vector<double>& time_s, const std::vector<Event>& events, const std::string& side,
                                          Diagnostics* diagnostics = nullptr);

// Strides of one side from its strikes (sample indices into time_s, increasing): one stride between
// each pair of consecutive strikes. Throws hdm::Error on an index outside time_s or out of order.
std::vector<Stride> strides_from_strikes(const std::vector<double>& time_s, const std::string& side, const std::vector<int>& strikes);

// Left and right strides from the "Foot Strike" events, ordered by start time (then side).
std::vector<Stride> strides_from_events(const std::vector<double>& time_s, const std::vector<Event>& events,
                                        Diagnostics* diagnostics = nullptr);

// Foot strikes and foot offs from kinematics alone, for trials with no force plates and no events:
// the method of Zeni, Richards and Higginson (2008, Gait & Posture 27:710-714) on the fitted model, so
// it works for every marker set.
//
// Signals. Each pose is placed by forward kinematics. For each foot (a contact group whose name ends
// in "_l" or "_r"), the heel is the group's first segment and the toes its last; their centres are
// taken relative to the root segment's centre (the pelvis, standing in for Zeni's sacrum) and
// projected on the direction of progression d_W (horizontal, unit):
//   heel_m[k] = (p_heel_W - p_pelvis_W) . d_W,   toe_m[k] = (p_toes_W - p_pelvis_W) . d_W   (m).
// d_W is the pelvis's mean horizontal velocity (its displacement from the first pose to the last over
// the duration); when that speed is below treadmill_speed_m_s (a treadmill, or no walking at all) it
// is the pelvis's mean heading instead, its segment +y axis (forward, docs/model.md) projected on the
// floor. Both signals are low-passed with lowpass_zero_lag at cutoff_hz.
//
// Events. A foot strike is a maximum of heel_m (the heel at its farthest ahead), a foot off a minimum of
// toe_m (the toes at their farthest behind). An extremum counts only when it stands out from the
// signal by at least min_excursion_over_leg x the leg length (its prominence: how far the signal falls
// back on both sides, before it passes the extremum again or the trial ends; at a trial's end only the
// inner side is asked, so an event in the last frames can be found), and of two extrema of one kind
// on one foot closer than two steps (2 x min_step_s) only the larger is kept.
//
// Landing. Zeni's heel maximum comes a few frames before the force plates' strike: the heel has
// stopped moving ahead of the pelvis while still falling its last millimetres (on the BTK Plug-in Gait
// walk 4 to 6 frames at 100 Hz). So each strike moves on to the first pose, from the heel maximum on,
// whose foot's lowest contact point (contact_geometry.h) has come down landing_descent of the way from
// its height at the heel maximum to its lowest within max_landing_delay_s: a share of the foot's own
// descent, not a height, so a floor the fit puts a few mm off, a treadmill belt or a sole resting
// above its contact shapes' bottom move it no more than the foot does. Foot offs are Zeni's.
// The leg length is the root segment's height in the model's reference pose
// (BodyModel::reference_root_position_W).
//
// The gait rule. The events are reported only when all of these hold; otherwise the motion is not
// cyclic gait (standing, reaching, a range-of-motion trial, punching), no events and no strides are
// reported and the result's diagnostics say which rule failed, with its numbers (code "not_gait"):
//   1. at least min_strikes foot strikes (enough for one complete stride);
//   2. alternation: in time order, foot strikes and foot offs alternate, the strikes alternate sides
//      and the offs alternate sides (walking: right strike, left off, left strike, right off; running
//      with flight phases also passes);
//   3. regular steps: every step time (from a strike to the next, opposite strike) lies within
//      [min_step_s, max_step_s] and within max_step_time_deviation of their median;
//   4. antiphase: the correlation of the left and right heel signals is at most max_side_correlation
//      (in gait the feet swing in turn; when the trunk leans or sways both move together).
struct KinematicEventOptions {
  double cutoff_hz = 6.0;                // zero-lag low-pass of the excursion signals (Hz)
  double treadmill_speed_m_s = 0.2;      // below this mean pelvis speed the heading gives the direction
  double min_excursion_over_leg = 0.15;  // an extremum's prominence, as a fraction of the leg length
  double min_step_s = 0.25;              // shortest plausible step (s); one foot's extrema are >= 2 steps apart
  double max_step_s = 2.0;               // longest plausible step (s)
  int min_strikes = 3;
  double max_step_time_deviation = 0.4;  // largest |step - median| / median
  double max_side_correlation = -0.3;
  double landing_descent = 0.65;     // a strike waits until the sole has come down this share of its last descent (0..1; 0 keeps Zeni's frame)
  double max_landing_delay_s = 0.1;  // ... looking at most this long after the heel's maximum (s); 0 keeps Zeni's frame
};

// One foot's signals and events.
struct FootExcursion {
  std::string side;          // "left" or "right"
  int contact_group = -1;    // index into BodyModel::contact_groups()
  int heel_segment = -1;     // the group's first segment
  int toe_segment = -1;      // the group's last segment
  Eigen::VectorXd heel_m;    // heel ahead of the pelvis along the progression, low-passed (m, dim frames)
  Eigen::VectorXd toe_m;     // the same for the toes
  std::vector<int> strikes;  // pose indices of the foot strikes (empty when the motion is not gait)
  std::vector<int> offs;     // pose indices of the foot offs (likewise)
  double floor_z_m = 0.0;    // the foot's floor level: 10th percentile of its lowest contact point's height (m)
};

struct KinematicEvents {
  bool gait = false;  // the gait rule held
  // Foot strikes ("Foot Strike") and offs ("Foot Off") with context "Left" or "Right", time_s on the
  // track's clock (PoseTrack::time_s of the event's pose), in time order; empty when not gait.
  std::vector<Event> events;
  std::vector<int> event_frames;  // pose index of each event (same order as events)
  // Complete strides only, each from a strike to the next strike of the same side (strides_from_strikes
  // on the track's times): the partial strides before the first strike and after the last are not
  // strides. Empty when not gait.
  std::vector<Stride> strides;
  std::array<FootExcursion, 2> feet;      // left, right
  Vec3 progression_W = Vec3::UnitY();     // d_W (unit, horizontal)
  bool progression_from_heading = false;  // the pelvis barely moved: the heading gave d_W
  double pelvis_speed_m_s = 0.0;          // mean horizontal pelvis speed
  double leg_length_m = 0.0;
  double side_correlation = 0.0;  // of the left and right heel signals
  std::string verdict;            // one line: the rule that decided, with its numbers
  Diagnostics diagnostics;        // "gait_events" (info) when gait, "not_gait" (info) when not
};

// Kinematic foot strikes and offs of a pose track (as above). Throws hdm::Error when the track is not
// usable with the model (check_track: rate, DOF count, non-finite poses; at least 3 frames), when the
// model has not exactly one left and one right foot (contact groups named "..._l" and "..._r"), when
// the pelvis's heading is vertical in every pose (no forward direction), or when an option is out of
// range (cutoff not in (0, 0.802 x rate / 2), steps not 0 < min_step_s < max_step_s, min_strikes < 2).
KinematicEvents kinematic_gait_events(const BodyModel& model, const PoseTrack& track, const KinematicEventOptions& options = {});

// Double-support frames from foot events (C3D's or kinematic_gait_events'): 1 from a foot strike of one
// side up to, not including, the next foot off of the other side, when no other event comes between
// them (in running, a strike is followed by its own foot's off: no double support). Each event snaps
// to the nearest sample of time_s as foot_strikes_from_events does; events outside the trial are left
// out with a diagnostic. A double support whose strike or off lies outside the trial is not marked.
// Returns one value per sample of time_s.
std::vector<std::uint8_t> double_support_mask(const std::vector<double>& time_s, const std::vector<Event>& events,
                                              Diagnostics* diagnostics = nullptr);

}  // namespace hdm
