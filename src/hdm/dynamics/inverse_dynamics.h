#pragma once
// Physics-based inverse dynamics (paper §2.4, brief §1.2-1.3). No markers: from a joint-angle
// sequence the model starts in the first frame's pose with the velocity that reaches the second, then
// each step every joint is driven by velocity motors to the next frame's angles (joints CFM
// dynamics.joint_cfm, motors dynamics.motor_cfm) while the body is held up as its Support says. The
// constraint forces the dense solver (dWorldStep, never QuickStep) finds are the joint torques, the
// joint reaction forces and the ground reaction forces.
//
// Generalized torques: tau_i = T . a_i, with T the net 3-D joint torque (every ODE joint between the
// two segments, about the joint centre) and a_i the i-th column of the rate map of the joint at the
// start of the step; then sum_i tau_i qdot_i = T . omega_rel exactly.
//
// Step k goes from frame k to frame k + 1; row k of every per-step table describes it, stamped with
// frame k's time. Two ways in: InverseDynamicsSolver, one step at a time with its own worlds and
// scratch memory, and inverse_dynamics, the whole track (a loop over the solver).
#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/dynamics/ground_forces.h"
#include "hdm/io/ground_loads.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/pose_track.h"
#include "hdm/sim/params.h"

namespace hdm {

// What holds the body up.
enum class Support {
  // The feet on the floor through ODE's contact solver and a weak, limited pitch/roll residual at the
  // pelvis (Params::residual): the paper's method.
  Contact,
  // The pelvis held on its fitted path; the whole-body wrench the motion needs shared over the sole
  // points near the floor and slow (ground_forces.h) and applied to the feet as virtual plates; what
  // they cannot carry stays with the residual.
  Distributed,
  // No floor: the full, unlimited 6-DOF residual carries the ground's share.
  Residual,
  // Recorded plates (IdOptions::ground_loads) applied to the feet standing on them, the full residual
  // for the rest.
  MeasuredForces,
};

// The contact segments (every contact group's, in order): where ground loads act.
std::vector<int> ground_segments(const BodyModel& model);

// "contact", "distributed", "residual", "measured-forces".
std::string_view support_name(Support support);
// The inverse of support_name; throws hdm::Error naming the accepted words.
Support parse_support(std::string_view name);
// Support::Contact and Support::Distributed stand the body on the floor (poses must meet z = 0).
bool stands_on_floor(Support support);

struct IdOptions {
  Support support = Support::Distributed;  // the most accurate against force plates (docs/dynamics.md)
  GroundForceOptions ground;  // Support::Distributed
  // Shipped: the motors have no force limit (equality rows, the dense solver is faster) and a torque
  // over dynamics.motor_fmax_nm is reported as a diagnostic; false: the paper's force-limited motors.
  bool unlimited_motors = true;
  // Support::MeasuredForces: plates already at the frame rate (sample k = frame k), each applied to the
  // foot nearest its centre of pressure.
  std::vector<ForcePlate> ground_loads;
  double plate_min_force_n = 20.0;  // a plate carrying less is not applied
  // Every n-th step is checked by rewinding and stepping again with the recovered torques and no
  // motors (0: no check).
  int step_check_every = 10;
  // Support::Distributed with unlimited motors: the motion is prescribed, so the feet's loads change
  // the held pass's torques linearly (each joint above a loaded foot takes the load's moment about its
  // centre, the residual what the feet do not carry); that is one dense pass a step. true: step the
  // world a second time with the loads applied, the reference the one pass is tested against.
  bool distributed_second_pass = false;
};

// A virtual plate of the distributed contact model is applied down to this force (N); recorded plates
// use IdOptions::plate_min_force_n, which keeps their noise off the feet.
inline constexpr double kVirtualPlateMinForceN = 1e-3;

// One step of inverse dynamics: the row of every IdResult table, in preallocated memory.
struct IdFrame {
  int step = 0;                         // k: from frame k to k + 1
  Eigen::VectorXd tau_nm;               // D, generalized torques (N m)
  Eigen::VectorXd qdot_rad_s;           // D, the DOF rates of the step
  Eigen::VectorXd stop_torque_nm;       // D, what range-of-motion stops held (not in tau_nm; zero with unlimited motors)
  std::vector<Vec3> joint_torque_W;     // J, net joint torque on the child about the joint centre (N m)
  std::vector<Vec3> joint_force_W;      // J, reaction force the parent exerts on the child (N)
  std::vector<Vec3> actuated_torque_W;  // J, the part along the DOF (motors and stops)
  std::vector<Vec3> actuated_torque_P;  // J, the same in the parent segment's frame at the start of the step
  std::vector<Vec3> omega_rel_W;        // J, child minus parent angular velocity (rad/s)
  std::vector<PlateSample> feet;        // per foot: ground force, centre of pressure (NaN unloaded), free moment
  // Per contact segment (ground_segments order): the ground's force on it (N) and torque about its centre
  // of mass at the start of the step (N m), world axes, and where that centre was (m); what
  // replay_consistency applies again.
  std::vector<Vec3> segment_force_W;
  std::vector<Vec3> segment_torque_W;
  std::vector<Vec3> segment_point_W;
  std::array<double, 6> residual{};     // along tx ty tz (N) and pitch roll yaw (N m)
  std::array<bool, 6> saturated{};
  Vec3 residual_force_W = Vec3::Zero();
  Vec3 residual_torque_W = Vec3::Zero();
  Vec3 pelvis_velocity_W = Vec3::Zero();          // at the end of the step (m/s)
  Vec3 pelvis_angular_velocity_W = Vec3::Zero();  // (rad/s)
  Pose achieved;                                  // the pose the model reached (frame k + 1)
  bool motor_over_limit = false;                  // unlimited motors: a torque over dynamics.motor_fmax_nm
  // Contact mode with balance.strategy "ankle": the largest ankle DOF correction of this step (rad).
  double ankle_correction_rad = 0.0;
  int loaded_feet = 0;  // the feet that carried load, and those of them standing flat (every segment loaded)
  int flat_feet = 0;
  // The rewind-and-replay check, when this step was checked (NaN otherwise): worst angle difference
  // with the step's ground forces applied as loads, and in contact mode with the contacts solved again
  // (and the ground force difference then).
  bool checked = false;
  double check_rad = 0.0;
  double check_contact_rad = 0.0;
  double check_contact_grf_n = 0.0;
  // Support::Distributed: the virtual plate per foot and what the feet could not carry (force N, torque
  // N m about the pelvis), left with the residual.
  std::vector<PlateSample> virtual_plates;
  Eigen::Matrix<double, 6, 1> unmatched = Eigen::Matrix<double, 6, 1>::Zero();
};

// What one step needs besides the solver's own state.
struct IdStepInput {
  const Pose* next = nullptr;             // frame k + 1: the joints' target and the residual's pelvis target
  Vec3 pelvis_velocity_W = Vec3::Zero();  // the fitted pelvis's velocity at frame k + 1 (pelvis_velocity)
  Vec3 pelvis_angular_velocity_W = Vec3::Zero();
  std::span<const PlateSample> plates;  // Support::MeasuredForces: the recorded loads of step k
};

// The pose whose difference from poses[0] over one frame is the velocity of frame 0 itself: the
// quadratic through frames 0, 1 and 2 extrapolated back to frame -1 and reflected (3 q1 - q2 - q0,
// rotations as rotation vectors). Starting from it, the first step of inverse dynamics has the
// acceleration of the start (the second difference of frames 0-2) instead of none, which left the
// first frame's ground force at the body weight whatever the motion did. poses[1] for fewer than 3.
Pose start_velocity_pose(const std::vector<Pose>& poses);

class InverseDynamicsSolver {
 public:
  // Throws hdm::Error for unusable options (a negative check interval, inconsistent ground options).
  // Support::Distributed needs options.ground.ground_velocity_W (zero when not given; the whole-track
  // call estimates it first).
  InverseDynamicsSolver(const BodyModel& model, const Params& params, const IdOptions& options);
  ~InverseDynamicsSolver();
  InverseDynamicsSolver(const InverseDynamicsSolver&) = delete;
  InverseDynamicsSolver& operator=(const InverseDynamicsSolver&) = delete;

  // Places the model in `first` with the velocity that reaches `second` one frame (1 / rate_hz) later.
  // A whole track starts with start_velocity_pose(poses) as `second`: the velocity frame 0 has, not the
  // one that leaves it.
  void start(const Pose& first, const Pose& second, double rate_hz);
  // The step from the current frame to input.next. The returned frame stays valid until the next call.
  const IdFrame& step(const IdStepInput& input);
  [[nodiscard]] int steps_done() const;
  // The pose the model is in now (after the last step, or the start).
  [[nodiscard]] const Pose& achieved() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct IdResult {
  Support support = Support::Contact;
  double rate_hz = 0.0;
  double weight_n = 0.0;
  double body_mass_kg = 0.0;
  std::vector<double> time_s;            // per step: frame k's time on the track's clock
  std::vector<std::string> dof_names;    // D
  std::vector<std::string> joint_names;  // J
  std::vector<std::vector<int>> joint_dofs;
  Eigen::MatrixXd tau_nm;                                     // steps x D, generalized torques (N m)
  Eigen::MatrixXd qdot_rad_s;                                 // steps x D, the DOF rates of the step
  // steps x D: what the range-of-motion stops held, reported apart and never part of tau_nm. With the
  // shipped unlimited motors the stops are off (the joints follow the angles exactly, and a stop would
  // only fight the motor where noisy angles leave the range); with --plain they act.
  Eigen::MatrixXd stop_torque_nm;
  Eigen::MatrixXd joint_torque_W;                             // steps x 3J, net joint torque on the child about the joint centre
  Eigen::MatrixXd joint_force_W;                              // steps x 3J, reaction force the parent exerts on the child (N)
  Eigen::MatrixXd actuated_torque_W;                          // steps x 3J, the part along the DOF (motors and stops)
  Eigen::MatrixXd actuated_torque_P;                          // steps x 3J, the same in the parent's frame at the step's start
  Eigen::MatrixXd omega_rel_W;                                // steps x 3J, child minus parent angular velocity (rad/s)
  std::vector<std::string> foot_names;                        // contact groups
  std::vector<int> foot_segments_first;                       // per foot: its first segment (where measured loads go)
  std::vector<Eigen::MatrixXd> grf_W;                         // per foot: steps x 3 (N), contact or applied plates
  std::vector<Eigen::MatrixXd> cop_W;                         // per foot: steps x 3 (m), NaN when the foot carries nothing
  std::vector<Eigen::VectorXd> free_moment_nm;                // per foot: steps, about the vertical through the COP
  std::vector<int> ground_segments;                           // the contact segments, in contact-group order
  Eigen::MatrixXd ground_force_W;                             // steps x 3 per ground segment: the ground's force on it (N)
  Eigen::MatrixXd ground_torque_W;                            // steps x 3 per ground segment: about its centre of mass (N m)
  Eigen::MatrixXd ground_point_W;                             // steps x 3 per ground segment: that centre at the step's start (m)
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
  int motor_over_limit_steps = 0;     // unlimited motors: steps with a torque over dynamics.motor_fmax_nm
  // Contact mode: Params::balance.strategy, and with "ankle" the largest ankle correction (rad) it made
  // to the fitted angles (the achieved poses carry it; tracking_max_rad includes it).
  std::string balance = "residual";
  double ankle_correction_max_rad = 0.0;
  double ankle_flat_fraction = 0.0;  // of the loaded feet over the steps, the share standing flat (where the ankles can balance)
  // Per DOF: frames whose angle lies outside the model's range of motion, and steps whose |torque| per
  // kg of body mass exceeds its physiological bound (dynamics.torque_bound_*_nm_per_kg; the largest
  // in N m/kg). Each non-zero one is also a warning naming the DOF and frames.
  std::vector<int> beyond_range_frames;
  std::vector<int> over_bound_steps;
  std::vector<double> max_torque_nm_per_kg;
  std::vector<double> torque_bound_nm_per_kg;
  // The distributed contact model: each foot's load as a virtual force plate (sample k = step k),
  // what the feet could not carry (steps x 6, N and N m about the pelvis), and the ground's velocity.
  std::vector<ForcePlate> distributed_ground;  // applied down to kVirtualPlateMinForceN
  Eigen::MatrixXd unmatched;
  Vec3 ground_velocity_W = Vec3::Zero();
  double seconds = 0.0;
  double fps = 0.0;
  Diagnostics diagnostics;

  [[nodiscard]] int steps() const { return static_cast<int>(time_s.size()); }
};

// The largest total vertical ground force over the steps, per body weight.
double peak_vertical_grf_over_weight(const IdResult& id);

// Runs inverse dynamics over `track` (at least 3 frames; the root pose of each is the pelvis target of
// the residual). `progress` gets (steps done, steps total).
IdResult inverse_dynamics(const BodyModel& model, const Params& params, const PoseTrack& track, const IdOptions& options,
                          const std::function<void(int, int)>& progress = {});

}  // namespace hdm
