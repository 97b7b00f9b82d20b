#pragma once
// Joint stiffness and co-contraction (issue 23; the paper's future work: "parametric programmable spring
// constants", and "increasing stiffness will increase the overall net movement energetic cost").
//
// A DOF with stiffness k (N m/rad) and damping c (N m s/rad) in the model file holds a spring-damper
// about its preferred angle q0, as co-contracting antagonists make one. Inverse dynamics' net torque tau
// is what the motion needs, whatever the joint's stiffness: it does not change. What changes is how the
// muscles make it:
//   - the spring's share of the net torque, tau_s = -k (q - q0) - c qdot, and its work (what the
//     stiffness stores and returns, and the damper dissipates);
//   - the co-contraction: an antagonist pair with torques T+ >= 0 and T- >= 0 makes the net torque
//     T+ - T- = tau, and, as muscle stiffness grows with muscle force (Hogan 1984), a joint stiffness
//     k = alpha (T+ + T-) with alpha the stiffness per unit of summed muscle torque (1/rad). So the pair's
//     summed torque is T+ + T- = max(|tau|, k / alpha): the muscle torque-time integral, sum over DOFs
//     of the integral of max(|tau|, k / alpha) dt, grows with k once k / alpha exceeds |tau|, and its
//     excess over the integral of |tau| dt is the co-contraction's cost.
// A DOF's stiffness_profile makes k and c change over the trial (both times the profile's factor at
// each step's time), as a subject who braces for part of a movement co-contracts for that part.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/model/body_model.h"

namespace hdm {

struct JointSpringOptions {
  double alpha_per_rad = 8.0;  // joint stiffness per unit of summed muscle torque (1/rad), an assumed value
};

struct JointSpringResult {
  std::vector<int> dofs;       // the DOFs with a spring (stiffness or damping > 0)
  Eigen::MatrixXd spring_nm;   // steps x D: tau_s (0 for DOFs without a spring)
  double spring_net_work_j = 0.0, spring_positive_work_j = 0.0, spring_negative_work_j = 0.0;
  double net_torque_time_nm_s = 0.0;            // sum over DOFs of the integral of |tau| dt
  double muscle_torque_time_nm_s = 0.0;         // ... of max(|tau|, k / alpha) dt
  double cocontraction_torque_time_nm_s = 0.0;  // the difference: what the stiffness costs
  double spring_share = 0.0;  // RMS of tau_s over RMS of tau, over the DOFs with a spring
};

// The factor a DOF's stiffness_profile gives at time t (s, the trial's clock): linear between its
// [time_s, factor] pairs, held beyond them; 1 without a profile.
double spring_factor(const Dof& dof, double t_s);

// The springs of `model`'s DOFs over an inverse-dynamics result (its torques, DOF rates and the poses
// it reached: q at each step's middle). Throws hdm::Error for alpha <= 0.
JointSpringResult joint_springs(const BodyModel& model, const IdResult& id, const JointSpringOptions& options = {});

// True when any DOF of the model has a stiffness or a damping.
bool has_joint_springs(const BodyModel& model);

}  // namespace hdm
