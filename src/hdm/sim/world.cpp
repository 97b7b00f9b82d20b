#include "hdm/sim/world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/sim/ode_support.h"
#include "hdm/sim/ode_world_internal.h"

namespace hdm {

using detail::param_id;
using detail::rotation_of;
using detail::vec_of;

namespace {

// Places a segment's body: the segment's frame at p, R, the body's origin at origin_S in that frame.
void set_body_pose(dBodyID b, const Vec3& p, const Mat3& R, const Vec3& origin_S) {
  const Vec3 o = p + R * origin_S;
  dBodySetPosition(b, o.x(), o.y(), o.z());
  const Quat q(R);
  const dQuaternion dq{q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(b, dq);
}

// The segment's origin and its velocity for a body whose origin sits at origin_S in the segment's
// frame (moving the body's origin does not turn it: the body's rotation is the segment's).
Vec3 segment_origin_W(dBodyID b, const Mat3& R, const Vec3& origin_S) {
  return vec_of(dBodyGetPosition(b)) - R * origin_S;
}
Vec3 segment_velocity_W(dBodyID b, const Mat3& R, const Vec3& origin_S) {
  return vec_of(dBodyGetLinearVel(b)) - vec_of(dBodyGetAngularVel(b)).cross(R * origin_S);
}

// A structural joint's two anchors in world, the one on body 1 and the one on body 2.
struct Anchors {
  dJointID joint;
  int type;
  Vec3 on_1, on_2;
};

}  // namespace

void detail::move_body_origin(OdeWorld& ode, std::size_t i, const Vec3& origin_S) {
  dBodyID b = ode.bodies[i];
  const Vec3 d_S = origin_S - ode.origin_S[i];
  if (d_S.isZero(0.0)) return;
  // A body has at most a parent joint, a few children and their two motors each: no heap.
  std::array<Anchors, 32> saved{};
  std::size_t n = 0;
  const int count = dBodyGetNumJoints(b);
  for (int k = 0; k < count; ++k) {
    dJointID j = dBodyGetJoint(b, k);
    const int type = dJointGetType(j);
    dVector3 a1, a2;
    switch (type) {
      case dJointTypeBall:
        dJointGetBallAnchor(j, a1);
        dJointGetBallAnchor2(j, a2);
        break;
      case dJointTypeHinge:
        dJointGetHingeAnchor(j, a1);
        dJointGetHingeAnchor2(j, a2);
        break;
      case dJointTypeUniversal:
        dJointGetUniversalAnchor(j, a1);
        dJointGetUniversalAnchor2(j, a2);
        break;
      default:
        continue;  // motors act on rotations only; contacts are made anew every step
    }
    if (n == saved.size()) fail("move_body_origin: segment {} has more than {} structural joints", i, saved.size());
    saved[n++] = Anchors{j, type, vec_of(a1), vec_of(a2)};
  }
  const Vec3 d = rotation_of(b) * d_S;
  const Vec3 p = vec_of(dBodyGetPosition(b)) + d;
  const Vec3 v = vec_of(dBodyGetLinearVel(b)) + vec_of(dBodyGetAngularVel(b)).cross(d);
  dBodySetPosition(b, p.x(), p.y(), p.z());
  dBodySetLinearVel(b, v.x(), v.y(), v.z());
  ode.origin_S[i] = origin_S;
  // Each joint gets its anchors back where they were on both bodies. ODE sets both from one world
  // point: body 2 is shifted by the joint's separation for that call, then put back.
  for (std::size_t k = 0; k < n; ++k) {
    const Anchors& a = saved[k];
    dBodyID b2 = dJointGetBody(a.joint, 1);
    const Vec3 p2 = b2 ? vec_of(dBodyGetPosition(b2)) : Vec3::Zero();
    if (b2) {
      const Vec3 shifted = p2 + (a.on_1 - a.on_2);
      dBodySetPosition(b2, shifted.x(), shifted.y(), shifted.z());
    }
    if (a.type == dJointTypeBall)
      dJointSetBallAnchor(a.joint, a.on_1.x(), a.on_1.y(), a.on_1.z());
    else if (a.type == dJointTypeHinge)
      dJointSetHingeAnchor(a.joint, a.on_1.x(), a.on_1.y(), a.on_1.z());
    else
      dJointSetUniversalAnchor(a.joint, a.on_1.x(), a.on_1.y(), a.on_1.z());
    if (b2) dBodySetPosition(b2, p2.x(), p2.y(), p2.z());
  }
}

struct World::Impl {
  Impl(const BodyModel& m, const Params& p, SimMode s) : model(m), params(p), mode(s) {}

