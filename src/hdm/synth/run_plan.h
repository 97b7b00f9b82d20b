#pragma once
// A built-in plan of level running whose ground reaction forces are known exactly, so the estimated
// forces of a running trial can be measured without force plates.
//
// The whole-body centre of mass follows a path made from the ground force, and the body's pose is
// fitted around it:
//  - Timing: strides of two steps; each step is one foot's stance (duty factor x stride time, shorter
//    than half a stride) and a flight phase, so a stride has two flight phases and no double support.
//    The trial starts and ends in the middle of a flight phase; the right foot lands first.
//  - Vertical: in stance the ground pushes with a half-sine of the stance time whose mean over a step
//    is the body weight (peak = weight x pi x step time / (2 x stance time)); in flight the centre of
//    mass is ballistic (z'' = -g). Touchdown and take-off heights are equal, so every step repeats.
//  - Horizontal: the spring-mass runner (Blickhan 1989; McMahon and Cheng 1990): the force points from
//    the centre of pressure at the centre of mass, F_h = F_z (c_h - p_h) / c_z, with the centre of
//    pressure p moving along the foot (heel to toe for a rearfoot strike, a little along the forefoot
//    for a forefoot strike) and standing at the step-width offset sideways. Each stance is symmetric
//    about its middle, so the forward force brakes and then propels with zero net impulse, the speed
//    returns to its touchdown value and the mean speed is the one asked; sideways the centre of mass
//    sways between the feet.
//  - Pose: joint angles from running-literature curves (below), the pelvis placed so that the model's
//    centre of mass (center_of_mass_W) is exactly on the planned path; in stance the stance leg's hip
//    flexion, hip adduction and knee flexion are corrected so that the foot lands on its planned
//    centre of pressure, its lowest point stays on z = 0 and the point touching the floor does not
//    slide (it rolls: heel, foot flat, toes), the ankle keeping the foot at its planned pitch. The
//    corrections fade smoothly to the literature curves in swing, so the foot lands and leaves the
//    floor with the rest of the body's velocity, not with an impact; the rate at toe off is carried
//    into swing only as far as it keeps the hip and knee inside their ranges.
//  - Angular momentum: the force points through the centre of mass, so the angular momentum about it
//    must stay constant in pitch and roll, in flight and in stance. The curves' limbs change it (by up
//    to 13 kg m^2/s within a step, hundreds of N m), so the whole body pitches and rolls against them
//    (a few degrees, as a runner's trunk and pelvis do), the stance corrections solved again under the
//    turned body, round by round, until the momentum varies by less than 0.1 kg m^2/s (a few N m of
//    change; the report measures what is left). About the vertical the stance foot's free moment
//    supplies the change; in flight the curves' twist is left unbalanced (max_flight_moment_nm), a
//    moment about the vertical that no estimate of the vertical force depends on.
// The known ground force is then m (a_com - g) on the stance foot and zero in flight, exact for the
// placed poses' centre of mass, at the planned centre of pressure under the foot, within a few
// centimetres of the one the placed poses' pitch and roll momentum needs (max_cop_offset_m). Before
// touchdown the stance corrections are faded in by value only, so the legs' joint angles turn a corner
// at touchdown (the centre of mass does not).
//
// Joint-angle curves (right side, % of the gait cycle from right foot strike, toe off at 35 % for the
// default duty factor and shifted smoothly for others) follow the shapes reported for running at about
// 3-4 m/s (Novacheck 1998; Dugan and Bhat 2005; Fukuchi et al. 2017): the hip flexed about 30 deg at
// contact, extending through stance to about -10 deg just after toe off and flexing to about 40 deg
// in late swing; the knee flexed about 20 deg at contact, about 40 deg in mid-stance and 90 deg in
// swing; the ankle dorsiflexing to about 20 deg in mid-stance and plantarflexed about 20 deg at toe
// off; an anteriorly tilted pelvis with small obliquity and rotation, a trunk leaning forward about
// 8 deg and counter-rotating, and arms swinging against the legs with the elbows flexed about 90 deg.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/pose_track.h"

