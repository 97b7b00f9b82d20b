#pragma once
// A built-in plan of whole-body reaching (the paper's Fig. 9): standing, the right hand reaches to a
// target in space, holds it and comes back; a target too far to touch with the feet in place is
// reached after a step forward with the right foot, as the paper's targets 5 to 8 were.
//
// Each frame's pose is solved by inverse kinematics (damped Gauss-Newton over the root and every DOF,
// warm-started from the frame before, joint limits kept): the feet's poses (flat, where they stand, or
// the stepping foot on a minimum-jerk path with a lift), the right hand's centre on a minimum-jerk
// straight line from where it hangs to the target, and the centre of mass over the support (the
// midpoint of the feet, or the stance foot while the other swings), so that the motion is
// quasi-statically balanced; a weak pull of every DOF toward the reference pose picks the pose among
// the many that reach. The phases: quiet standing, [weight onto the left foot, the right foot's step,
// the weight onto both], the reach, the hold at the target, the return, quiet standing.
#include <string>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

// Where the target is, from where the subject stands: forward of the midpoint of the two feet's
// centres along the feet, above the floor, and sideways from the right shoulder (+: to the right).
struct ReachTarget {
  double forward_m = 0.45;
  double height_m = 1.1;
  double side_m = 0.0;
};

struct ReachOptions {
  ReachTarget target;
  double rate_hz = 100.0;   // 30..2000 Hz
  double quiet_s = 0.5;     // quiet standing before and after (s)
  double reach_s = 1.0;     // the reach, and the return (s)
  double hold_s = 0.5;      // the hand at the target (s)
  double shift_s = 0.6;     // a step: the weight onto the stance foot, and back onto both (s)
  double step_s = 0.8;      // a step: the swing (s)
  double max_step_m = 0.8;  // the longest step the plan takes (m)
  double tolerance_m = 0.02;  // the hand touches the target within this distance (m)
};

struct ReachPlan {
  ReachOptions options;
  PoseTrack track;            // the poses, frame k at k / rate_hz
  Vec3 target_W = Vec3::Zero();
  Vec3 forward_W = Vec3::UnitY();  // the feet's forward direction (horizontal, unit)
  double step_m = 0.0;        // the step's length (0: no step)
  double hand_error_m = 0.0;  // the hand centre's largest distance from the target while it holds it
  double max_stance_slip_m = 0.0;  // the largest move of a foot that should stand (m)
  double max_com_offset_m = 0.0;   // the centre of mass's largest horizontal distance from its target (m)
  int reach_start_frame = 0, hold_start_frame = 0, hold_end_frame = 0;
};

// The plan for `model`, which needs segments named heel_r, heel_l (the feet: their frames are held)
// and hand_r. Throws hdm::Error for options out of range, a model without them, or a target the hand
// cannot touch even after the longest step.
ReachPlan reach_plan(const BodyModel& model, const ReachOptions& options);

// "0.45:1.1" or "0.45:1.1:0.1" (forward:height[:side], m) as a target; throws hdm::Error naming the text.
ReachTarget parse_reach_target(const std::string& text);

}  // namespace hdm
