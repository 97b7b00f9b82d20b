#include "hdm/energetics/joint_springs.h"

#include <algorithm>
#include <cmath>

#include "hdm/core/error.h"

namespace hdm {

bool has_joint_springs(const BodyModel& model) {
  return std::any_of(model.dofs().begin(), model.dofs().end(),
                     [](const Dof& d) { return d.stiffness_nm_per_rad > 0.0 || d.damping_nm_s_per_rad > 0.0; });
}

double spring_factor(const Dof& dof, double t_s) {
  const auto& p = dof.stiffness_profile;
  if (p.empty()) return 1.0;
  if (t_s <= p.front()[0]) return p.front()[1];
  if (t_s >= p.back()[0]) return p.back()[1];
  const auto after = std::upper_bound(p.begin(), p.end(), t_s, [](double t, const std::array<double, 2>& e) { return t < e[0]; });
  const auto& a = *(after - 1);
  const auto& b = *after;
  return a[1] + (b[1] - a[1]) * (t_s - a[0]) / (b[0] - a[0]);
}

JointSpringResult joint_springs(const BodyModel& model, const IdResult& id, const JointSpringOptions& options) {
  if (!(options.alpha_per_rad > 0.0) || !std::isfinite(options.alpha_per_rad))
    fail("joint springs: the stiffness per unit of muscle torque must be a positive number (1/rad), got {}", options.alpha_per_rad);
  const int D = model.dof_count(), steps = id.steps();
  JointSpringResult r;
  r.spring_nm = Eigen::MatrixXd::Zero(steps, D);
  for (int d = 0; d < D; ++d) {
    const Dof& dof = model.dofs()[static_cast<std::size_t>(d)];
    if (dof.stiffness_nm_per_rad > 0.0 || dof.damping_nm_s_per_rad > 0.0) r.dofs.push_back(d);
  }
  const double dt = 1.0 / id.rate_hz;
  double spring_ss = 0.0, net_ss = 0.0;
  for (int k = 0; k < steps; ++k) {
    const auto a = static_cast<std::size_t>(k), b = std::min(static_cast<std::size_t>(k + 1), id.achieved.size() - 1);
    for (int d = 0; d < D; ++d) {
      const Dof& dof = model.dofs()[static_cast<std::size_t>(d)];
      const double tau = id.tau_nm(k, d), qdot = id.qdot_rad_s(k, d);
      const double q = 0.5 * (id.achieved[a].q[d] + id.achieved[b].q[d]);
      // The step's middle on the trial's clock, where q is taken.
      const double f = spring_factor(dof, id.time_s[a] + 0.5 / id.rate_hz);
      const double k_now = f * dof.stiffness_nm_per_rad, c_now = f * dof.damping_nm_s_per_rad;
      const double spring = -k_now * (q - dof.preferred_rad) - c_now * qdot;
      r.spring_nm(k, d) = spring;
      const double p = spring * qdot * dt;
      r.spring_net_work_j += p;
      (p > 0.0 ? r.spring_positive_work_j : r.spring_negative_work_j) += p;
      r.net_torque_time_nm_s += std::abs(tau) * dt;
      r.muscle_torque_time_nm_s += std::max(std::abs(tau), k_now / options.alpha_per_rad) * dt;
      if (dof.stiffness_nm_per_rad > 0.0 || dof.damping_nm_s_per_rad > 0.0) {
        spring_ss += spring * spring;
        net_ss += tau * tau;
      }
    }
  }
  r.cocontraction_torque_time_nm_s = r.muscle_torque_time_nm_s - r.net_torque_time_nm_s;
  r.spring_share = net_ss > 0.0 ? std::sqrt(spring_ss / net_ss) : 0.0;
  return r;
}

}  // namespace hdm