namespace hdm {

enum class FootStrike {
  kRearfoot,  // the heel lands, the foot rolls flat and pushes off from the toes
  kForefoot,  // the forefoot lands and carries the whole stance, the heel just clear of the floor
};

// "rearfoot", "forefoot".
std::string_view foot_strike_name(FootStrike strike);
// The inverse of foot_strike_name; throws hdm::Error naming the accepted words.
FootStrike parse_foot_strike(std::string_view name);

struct RunOptions {
  double speed_m_s = 3.5;          // mean forward speed (+y), 1..8 m/s
  double step_frequency_hz = 2.9;  // steps per second, two per stride (174 steps per minute), 1.5..4.5
  double duty_factor = 0.35;       // one foot's stance time over the stride time, 0.22..0.42
  int strides = 3;                 // 1..100
  double rate_hz = 120.0;          // 60..2000 Hz
  FootStrike strike = FootStrike::kRearfoot;
  double step_width_m = 0.08;  // sideways distance between the right and the left centre of pressure, 0..0.3 m
  double gravity_m_s2 = 9.81;  // as Params::world.gravity_m_s2
};

// The step timing of a plan (s). Throws hdm::Error, naming the option and its range, for options out
// of range.
struct RunTiming {
  double stride_s = 0.0;  // two steps
  double step_s = 0.0;    // one stance and one flight
  double stance_s = 0.0;  // duty factor x stride
  double flight_s = 0.0;  // step - stance, > 0
  double first_touchdown_s = 0.0;  // the right foot's; half a flight after the trial's start
};
RunTiming run_timing(const RunOptions& options);

// One foot's contact with the floor: touchdown and toe off (s, trial time).
struct FootStance {
  int foot = 0;  // contact group (BodyModel::contact_groups())
  double touchdown_s = 0.0;
  double toe_off_s = 0.0;
};

// What the plan's placed poses reach, measured on them (not the solver's own tolerances).
struct RunPlanReport {
  double max_stance_slip_m = 0.0;    // largest horizontal move, frame to frame, of the point the stance foot touches the floor with
  double max_stance_height_m = 0.0;  // largest |height| of the stance foot's lowest point in stance (0: on the floor)
  double min_clearance_m = 0.0;      // lowest height of a foot out of stance, over those frames (> 0: above the floor)
  // Largest horizontal distance, while the vertical force is over 20 % of the weight, between the
  // planned centre of pressure (the one given) and the one the placed poses' rate of change of angular
  // momentum about the centre of mass would need: how far the moments are from balance.
  double max_cop_offset_m = 0.0;
  // Largest horizontal distance of the given centre of pressure outside the footprint of the stance
  // foot (the convex hull of its sole points within 5 mm of the floor), over the same frames: 0 when
  // every force could come from the foot's own contact.
  double max_cop_outside_foot_m = 0.0;
  // Largest |dH/dt| about the centre of mass in flight (N m): the moment no ground supplies. A body
  // in flight keeps its angular momentum, so this is what the literature curves leave unbalanced.
  double max_flight_moment_nm = 0.0;
  // Of that, the part about horizontal axes (pitch and roll), which the whole body's turn balances;
  // the rest is about the vertical (the curves' legs and arms do not cancel their twist).
  double max_flight_tilt_moment_nm = 0.0;
  // Largest |free moment| the known forces carry in stance (N m): the twist about the vertical the
  // stance foot's friction supplies.
  double max_free_moment_nm = 0.0;
  double max_correction_rad = 0.0;  // largest correction of the literature hip flexion, knee flexion or hip adduction
  int iterations = 0;               // rounds of the two legs' corrections until they agree
  // Largest turn of the whole body (rad, about horizontal axes) away from the curves' pelvis that keeps
  // the angular momentum about the centre of mass constant in pitch and roll, and the rounds of turn
  // and corrections it took.
  double max_turn_rad = 0.0;
  int turn_rounds = 0;
  // The least share (0..1) of a stance's last rate and acceleration of the corrections carried into
  // swing: 1 unless carrying them all would take the hip or knee within 3 deg of its range's end.
  double min_swing_rate_carried = 1.0;
};

struct RunPlan {
  RunOptions options;
  RunTiming timing;
  PoseTrack track;  // the placed poses, frame k at k / rate_hz
  // The planned centre of mass per frame (m, m/s, m/s^2, world): the placed poses' centre of mass is
  // on it to round-off.
  std::vector<Vec3> com_W;
  std::vector<Vec3> com_velocity_W;
  std::vector<Vec3> com_acceleration_W;
  // Per contact group (foot): the known ground force on it (N), centre of pressure on the floor (m,
  // the planned one; NaN while the foot carries nothing), free moment about the vertical through it
  // (0, N m) and moment about the world origin (N m), sample k = frame k (type-0 plates at the frame
  // rate).
  std::vector<ForcePlate> ground;
  std::vector<std::string> foot_names;             // the contact groups' names, as `ground`
  std::vector<FootStance> stances;                 // in time order, all within the trial
  std::vector<std::pair<double, double>> flights;  // (start, end) s, the first and last cut by the trial's ends
  double mass_kg = 0.0;
  double weight_n = 0.0;
  double peak_vertical_force_n = 0.0;
  RunPlanReport report;
};

// The plan for `model`, which needs the default model's DOF names (hip_flexion_r, ...) and its heel_r,
// heel_l segments in two contact groups. Throws hdm::Error for options out of range, a model without
// those names, or poses the stance corrections cannot reach (the message names the time and the foot).
RunPlan run_plan(const BodyModel& model, const RunOptions& options);

}  // namespace hdm
