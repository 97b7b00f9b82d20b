#pragma once
// Physics-based inverse dynamics (paper §2.4, brief §1.2-1.3). No markers: from a joint-angle
// sequence the model starts in the first frame's pose with the velocity that reaches the second, then
// each step every joint is driven by velocity motors to the next frame's angles (joints CFM
// dynamics.joint_cfm, motors dynamics.motor_cfm) while the feet touch the ground and a weak,
// limited residual joint holds the pelvis toward its fitted pose. The constraint forces the dense
// solver (dWorldStep, never QuickStep) finds are the joint torques, the joint reaction forces and the
// ground reaction forces.
//
// Generalized torques: tau_i = T . a_i, with T the net 3-D joint torque (every ODE joint between the
// two segments, about the joint centre) and a_i the i-th column of the rate map of the joint at the
// start of the step; then sum_i tau_i qdot_i = T . omega_rel exactly.
//
// Row k of every per-step table describes the step from frame k to frame k + 1 (k = 0 .. frames-2),
// stamped with frame k's time.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/sim/params.h"

namespace hdm {

// The `distributed` contact model (ground_forces.h): how available a sole point is to carry load.
struct GroundForceOptions {
  double full_height_m = 0.01;   // a sole point this close to the floor is fully available
  double zero_height_m = 0.04;   // from this height up it carries nothing
  double full_speed_m_s = 0.3;   // horizontal speed (against the ground) under which a point is fully available
  double zero_speed_m_s = 1.0;   // and from which on it carries nothing (a swinging foot skimming the floor)
  // Velocity of the ground (m/s, world): a treadmill belt's. Not given: estimated from the trial
  // (estimate_ground_velocity), zero for overground walking.
  std::optional<Vec3> ground_velocity_W;
  double friction = 1.0;      // Coulomb mu of the linearized (4-sided, inscribed) cone
  double moment_arm_m = 0.1;  // weighs torque rows against force rows: 1 N m unmatched counts as 10 N
  double spread = 1e-6;       // weight of the load-spreading term against an unmatched newton squared
  double load_change_n_per_s = 1000.0;  // how fast a point's force may change before it costs (0: free)
};

struct IdOptions {
  bool contacts = true;  // foot-ground contact (off in measured-force mode)
  // Contact mode with the `distributed` contact model instead of ODE's contact solver: the pelvis is
  // held on its fitted path, the whole-body wrench the motion needs is shared out over the sole points
  // that can carry it (ground_forces.h), and the joint torques follow with those loads applied.
  bool distributed = false;
  GroundForceOptions ground;
  // Shipped: the motors have no force limit (equality rows, the dense solver is faster) and a torque
  // over dynamics.motor_fmax_nm is reported as a diagnostic; false: the paper's force-limited motors.
  bool unlimited_motors = true;
  // Measured-force mode: these plates (already at the angle rate, sample j = frame j) are applied to
  // the foot nearest their centre of pressure, contacts are off and the residual has all six DOF.
  std::vector<ForcePlate> force_plates;
  bool measured_forces = false;
  double plate_min_force_n = 20.0;  // a plate carrying less is not applied
  // Every n-th step is checked by rewinding and stepping again with the recovered torques and no
  // motors (0: no check).
  int step_check_every = 10;
};

// A virtual plate of the distributed contact model is applied down to this force (N); recorded plates
// use IdOptions::plate_min_force_n, which keeps their noise off the feet.
inline constexpr double kVirtualPlateMinForceN = 1e-3;

struct IdResult {
  double rate_hz = 0.0;
  double weight_n = 0.0;
  std::vector<double> time_s;            // per step
  std::vector<std::string> dof_names;    // D
  std::vector<std::string> joint_names;  // J
  std::vector<std::vector<int>> joint_dofs;
  Eigen::MatrixXd tau_nm;                                     // steps x D, generalized torques (N m)
  Eigen::MatrixXd qdot_rad_s;                                 // steps x D, the DOF rates of the step
  Eigen::MatrixXd joint_torque_W;                             // steps x 3J, net joint torque on the child about the joint centre
  Eigen::MatrixXd joint_force_W;                              // steps x 3J, reaction force the parent exerts on the child (N)
  Eigen::MatrixXd actuated_torque_W;                          // steps x 3J, the part along the DOF (motors and stops)
  Eigen::MatrixXd omega_rel_W;                                // steps x 3J, child minus parent angular velocity (rad/s)
  std::vector<std::string> foot_names;                        // contact groups
  std::vector<int> foot_segments_first;                       // per foot: its first segment (where measured loads go)
  std::vector<Eigen::MatrixXd> grf_W;                         // per foot: steps x 3 (N), contact or applied plates
  std::vector<Eigen::MatrixXd> cop_W;                         // per foot: steps x 3 (m), NaN when the foot carries nothing
  std::vector<Eigen::VectorXd> free_moment_nm;                // per foot: steps, about the vertical through the COP
  Eigen::MatrixXd residual;                                   // steps x 6, along tx ty tz (N) and pitch roll yaw (N m)
  Eigen::MatrixXd residual_force_W;                           // steps x 3
  Eigen::MatrixXd residual_torque_W;                          // steps x 3
  Eigen::Matrix<bool, Eigen::Dynamic, 6> residual_saturated;  // steps x 6
  Eigen::MatrixXd pelvis_twist;                               // steps x 6: linear (m/s) and angular (rad/s) velocity
  std::vector<Pose> achieved;                                 // frames: the poses the model reached
  double tracking_max_rad = 0.0;                              // worst |achieved - target| angle over frames and DOF
  double tracking_rms_rad = 0.0;
  Eigen::VectorXd pelvis_position_error_m;       // frames: |achieved - target| pelvis position
  Eigen::VectorXd pelvis_orientation_error_rad;  // frames
  // What the feet and the tilt residual must hold: the pelvis's tilt from vertical against the fitted
  // one (heading apart) and its height. The floor is the same everywhere and in every direction, so
  // a model that walks a few cm behind or turned from the recording meets the same ground forces and
  // joint torques; contact mode is lost only when tilt or height are (id.lost_track).
  Eigen::VectorXd pelvis_tilt_error_rad;  // frames
  Eigen::VectorXd pelvis_height_error_m;  // frames, achieved - target
  int lost_track_frame = -1;              // first frame with tilt error > 0.1 rad or |height error| > 5 cm

