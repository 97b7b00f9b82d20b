#include "hdm/sim/world.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/sim/ode_support.h"

namespace hdm {

namespace {

int param_id(int base, int axis) {
  return base + dParamGroup * axis;
}

Quat quat_of(dBodyID b) {
  const dReal* q = dBodyGetQuaternion(b);
  return {q[0], q[1], q[2], q[3]};
}

Vec3 vec_of(const dReal* v) {
  return {v[0], v[1], v[2]};
}

void set_body_pose(dBodyID b, const Vec3& p, const Mat3& R) {
  dBodySetPosition(b, p.x(), p.y(), p.z());
  const Quat q(R);
  const dQuaternion dq{q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(b, dq);
}

}  // namespace

World::World(const BodyModel& model, const Params& params, SimMode mode) : model_(model), params_(params), mode_(mode) {
  validate(params_);
  ode::ensure_initialized();
  motor_cfm_ = mode_ == SimMode::kFit ? params_.fit.pose_motor_cfm : params_.dynamics.motor_cfm;
  motor_time_constant_s_ = mode_ == SimMode::kFit ? params_.fit.pose_motor_time_s : 0.0;
  stop_cfm_ = mode_ == SimMode::kFit ? params_.fit.stop_cfm : params_.dynamics.stop_cfm;
  const double fmax = mode_ == SimMode::kFit ? params_.fit.pose_motor_fmax_nm : params_.dynamics.motor_fmax_nm;
  motor_fmax_ = Eigen::VectorXd::Constant(model_.dof_count(), fmax);
  motor_target_ = preferred_pose(model_).q;
  residual_enabled_ = params_.residual.enabled;
  residual_limit_ = params_.residual.limit;
  build();
}

World::~World() {
  if (contact_joints_) dJointGroupDestroy(contact_joints_);
  for (dGeomID g : geoms_)
    if (g) dGeomDestroy(g);
  if (ground_) dGeomDestroy(ground_);
  if (world_) {
    dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
    dWorldDestroy(world_);
  }
  if (threading_) dThreadingFreeImplementation(threading_);
}

void World::build() {
  world_ = dWorldCreate();
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_), threading_);
  const Vec3& g = params_.world.gravity_m_s2;
  dWorldSetGravity(world_, g.x(), g.y(), g.z());
  dWorldSetERP(world_, params_.world.erp);
  // Universal and hinge joints take their softness from the world CFM; ball joints get it explicitly.
  const double joint_cfm = mode_ == SimMode::kFit ? params_.fit.joint_cfm : params_.dynamics.joint_cfm;
  dWorldSetCFM(world_, joint_cfm);
  dWorldSetAutoDisableFlag(world_, 0);