  const BodyModel& model;
  Params params;
  SimMode mode;
  double time_s = 0.0;
  int quick_iterations = 0;
  // An error was thrown out of an ODE step (an internal check on a state gone non-finite): the step's
  // job list is left unfinished, and freeing the threading implementation would fail ODE's own check
  // in a destructor and end the process, so it is left allocated.
  bool step_failed = false;

  detail::OdeWorld ode;
  std::vector<dJointID> joints;
  std::vector<dJointID> motors;  // pose motors, one user-mode AMotor per joint
  std::vector<dJointID> stops;   // range-of-motion stops, one user-mode AMotor per joint
  std::unique_ptr<Residual> residual;
  std::unique_ptr<GroundContact> ground;

  Eigen::VectorXd motor_target;
  Eigen::VectorXd motor_fmax;
  double motor_cfm = 0.0;
  double motor_time_constant_s = 0.0;
  bool springs = false;
  Eigen::VectorXd spring_nm_per_rad;
  double stop_cfm = 0.0;

  bool tracking = false;
  std::vector<Mat3> tracking_R;  // per joint: target relative rotation (parent to child)
  Eigen::VectorXd tracking_q;
  bool stops_enabled = true;

  bool feedback = false;
  std::vector<std::array<dJointFeedback, 3>> joint_feedback;  // structural, motor, stop
  SegmentPoses pre_step;
  SegmentPoses scratch;  // pose()'s, so that reading a pose does not allocate

