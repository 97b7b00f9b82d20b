#pragma once
// A built-in plan of standing weight shift (the paper's Fig. 8) whose ground reaction forces, per foot,
// are known, so the estimated split of the weight between two feet can be measured without plates.
//
// The subject stands with both feet flat on the floor, as the model's reference pose places them, and
// moves the pelvis sideways over one foot, back, over the other and back, keeping the trunk upright:
// both hips ab/adduct by the same angle theta(t), in opposite senses, and both ankles invert/evert so
// that the feet stay flat; the legs stay straight, so they swing like the sides of a parallelogram
// over the fixed feet. theta(t) = theta_max sin(2 pi s) sin^2(pi s) over the shift (s from 0 to 1),
// which starts and ends at rest, with quiet standing before and after. The body is placed so that the
// right foot does not move; the plan measures how far the left one does (max_foot_slip_m).
//
// The known ground force is m (a_com - g) of the placed poses' centre of mass (accelerations by
// central differences). Its total centre of pressure balances the moment of that force about the
// centre of mass (the angular momentum, slow and small here, left out: its size is reported as
// max_cop_offset_m); it lies on the line between the two feet's centres, and splits the force between
// the feet by the lever rule, each foot's share at its own centre. Free moments are zero.
#include <string>
#include <vector>

#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

struct WeightShiftOptions {
  double seconds = 6.0;           // the whole trial (s), 2..60
  double quiet_s = 1.0;           // quiet standing before and after the shift (s), 0..10, less than half the trial
  double hip_angle_deg = 6.0;     // theta_max (deg), 0..20
  double rate_hz = 120.0;         // 60..2000 Hz
  double gravity_m_s2 = 9.81;     // as Params::world.gravity_m_s2
};

struct WeightShiftPlan {
  WeightShiftOptions options;
  PoseTrack track;                  // the placed poses, frame k at k / rate_hz
  std::vector<Vec3> com_W;          // the placed poses' centre of mass per frame (m)
  std::vector<ForcePlate> ground;   // per contact group (foot): the known load, type-0 samples at the frame rate
  std::vector<std::string> foot_names;
  double mass_kg = 0.0, weight_n = 0.0;
  double max_com_shift_m = 0.0;     // largest sideways move of the centre of mass from where it starts
  double max_foot_slip_m = 0.0;     // largest move of either foot's sole points (m)
  double max_cop_offset_m = 0.0;    // largest horizontal distance the angular momentum's rate would move the centre of pressure
  double min_foot_share = 1.0;      // smallest share of the vertical force a foot carries (0 when the body is over one foot)
};

// The plan for `model`, which needs the default model's DOF names (hip_adduction_r, ankle_inversion_r,
// ...) and two contact groups (feet), right first. Throws hdm::Error for options out of range or a
// model without them.
WeightShiftPlan weight_shift_plan(const BodyModel& model, const WeightShiftOptions& options);

}  // namespace hdm