  // Bodies in the reference pose (all segment frames parallel to the world), so joint axes given in
  // segment frames are also world axes while the joints are created.
  const auto& segs = model_.segments();
  bodies_.resize(segs.size());
  geoms_.assign(segs.size(), nullptr);
  const SegmentPoses ref = forward_kinematics(model_, reference_pose(model_));
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    dBodyID b = dBodyCreate(world_);
    dMass m;
    const Mat3& I = s.mass.inertia_kg_m2;
    dMassSetParameters(&m, s.mass.mass_kg, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    dBodySetMass(b, &m);
    set_body_pose(b, ref.p_W[i], ref.R_W[i]);
    dBodySetData(b, reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    bodies_[i] = b;
    if (s.contact_group >= 0) {
      dGeomID geom = nullptr;
      switch (s.shape.type) {
        case ShapeType::kSphere:
          geom = dCreateSphere(nullptr, s.shape.radius_m);
          break;
        case ShapeType::kBox:
          geom = dCreateBox(nullptr, s.shape.size_m.x(), s.shape.size_m.y(), s.shape.size_m.z());
          break;
        case ShapeType::kCapsule:
          geom = dCreateCapsule(nullptr, s.shape.radius_m, s.shape.length_m);
          break;
      }
      dGeomSetBody(geom, b);
      if (s.shape.type == ShapeType::kCapsule && s.shape.axis != 2) {
        dMatrix3 R;
        if (s.shape.axis == 0)
          dRFromAxisAndAngle(R, 0, 1, 0, M_PI / 2);  // capsule z -> segment x
        else
          dRFromAxisAndAngle(R, 1, 0, 0, -M_PI / 2);  // capsule z -> segment y
        dGeomSetOffsetRotation(geom, R);
      }
      geoms_[i] = geom;
    }
  }
  ground_ = dCreatePlane(nullptr, 0, 0, 1, 0);

  // Joints and their DOF motors.
  const auto& js = model_.joints();
  joints_.resize(js.size());
  motors_.resize(js.size());
  stops_.resize(js.size());
  for (std::size_t j = 0; j < js.size(); ++j) {
    const Joint& jt = js[j];
    dBodyID parent = bodies_[static_cast<std::size_t>(jt.parent)];
    dBodyID child = bodies_[static_cast<std::size_t>(jt.child)];
    const Vec3 anchor = ref.p_W[static_cast<std::size_t>(jt.parent)] + jt.anchor_parent_S;
    const auto axis = [&](int k) -> const Vec3& { return model_.dofs()[static_cast<std::size_t>(jt.first_dof + k)].axis; };
    dJointID id = nullptr;
    switch (jt.type) {
      case JointType::kBall:
        id = dJointCreateBall(world_, nullptr);
        dJointAttach(id, parent, child);
        dJointSetBallAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetBallParam(id, dParamCFM, joint_cfm);
        dJointSetBallParam(id, dParamERP, params_.world.erp);
        break;
      case JointType::kUniversal:
        id = dJointCreateUniversal(world_, nullptr);
        dJointAttach(id, parent, child);
        dJointSetUniversalAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetUniversalAxis1(id, axis(0).x(), axis(0).y(), axis(0).z());
        dJointSetUniversalAxis2(id, axis(1).x(), axis(1).y(), axis(1).z());
        break;
      case JointType::kHinge:
        id = dJointCreateHinge(world_, nullptr);
        dJointAttach(id, parent, child);
        dJointSetHingeAnchor(id, anchor.x(), anchor.y(), anchor.z());
        dJointSetHingeAxis(id, axis(0).x(), axis(0).y(), axis(0).z());
        break;
    }
    joints_[j] = id;

    // Two user-mode angular motors on the same DOF axes: one carries the pose motors, the other the
    // range-of-motion stops. On one motor, ODE would apply the full motor force as an external torque
    // whenever a powered DOF sits at a stop; two separate rows let the solver handle that case.
    auto make_amotor = [&](bool is_stop) {
      dJointID am = dJointCreateAMotor(world_, nullptr);
      dJointAttach(am, parent, child);
      dJointSetAMotorMode(am, dAMotorUser);
      dJointSetAMotorNumAxes(am, jt.dof_count);
      for (int k = 0; k < jt.dof_count; ++k) {
        dJointSetAMotorAxis(am, k, 0, axis(k).x(), axis(k).y(), axis(k).z());
        if (is_stop) {
          dJointSetAMotorParam(am, param_id(dParamStopCFM, k), stop_cfm_);
          dJointSetAMotorParam(am, param_id(dParamStopERP, k), params_.world.erp);
          dJointSetAMotorParam(am, param_id(dParamBounce, k), 0.0);
        } else {
          dJointSetAMotorParam(am, param_id(dParamCFM, k), motor_cfm_);
        }
      }
      return am;
    };
    motors_[j] = make_amotor(false);
    stops_[j] = make_amotor(true);
  }

  // The residual joint between pelvis and world: a linear motor on the world axes and an angular motor
  // on the pelvis's axes, both inactive (no solver rows) until a residual target is set.
  dBodyID pelvis = bodies_[static_cast<std::size_t>(model_.root_segment())];
  residual_linear_ = dJointCreateLMotor(world_, nullptr);
  dJointAttach(residual_linear_, pelvis, nullptr);
  dJointSetLMotorNumAxes(residual_linear_, 3);
  residual_angular_ = dJointCreateAMotor(world_, nullptr);
  dJointAttach(residual_angular_, pelvis, nullptr);
  dJointSetAMotorMode(residual_angular_, dAMotorUser);
  dJointSetAMotorNumAxes(residual_angular_, 3);
  for (int k = 0; k < 3; ++k) {
    dJointSetLMotorAxis(residual_linear_, k, 0, k == 0, k == 1, k == 2);
    dJointSetAMotorAxis(residual_angular_, k, 0, k == 0, k == 1, k == 2);
    dJointSetLMotorParam(residual_linear_, param_id(dParamCFM, k), params_.residual.cfm);
    dJointSetAMotorParam(residual_angular_, param_id(dParamCFM, k), params_.residual.cfm);
    dJointSetLMotorParam(residual_linear_, param_id(dParamFMax, k), 0.0);
    dJointSetAMotorParam(residual_angular_, param_id(dParamFMax, k), 0.0);
  }
  dJointSetFeedback(residual_linear_, &residual_linear_fb_);
  dJointSetFeedback(residual_angular_, &residual_angular_fb_);

  contact_joints_ = dJointGroupCreate(0);
  const std::size_t max_contacts = model_.contact_groups().size() * static_cast<std::size_t>(params_.contact.max_points_per_foot);
  contact_feedback_.resize(max_contacts);
  contacts_.reserve(max_contacts);
  contact_ids_.reserve(max_contacts);
}

void World::set_pose(const Pose& pose) {
  if (pose.q.size() != model_.dof_count()) fail("pose has {} joint angles, the model has {} DOF", pose.q.size(), model_.dof_count());
  if (!pose.q.allFinite() || !pose.root_position_W.allFinite() || !pose.root_orientation_W.coeffs().allFinite())
    fail("pose contains NaN or infinite values; cannot place the model");
  const SegmentPoses sp = forward_kinematics(model_, pose);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    set_body_pose(bodies_[i], sp.p_W[i], sp.R_W[i]);
    dBodySetLinearVel(bodies_[i], 0, 0, 0);
    dBodySetAngularVel(bodies_[i], 0, 0, 0);
  }
}