  double mean_vertical_grf_over_weight = 0.0;
  double residual_force_rms_n = 0.0;         // RMS over steps of |residual force|
  double residual_torque_rms_nm = 0.0;       // RMS over steps of |residual torque|
  double residual_saturated_fraction = 0.0;  // steps in which some residual DOF sat at its limit
  int steps_checked = 0;
  // The per-step check: rewind, apply the recovered joint torques, residual and ground forces as plain
  // loads with motors and contacts off, step, compare with the motor-driven state (round-off).
  double step_check_max_rad = 0.0;     // worst angle difference
  double step_check_median_rad = 0.0;  // median over the checked steps of their worst angle difference
  // Contact mode, the same with the contacts solved again instead of applied (the split of a foot's
  // load between its contact points and segments need not be unique).
  double step_check_contact_max_rad = 0.0;
  double step_check_contact_median_rad = 0.0;
  double step_check_max_grf_n = 0.0;  // worst ground force difference in that check
  int motor_over_limit_steps = 0;      // unlimited motors: steps with a torque over dynamics.motor_fmax_nm
  // The distributed contact model: each foot's load as a virtual force plate (sample k = step k),
  // what the feet could not carry (steps x 6, N and N m about the pelvis), and the ground's velocity.
  std::vector<ForcePlate> distributed_ground;  // applied down to kVirtualPlateMinForceN
  Vec3 ground_velocity_W = Vec3::Zero();
  double seconds = 0.0;
  double fps = 0.0;
  Diagnostics diagnostics;

  [[nodiscard]] int steps() const { return static_cast<int>(time_s.size()); }
};

// Runs inverse dynamics over `poses` (at least 3 frames at rate_hz; the root pose of each is the
// pelvis target of the residual). `progress` gets (steps done, steps total).
IdResult inverse_dynamics(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                          const IdOptions& options, const std::function<void(int, int)>& progress = {});

// Forward dynamics replay (paper steps 3 and 5): from the first frame's state, with no motors and no
// stops, apply the recovered joint torques (their actuated part: the joints carry the rest) and the
// residual open loop, with the same contacts or measured loads, and see where the model goes.
struct ReplayResult {
  std::vector<double> time_s;      // frames
  Eigen::MatrixXd drift_rad;       // frames x D: replayed minus target angle
  Eigen::VectorXd drift_rms_rad;   // frames: RMS over DOF
  Eigen::VectorXd pelvis_drift_m;  // frames: pelvis position error
  double replay_drift_rad = 0.0;   // RMS over DOF at the end (or when it fell)
  double fell_at_s = -1.0;         // first time the pelvis dropped below half its height (-1: never)
  int frames_replayed = 0;
};
ReplayResult replay_forward(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                            const IdOptions& options, const IdResult& id);

// Centre of pressure and free moment of a set of point forces on the ground plane z = height:
// returns false (and leaves the outputs) when the vertical force is under 1e-6 N.
bool centre_of_pressure(const std::vector<Vec3>& points_W, const std::vector<Vec3>& forces_W, double height_m, Vec3& cop_W,
                        double& free_moment_nm);

}  // namespace hdm

namespace hdm {

// Contact-mode ground forces against force plates that were recorded but not used (plates already at
// the angle frames, sample k = frame k = step k). Each plate sample carrying more than min_force_n is
// given to the foot whose segments, in the fitted pose of that frame, stand nearest its centre of
// pressure (the recording's feet, not the model's, which may walk a few cm beside them).
struct PlateComparison {
  int samples = 0;                                 // plate samples compared
  double vertical_rmse_n = 0.0;                    // per-foot vertical force, contact minus plate
  double vertical_rmse_over_weight = 0.0;
  std::vector<Eigen::VectorXd> measured_vertical_n;  // per foot: steps, the plates' vertical force given to it
};
PlateComparison compare_with_plates(const BodyModel& model, const std::vector<Pose>& poses, const IdResult& id,
                                    const std::vector<ForcePlate>& plates, double min_force_n = 20.0);

}  // namespace hdm
