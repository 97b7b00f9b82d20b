#include "hdm/sim/residual.h"

#include <algorithm>
#include <cmath>

#include "hdm/core/error.h"
#include "hdm/model/body_model.h"
#include "hdm/sim/ode_world_internal.h"
#include "hdm/sim/params.h"

namespace hdm {

using detail::param_id;
using detail::quat_of;
using detail::vec_of;

struct Residual::Impl {
  const Params& params;
  dBodyID pelvis = nullptr;
  dJointID linear = nullptr;   // an LMotor on the world axes
  dJointID angular = nullptr;  // an AMotor on the pelvis's axes
  dJointFeedback linear_fb{};
  dJointFeedback angular_fb{};
  bool active = false;
  bool springs = true;
  double dead_band = 0.0;
  std::array<bool, 6> enabled{};
  std::array<double, 6> limit{};
  Vec3 p = Vec3::Zero();
  Quat R = Quat::Identity();
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  std::array<Vec3, 6> axes{};
  ResidualWrench wrench;

  explicit Impl(const Params& p_) : params(p_) {}
};

Residual::Residual(detail::OdeWorld& ode, const BodyModel& model, const Params& params) : impl_(std::make_unique<Impl>(params)) {
  Impl& m = *impl_;
  m.enabled = params.residual.enabled;
  m.limit = params.residual.limit;
  // A linear motor on the world axes and an angular motor on the pelvis's axes, both inactive (no
  // solver rows) until a target is set.
  m.pelvis = ode.bodies[static_cast<std::size_t>(model.root_segment())];
  m.linear = dJointCreateLMotor(ode.world, nullptr);
  dJointAttach(m.linear, m.pelvis, nullptr);
  dJointSetLMotorNumAxes(m.linear, 3);
  m.angular = dJointCreateAMotor(ode.world, nullptr);
  dJointAttach(m.angular, m.pelvis, nullptr);
  dJointSetAMotorMode(m.angular, dAMotorUser);
  dJointSetAMotorNumAxes(m.angular, 3);
  for (int k = 0; k < 3; ++k) {
    dJointSetLMotorAxis(m.linear, k, 0, k == 0, k == 1, k == 2);
    dJointSetAMotorAxis(m.angular, k, 0, k == 0, k == 1, k == 2);
    dJointSetLMotorParam(m.linear, param_id(dParamCFM, k), params.residual.cfm);
    dJointSetAMotorParam(m.angular, param_id(dParamCFM, k), params.residual.cfm);
    dJointSetLMotorParam(m.linear, param_id(dParamFMax, k), 0.0);
    dJointSetAMotorParam(m.angular, param_id(dParamFMax, k), 0.0);
  }
  dJointSetFeedback(m.linear, &m.linear_fb);
  dJointSetFeedback(m.angular, &m.angular_fb);
}

Residual::~Residual() = default;  // the joints go with their world

void Residual::set_target(const Vec3& pelvis_position_W, const Quat& pelvis_orientation_W, const Vec3& velocity_W,
                          const Vec3& angular_velocity_W) {
  if (!pelvis_position_W.allFinite() || !pelvis_orientation_W.coeffs().allFinite() || !velocity_W.allFinite() ||
      !angular_velocity_W.allFinite())
    fail("residual target: the pelvis pose contains NaN or infinite values");
  Impl& m = *impl_;
  m.p = pelvis_position_W;
  m.R = pelvis_orientation_W.normalized();
  m.v = velocity_W;
  m.w = angular_velocity_W;
  m.active = true;
}

void Residual::set_dofs(const std::array<bool, 6>& enabled, const std::array<double, 6>& limit) {
  for (std::size_t i = 0; i < 6; ++i)
    if (!(limit[i] >= 0.0)) fail("residual {} limit must be >= 0, got {}", kResidualDofNames[i], limit[i]);
  impl_->enabled = enabled;
  impl_->limit = limit;
}

void Residual::set_springs(bool use_springs) {
  impl_->springs = use_springs;
}
void Residual::set_dead_band(double tilt_rad) {
  if (!(tilt_rad >= 0.0)) fail("residual dead band must be >= 0 rad, got {}", tilt_rad);
  impl_->dead_band = tilt_rad;
}
void Residual::clear() {
  impl_->active = false;
}
bool Residual::active() const {
  return impl_->active;
}
const ResidualWrench& Residual::wrench() const {
  return impl_->wrench;
}

void Residual::before_step(double dt) {
  Impl& m = *impl_;
  if (!m.active) {
    for (int k = 0; k < 3; ++k) {
      dJointSetLMotorParam(m.linear, param_id(dParamFMax, k), 0.0);
      dJointSetAMotorParam(m.angular, param_id(dParamFMax, k), 0.0);
    }
    return;
  }
  const Vec3 p = vec_of(dBodyGetPosition(m.pelvis));
  const Mat3 R = detail::rotation_of(m.pelvis);
  const Vec3 e_lin = m.p - p;
  Mat3 R_target = m.R.toRotationMatrix();
  // Without a yaw residual the body may turn about the vertical as its feet make it; pitch and roll
  // then aim at the fitted tilt about the current heading, not at the fitted heading.
  if (!m.enabled[5]) R_target = with_heading_of(R_target, R);
  const Vec3 e_ang = log_so3(R_target * R.transpose());
  auto fmax = [&](std::size_t i) {
    if (!m.enabled[i]) return 0.0;
    return (m.limit[i] > 0.0 && std::isfinite(m.limit[i])) ? m.limit[i] : dInfinity;
  };
  // One row per DOF with velocity target c and softness CFM: ODE finds the force f with
  // rate_after = c - CFM f, so f = (c - rate_after) / CFM. A spring-damper toward the target, implicit
  // in the step, wants f = kp (e - dt rate_after) + kd (rate_target - rate_after), which is
  // CFM = 1 / (kp dt + kd) and c = (kp e + kd rate_target) CFM. Without a stiffness the row is a servo
  // that reaches the target within the step (c = e / dt, CFM residual.cfm).
  auto row = [&](double kp, double kd, double e, double rate_target, double& c, double& cfm) {
    if (kp > 0.0 || kd > 0.0) {
      const double g = kp * dt + kd;
      cfm = 1.0 / g;
      c = (kp * e + kd * rate_target) / g;
    } else {
      cfm = m.params.residual.cfm;
      c = e / dt;
    }
  };
  const auto& rp = m.params.residual;
  const double kf = m.springs ? rp.force_stiffness_n_per_m : 0.0;
  const double kt = m.springs ? rp.torque_stiffness_nm_per_rad : 0.0;
  const double df = m.springs && kf > 0.0 ? rp.force_damping_n_s_per_m : 0.0;
  const double dtq = m.springs && kt > 0.0 ? rp.torque_damping_nm_s_per_rad : 0.0;
  for (int k = 0; k < 3; ++k) {
    m.axes[static_cast<std::size_t>(k)] = Vec3::Unit(k);
    const Vec3 a = R.col(k);
    m.axes[static_cast<std::size_t>(3 + k)] = a;
    dJointSetAMotorAxis(m.angular, k, 0, a.x(), a.y(), a.z());
    // Both motors act between the pelvis (body 1) and the world: the rate is axis . pelvis velocity.
    double c = 0.0, cfm = 0.0;
    row(kf, df, e_lin[k], m.v[k], c, cfm);
    dJointSetLMotorParam(m.linear, param_id(dParamVel, k), c);
    dJointSetLMotorParam(m.linear, param_id(dParamCFM, k), cfm);
    // Inside the dead band the row is off; outside it pulls toward the band's edge.
    const double e_k = e_ang.dot(a);
    const bool in_band = std::abs(e_k) <= m.dead_band;
    row(kt, dtq, e_k - std::copysign(std::min(std::abs(e_k), m.dead_band), e_k), m.w.dot(a), c, cfm);
    dJointSetAMotorParam(m.angular, param_id(dParamVel, k), c);
    dJointSetAMotorParam(m.angular, param_id(dParamCFM, k), cfm);
    dJointSetLMotorParam(m.linear, param_id(dParamFMax, k), fmax(static_cast<std::size_t>(k)));
    dJointSetAMotorParam(m.angular, param_id(dParamFMax, k), in_band ? 0.0 : fmax(static_cast<std::size_t>(3 + k)));
  }
}

void Residual::after_step() {
  Impl& m = *impl_;
  ResidualWrench r;
  if (m.active) {
    r.force_W = vec_of(m.linear_fb.f1);
    r.torque_W = vec_of(m.angular_fb.t1) + vec_of(m.linear_fb.t1);
    for (std::size_t i = 0; i < 6; ++i) {
      const Vec3& a = m.axes[i];
      r.component[i] = i < 3 ? r.force_W.dot(a) : r.torque_W.dot(a);
      const double lim = m.limit[i];
      r.saturated[i] = m.enabled[i] && lim > 0.0 && std::isfinite(lim) && std::abs(r.component[i]) >= 0.999 * lim;
    }
  }
  m.wrench = r;
}

}  // namespace hdm