  void build();
  void update_joint_motors(double dt);
  void check_finite() const;
};

World::World(const BodyModel& model, const Params& params, SimMode mode) : impl_(std::make_unique<Impl>(model, params, mode)) {
  Impl& m = *impl_;
  validate(m.params);
  ode::ensure_initialized();
  m.motor_cfm = mode == SimMode::kFit ? m.params.fit.pose_motor_cfm : m.params.dynamics.motor_cfm;
  m.motor_time_constant_s = mode == SimMode::kFit ? m.params.fit.pose_motor_time_s : 0.0;
  m.stop_cfm = mode == SimMode::kFit ? m.params.fit.stop_cfm : m.params.dynamics.stop_cfm;
  const double fmax = mode == SimMode::kFit ? m.params.fit.pose_motor_fmax_nm : m.params.dynamics.motor_fmax_nm;
  m.motor_fmax = Eigen::VectorXd::Constant(model.dof_count(), fmax);
  m.motor_target = preferred_pose(model).q;
  m.tracking_R.resize(model.joints().size());
  m.build();
  // The residual's joints come after the model's (ODE's solver sees its rows in creation order).
  m.residual.reset(new Residual(m.ode, model, m.params));
  m.ground.reset(new GroundContact(m.ode, model, m.params, mode));
}

World::~World() {
  Impl& m = *impl_;
  m.ground.reset();  // its geoms and contact joints go before the world
  m.residual.reset();
  if (m.ode.world) {
    dWorldSetStepThreadingImplementation(m.ode.world, nullptr, nullptr);
    dWorldDestroy(m.ode.world);
  }
  if (m.ode.threading && !m.step_failed) dThreadingFreeImplementation(m.ode.threading);
}

void World::Impl::build() {
  ode.world = dWorldCreate();
  ode.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(ode.world, dThreadingImplementationGetFunctions(ode.threading), ode.threading);
  const Vec3& g = params.world.gravity_m_s2;
  dWorldSetGravity(ode.world, g.x(), g.y(), g.z());
  dWorldSetERP(ode.world, params.world.erp);
  // Universal and hinge joints take their softness from the world CFM; ball joints get it explicitly.
  const double joint_cfm = mode == SimMode::kFit ? params.fit.joint_cfm : params.dynamics.joint_cfm;
  dWorldSetCFM(ode.world, joint_cfm);
  dWorldSetAutoDisableFlag(ode.world, 0);

  // Bodies in the reference pose (all segment frames parallel to the world), so joint axes given in
  // segment frames are also world axes while the joints are created.
  const auto& segs = model.segments();
  ode.bodies.resize(segs.size());
  ode.origin_S.assign(segs.size(), Vec3::Zero());
  const SegmentPoses ref = forward_kinematics(model, reference_pose(model));
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    dBodyID b = dBodyCreate(ode.world);
    detail::set_body_mass(b, s.mass.mass_kg, s.mass.inertia_kg_m2);
    set_body_pose(b, ref.p_W[i], ref.R_W[i], Vec3::Zero());
    dBodySetData(b, reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    ode.bodies[i] = b;
  }

  // Joints and their DOF motors.
  const auto& js = model.joints();
  joints.resize(js.size());
  motors.resize(js.size());
  stops.resize(js.size());
  for (std::size_t j = 0; j < js.size(); ++j) {
    const Joint& jt = js[j];
    dBodyID parent = ode.bodies[static_cast<std::size_t>(jt.parent)];
    dBodyID child = ode.bodies[static_cast<std::size_t>(jt.child)];
    const Vec3 anchor = ref.p_W[static_cast<std::size_t>(jt.parent)] + jt.anchor_parent_S;
    const auto axis = [&](int k) -> const Vec3& { return model.dofs()[static_cast<std::size_t>(jt.first_dof + k)].axis; };
    dJointID id = nullptr;
    switch (jt.type) {
      case JointType::kBall:
        id = dJointCreateBall(ode.world, nullptr);
        dJointAttach(id, parent, child);
        dJointSetBallAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetBallParam(id, dParamCFM, joint_cfm);
        dJointSetBallParam(id, dParamERP, params.world.erp);
        break;
      case JointType::kUniversal:
        id = dJointCreateUniversal(ode.world, nullptr);
        dJointAttach(id, parent, child);
        dJointSetUniversalAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetUniversalAxis1(id, axis(0).x(), axis(0).y(), axis(0).z());
        dJointSetUniversalAxis2(id, axis(1).x(), axis(1).y(), axis(1).z());
        break;
      case JointType::kHinge:
        id = dJointCreateHinge(ode.world, nullptr);
        dJointAttach(id, parent, child);
        dJointSetHingeAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetHingeAxis(id, axis(0).x(), axis(0).y(), axis(0).z());
        break;
    }
    joints[j] = id;

    // Two user-mode angular motors on the same DOF axes: one carries the pose motors, the other the
    // range-of-motion stops. On one motor, ODE would apply the full motor force as an external torque
    // whenever a powered DOF sits at a stop; two separate rows let the solver handle that case.
    auto make_amotor = [&](bool is_stop) {
      dJointID am = dJointCreateAMotor(ode.world, nullptr);
      dJointAttach(am, parent, child);
      dJointSetAMotorMode(am, dAMotorUser);
      dJointSetAMotorNumAxes(am, jt.dof_count);
      for (int k = 0; k < jt.dof_count; ++k) {
        dJointSetAMotorAxis(am, k, 0, axis(k).x(), axis(k).y(), axis(k).z());
        if (is_stop) {
          dJointSetAMotorParam(am, param_id(dParamStopCFM, k), stop_cfm);
          dJointSetAMotorParam(am, param_id(dParamStopERP, k), params.world.erp);
          dJointSetAMotorParam(am, param_id(dParamBounce, k), 0.0);
        } else {
          dJointSetAMotorParam(am, param_id(dParamCFM, k), motor_cfm);
        }
      }
      return am;
    };
    motors[j] = make_amotor(false);
    stops[j] = make_amotor(true);
  }
}

const BodyModel& World::model() const {
  return impl_->model;
}
const Params& World::params() const {
  return impl_->params;
}
SimMode World::mode() const {
  return impl_->mode;
}
double World::time_s() const {
  return impl_->time_s;
}
GroundContact& World::ground() {
  return *impl_->ground;
}
const GroundContact& World::ground() const {
  return *impl_->ground;
}
Residual& World::residual() {
  return *impl_->residual;
}
const Residual& World::residual() const {
  return *impl_->residual;
}
detail::OdeWorld& World::ode() {
  return impl_->ode;
}
int World::solver_iterations() const {
  return impl_->quick_iterations;
}
void World::set_motor_time_constant(double tau_s) {
  impl_->motor_time_constant_s = tau_s;
}
void World::clear_tracking_target() {
  impl_->tracking = false;
}
void World::set_stops_enabled(bool enabled) {
  impl_->stops_enabled = enabled;
}
const SegmentPoses& World::pre_step_segment_poses() const {
  return impl_->pre_step;
}

void World::set_pose(const Pose& pose) {
  const BodyModel& model = impl_->model;
  if (pose.q.size() != model.dof_count()) fail("pose has {} joint angles, the model has {} DOF", pose.q.size(), model.dof_count());
  if (!pose.q.allFinite() || !pose.root_position_W.allFinite() || !pose.root_orientation_W.coeffs().allFinite())
    fail("pose contains NaN or infinite values; cannot place the model");
  const SegmentPoses sp = forward_kinematics(model, pose);
  const auto& bodies = impl_->ode.bodies;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    set_body_pose(bodies[i], sp.p_W[i], sp.R_W[i], impl_->ode.origin_S[i]);
    dBodySetLinearVel(bodies[i], 0, 0, 0);
    dBodySetAngularVel(bodies[i], 0, 0, 0);
  }
}

void World::set_pose(const Pose& pose, const Pose& next, double dt) {
  if (!(dt > 0.0)) fail("set_pose: the time step must be positive, got {} s", dt);
  set_pose(pose);
  const SegmentPoses a = forward_kinematics(impl_->model, pose);
  const SegmentPoses b = forward_kinematics(impl_->model, next);
  const auto& bodies = impl_->ode.bodies;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Vec3 w = log_so3(b.R_W[i] * a.R_W[i].transpose()) / dt;
    const Vec3 v = (b.p_W[i] - a.p_W[i]) / dt + w.cross(a.R_W[i] * impl_->ode.origin_S[i]);
    dBodySetLinearVel(bodies[i], v.x(), v.y(), v.z());
    dBodySetAngularVel(bodies[i], w.x(), w.y(), w.z());
  }
}

void World::segment_poses(SegmentPoses& out) const {
  const auto& bodies = impl_->ode.bodies;
  out.p_W.resize(bodies.size());
  out.R_W.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    out.R_W[i] = rotation_of(bodies[i]);
    out.p_W[i] = segment_origin_W(bodies[i], out.R_W[i], impl_->ode.origin_S[i]);
  }
}

SegmentPoses World::segment_poses() const {
  SegmentPoses out;
  segment_poses(out);
  return out;
}

void World::pose(Pose& out) const {
  segment_poses(impl_->scratch);
  pose_from_segments(impl_->model, impl_->scratch, out);
}

Pose World::pose() const {
  Pose p;
  pose(p);
  return p;
}

Vec3 World::position_W(int segment) const {
  dBodyID b = impl_->ode.bodies.at(static_cast<std::size_t>(segment));
  return segment_origin_W(b, rotation_of(b), impl_->ode.origin_S[static_cast<std::size_t>(segment)]);
}
Vec3 World::linear_velocity_W(int segment) const {
  dBodyID b = impl_->ode.bodies.at(static_cast<std::size_t>(segment));
  return segment_velocity_W(b, rotation_of(b), impl_->ode.origin_S[static_cast<std::size_t>(segment)]);
}
Vec3 World::angular_velocity_W(int segment) const {
  return vec_of(dBodyGetAngularVel(impl_->ode.bodies.at(static_cast<std::size_t>(segment))));
}

