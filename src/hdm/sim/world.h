#pragma once
// A BodyModel living in an ODE world: one rigid body per segment, one ODE joint per model joint (ball,
// universal, hinge), two user-mode angular motors per joint on the documented DOF axes (one for the
// pose motors, one for the range-of-motion stops), a ground plane and foot-ground contacts (at most
// contact.max_points_per_foot per contact group). Each World owns its own ODE threading
// implementation, so several worlds can step at once in different threads.
//
// Joint angles are always computed from body orientations (kinematics.h), never read from ODE's
// motors. For each DOF i the motor axis is the direction g_i with dq_i/dt = g_i . omega_rel, so stops
// and motor targets act on exactly the documented DOF.
#include <ode/ode.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/sim/params.h"

namespace hdm {

enum class SimMode {
  kFit,       // pose fitting: joint CFM fit.joint_cfm, weak pose motors toward the preferred pose
  kDynamics,  // inverse/forward dynamics: joint CFM dynamics.joint_cfm, stiff force-limited motors
};

struct ContactPoint {
  int segment = -1;
  int group = -1;
  Vec3 position_W = Vec3::Zero();
  Vec3 normal_W = Vec3::UnitZ();
  double depth_m = 0.0;
  Vec3 force_W = Vec3::Zero();   // force of the ground on the segment during the last step (N)
  Vec3 torque_W = Vec3::Zero();  // about the segment's centre of mass (N m)
};

// What one model joint transmitted during the last step: the sum over every ODE joint between its two
// segments (the structural joint, the pose motors, the stops), as applied to the child by the parent.
struct JointWrench {
  Vec3 force_W = Vec3::Zero();            // joint reaction force (N)
  Vec3 torque_W = Vec3::Zero();           // net joint torque about the joint centre (N m)
  Vec3 actuated_torque_W = Vec3::Zero();  // the part from motors and stops alone (along the DOF)
};

// What the pelvis-world residual joint applied to the pelvis during the last step.
struct ResidualWrench {
  Vec3 force_W = Vec3::Zero();        // N, world axes
  Vec3 torque_W = Vec3::Zero();       // N m
  std::array<double, 6> component{};  // along tx, ty, tz (world) and pitch, roll, yaw (pelvis x, y, z)
  std::array<bool, 6> saturated{};    // at its limit (within 0.1%)
};

// The complete dynamic state of a World: enough to rewind and replay a step exactly.
struct WorldState {
  double time_s = 0.0;
  // Per body: position (3), quaternion w,x,y,z (4), linear velocity (3), angular velocity (3).
  std::vector<std::array<double, 13>> bodies;
};

class World {
 public:
  World(const BodyModel& model, const Params& params, SimMode mode);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  [[nodiscard]] const BodyModel& model() const { return model_; }
  [[nodiscard]] const Params& params() const { return params_; }
  [[nodiscard]] SimMode mode() const { return mode_; }
  [[nodiscard]] double time_s() const { return time_s_; }

  // Places every body by forward kinematics, at rest.
  void set_pose(const Pose& pose);
  // Places every body and gives it the velocity that moves it from `pose` to `next` in dt seconds.
  void set_pose(const Pose& pose, const Pose& next, double dt);
  [[nodiscard]] SegmentPoses segment_poses() const;
  // Joint angles and root pose from the current body orientations.
  [[nodiscard]] Pose pose() const;
  [[nodiscard]] Eigen::VectorXd joint_angles() const;

  // Pose motors: each DOF is driven toward its target angle (rad) at the rate (target - q) / tau,
  // limited to the mode's motor force; tau is fit.pose_motor_time_s in fitting mode and one step in
  // dynamics mode. A motor that wants a slow approach also brakes faster motion, so the prior damps.
  // Targets start at the model's preferred pose.
  void set_motor_targets(const Eigen::VectorXd& q_target);
  // Per-DOF motor torque limits (N m); a limit of 0 switches that motor off.
  void set_motor_limits(const Eigen::VectorXd& fmax_nm);
  void set_all_motor_limits(double fmax_nm);
  // Replaces the force-limited pose motors by implicit linear springs toward the targets, one
  // stiffness per DOF (N m/rad); a DOF with 0 gets no row at all, so a prior only where the markers
  // leave a DOF open costs the solver almost nothing. use_pose_motors() switches back.
  void set_pose_springs(const Eigen::VectorXd& stiffness_nm_per_rad);
  void use_pose_motors();
  // Time constant tau (s) of the approach to the motor targets; 0 means within one step.
  void set_motor_time_constant(double tau_s) { motor_time_constant_s_ = tau_s; }

  void set_contacts_enabled(bool enabled) { contacts_enabled_ = enabled; }
  [[nodiscard]] bool contacts_enabled() const { return contacts_enabled_; }

  // Advances by dt seconds. Throws hdm::Error when the state becomes non-finite, naming the time and
  // segment.
  void step(double dt);

  // Solver for step(): 0 (the default) is ODE's dense dWorldStep; n > 0 is the iterative
  // dWorldQuickStep with n iterations and successive over-relaxation factor w, cheaper but approximate
  // (never used for reported torques).
  void set_solver(int quick_iterations, double over_relaxation = 1.3);
  [[nodiscard]] int solver_iterations() const { return quick_iterations_; }

  // --- Inverse and forward dynamics ---------------------------------------------------------------
  // Tracking: each following step drives every joint so that it reaches `next`'s angles at the end of
  // the step: ball joints about three orthonormal parent-fixed axes with the rotation vector of the
  // remaining relative rotation (no gimbal lock), universal and hinge joints along their DOF. The
  // motors' force limits (set_motor_limits) still apply. clear_tracking_target() returns to the pose
  // motor targets.
  void set_tracking_target(const Pose& next);
  void clear_tracking_target() { tracking_ = false; }
  // Range-of-motion stops on or off (forward replay of recorded torques switches them off: the torques
  // already contain what the stops did).
  void set_stops_enabled(bool enabled) { stops_enabled_ = enabled; }
  // The pelvis-world residual joint (Params::residual): each following step pulls the pelvis toward
  // the given pose (reached within one step), each DOF limited to its force or torque limit; DOF that
  // are disabled apply nothing. `limit` overrides Params::residual.limit when given.
  // The target's velocity (world, m/s and rad/s) is what the residual's damping
  // (residual.*_damping_*) measures the pelvis's velocity against.
  void set_residual_target(const Vec3& pelvis_position_W, const Quat& pelvis_orientation_W, const Vec3& velocity_W = Vec3::Zero(),
                           const Vec3& angular_velocity_W = Vec3::Zero());
  void set_residual_dofs(const std::array<bool, 6>& enabled, const std::array<double, 6>& limit);
  // Springs (stiffness from Params::residual) or, with use_springs false, servos that reach the target.
  void set_residual_springs(bool use_springs) { residual_springs_ = use_springs; }
  void clear_residual() { residual_active_ = false; }
  [[nodiscard]] const ResidualWrench& residual_wrench() const { return residual_wrench_; }
  // External loads for the next step only (ODE clears them after each step).
  void add_force_at(int segment, const Vec3& force_W, const Vec3& point_W);
  void add_torque(int segment, const Vec3& torque_W);
  // A joint torque: +T on the child, -T on the parent (N m, world).
  void add_joint_torque(int joint, const Vec3& torque_W);
  // Joint wrenches are measured on every step after this call (the feedback costs a little).
  void enable_joint_feedback();
  // During the last step, with the torque taken about the joint centre at the start of the step.
  [[nodiscard]] JointWrench joint_wrench(int joint) const;
  // Segment poses at the start of the last step.
  [[nodiscard]] const SegmentPoses& pre_step_segment_poses() const { return pre_step_; }

