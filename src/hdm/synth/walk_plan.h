#pragma once
// A built-in kinematic plan of normal level walking: joint-angle curves over the gait cycle
// (approximating the normative sagittal curves of Winter (1991) and Perry (1992): hip, knee and ankle
// flexion, hip ab/adduction and rotation, pelvis tilt, obliquity and rotation, counter-rotating trunk,
// arm swing), so the project can make a walking trial without external data. The left side follows
// the right half a cycle later.
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

struct WalkOptions {
  int strides = 3;              // gait cycles
  double stride_time_s = 1.1;   // one gait cycle (about 109 steps per minute)
  double rate_hz = 120.0;
  double start_phase = 0.25;    // gait-cycle phase of the first frame (0 = right heel strike)
};

struct JointAngleSequence {
  double rate_hz = 0.0;
  std::vector<double> time_s;
  std::vector<Eigen::VectorXd> q;          // per frame, rad, BodyModel::dofs() order
  std::vector<Quat> root_orientation_W;    // per frame
};

// The plan's joint angles and pelvis orientation (heading +y) for every frame; the pelvis position is
// left to place_on_ground().
JointAngleSequence walk_plan(const BodyModel& model, const WalkOptions& options);

// Periodic interpolation through (phase %, value) knots, phase in [0, 100): a cubic Hermite spline with
// centred tangents, wrapping at 100 %. Exposed for tests.
double periodic_curve(const std::vector<std::pair<double, double>>& knots, double phase_percent);

}  // namespace hdm
