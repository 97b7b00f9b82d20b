#pragma once
// Forward dynamics replays of what inverse dynamics recovered (paper steps 3 and 5), from the first
// frame's state with the motors and the stops off, each frame's recovered joint torques (their
// actuated part: the joints carry the rest) applied in their parent segment's frame:
//
// - replay_consistency: the step's ground loads (per contact segment, as inverse dynamics found them,
//   fixed in the world where they acted) and the residual wrench applied as loads, no contacts: the
//   recovered quantities, together, must reproduce the motion inverse dynamics reached. Open loop that
//   holds to round-off for a few frames only: a loaded toe or foot under a prescribed push is a strut
//   that buckles, and round-off grows about a hundredfold every five frames (CMU 02_01:
//   docs/dynamics.md). So each DOF also has a servo toward the recovered motion of at most
//   dynamics.replay_servo_limit_nm (1 N m): it cannot hide a torque wrong by more than that, and what
//   it carried (servo_max_nm) is reported beside the drift, with how long the open-loop replay held.
// - replay_through_contacts: the torques feed-forward, the real foot contacts and the same weak, limited
//   pelvis residual as contact-mode inverse dynamics (Params::residual, live, toward the fitted pelvis):
//   does the body walk the recording on its own feet? How long it follows (the RMS angle drift under
//   0.1 rad) says how well the torques and the contact model agree.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"
#include "hdm/sim/params.h"

namespace hdm {

struct ReplayResult {
  std::vector<double> time_s;      // frames, the track's clock
  Eigen::MatrixXd drift_rad;       // frames x D: replayed minus target angle (NaN after a fall)
  Eigen::VectorXd drift_rms_rad;   // frames: RMS over DOF
  Eigen::VectorXd pelvis_drift_m;  // frames: pelvis position error
  double replay_drift_rad = 0.0;   // RMS over DOF at the end (or when it fell)
  double max_drift_rad = 0.0;      // the largest RMS over DOF over the frames replayed
  // Time (s from the first frame) the RMS drift stayed under follow_rad (0.1 rad): the whole duration
  // when it never passed it.
  double followed_s = 0.0;
  double fell_at_s = -1.0;  // first time (track clock) the pelvis dropped below half its height or the solver failed (-1: never)
  int fell_at_frame = -1;
  std::string failure;  // the solver's error when it failed, "" otherwise
  int frames_replayed = 0;
  // Consistency replay only: the servo's limit, the largest and the RMS torque it applied on a joint
  // (N m), and the time the same replay without a servo stayed within follow_rad.
  double servo_limit_nm = 0.0;
  double servo_max_nm = 0.0;
  double servo_rms_nm = 0.0;
  double open_loop_followed_s = 0.0;
  Diagnostics diagnostics;  // replay.fell / replay.failed, naming the frame
};

inline constexpr double kReplayFollowRad = 0.1;

// `track` must be the poses that produced `id`.
ReplayResult replay_consistency(const BodyModel& model, const Params& params, const PoseTrack& track, const IdResult& id);
ReplayResult replay_through_contacts(const BodyModel& model, const Params& params, const PoseTrack& track, const IdResult& id);

}  // namespace hdm