void World::set_motor_targets(const Eigen::VectorXd& q_target) {
  const BodyModel& model = impl_->model;
  if (q_target.size() != model.dof_count()) fail("motor targets: got {} values for {} DOF", q_target.size(), model.dof_count());
  if (!q_target.allFinite()) fail("motor targets contain NaN or infinite values");
  impl_->motor_target = q_target;
}

void World::set_motor_limits(const Eigen::VectorXd& fmax_nm) {
  const BodyModel& model = impl_->model;
  if (fmax_nm.size() != model.dof_count()) fail("motor limits: got {} values for {} DOF", fmax_nm.size(), model.dof_count());
  if ((fmax_nm.array() < 0.0).any() || fmax_nm.hasNaN()) fail("motor limits must be >= 0 N m (infinity: no limit)");
  impl_->motor_fmax = fmax_nm;
}

void World::set_all_motor_limits(double fmax_nm) {
  if (!(fmax_nm >= 0.0)) fail("motor limits must be >= 0 N m (infinity: no limit)");
  impl_->motor_fmax.setConstant(impl_->model.dof_count(), fmax_nm);
}

void World::set_pose_springs(const Eigen::VectorXd& stiffness_nm_per_rad) {
  const BodyModel& model = impl_->model;
  if (stiffness_nm_per_rad.size() != model.dof_count())
    fail("pose springs: got {} stiffnesses for {} DOF", stiffness_nm_per_rad.size(), model.dof_count());
  if ((stiffness_nm_per_rad.array() < 0.0).any() || !stiffness_nm_per_rad.allFinite())
    fail("pose spring stiffness must be finite and >= 0 N m/rad");
  impl_->spring_nm_per_rad = stiffness_nm_per_rad;
  impl_->springs = true;
}

void World::use_pose_motors() {
  Impl& m = *impl_;
  m.springs = false;
  for (std::size_t j = 0; j < m.motors.size(); ++j)
    for (int k = 0; k < m.model.joints()[j].dof_count; ++k) dJointSetAMotorParam(m.motors[j], param_id(dParamCFM, k), m.motor_cfm);
}

