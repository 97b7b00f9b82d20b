#pragma once
// Gait analysis after inverse dynamics and energetics: the spatiotemporal parameters of every complete
// stride, each side's angles, moments, powers and ground forces resampled to the gait cycle (0-100% of
// a stride, 101 points) with their mean and standard deviation across strides, and the peaks a gait
// report quotes. Analysis code on the model's poses and the stages' arrays; the report only draws it.
//
// Definitions (per stride of side s, from the strike of s at t0 to its next strike at t1; o is the
// other side; d is the stride's direction of progression, the horizontal displacement of the heel of
// s from t0 to t1, as a unit vector):
//   footprint        the heel segment's centre (the foot's first contact segment) at a foot strike,
//                    on the floor plane
//   stride time      t1 - t0 (s); cadence 2 x 60 / stride time (steps per minute)
//   stride length    |footprint of s at t1 - footprint of s at t0| horizontally (m); speed = stride
//                    length / stride time (m/s)
//   step length      the step that ends the stride: (footprint of s at t1 - footprint of o at its
//                    strike inside the stride) . d (m)
//   step width       the same two footprints' distance across d (m, unsigned)
//   foot off         the first foot off of s inside the stride, in % of the stride; stance % = foot
//                    off %, swing % = 100 - stance %
//   double support   from t0 to o's foot off (initial, 0 when o was already off the floor, as in
//                    running) plus from o's strike to s's foot off (terminal, 0 when o lands after it),
//                    in % of the stride
//   foot progression the angle of the foot's long axis (heel segment centre to toe segment centre,
//                    horizontal) to d over the middle half of stance (deg), toe-out positive
// A parameter whose events are missing (no foot off of s in the stride, no strike of o) is NaN and
// counted in no mean.
//
// Curves, per side (the quantities of the side's DOF, and every midline DOF for both sides' strides):
//   <dof>_angle (deg) for every DOF, with the side suffix dropped ("knee_flexion_angle"), and
//   pelvis_tilt_angle, pelvis_list_angle, pelvis_rotation_angle (fit_output.h's pelvis angles; the
//   rotation relative to the stride's progression);
//   <dof>_moment (N m/kg): the generalized torque of inverse dynamics over body mass;
//   <dof>_power (W/kg): tau_i qdot_i; <joint>_joint_power (W/kg): the joint's power T . omega_rel;
//   grf_vertical, grf_anterior (along d), grf_medial (toward the other foot) of the side's foot, in %
//   of body weight.
// Each stride's curve is the signal linearly interpolated in time at t0 + p (t1 - t0), p = 0..100%;
// a point whose neighbours are missing (NaN, or outside the signal's times) is NaN, and the mean and
// SD at a point use the strides that have it (n).
#include <Eigen/Core>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "hdm/energetics/energetics.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

struct IdResult;
struct DynamicsResult;

inline constexpr int kGaitCyclePoints = 101;  // 0, 1, ..., 100 % of the stride

// Mean and sample standard deviation of the finite values; sd is NaN below two values, mean below one.
struct GaitStat {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
};
GaitStat gait_stat(const std::vector<double>& values);

struct StrideParameters {
  Stride stride;
  Vec3 progression_W = Vec3::UnitY();  // d: horizontal, unit
  double stride_time_s = 0.0;
  double cadence_steps_per_min = 0.0;
  double stride_length_m = 0.0;
  double speed_m_s = 0.0;
  double step_length_m = std::numeric_limits<double>::quiet_NaN();
  double step_width_m = std::numeric_limits<double>::quiet_NaN();
  double foot_off_percent = std::numeric_limits<double>::quiet_NaN();
  double stance_percent = std::numeric_limits<double>::quiet_NaN();
  double swing_percent = std::numeric_limits<double>::quiet_NaN();
  double double_support_percent = std::numeric_limits<double>::quiet_NaN();
  double foot_progression_deg = std::numeric_limits<double>::quiet_NaN();
};

// The spatiotemporal parameters of one side's strides (or of both sides' together).
struct Spatiotemporal {
  GaitStat speed_m_s, cadence_steps_per_min, stride_time_s, stride_length_m, step_length_m, step_width_m, foot_off_percent,
      stance_percent, swing_percent, double_support_percent, foot_progression_deg;
};

// One quantity of one side over the gait cycle.
struct GaitCurve {
  std::string quantity;  // e.g. "knee_flexion_angle"
  std::string side;      // "left" or "right"
  std::string unit;      // "deg", "N m/kg", "W/kg", "%BW"
  std::vector<double> mean, sd;            // kGaitCyclePoints each (NaN where n < 1, resp. n < 2)
  std::vector<int> n;                      // strides with a value at each point
  std::vector<std::vector<double>> strides;  // [stride of the side][point]
};

// A peak of one stride's curve, over a part of the cycle, summarised across a side's strides.
struct GaitPeak {
  std::string name;  // e.g. "peak_knee_flexion_swing_deg"
  std::string side;
  GaitStat value;
};

struct GaitAnalysis {
  std::vector<StrideParameters> strides;  // in the order given (complete strides only)
  Spatiotemporal left, right, both;
  std::vector<GaitCurve> curves;
  std::vector<GaitPeak> peaks;
  double body_mass_kg = 0.0;
  std::string note;  // why there is nothing ("" when there are strides)

  [[nodiscard]] const GaitCurve* find(const std::string& quantity, const std::string& side) const;
  [[nodiscard]] const Spatiotemporal& side(const std::string& name) const;  // "left", "right", else both
};

// What the gait analysis reads. track: the poses inverse dynamics ran on (DynamicsResult::track);
// events: the foot strikes and offs (DynamicsResult::events); strides: the complete strides on the
// track's clock. id, power and energetics may be null (no moments, powers or forces then).
struct GaitInput {
  const BodyModel* model = nullptr;
  const PoseTrack* track = nullptr;
  std::vector<Event> events;
  std::vector<Stride> strides;
  const IdResult* id = nullptr;
  const PowerInput* power = nullptr;  // its time_s and joint names, for the energetics' powers
  const EnergeticsResult* energetics = nullptr;
  double body_mass_kg = 0.0;  // moments, powers and forces are per kg only when > 0
};

// Throws hdm::Error when model or track is null or a stride lies outside the track's times.
GaitAnalysis analyze_gait(const GaitInput& input);

// The input every stage fills the same way (hdm id, hdm analyze): the poses inverse dynamics ran on,
// its events and strides, its result and the model's mass; power and energetics are left null.
GaitInput gait_input(const BodyModel& model, const DynamicsResult& dynamics);

// One quantity resampled to the gait cycle over the strides of `side` (others are skipped): time_s and
// values of equal length, time increasing.
GaitCurve gait_cycle_curve(const std::string& quantity, const std::string& side, const std::string& unit,
                           const std::vector<double>& time_s, const std::vector<double>& values, const std::vector<Stride>& strides);

// gait_cycle.csv: one row per curve and point, columns quantity, side, percent, mean, sd, n, unit
// (blank for NaN); written atomically. Throws hdm::Error naming the path on failure.
void write_gait_cycle_csv(const std::string& path, const GaitAnalysis& gait);

// summary.json's "spatiotemporal" ({left, right, both}: each key {mean, sd, n}, null for NaN) and
// "peaks" ({left, right}: each peak {mean, sd, n}), and "gait_strides" (one object per stride).
nlohmann::json gait_summary_json(const GaitAnalysis& gait);

// One console line: speed, cadence, stride and step length, stance and double support, per side.
std::string spatiotemporal_text(const GaitAnalysis& gait);

}  // namespace hdm