void World::set_pose(const Pose& pose, const Pose& next, double dt) {
  if (!(dt > 0.0)) fail("set_pose: the time step must be positive, got {} s", dt);
  set_pose(pose);
  const SegmentPoses a = forward_kinematics(model_, pose);
  const SegmentPoses b = forward_kinematics(model_, next);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Vec3 v = (b.p_W[i] - a.p_W[i]) / dt;
    const Vec3 w = log_so3(b.R_W[i] * a.R_W[i].transpose()) / dt;
    dBodySetLinearVel(bodies_[i], v.x(), v.y(), v.z());
    dBodySetAngularVel(bodies_[i], w.x(), w.y(), w.z());
  }
}

SegmentPoses World::segment_poses() const {
  SegmentPoses out;
  out.p_W.resize(bodies_.size());
  out.R_W.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    out.p_W[i] = vec_of(dBodyGetPosition(bodies_[i]));
    out.R_W[i] = quat_of(bodies_[i]).normalized().toRotationMatrix();
  }
  return out;
}

Pose World::pose() const {
  return pose_from_segments(model_, segment_poses());
}

Eigen::VectorXd World::joint_angles() const {
  return pose().q;
}

void World::set_motor_targets(const Eigen::VectorXd& q_target) {
  if (q_target.size() != model_.dof_count()) fail("motor targets: got {} values for {} DOF", q_target.size(), model_.dof_count());
  if (!q_target.allFinite()) fail("motor targets contain NaN or infinite values");
  motor_target_ = q_target;
}

void World::set_motor_limits(const Eigen::VectorXd& fmax_nm) {
  if (fmax_nm.size() != model_.dof_count()) fail("motor limits: got {} values for {} DOF", fmax_nm.size(), model_.dof_count());
  if ((fmax_nm.array() < 0.0).any() || fmax_nm.hasNaN()) fail("motor limits must be >= 0 N m (infinity: no limit)");
  motor_fmax_ = fmax_nm;
}

void World::set_pose_springs(const Eigen::VectorXd& stiffness_nm_per_rad) {
  if (stiffness_nm_per_rad.size() != model_.dof_count())
    fail("pose springs: got {} stiffnesses for {} DOF", stiffness_nm_per_rad.size(), model_.dof_count());
  if ((stiffness_nm_per_rad.array() < 0.0).any() || !stiffness_nm_per_rad.allFinite())
    fail("pose spring stiffness must be finite and >= 0 N m/rad");
  spring_nm_per_rad_ = stiffness_nm_per_rad;
  springs_ = true;
}

void World::use_pose_motors() {
  springs_ = false;
  for (std::size_t j = 0; j < motors_.size(); ++j)
    for (int k = 0; k < model_.joints()[j].dof_count; ++k) dJointSetAMotorParam(motors_[j], param_id(dParamCFM, k), motor_cfm_);
}

void World::set_all_motor_limits(double fmax_nm) {
  set_motor_limits(Eigen::VectorXd::Constant(model_.dof_count(), fmax_nm));
}