void World::Impl::update_joint_motors(double dt) {
  const auto& js = model.joints();
  for (std::size_t j = 0; j < js.size(); ++j) {
    const Joint& jt = js[j];
    const Mat3 R_P = rotation_of(ode.bodies[static_cast<std::size_t>(jt.parent)]);
    const Mat3 R_C = rotation_of(ode.bodies[static_cast<std::size_t>(jt.child)]);
    double q[3] = {0, 0, 0};
    hdm::joint_angles(model, jt, R_P.transpose() * R_C, q);
    const int n = jt.dof_count;
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;  // no heap allocation
    const Small A = joint_rate_axes(model, jt, q).leftCols(n);
    // Rows of the pseudo-inverse: dq_i/dt = G.row(i) . omega_rel (parent frame).
    const Small AtA = A.transpose() * A;
    const Small G = AtA.inverse() * A.transpose();
    dJointID motor = motors[j];
    dJointID stop = stops[j];
    const bool ball_tracking = tracking && jt.type == JointType::kBall;
    if (ball_tracking) {
      // Three orthonormal parent-fixed axes; the rotation vector of what is left to turn, per step.
      const Mat3 R_rel = R_P.transpose() * R_C;
      const Vec3 w = log_so3(tracking_R[j] * R_rel.transpose()) / dt;
      for (int k = 0; k < 3; ++k) {
        const Vec3 u = -R_P.col(k);
        dJointSetAMotorAxis(motor, k, 0, u.x(), u.y(), u.z());
        dJointSetAMotorParam(motor, param_id(dParamVel, k), w[k]);
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), motor_fmax[jt.first_dof + k]);
        dJointSetAMotorParam(motor, param_id(dParamCFM, k), motor_cfm);
      }
    }
    for (int k = 0; k < n; ++k) {
      const auto& dof = model.dofs()[static_cast<std::size_t>(jt.first_dof + k)];
      const Vec3 g = G.row(k).transpose();
      const double s = g.norm();
      // ODE measures an angular motor's rate as axis . (omega_body1 - omega_body2), body1 being the
      // parent, so the axis points against g for the rate to be +dq/dt.
      const Vec3 u = -(R_P * (g / s));
      dJointSetAMotorAxis(stop, k, 0, u.x(), u.y(), u.z());
      // ODE's rate along the unit axis is dq/dt / s: scale angles and stops alike.
      dJointSetAMotorAngle(stop, k, q[k] / s);
      dJointSetAMotorParam(stop, param_id(dParamLoStop, k), stops_enabled ? dof.lo_rad / s : -dInfinity);
      dJointSetAMotorParam(stop, param_id(dParamHiStop, k), stops_enabled ? dof.hi_rad / s : dInfinity);
      if (ball_tracking) continue;
      dJointSetAMotorAxis(motor, k, 0, u.x(), u.y(), u.z());
      if (tracking) {
        dJointSetAMotorParam(motor, param_id(dParamVel, k), (tracking_q[jt.first_dof + k] - q[k]) / dt / s);
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), motor_fmax[jt.first_dof + k] * s);
        continue;
      }
      const double target = motor_target[jt.first_dof + k];
      if (springs) {
        // Implicit linear spring: an unbounded motor row whose force is (target rate - rate) / CFM, so
        // tau = k (target - q) for CFM = 1 / (k dt s^2) (plus a damping of k dt). k = 0: no row at all.
        const double k_spring = spring_nm_per_rad[jt.first_dof + k];
        dJointSetAMotorParam(motor, param_id(dParamVel, k), (target - q[k]) / dt / s);
        if (k_spring > 0.0) dJointSetAMotorParam(motor, param_id(dParamCFM, k), 1.0 / (k_spring * dt * s * s));
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), k_spring > 0.0 ? dInfinity : 0.0);
        continue;
      }
      const double fmax = motor_fmax[jt.first_dof + k];
      const double reach_s = std::max(dt, motor_time_constant_s);
      dJointSetAMotorParam(motor, param_id(dParamVel, k), fmax > 0.0 ? (target - q[k]) / reach_s / s : 0.0);
      // A torque lambda along u is a generalized torque lambda / s on DOF k.
      dJointSetAMotorParam(motor, param_id(dParamFMax, k), fmax * s);
    }
  }
}

void World::Impl::check_finite() const {
  for (std::size_t i = 0; i < ode.bodies.size(); ++i) {
    const dReal* p = dBodyGetPosition(ode.bodies[i]);
    const dReal* v = dBodyGetLinearVel(ode.bodies[i]);
    const dReal* w = dBodyGetAngularVel(ode.bodies[i]);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k]))
        throw ConvergenceError(fmt::format(
            "simulation diverged at t = {:.4f} s: segment '{}' has a non-finite state (try a smaller time step or softer CFM)", time_s,
            model.segments()[i].name));
    }
  }
}

void World::step(double dt) {
  if (!(dt > 0.0 && std::isfinite(dt))) fail("step: the time step must be a positive number of seconds, got {}", dt);
  Impl& m = *impl_;
  ode::ensure_initialized();
  if (m.feedback) segment_poses(m.pre_step);
  m.update_joint_motors(dt);
  if (m.ode.before_step) m.ode.before_step(dt);
  m.residual->before_step(dt);
  m.ground->before_step(dt);
  try {
    if (m.quick_iterations > 0) {
      dRandSetSeed(0);  // the same shuffle every step: the same input gives the same answer, in any thread order
      dWorldQuickStep(m.ode.world, dt);
    } else {
      dWorldStep(m.ode.world, dt);
    }
  } catch (...) {
    m.step_failed = true;
    throw;
  }
  m.ground->after_step();
  m.residual->after_step();
  m.time_s += dt;
  m.check_finite();
}