  // Contacts used by the last step, with the forces they applied.
  [[nodiscard]] const std::vector<ContactPoint>& contacts() const { return contacts_; }
  // Sum of all ground contact forces during the last step (N, world frame).
  [[nodiscard]] Vec3 total_contact_force_W() const;
  // Largest distance between a joint's centre as seen from its parent and from its child (m).
  [[nodiscard]] double max_joint_separation_m() const;
  // Total kinetic energy (J) and the centre of mass (m, world).
  [[nodiscard]] double kinetic_energy_j() const;
  [[nodiscard]] Vec3 center_of_mass_W() const;

  [[nodiscard]] WorldState save_state() const;
  void restore_state(const WorldState& state);

  // Access for the solver stages built on top of a World (fitting, dynamics).
  [[nodiscard]] dWorldID ode_world() const { return world_; }
  [[nodiscard]] dBodyID body(int segment) const { return bodies_[static_cast<std::size_t>(segment)]; }
  [[nodiscard]] dJointID joint(int joint) const { return joints_[static_cast<std::size_t>(joint)]; }
  [[nodiscard]] dJointID joint_motor(int joint) const { return motors_[static_cast<std::size_t>(joint)]; }
  [[nodiscard]] dJointID joint_stop(int joint) const { return stops_[static_cast<std::size_t>(joint)]; }

 private:
  void build();
  void update_joint_motors(double dt);
  void generate_contacts(double dt);
  void read_contact_forces();
  void check_finite() const;
  void update_residual(double dt);
  void read_residual();

  const BodyModel& model_;
  Params params_;
  SimMode mode_;
  double time_s_ = 0.0;
  bool contacts_enabled_ = true;
  int quick_iterations_ = 0;

  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  dJointGroupID contact_joints_ = nullptr;
  dGeomID ground_ = nullptr;
  std::vector<dBodyID> bodies_;
  std::vector<dGeomID> geoms_;  // per segment, null for segments without contact
  std::vector<dJointID> joints_;
  std::vector<dJointID> motors_;  // pose motors, one user-mode AMotor per joint
  std::vector<dJointID> stops_;   // range-of-motion stops, one user-mode AMotor per joint

  Eigen::VectorXd motor_target_;
  Eigen::VectorXd motor_fmax_;
  double motor_cfm_ = 0.0;
  double motor_time_constant_s_ = 0.0;
  bool springs_ = false;
  Eigen::VectorXd spring_nm_per_rad_;
  double stop_cfm_ = 0.0;

  bool tracking_ = false;
  std::vector<Mat3> tracking_R_;  // per joint: target relative rotation (parent to child)
  Eigen::VectorXd tracking_q_;
  bool stops_enabled_ = true;

  bool feedback_ = false;
  std::vector<std::array<dJointFeedback, 3>> joint_feedback_;  // structural, motor, stop
  SegmentPoses pre_step_;

  dJointID residual_linear_ = nullptr;
  dJointID residual_angular_ = nullptr;
  dJointFeedback residual_linear_fb_{};
  dJointFeedback residual_angular_fb_{};
  bool residual_active_ = false;
  bool residual_springs_ = true;
  std::array<bool, 6> residual_enabled_{};
  std::array<double, 6> residual_limit_{};
  Vec3 residual_p_ = Vec3::Zero();
  Quat residual_R_ = Quat::Identity();
  Vec3 residual_v_ = Vec3::Zero();
  Vec3 residual_w_ = Vec3::Zero();
  std::array<Vec3, 6> residual_axes_{};
  ResidualWrench residual_wrench_;

  double ground_offset_ = 0.0;
  std::vector<std::pair<int, dContactGeom>> contact_scratch_;
  std::vector<ContactPoint> contacts_;
  std::vector<dJointID> contact_ids_;
  std::vector<dJointFeedback> contact_feedback_;
};

}  // namespace hdm