void World::update_joint_motors(double dt) {
  const auto& js = model_.joints();
  for (std::size_t j = 0; j < js.size(); ++j) {
    const Joint& jt = js[j];
    const Mat3 R_P = quat_of(bodies_[static_cast<std::size_t>(jt.parent)]).normalized().toRotationMatrix();
    const Mat3 R_C = quat_of(bodies_[static_cast<std::size_t>(jt.child)]).normalized().toRotationMatrix();
    double q[3] = {0, 0, 0};
    hdm::joint_angles(model_, jt, R_P.transpose() * R_C, q);
    const int n = jt.dof_count;
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;  // no heap allocation
    const Small A = joint_rate_axes(model_, jt, q).leftCols(n);
    // Rows of the pseudo-inverse: dq_i/dt = G.row(i) . omega_rel (parent frame).
    const Small AtA = A.transpose() * A;
    const Small G = AtA.inverse() * A.transpose();
    dJointID motor = motors_[j];
    dJointID stop = stops_[j];
    const bool ball_tracking = tracking_ && jt.type == JointType::kBall;
    if (ball_tracking) {
      // Three orthonormal parent-fixed axes; the rotation vector of what is left to turn, per step.
      const Mat3 R_rel = R_P.transpose() * R_C;
      const Vec3 w = log_so3(tracking_R_[j] * R_rel.transpose()) / dt;
      for (int k = 0; k < 3; ++k) {
        const Vec3 u = -R_P.col(k);
        dJointSetAMotorAxis(motor, k, 0, u.x(), u.y(), u.z());
        dJointSetAMotorParam(motor, param_id(dParamVel, k), w[k]);
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), motor_fmax_[jt.first_dof + k]);
        dJointSetAMotorParam(motor, param_id(dParamCFM, k), motor_cfm_);
      }
    }
    for (int k = 0; k < n; ++k) {
      const auto& dof = model_.dofs()[static_cast<std::size_t>(jt.first_dof + k)];
      const Vec3 g = G.row(k).transpose();
      const double s = g.norm();
      // ODE measures an angular motor's rate as axis . (omega_body1 - omega_body2), body1 being the
      // parent, so the axis points against g for the rate to be +dq/dt.
      const Vec3 u = -(R_P * (g / s));
      dJointSetAMotorAxis(stop, k, 0, u.x(), u.y(), u.z());
      // ODE's rate along the unit axis is dq/dt / s: scale angles and stops alike.
      dJointSetAMotorAngle(stop, k, q[k] / s);
      dJointSetAMotorParam(stop, param_id(dParamLoStop, k), stops_enabled_ ? dof.lo_rad / s : -dInfinity);
      dJointSetAMotorParam(stop, param_id(dParamHiStop, k), stops_enabled_ ? dof.hi_rad / s : dInfinity);
      if (ball_tracking) continue;
      dJointSetAMotorAxis(motor, k, 0, u.x(), u.y(), u.z());
      if (tracking_) {
        dJointSetAMotorParam(motor, param_id(dParamVel, k), (tracking_q_[jt.first_dof + k] - q[k]) / dt / s);
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), motor_fmax_[jt.first_dof + k] * s);
        continue;
      }
      const double target = motor_target_[jt.first_dof + k];
      if (springs_) {
        // Implicit linear spring: an unbounded motor row whose force is (target rate - rate) / CFM, so
        // tau = k (target - q) for CFM = 1 / (k dt s^2) (plus a damping of k dt). k = 0: no row at all.
        const double k_spring = spring_nm_per_rad_[jt.first_dof + k];
        dJointSetAMotorParam(motor, param_id(dParamVel, k), (target - q[k]) / dt / s);
        if (k_spring > 0.0) dJointSetAMotorParam(motor, param_id(dParamCFM, k), 1.0 / (k_spring * dt * s * s));
        dJointSetAMotorParam(motor, param_id(dParamFMax, k), k_spring > 0.0 ? dInfinity : 0.0);
        continue;
      }
      const double fmax = motor_fmax_[jt.first_dof + k];
      const double reach_s = std::max(dt, motor_time_constant_s_);
      dJointSetAMotorParam(motor, param_id(dParamVel, k), fmax > 0.0 ? (target - q[k]) / reach_s / s : 0.0);
      // A torque lambda along u is a generalized torque lambda / s on DOF k.
      dJointSetAMotorParam(motor, param_id(dParamFMax, k), fmax * s);
    }
  }
}

void World::generate_contacts(double dt) {
  dJointGroupEmpty(contact_joints_);
  contacts_.clear();
  contact_ids_.clear();
  if (!contacts_enabled_) return;
  const int max_points = params_.contact.max_points_per_foot;
  // In dynamics the floor is probed a margin higher: a point within the margin gets a contact of
  // depth 0 (ODE clamps negative depth), which only stops it from moving further down.
  const double margin = mode_ == SimMode::kDynamics ? params_.contact.margin_m : 0.0;
  if (margin != ground_offset_) {
    dGeomPlaneSetParams(ground_, 0, 0, 1, margin);
    ground_offset_ = margin;
  }
  std::vector<std::pair<int, dContactGeom>>& found = contact_scratch_;
  std::vector<std::pair<int, dContactGeom>> chosen;
  for (std::size_t g = 0; g < model_.contact_groups().size(); ++g) {
    found.clear();
    for (int s : model_.contact_groups()[g].segments) {
      dContactGeom cg[8];
      const int n = dCollide(geoms_[static_cast<std::size_t>(s)], ground_, 8, cg, sizeof(dContactGeom));
      for (int k = 0; k < n; ++k) {
        cg[k].depth -= margin;
        found.emplace_back(s, cg[k]);
      }
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.second.depth > b.second.depth; });
    // Keep the points that span the largest support: the deepest, the farthest from it, then the one
    // making the largest triangle with those two, then (beyond 3) the farthest from all chosen.
    chosen.clear();
    auto xy = [](const dContactGeom& c) { return Eigen::Vector2d(c.pos[0], c.pos[1]); };
    std::vector<char> used(found.size(), 0);
    while (static_cast<int>(chosen.size()) < max_points && chosen.size() < found.size()) {
      std::size_t best = 0;
      double best_score = -1.0;
      for (std::size_t i = 0; i < found.size(); ++i) {
        if (used[i]) continue;
        double score = 0.0;
        const Eigen::Vector2d p = xy(found[i].second);
        if (chosen.empty()) {
          score = found.size() - i;  // the deepest (sorted)
        } else if (chosen.size() == 1) {
          score = (p - xy(chosen[0].second)).norm();
        } else if (chosen.size() == 2) {
          const Eigen::Vector2d a = xy(chosen[0].second), b = xy(chosen[1].second);
          const Eigen::Vector2d u = b - a, v = p - a;
          score = std::abs(u.x() * v.y() - u.y() * v.x());
          if (score < 1e-9) score = 1e-9 * (p - a).norm();  // collinear: prefer the farther
        } else {
          score = std::numeric_limits<double>::infinity();
          for (const auto& c : chosen) score = std::min(score, (p - xy(c.second)).norm());
        }
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
      used[best] = 1;
      chosen.push_back(found[best]);
    }
    for (const auto& [s, cg] : chosen) {
      dContact c{};
      c.surface.mode = dContactSoftCFM | dContactSoftERP | dContactApprox1;
      c.surface.mu = mode_ == SimMode::kFit ? params_.fit.contact_friction : params_.contact.friction;
      c.surface.soft_cfm = params_.contact.cfm;
      c.surface.soft_erp = params_.contact.erp;
      if (mode_ == SimMode::kDynamics && params_.contact.stiffness_n_per_m > 0.0) {
        // A spring-damper per point whose stiffness grows with the depth (a heel pad stiffens as it
        // is loaded): kp = k0 + k1 depth, kd = damping; implicit in the step (ERP/CFM of kp and kd).
        const double depth = std::max(0.0, cg.depth);
        const double kp = params_.contact.stiffness_n_per_m + params_.contact.stiffening_n_per_m2 * depth;
        const double kd = params_.contact.damping_n_s_per_m;
        c.surface.soft_cfm = 1.0 / (dt * kp + kd);
        c.surface.soft_erp = dt * kp / (dt * kp + kd);
      }
      if (params_.contact.slip_m_s_per_n > 0.0) {
        c.surface.mode |= dContactSlip1 | dContactSlip2;
        c.surface.slip1 = c.surface.slip2 = params_.contact.slip_m_s_per_n;
      }
      if (mode_ == SimMode::kDynamics && (params_.contact.rolling_friction_m > 0.0 || params_.contact.spinning_friction_m > 0.0)) {
        // A foot touches over an area, not at a point: up to rho x normal force of torque about the
        // tangent axes (the pressure moving within rho of the point) and rhoN x normal force about the
        // normal (the free moment an area can hold).
        // (dContactAxisDep: without it ODE uses rho for all three axes; mu2 then must be given too.)
        c.surface.mode |= dContactRolling | dContactAxisDep;
        c.surface.mu2 = c.surface.mu;
        c.surface.rho = c.surface.rho2 = params_.contact.rolling_friction_m;
        c.surface.rhoN = params_.contact.spinning_friction_m;
      }
      c.geom = cg;
      dJointID id = dJointCreateContact(world_, contact_joints_, &c);
      dJointAttach(id, bodies_[static_cast<std::size_t>(s)], nullptr);
      dJointSetFeedback(id, &contact_feedback_[contact_ids_.size()]);
      contact_ids_.push_back(id);
      ContactPoint cp;
      cp.segment = s;
      cp.group = static_cast<int>(g);
      cp.position_W = vec_of(cg.pos);
      cp.normal_W = vec_of(cg.normal);
      cp.depth_m = cg.depth;
      contacts_.push_back(cp);
    }
  }
}

void World::read_contact_forces() {
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    contacts_[i].force_W = vec_of(contact_feedback_[i].f1);
    contacts_[i].torque_W = vec_of(contact_feedback_[i].t1);
  }
}

void World::check_finite() const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k]))
        fail("simulation diverged at t = {:.4f} s: segment '{}' has a non-finite state (try a smaller time step or softer CFM)", time_s_,
             model_.segments()[i].name);
    }
  }
}

void World::step(double dt) {
  if (!(dt > 0.0 && std::isfinite(dt))) fail("step: the time step must be a positive number of seconds, got {}", dt);
  ode::ensure_initialized();
  if (feedback_) pre_step_ = segment_poses();
  update_joint_motors(dt);
  update_residual(dt);
  generate_contacts(dt);
  if (quick_iterations_ > 0) {
    dRandSetSeed(0);  // the same shuffle every step: the same input gives the same answer, in any thread order
    dWorldQuickStep(world_, dt);
  } else {
    dWorldStep(world_, dt);
  }
  read_contact_forces();
  read_residual();
  time_s_ += dt;
  check_finite();
}

void World::set_tracking_target(const Pose& next) {
  if (next.q.size() != model_.dof_count())
    fail("tracking target has {} joint angles, the model has {} DOF", next.q.size(), model_.dof_count());
  if (!next.q.allFinite()) fail("tracking target contains NaN or infinite joint angles");
  tracking_q_ = next.q;
  tracking_R_.resize(model_.joints().size());
  for (std::size_t j = 0; j < model_.joints().size(); ++j) {
    const Joint& jt = model_.joints()[j];
    tracking_R_[j] = joint_rotation(model_, jt, next.q.data() + jt.first_dof);
  }
  tracking_ = true;
}

void World::set_residual_target(const Vec3& pelvis_position_W, const Quat& pelvis_orientation_W, const Vec3& velocity_W,
                                const Vec3& angular_velocity_W) {
  if (!pelvis_position_W.allFinite() || !pelvis_orientation_W.coeffs().allFinite() || !velocity_W.allFinite() ||
      !angular_velocity_W.allFinite())
    fail("residual target: the pelvis pose contains NaN or infinite values");
  residual_p_ = pelvis_position_W;
  residual_R_ = pelvis_orientation_W.normalized();
  residual_v_ = velocity_W;
  residual_w_ = angular_velocity_W;
  residual_active_ = true;
}

void World::set_residual_dofs(const std::array<bool, 6>& enabled, const std::array<double, 6>& limit) {
  for (std::size_t i = 0; i < 6; ++i)
    if (!(limit[i] >= 0.0)) fail("residual {} limit must be >= 0, got {}", kResidualDofNames[i], limit[i]);
  residual_enabled_ = enabled;
  residual_limit_ = limit;
}

void World::update_residual(double dt) {
  const dBodyID pelvis = bodies_[static_cast<std::size_t>(model_.root_segment())];
  if (!residual_active_) {
    for (int k = 0; k < 3; ++k) {
      dJointSetLMotorParam(residual_linear_, param_id(dParamFMax, k), 0.0);
      dJointSetAMotorParam(residual_angular_, param_id(dParamFMax, k), 0.0);
    }
    return;
  }
  const Vec3 p = vec_of(dBodyGetPosition(pelvis));
  const Mat3 R = quat_of(pelvis).normalized().toRotationMatrix();
  const Vec3 e_lin = residual_p_ - p;
  Mat3 R_target = residual_R_.toRotationMatrix();
  // Without a yaw residual the body may turn about the vertical as its feet make it; pitch and roll
  // then aim at the fitted tilt about the current heading, not at the fitted heading.
  if (!residual_enabled_[5]) R_target = with_heading_of(R_target, R);
  const Vec3 e_ang = log_so3(R_target * R.transpose());
  auto fmax = [&](std::size_t i) {
    if (!residual_enabled_[i]) return 0.0;
    return (residual_limit_[i] > 0.0 && std::isfinite(residual_limit_[i])) ? residual_limit_[i] : dInfinity;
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
      cfm = params_.residual.cfm;
      c = e / dt;
    }
  };
  const double kf = residual_springs_ ? params_.residual.force_stiffness_n_per_m : 0.0;
  const double kt = residual_springs_ ? params_.residual.torque_stiffness_nm_per_rad : 0.0;
  const double df = residual_springs_ && kf > 0.0 ? params_.residual.force_damping_n_s_per_m : 0.0;
  const double dtq = residual_springs_ && kt > 0.0 ? params_.residual.torque_damping_nm_s_per_rad : 0.0;
  for (int k = 0; k < 3; ++k) {
    residual_axes_[static_cast<std::size_t>(k)] = Vec3::Unit(k);
    const Vec3 a = R.col(k);
    residual_axes_[static_cast<std::size_t>(3 + k)] = a;
    dJointSetAMotorAxis(residual_angular_, k, 0, a.x(), a.y(), a.z());
    // Both motors act between the pelvis (body 1) and the world: the rate is axis . pelvis velocity.
    double c = 0.0, cfm = 0.0;
    row(kf, df, e_lin[k], residual_v_[k], c, cfm);
    dJointSetLMotorParam(residual_linear_, param_id(dParamVel, k), c);
    dJointSetLMotorParam(residual_linear_, param_id(dParamCFM, k), cfm);
    row(kt, dtq, e_ang.dot(a), residual_w_.dot(a), c, cfm);
    dJointSetAMotorParam(residual_angular_, param_id(dParamVel, k), c);
    dJointSetAMotorParam(residual_angular_, param_id(dParamCFM, k), cfm);
    dJointSetLMotorParam(residual_linear_, param_id(dParamFMax, k), fmax(static_cast<std::size_t>(k)));
    dJointSetAMotorParam(residual_angular_, param_id(dParamFMax, k), fmax(static_cast<std::size_t>(3 + k)));
  }
}

void World::read_residual() {
  ResidualWrench r;
  if (residual_active_) {
    r.force_W = vec_of(residual_linear_fb_.f1);
    r.torque_W = vec_of(residual_angular_fb_.t1) + vec_of(residual_linear_fb_.t1);
    for (std::size_t i = 0; i < 6; ++i) {
      const Vec3& a = residual_axes_[i];
      r.component[i] = i < 3 ? r.force_W.dot(a) : r.torque_W.dot(a);
      const double lim = residual_limit_[i];
      r.saturated[i] = residual_enabled_[i] && lim > 0.0 && std::isfinite(lim) && std::abs(r.component[i]) >= 0.999 * lim;
    }
  }
  residual_wrench_ = r;
}

void World::add_force_at(int segment, const Vec3& force_W, const Vec3& point_W) {
  if (segment < 0 || segment >= static_cast<int>(bodies_.size())) fail("add_force_at: no segment {}", segment);
  if (!force_W.allFinite() || !point_W.allFinite())
    fail("external force on '{}' is not finite", model_.segments()[static_cast<std::size_t>(segment)].name);
  dBodyAddForceAtPos(bodies_[static_cast<std::size_t>(segment)], force_W.x(), force_W.y(), force_W.z(), point_W.x(), point_W.y(),
                     point_W.z());
}

void World::add_torque(int segment, const Vec3& torque_W) {
  if (segment < 0 || segment >= static_cast<int>(bodies_.size())) fail("add_torque: no segment {}", segment);
  if (!torque_W.allFinite()) fail("external torque on '{}' is not finite", model_.segments()[static_cast<std::size_t>(segment)].name);
  dBodyAddTorque(bodies_[static_cast<std::size_t>(segment)], torque_W.x(), torque_W.y(), torque_W.z());
}

void World::add_joint_torque(int joint, const Vec3& torque_W) {
  if (joint < 0 || joint >= static_cast<int>(joints_.size())) fail("add_joint_torque: no joint {}", joint);
  const Joint& jt = model_.joints()[static_cast<std::size_t>(joint)];
  add_torque(jt.child, torque_W);
  add_torque(jt.parent, -torque_W);
}

void World::enable_joint_feedback() {
  if (feedback_) return;
  joint_feedback_.assign(joints_.size(), {});
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    dJointSetFeedback(joints_[j], &joint_feedback_[j][0]);
    dJointSetFeedback(motors_[j], &joint_feedback_[j][1]);
    dJointSetFeedback(stops_[j], &joint_feedback_[j][2]);
  }
  feedback_ = true;
  pre_step_ = segment_poses();
}

JointWrench World::joint_wrench(int joint) const {
  if (!feedback_) fail("joint_wrench: call enable_joint_feedback() before stepping");
  if (joint < 0 || joint >= static_cast<int>(joints_.size())) fail("joint_wrench: no joint {}", joint);
  const Joint& jt = model_.joints()[static_cast<std::size_t>(joint)];
  const auto& fb = joint_feedback_[static_cast<std::size_t>(joint)];
  JointWrench w;
  // Body 2 of each of these joints is the child; its torque is about the child's centre of mass.
  Vec3 t = Vec3::Zero();
  for (const dJointFeedback& f : fb) {
    w.force_W += vec_of(f.f2);
    t += vec_of(f.t2);
  }
  w.actuated_torque_W = vec_of(fb[1].t2) + vec_of(fb[2].t2);
  const Vec3 com = pre_step_.p_W[static_cast<std::size_t>(jt.child)];
  const Vec3 anchor = joint_anchor_from_child_W(jt, pre_step_);
  w.torque_W = t + (com - anchor).cross(w.force_W);
  return w;
}

void World::set_solver(int quick_iterations, double over_relaxation) {
  if (quick_iterations < 0 || quick_iterations > 100000)
    fail("solver iterations must be 0 (dense) or a positive count, got {}", quick_iterations);
  if (!(over_relaxation > 0.0 && over_relaxation < 2.0)) fail("solver over-relaxation must be in (0, 2), got {}", over_relaxation);
  quick_iterations_ = quick_iterations;
  if (quick_iterations_ > 0) {
    dWorldSetQuickStepNumIterations(world_, quick_iterations_);
    dWorldSetQuickStepW(world_, over_relaxation);
    // QuickStep shuffles its constraints with ODE's process-wide random generator: seed it so the
    // same input gives the same result (when worlds step in parallel the shuffles interleave).
    dRandSetSeed(0);
  }
}

Vec3 World::total_contact_force_W() const {
  Vec3 f = Vec3::Zero();
  for (const auto& c : contacts_) f += c.force_W;
  return f;
}

double World::max_joint_separation_m() const {
  const SegmentPoses sp = segment_poses();
  double worst = 0.0;
  for (const Joint& jt : model_.joints())
    worst = std::max(worst, (joint_anchor_from_parent_W(jt, sp) - joint_anchor_from_child_W(jt, sp)).norm());
  return worst;
}

double World::kinetic_energy_j() const {
  double e = 0.0;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const auto& mp = model_.segments()[i].mass;
    const Vec3 v = vec_of(dBodyGetLinearVel(bodies_[i]));
    const Vec3 w = vec_of(dBodyGetAngularVel(bodies_[i]));
    const Mat3 R = quat_of(bodies_[i]).normalized().toRotationMatrix();
    e += 0.5 * mp.mass_kg * v.squaredNorm() + 0.5 * w.dot(R * mp.inertia_kg_m2 * R.transpose() * w);
  }
  return e;
}

Vec3 World::center_of_mass_W() const {
  Vec3 c = Vec3::Zero();
  for (std::size_t i = 0; i < bodies_.size(); ++i) c += model_.segments()[i].mass.mass_kg * vec_of(dBodyGetPosition(bodies_[i]));
  return c / model_.total_mass_kg();
}

WorldState World::save_state() const {
  WorldState s;
  s.time_s = time_s_;
  s.bodies.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    auto& b = s.bodies[i];
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* q = dBodyGetQuaternion(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(k)] = p[k];
    for (int k = 0; k < 4; ++k) b[static_cast<std::size_t>(3 + k)] = q[k];
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(7 + k)] = v[k];
    for (int k = 0; k < 3; ++k) b[static_cast<std::size_t>(10 + k)] = w[k];
  }
  return s;
}

void World::restore_state(const WorldState& state) {
  if (state.bodies.size() != bodies_.size())
    fail("restore_state: the state holds {} bodies, this world has {}", state.bodies.size(), bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const auto& b = state.bodies[i];
    dBodySetPosition(bodies_[i], b[0], b[1], b[2]);
    const dQuaternion q{b[3], b[4], b[5], b[6]};
    dBodySetQuaternion(bodies_[i], q);
    dBodySetLinearVel(bodies_[i], b[7], b[8], b[9]);
    dBodySetAngularVel(bodies_[i], b[10], b[11], b[12]);
  }
  time_s_ = state.time_s;
}

}  // namespace hdm
