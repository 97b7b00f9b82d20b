#pragma once
// A BodyModel living in an ODE world: one rigid body per segment, one ODE joint per model joint (ball,
// universal, hinge), two user-mode angular motors per joint on the documented DOF axes (one for the
// pose motors, one for the range-of-motion stops), the floor with the feet's contacts (GroundContact,
// ground_contact.h) and the pelvis-world residual (Residual, residual.h). Each World owns its own ODE
// threading implementation, so several worlds can step at once in different threads.
//
// Joint angles are always computed from body orientations (kinematics.h), never read from ODE's
// motors. For each DOF i the motor axis is the direction g_i with dq_i/dt = g_i . omega_rel, so stops
// and motor targets act on exactly the documented DOF.
//
// No ODE type appears here: the ODE objects live behind the World (sim/ode_world_internal.h, private
// to sim/), and the solver stages (fit/, dynamics/) use only this interface.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/sim/ground_contact.h"
#include "hdm/sim/params.h"
#include "hdm/sim/residual.h"

namespace hdm {

namespace detail {
struct OdeWorld;
}

enum class SimMode {
  kFit,       // pose fitting: joint CFM fit.joint_cfm, weak pose motors toward the preferred pose
  kDynamics,  // inverse/forward dynamics: joint CFM dynamics.joint_cfm, stiff force-limited motors
};

// What one model joint transmitted during the last step: the sum over every ODE joint between its two
// segments (the structural joint, the pose motors, the stops), as applied to the child by the parent.
struct JointWrench {
  Vec3 force_W = Vec3::Zero();            // joint reaction force (N)
  Vec3 torque_W = Vec3::Zero();           // net joint torque about the joint centre (N m)
  Vec3 actuated_torque_W = Vec3::Zero();  // the part from motors and stops alone (along the DOF)
  Vec3 stop_torque_W = Vec3::Zero();      // the range-of-motion stops' part of it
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

  [[nodiscard]] const BodyModel& model() const;
  [[nodiscard]] const Params& params() const;
  [[nodiscard]] SimMode mode() const;
  [[nodiscard]] double time_s() const;

  // --- State -------------------------------------------------------------------------------------
  // Places every body by forward kinematics, at rest.
  void set_pose(const Pose& pose);
  // Places every body and gives it the velocity that moves it from `pose` to `next` in dt seconds.
  void set_pose(const Pose& pose, const Pose& next, double dt);
  [[nodiscard]] SegmentPoses segment_poses() const;
  void segment_poses(SegmentPoses& out) const;  // into `out`, reusing its memory
  // Joint angles and root pose from the current body orientations.
  [[nodiscard]] Pose pose() const;
  void pose(Pose& out) const;
  // One segment's centre of mass (m, world) and its velocities (m/s, rad/s, world).
  [[nodiscard]] Vec3 position_W(int segment) const;
  [[nodiscard]] Vec3 linear_velocity_W(int segment) const;
  [[nodiscard]] Vec3 angular_velocity_W(int segment) const;
  [[nodiscard]] WorldState save_state() const;
  void save_state(WorldState& out) const;  // into `out`, reusing its memory
  void restore_state(const WorldState& state);

  // --- Pose motors and stops -----------------------------------------------------------------------
  // Each DOF is driven toward its target angle (rad) at the rate (target - q) / tau, limited to the
  // mode's motor force; tau is fit.pose_motor_time_s in fitting mode and one step in dynamics mode. A
  // motor that wants a slow approach also brakes faster motion, so the prior damps. Targets start at
  // the model's preferred pose.
  void set_motor_targets(const Eigen::VectorXd& q_target);
  // Per-DOF motor torque limits (N m); a limit of 0 switches that motor off, infinity removes the limit.
  void set_motor_limits(const Eigen::VectorXd& fmax_nm);
  void set_all_motor_limits(double fmax_nm);
  // Replaces the force-limited pose motors by implicit linear springs toward the targets, one
  // stiffness per DOF (N m/rad); a DOF with 0 gets no row at all, so a prior only where the markers
  // leave a DOF open costs the solver almost nothing. use_pose_motors() switches back.
  void set_pose_springs(const Eigen::VectorXd& stiffness_nm_per_rad);
  void use_pose_motors();
  // Time constant tau (s) of the approach to the motor targets; 0 means within one step.
  void set_motor_time_constant(double tau_s);
  // Tracking (inverse dynamics): each following step drives every joint so that it reaches `next`'s
  // angles at the end of the step: ball joints about three orthonormal parent-fixed axes with the
  // rotation vector of the remaining relative rotation (no gimbal lock), universal and hinge joints
  // along their DOF. The motors' force limits still apply. clear_tracking_target() returns to the
  // pose motor targets.
  void set_tracking_target(const Pose& next);
  void clear_tracking_target();
  // Range-of-motion stops on or off (forward replay of recorded torques switches them off: the torques
  // already contain what the stops did).
  void set_stops_enabled(bool enabled);

  // --- The floor and the pelvis residual ------------------------------------------------------------
  [[nodiscard]] GroundContact& ground();
  [[nodiscard]] const GroundContact& ground() const;
  [[nodiscard]] Residual& residual();
  [[nodiscard]] const Residual& residual() const;

  // --- Stepping ------------------------------------------------------------------------------------
  // Advances by dt seconds. Throws hdm::Error when the state becomes non-finite, naming the time and
  // segment.
  void step(double dt);
  // Solver for step(): 0 (the default) is ODE's dense dWorldStep; n > 0 is the iterative
  // dWorldQuickStep with n iterations and successive over-relaxation factor w, cheaper but approximate
  // (never used for reported torques).
  void set_solver(int quick_iterations, double over_relaxation = 1.3);
  [[nodiscard]] int solver_iterations() const;

  // --- Loads and what the joints transmitted -------------------------------------------------------
  // External loads for the next step only (cleared after each step).
  void add_force_at(int segment, const Vec3& force_W, const Vec3& point_W);
  void add_torque(int segment, const Vec3& torque_W);
  // A joint torque: +T on the child, -T on the parent (N m, world).
  void add_joint_torque(int joint, const Vec3& torque_W);
  // Joint wrenches are measured on every step after this call (the feedback costs a little).
  void enable_joint_feedback();
  // During the last step, with the torque taken about the joint centre at the start of the step.
  [[nodiscard]] JointWrench joint_wrench(int joint) const;
  // Segment poses at the start of the last step (with joint feedback on).
  [[nodiscard]] const SegmentPoses& pre_step_segment_poses() const;

  // --- Checks --------------------------------------------------------------------------------------
  // Largest distance between a joint's centre as seen from its parent and from its child (m).
  [[nodiscard]] double max_joint_separation_m() const;
  // Total kinetic energy (J) and the centre of mass (m, world).
  [[nodiscard]] double kinetic_energy_j() const;
  [[nodiscard]] Vec3 center_of_mass_W() const;

  // The ODE objects, for the other sim/ helpers built on a World (marker_tethers.h).
  [[nodiscard]] detail::OdeWorld& ode();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdm
