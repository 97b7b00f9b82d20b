#pragma once
// The 6-DOF residual joint between the pelvis and the world (Params::residual): forces along the world
// x, y, z axes (N) and torques about the pelvis's pitch (x), roll (y) and yaw (z) axes (N m). Part of
// a World (world.h): each step it pulls the pelvis toward its target, each DOF limited; DOF that are
// disabled apply nothing. Inactive (no solver rows) until a target is set.
#include <array>
#include <memory>

#include "hdm/core/rotation.h"

namespace hdm {

class BodyModel;
struct Params;
class World;
namespace detail {
struct OdeWorld;
}

// What the residual applied to the pelvis during the last step.
struct ResidualWrench {
  Vec3 force_W = Vec3::Zero();        // N, world axes
  Vec3 torque_W = Vec3::Zero();       // N m
  std::array<double, 6> component{};  // along tx, ty, tz (world) and pitch, roll, yaw (pelvis x, y, z)
  std::array<bool, 6> saturated{};    // at its limit (within 0.1%)
};

class Residual {
 public:
  ~Residual();
  Residual(const Residual&) = delete;
  Residual& operator=(const Residual&) = delete;

  // Each following step pulls the pelvis toward this pose. The target's velocity (world, m/s and
  // rad/s) is what the residual's damping (residual.*_damping_*) measures the pelvis's velocity
  // against. Without the yaw DOF, pitch and roll aim at the target's tilt about the pelvis's current
  // heading.
  void set_target(const Vec3& pelvis_position_W, const Quat& pelvis_orientation_W, const Vec3& velocity_W = Vec3::Zero(),
                  const Vec3& angular_velocity_W = Vec3::Zero());
  // Which DOF act and their limits (N for 0-2, N m for 3-5; 0 or infinity: unlimited). Throws for a
  // negative limit.
  void set_dofs(const std::array<bool, 6>& enabled, const std::array<double, 6>& limit);
  // Springs (stiffness and damping from Params::residual, the default) or, with false, servos that
  // reach the target within the step.
  void set_springs(bool use_springs);
  // The torque rows act only on the tilt error beyond this (rad, per axis; 0, the default: everywhere):
  // inside it they apply nothing, outside their spring pulls the error back to the band's edge. The
  // fallback of contact mode's ankle strategy (Params::balance).
  void set_dead_band(double tilt_rad);
  void clear();
  [[nodiscard]] bool active() const;
  [[nodiscard]] const ResidualWrench& wrench() const;

 private:
  friend class World;
  Residual(detail::OdeWorld& ode, const BodyModel& model, const Params& params);
  void before_step(double dt);  // sets the motor rows for the coming step
  void after_step();            // reads what they applied

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdm
