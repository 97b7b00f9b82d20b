#pragma once
// Ground reaction forces from whole-body dynamics, shared out over the sole points that can carry them
// (the contact model `distributed`, beside ODE's contact solver; docs/dynamics.md).
//
// With the pelvis held on its fitted path by an unlimited 6-DOF residual and no ground, the residual
// carries the whole external wrench the motion needs: weight plus the rates of linear and angular
// momentum. Each step, that wrench is given to the feet. Every sole point (the bottom of a heel
// sphere, the two bottoms of a toe capsule and the two bottom edges of its front half, the lowest
// corners of a box) may push with a force inside a linearized friction cone, weighted by how available
// it is: fully within full_height_m of the floor and slower than full_speed_m_s against the ground,
// not at all from zero_height_m or zero_speed_m_s on, linearly between (GroundForceOptions,
// inverse_dynamics.h). A non-negative least-squares problem finds the forces whose wrench matches the
// needed one; where the wrench leaves a choice (in double support, how the feet share the load) the
// forces change as little as they can from the previous step and spread in proportion to
// availability. What the feet cannot carry (a pull, a push outside the feet) stays with the residual.
//
// The result is one virtual force plate per foot (force, centre of pressure, free moment), which
// measured-force inverse dynamics applies like recorded plates.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {


struct GroundForceEstimate {
  std::vector<ForcePlate> feet;     // per contact group: a virtual plate (type 0), sample k = step k
  Eigen::MatrixXd unmatched;        // steps x 6: needed minus carried, force (N) and torque (N m) about the pelvis
  double unmatched_force_rms_n = 0.0;
  double unmatched_torque_rms_nm = 0.0;
  double mean_vertical_over_weight = 0.0;  // of the feet's forces
  Vec3 ground_velocity_W = Vec3::Zero();   // the one used (given or estimated)
};

// `held` is measured-force inverse dynamics of `poses` with no plates (the residual carries the whole
// external wrench); `poses` must be the same, standing on z = 0 (prepare_for_contact).
GroundForceEstimate distribute_ground_forces(const BodyModel& model, const std::vector<Pose>& poses, double rate_hz, const IdResult& held,
                                             const GroundForceOptions& options = {});

// The distributed contact model end to end (IdOptions::distributed): measured-force inverse dynamics
// with no plates, distribute_ground_forces, then measured-force inverse dynamics with the feet's loads.
// The residual of the result is what the feet could not carry; a step counts as saturated when that
// exceeds the contact-mode residual on one of its enabled DOF (Params::residual: pitch and roll beyond
// their limit). Forces and the yaw torque left over are in the residual RMS figures, as the contact
// solver's drift would be. Poses must stand on z = 0 (prepare_for_contact).
IdResult distributed_inverse_dynamics(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                                      const IdOptions& options, const std::function<void(int, int)>& progress = {});

// The ground's velocity seen by the feet (m/s, world, horizontal): the median velocity of sole points
// within full_height_m of the floor. About zero overground; a treadmill's belt velocity on one.
Vec3 estimate_ground_velocity(const BodyModel& model, const std::vector<Pose>& poses, double rate_hz, const GroundForceOptions& options = {});

// Non-negative least squares, min |A x - b| with x >= 0 (Lawson and Hanson's active-set method).
Eigen::VectorXd nonnegative_least_squares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int max_iterations = 0);

}  // namespace hdm