void World::set_tracking_target(const Pose& next) {
  Impl& m = *impl_;
  if (next.q.size() != m.model.dof_count())
    fail("tracking target has {} joint angles, the model has {} DOF", next.q.size(), m.model.dof_count());
  if (!next.q.allFinite()) fail("tracking target contains NaN or infinite joint angles");
  m.tracking_q = next.q;
  for (std::size_t j = 0; j < m.model.joints().size(); ++j) {
    const Joint& jt = m.model.joints()[j];
    m.tracking_R[j] = joint_rotation(m.model, jt, next.q.data() + jt.first_dof);
  }
  m.tracking = true;
}

void World::add_force_at(int segment, const Vec3& force_W, const Vec3& point_W) {
  const auto& bodies = impl_->ode.bodies;
  if (segment < 0 || segment >= static_cast<int>(bodies.size())) fail("add_force_at: no segment {}", segment);
  if (!force_W.allFinite() || !point_W.allFinite())
    fail("external force on '{}' is not finite", impl_->model.segments()[static_cast<std::size_t>(segment)].name);
  dBodyAddForceAtPos(bodies[static_cast<std::size_t>(segment)], force_W.x(), force_W.y(), force_W.z(), point_W.x(), point_W.y(),
                     point_W.z());
}

void World::add_torque(int segment, const Vec3& torque_W) {
  const auto& bodies = impl_->ode.bodies;
  if (segment < 0 || segment >= static_cast<int>(bodies.size())) fail("add_torque: no segment {}", segment);
  if (!torque_W.allFinite()) fail("external torque on '{}' is not finite", impl_->model.segments()[static_cast<std::size_t>(segment)].name);
  dBodyAddTorque(bodies[static_cast<std::size_t>(segment)], torque_W.x(), torque_W.y(), torque_W.z());
}

void World::add_joint_torque(int joint, const Vec3& torque_W) {
  if (joint < 0 || joint >= static_cast<int>(impl_->joints.size())) fail("add_joint_torque: no joint {}", joint);
  const Joint& jt = impl_->model.joints()[static_cast<std::size_t>(joint)];
  add_torque(jt.child, torque_W);
  add_torque(jt.parent, -torque_W);
}

void World::enable_joint_feedback() {
  Impl& m = *impl_;
  if (m.feedback) return;
  m.joint_feedback.assign(m.joints.size(), {});
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    dJointSetFeedback(m.joints[j], &m.joint_feedback[j][0]);
    dJointSetFeedback(m.motors[j], &m.joint_feedback[j][1]);
    dJointSetFeedback(m.stops[j], &m.joint_feedback[j][2]);
  }
  m.feedback = true;
  segment_poses(m.pre_step);
}

JointWrench World::joint_wrench(int joint) const {
  const Impl& m = *impl_;
  if (!m.feedback) fail("joint_wrench: call enable_joint_feedback() before stepping");
  if (joint < 0 || joint >= static_cast<int>(m.joints.size())) fail("joint_wrench: no joint {}", joint);
  const Joint& jt = m.model.joints()[static_cast<std::size_t>(joint)];
  const auto& fb = m.joint_feedback[static_cast<std::size_t>(joint)];
  JointWrench w;
  // Body 2 of each of these joints is the child; its torque is about the child's centre of mass.
  Vec3 t = Vec3::Zero();
  for (const dJointFeedback& f : fb) {
    w.force_W += vec_of(f.f2);
    t += vec_of(f.t2);
  }
  w.actuated_torque_W = vec_of(fb[1].t2) + vec_of(fb[2].t2);
  w.stop_torque_W = vec_of(fb[2].t2);
  // ODE's torque is about the body's origin before the step: the centre of mass but where marker
  // tethers moved it.
  const auto c = static_cast<std::size_t>(jt.child);
  const Vec3 origin = m.pre_step.p_W[c] + m.pre_step.R_W[c] * m.ode.origin_S[c];
  const Vec3 anchor = joint_anchor_from_child_W(jt, m.pre_step);
  w.torque_W = t + (origin - anchor).cross(w.force_W);
  return w;
}

void World::set_solver(int quick_iterations, double over_relaxation) {
  if (quick_iterations < 0 || quick_iterations > 100000)
    fail("solver iterations must be 0 (dense) or a positive count, got {}", quick_iterations);
  if (!(over_relaxation > 0.0 && over_relaxation < 2.0)) fail("solver over-relaxation must be in (0, 2), got {}", over_relaxation);
  Impl& m = *impl_;
  m.quick_iterations = quick_iterations;
  if (m.quick_iterations > 0) {
    dWorldSetQuickStepNumIterations(m.ode.world, m.quick_iterations);
    dWorldSetQuickStepW(m.ode.world, over_relaxation);
    // QuickStep shuffles its constraints with ODE's process-wide random generator: seed it so the
    // same input gives the same result (when worlds step in parallel the shuffles interleave).
    dRandSetSeed(0);
  }
}

double World::max_joint_separation_m() const {
  const SegmentPoses sp = segment_poses();
  double worst = 0.0;
  for (const Joint& jt : impl_->model.joints())
    worst = std::max(worst, (joint_anchor_from_parent_W(jt, sp) - joint_anchor_from_child_W(jt, sp)).norm());
  return worst;
}

double World::kinetic_energy_j() const {
  const auto& bodies = impl_->ode.bodies;
  double e = 0.0;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& mp = impl_->model.segments()[i].mass;
    const Mat3 R = rotation_of(bodies[i]);
    const Vec3 v = segment_velocity_W(bodies[i], R, impl_->ode.origin_S[i]);
    const Vec3 w = vec_of(dBodyGetAngularVel(bodies[i]));
    e += 0.5 * mp.mass_kg * v.squaredNorm() + 0.5 * w.dot(R * mp.inertia_kg_m2 * R.transpose() * w);
  }
  return e;
}

Vec3 World::center_of_mass_W() const {
  const auto& bodies = impl_->ode.bodies;
  Vec3 c = Vec3::Zero();
  for (std::size_t i = 0; i < bodies.size(); ++i) c += impl_->model.segments()[i].mass.mass_kg * position_W(static_cast<int>(i));
  return c / impl_->model.total_mass_kg();
}

void World::save_state(WorldState& s) const {
  const auto& bodies = impl_->ode.bodies;
  s.time_s = impl_->time_s;
  s.bodies.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    // The segment's frame and its velocity, whatever the body's origin (position_W, linear_velocity_W).
    auto& b = s.bodies[i];
    const Vec3 pv = position_W(static_cast<int>(i)), vv = linear_velocity_W(static_cast<int>(i));
    const dReal* p = pv.data();
    const dReal* q = dBodyGetQuaternion(bodies[i]);
    const dReal* v = vv.data();
    const dReal* w = dBodyGetAngularVel(bodies[i]);
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(k)] = p[k];
    for (int k = 0; k < 4; ++k) b[static_cast<std::size_t>(3 + k)] = q[k];
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(7 + k)] = v[k];
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(10 + k)] = w[k];
  }
}

WorldState World::save_state() const {
  WorldState s;
  save_state(s);
  return s;
}

void World::restore_state(const WorldState& state) {
  const auto& bodies = impl_->ode.bodies;
  if (state.bodies.size() != bodies.size())
    fail("restore_state: the state holds {} bodies, this world has {}", state.bodies.size(), bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& b = state.bodies[i];
    const dQuaternion q{b[3], b[4], b[5], b[6]};
    dBodySetQuaternion(bodies[i], q);
    const Vec3 o = rotation_of(bodies[i]) * impl_->ode.origin_S[i];
    const Vec3 w{b[10], b[11], b[12]};
    const Vec3 p = Vec3{b[0], b[1], b[2]} + o, v = Vec3{b[7], b[8], b[9]} + w.cross(o);
    dBodySetPosition(bodies[i], p.x(), p.y(), p.z());
    dBodySetLinearVel(bodies[i], v.x(), v.y(), v.z());
    dBodySetAngularVel(bodies[i], w.x(), w.y(), w.z());
  }
  impl_->time_s = state.time_s;
}

}  // namespace hdm
