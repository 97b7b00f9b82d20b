#include "hdm/dynamics/inverse_dynamics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/dynamics/ground_forces.h"
#include "hdm/sim/world.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vec3 body_angular_velocity(const World& w, int segment) {
  const dReal* v = dBodyGetAngularVel(w.body(segment));
  return {v[0], v[1], v[2]};
}

Vec3 body_linear_velocity(const World& w, int segment) {
  const dReal* v = dBodyGetLinearVel(w.body(segment));
  return {v[0], v[1], v[2]};
}

void check_poses(const BodyModel& model, const std::vector<Pose>& poses, double rate_hz) {
  if (!(rate_hz > 0.0 && std::isfinite(rate_hz))) fail("inverse dynamics: the frame rate must be positive, got {} Hz", rate_hz);
  if (poses.size() < 3) fail("inverse dynamics needs at least 3 frames of joint angles, got {}", poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Pose& p = poses[k];
    if (p.q.size() != model.dof_count())
      fail("inverse dynamics: frame {} has {} joint angles, the model has {} DOF", k, p.q.size(), model.dof_count());
    if (!p.q.allFinite() || !p.root_position_W.allFinite() || !p.root_orientation_W.coeffs().allFinite()) {
      int dof = -1;
      for (int i = 0; i < p.q.size(); ++i)
        if (!std::isfinite(p.q[i])) dof = i;
      fail("inverse dynamics: frame {} has a non-finite {} (fill or cut the gap before running inverse dynamics)", k,
           dof >= 0 ? "angle of " + model.dofs()[static_cast<std::size_t>(dof)].name : std::string("root pose"));
    }
  }
}

// For each foot: the plates (indices) whose load goes to it at this frame, and where.
struct AppliedLoad {
  int foot = -1;
  int segment = -1;
  Vec3 force_W = Vec3::Zero();
  Vec3 cop_W = Vec3::Zero();
  double free_moment_nm = 0.0;
};

std::vector<AppliedLoad> plate_loads(const BodyModel& model, const std::vector<ForcePlate>& plates, int frame, const SegmentPoses& segments,
                                     double min_force_n) {
  std::vector<AppliedLoad> loads;
  for (const ForcePlate& plate : plates) {
    if (frame >= plate.samples()) continue;
    const Vec3& f = plate.force_W[static_cast<std::size_t>(frame)];
    const Vec3& c = plate.cop_W[static_cast<std::size_t>(frame)];
    if (!f.allFinite() || !c.allFinite() || f.norm() < min_force_n) continue;
    AppliedLoad load;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < model.contact_groups().size(); ++g) {
      for (int s : model.contact_groups()[g].segments) {
        const Vec3 d = segments.p_W[static_cast<std::size_t>(s)] - c;
        const double dist = std::hypot(d.x(), d.y());
        if (dist < best) {
          best = dist;
          load.foot = static_cast<int>(g);
          load.segment = s;
        }
      }
    }
    if (load.foot < 0) continue;
    load.force_W = f;
    load.cop_W = c;
    const double fm = frame < static_cast<int>(plate.free_moment_nm.size()) ? plate.free_moment_nm[static_cast<std::size_t>(frame)] : 0.0;
    load.free_moment_nm = std::isfinite(fm) ? fm : 0.0;
    loads.push_back(load);
  }
  return loads;
}

void apply_loads(World& w, const std::vector<AppliedLoad>& loads) {
  for (const AppliedLoad& l : loads) {
    w.add_force_at(l.segment, l.force_W, l.cop_W);
    w.add_torque(l.segment, Vec3(0.0, 0.0, l.free_moment_nm));
  }
}

// Residual DOF for the options: measured forces take all six, unlimited.
void configure_residual(World& w, const Params& params, const IdOptions& options) {
  if (options.measured_forces) {
    w.set_residual_dofs({true, true, true, true, true, true}, {0, 0, 0, 0, 0, 0});
    w.set_residual_springs(false);
  } else {
    w.set_residual_dofs(params.residual.enabled, params.residual.limit);
  }
}

// The fitted pelvis velocity at frame k (central difference; one-sided at the ends), world axes.
void pelvis_rate(const std::vector<Pose>& poses, int k, double dt, Vec3& v_W, Vec3& w_W) {
  const int n = static_cast<int>(poses.size());
  const int a = std::max(0, k - 1), b = std::min(n - 1, k + 1);
  const double h = (b - a) * dt;
  const Pose& pa = poses[static_cast<std::size_t>(a)];
  const Pose& pb = poses[static_cast<std::size_t>(b)];
  v_W = (pb.root_position_W - pa.root_position_W) / h;
  w_W = log_so3(pb.root_orientation_W.toRotationMatrix() * pa.root_orientation_W.toRotationMatrix().transpose()) / h;
}

// The tilt error (rad): the rotation from a to b once b is turned to a's heading.
double tilt_error_rad(const Quat& a, const Quat& b) {
  const Mat3 Ra = a.toRotationMatrix();
  return log_so3(with_heading_of(b.toRotationMatrix(), Ra) * Ra.transpose()).norm();
}

}  // namespace

bool centre_of_pressure(const std::vector<Vec3>& points_W, const std::vector<Vec3>& forces_W, double height_m, Vec3& cop_W,
                        double& free_moment_nm) {
  Vec3 F = Vec3::Zero();
  Vec3 M = Vec3::Zero();  // about (0, 0, height)
  const Vec3 o(0.0, 0.0, height_m);
  for (std::size_t i = 0; i < points_W.size(); ++i) {
    F += forces_W[i];
    M += (points_W[i] - o).cross(forces_W[i]);
  }
  if (!(F.z() > 1e-6)) return false;
  // M = p x F + (0, 0, Tz) with p = (x, y, 0) relative to o.
  const double x = -M.y() / F.z();
  const double y = M.x() / F.z();
  cop_W = Vec3(x, y, height_m);
  free_moment_nm = M.z() - (x * F.y() - y * F.x());
  return true;
}

IdResult inverse_dynamics(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                          const IdOptions& options, const std::function<void(int, int)>& progress) {
  check_poses(model, poses, rate_hz);
  if (options.step_check_every < 0) fail("inverse dynamics: step_check_every must be >= 0, got {}", options.step_check_every);
  if (options.distributed && options.contacts && !options.measured_forces)
    return distributed_inverse_dynamics(model, params, poses, rate_hz, options, progress);
  const double dt = 1.0 / rate_hz;
  const int frames = static_cast<int>(poses.size());
  const int steps = frames - 1;
  const int D = model.dof_count();
  const int J = static_cast<int>(model.joints().size());
  const int F = static_cast<int>(model.contact_groups().size());

  IdResult r;
  r.rate_hz = rate_hz;
  r.weight_n = model.total_mass_kg() * params.world.gravity_m_s2.norm();
  for (const Dof& d : model.dofs()) r.dof_names.push_back(d.name);
  for (const Joint& jt : model.joints()) {
    r.joint_names.push_back(jt.name);
    std::vector<int> idx;
    for (int k = 0; k < jt.dof_count; ++k) idx.push_back(jt.first_dof + k);
    r.joint_dofs.push_back(idx);
  }
  for (const ContactGroup& g : model.contact_groups()) {
    r.foot_names.push_back(g.name);
    r.foot_segments_first.push_back(g.segments.empty() ? -1 : g.segments.front());
  }
  r.time_s.resize(static_cast<std::size_t>(steps));
  r.tau_nm.setZero(steps, D);
  r.qdot_rad_s.setZero(steps, D);
  r.joint_torque_W.setZero(steps, 3 * J);
  r.joint_force_W.setZero(steps, 3 * J);
  r.actuated_torque_W.setZero(steps, 3 * J);
  r.omega_rel_W.setZero(steps, 3 * J);
  r.grf_W.assign(static_cast<std::size_t>(F), Eigen::MatrixXd::Zero(steps, 3));
  r.cop_W.assign(static_cast<std::size_t>(F), Eigen::MatrixXd::Constant(steps, 3, kNaN));
  r.free_moment_nm.assign(static_cast<std::size_t>(F), Eigen::VectorXd::Zero(steps));
  r.residual.setZero(steps, 6);
  r.residual_force_W.setZero(steps, 3);
  r.residual_torque_W.setZero(steps, 3);
  r.residual_saturated.setConstant(steps, 6, false);
  r.pelvis_twist.setZero(steps, 6);
  r.achieved.resize(static_cast<std::size_t>(frames));

  World w(model, params, SimMode::kDynamics);
  w.enable_joint_feedback();
  w.set_contacts_enabled(options.contacts && !options.measured_forces);
  const double fmax = params.dynamics.motor_fmax_nm;
  const Eigen::VectorXd limits = Eigen::VectorXd::Constant(D, options.unlimited_motors ? dInfinity : fmax);
  w.set_motor_limits(limits);
  configure_residual(w, params, options);
  w.set_pose(poses[0], poses[1], dt);
  r.achieved[0] = w.pose();
  const int root = model.root_segment();

  int saturated_steps = 0;
  std::vector<double> check_errors, contact_check_errors;
  double grf_z_sum = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Vec3> points, forces;
  for (int k = 0; k < steps; ++k) {
    r.time_s[static_cast<std::size_t>(k)] = k * dt;
    const Pose& next = poses[static_cast<std::size_t>(k + 1)];
    w.set_tracking_target(next);
    Vec3 v_target, w_target;
    pelvis_rate(poses, k + 1, dt, v_target, w_target);
    w.set_residual_target(next.root_position_W, next.root_orientation_W, v_target, w_target);
    std::vector<AppliedLoad> loads;
    if (options.measured_forces) {
      loads = plate_loads(model, options.force_plates, k, w.segment_poses(), options.plate_min_force_n);
      apply_loads(w, loads);
    }
    const bool check = options.step_check_every > 0 && k % options.step_check_every == 0;
    WorldState before;
    if (check) before = w.save_state();
    w.step(dt);

    const SegmentPoses pre = w.pre_step_segment_poses();  // a copy: the step check steps the world again
    const Pose q_pre = pose_from_segments(model, pre);
    for (int j = 0; j < J; ++j) {
      const Joint& jt = model.joints()[static_cast<std::size_t>(j)];
      const JointWrench jw = w.joint_wrench(j);
      const Mat3& R_P = pre.R_W[static_cast<std::size_t>(jt.parent)];
      const Mat3 A = joint_rate_axes(model, jt, q_pre.q.data() + jt.first_dof);
      const Vec3 w_rel = body_angular_velocity(w, jt.child) - body_angular_velocity(w, jt.parent);
      const int n = jt.dof_count;
      const Eigen::MatrixXd An = A.leftCols(n);
      const Eigen::MatrixXd G = (An.transpose() * An).inverse() * An.transpose();
      const Eigen::VectorXd qd = G * (R_P.transpose() * w_rel);
      for (int i = 0; i < n; ++i) {
        const Vec3 a = R_P * A.col(i);
        r.tau_nm(k, jt.first_dof + i) = jw.torque_W.dot(a);
        r.qdot_rad_s(k, jt.first_dof + i) = qd[i];
      }
      r.joint_torque_W.block<1, 3>(k, 3 * j) = jw.torque_W.transpose();
      r.joint_force_W.block<1, 3>(k, 3 * j) = jw.force_W.transpose();
      r.actuated_torque_W.block<1, 3>(k, 3 * j) = jw.actuated_torque_W.transpose();
      r.omega_rel_W.block<1, 3>(k, 3 * j) = w_rel.transpose();
    }

    // Ground forces per foot.
    double fz = 0.0;
    for (int g = 0; g < F; ++g) {
      points.clear();
      forces.clear();
      double extra_free = 0.0;
      if (options.measured_forces) {
        for (const AppliedLoad& l : loads) {
          if (l.foot != g) continue;
          points.push_back(l.cop_W);
          forces.push_back(l.force_W);
          extra_free += l.free_moment_nm;
        }
      } else {
        for (const ContactPoint& c : w.contacts()) {
          if (c.group != g) continue;
          points.push_back(c.position_W);
          forces.push_back(c.force_W);
        }
      }
      Vec3 total = Vec3::Zero();
      for (const Vec3& f : forces) total += f;
      r.grf_W[static_cast<std::size_t>(g)].row(k) = total.transpose();
      fz += total.z();
      double height = 0.0;
      for (const Vec3& p : points) height += p.z();
      if (!points.empty()) height /= static_cast<double>(points.size());
      Vec3 cop;
      double tz = 0.0;
      if (centre_of_pressure(points, forces, height, cop, tz)) {
        r.cop_W[static_cast<std::size_t>(g)].row(k) = cop.transpose();
        r.free_moment_nm[static_cast<std::size_t>(g)][k] = tz + extra_free;
      }
    }
    grf_z_sum += fz;

    const ResidualWrench res = w.residual_wrench();  // a copy: the step check steps the world again
    bool sat = false;
    for (int i = 0; i < 6; ++i) {
      r.residual(k, i) = res.component[static_cast<std::size_t>(i)];
      r.residual_saturated(k, i) = res.saturated[static_cast<std::size_t>(i)];
      sat = sat || res.saturated[static_cast<std::size_t>(i)];
    }
    if (sat) ++saturated_steps;
    r.residual_force_W.row(k) = res.force_W.transpose();
    r.residual_torque_W.row(k) = res.torque_W.transpose();
    r.pelvis_twist.block<1, 3>(k, 0) = body_linear_velocity(w, root).transpose();
    r.pelvis_twist.block<1, 3>(k, 3) = body_angular_velocity(w, root).transpose();
    if (options.unlimited_motors && (r.tau_nm.row(k).array().abs() > fmax).any()) ++r.motor_over_limit_steps;

    if (check) {
      // Rewind, switch the motors off, apply what they did as plain torques, step again: once with the
      // ground forces of the step applied as plain loads too (contacts off: an identity, round-off
      // only), and in contact mode once more with the contacts solved again (where a foot's several
      // contacts can share its load in more than one way the solver may pick another split).
      const WorldState after = w.save_state();
      const Pose q_motor = w.pose();
      const Vec3 grf_motor = w.total_contact_force_W();
      const std::vector<ContactPoint> contacts = w.contacts();
      const bool contacts_on = w.contacts_enabled();
      auto replay_step = [&](bool resolve_contacts) {
        w.restore_state(before);
        w.clear_tracking_target();
        w.set_all_motor_limits(0.0);
        w.set_stops_enabled(false);
        w.clear_residual();
        for (int j = 0; j < J; ++j) w.add_joint_torque(j, r.actuated_torque_W.block<1, 3>(k, 3 * j).transpose());
        w.add_force_at(root, res.force_W, pre.p_W[static_cast<std::size_t>(root)]);
        w.add_torque(root, res.torque_W);
        apply_loads(w, loads);
        if (!resolve_contacts) {
          w.set_contacts_enabled(false);
          for (const ContactPoint& c : contacts) {
            const dReal* com = dBodyGetPosition(w.body(c.segment));
            w.add_force_at(c.segment, c.force_W, Vec3(com[0], com[1], com[2]));
            w.add_torque(c.segment, c.torque_W);
          }
        }
        w.step(dt);
        w.set_contacts_enabled(contacts_on);
        const Pose q_free = w.pose();
        double worst = (q_free.q - q_motor.q).cwiseAbs().maxCoeff();
        worst = std::max(
            worst, 2.0 * std::asin(std::min(1.0, (q_free.root_orientation_W.inverse() * q_motor.root_orientation_W).vec().norm())));
        return worst;
      };
      const double worst = replay_step(false);
      r.step_check_max_rad = std::max(r.step_check_max_rad, worst);
      check_errors.push_back(worst);
      if (contacts_on) {
        const double worst_c = replay_step(true);
        r.step_check_contact_max_rad = std::max(r.step_check_contact_max_rad, worst_c);
        contact_check_errors.push_back(worst_c);
        r.step_check_max_grf_n = std::max(r.step_check_max_grf_n, (w.total_contact_force_W() - grf_motor).norm());
      }
      ++r.steps_checked;
      w.restore_state(after);
      w.set_motor_limits(limits);
      w.set_stops_enabled(true);
      // The residual target is set again at the next step; the contact forces of the motor-driven step
      // are what the tables already hold.
    }
    r.achieved[static_cast<std::size_t>(k + 1)] = w.pose();
    if (progress) progress(k + 1, steps);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.fps = r.seconds > 0.0 ? steps / r.seconds : 0.0;

  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  r.step_check_median_rad = median(check_errors);
  r.step_check_contact_median_rad = median(contact_check_errors);
  r.mean_vertical_grf_over_weight = r.weight_n > 0.0 ? grf_z_sum / steps / r.weight_n : 0.0;
  r.residual_force_rms_n = std::sqrt(r.residual_force_W.rowwise().squaredNorm().mean());
  r.residual_torque_rms_nm = std::sqrt(r.residual_torque_W.rowwise().squaredNorm().mean());
  r.residual_saturated_fraction = static_cast<double>(saturated_steps) / steps;
  double sq = 0.0;
  r.pelvis_position_error_m.resize(frames);
  r.pelvis_orientation_error_rad.resize(frames);
  r.pelvis_tilt_error_rad.resize(frames);
  r.pelvis_height_error_m.resize(frames);
  for (int k = 0; k < frames; ++k) {
    const Pose& a = r.achieved[static_cast<std::size_t>(k)];
    const Pose& t = poses[static_cast<std::size_t>(k)];
    r.pelvis_position_error_m[k] = (a.root_position_W - t.root_position_W).norm();
    r.pelvis_orientation_error_rad[k] = a.root_orientation_W.angularDistance(t.root_orientation_W);
    r.pelvis_height_error_m[k] = a.root_position_W.z() - t.root_position_W.z();
    r.pelvis_tilt_error_rad[k] = tilt_error_rad(a.root_orientation_W, t.root_orientation_W);
    const Eigen::VectorXd e = r.achieved[static_cast<std::size_t>(k)].q - poses[static_cast<std::size_t>(k)].q;
    r.tracking_max_rad = std::max(r.tracking_max_rad, e.cwiseAbs().maxCoeff());
    sq += e.squaredNorm();
  }
  r.tracking_rms_rad = std::sqrt(sq / (static_cast<double>(frames) * D));

  if (!options.measured_forces) {
    for (int k = 0; k < frames && r.lost_track_frame < 0; ++k)
      if (r.pelvis_tilt_error_rad[k] > 0.1 || std::abs(r.pelvis_height_error_m[k]) > 0.05) r.lost_track_frame = k;
    if (r.lost_track_frame >= 0)
      r.diagnostics.warn(
          "id.lost_track",
          fmt::format("from frame {} ({:.2f} s) the model no longer follows the fitted pelvis (tilted more than 0.1 rad from it or more "
                      "than 5 cm higher or lower; worst {:.2f} rad, {:.2f} m): the feet and the limited residual do not hold it, and "
                      "torques and ground forces after that frame do not describe the recorded motion (try --support residual, or "
                      "force plates)",
                      r.lost_track_frame, r.lost_track_frame * dt, r.pelvis_tilt_error_rad.maxCoeff(),
                      r.pelvis_height_error_m.cwiseAbs().maxCoeff()),
          r.lost_track_frame);
  }
  if (r.motor_over_limit_steps > 0)
    r.diagnostics.warn("id.motor_limit", fmt::format("{} of {} steps needed a joint torque over dynamics.motor_fmax_nm = {} N m",
                                                     r.motor_over_limit_steps, steps, fmax));
  if (r.residual_saturated_fraction > 0.05)
    r.diagnostics.warn("id.residual_saturated",
                       fmt::format("the residual sat at its limit in {:.1f}% of steps: the motion needs more support than the feet give "
                                   "(check the model's mass, the contact, or raise residual.*_limit)",
                                   100.0 * r.residual_saturated_fraction));
  if (r.tracking_max_rad > 0.05)
    r.diagnostics.warn("id.tracking",
                       fmt::format("the model followed the angles within {:.3f} rad at worst (motors at their limits or stops in the way)",
                                   r.tracking_max_rad));
  return r;
}

ReplayResult replay_forward(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                            const IdOptions& options, const IdResult& id) {
  check_poses(model, poses, rate_hz);
  if (id.steps() + 1 != static_cast<int>(poses.size()))
    fail("replay: the inverse dynamics has {} steps for {} frames", id.steps(), poses.size());
  const double dt = 1.0 / rate_hz;
  const int frames = static_cast<int>(poses.size());
  const int D = model.dof_count();
  const int J = static_cast<int>(model.joints().size());
  const int root = model.root_segment();

  ReplayResult out;
  out.time_s.resize(static_cast<std::size_t>(frames));
  out.drift_rad = Eigen::MatrixXd::Constant(frames, D, kNaN);
  out.drift_rms_rad = Eigen::VectorXd::Constant(frames, kNaN);
  out.pelvis_drift_m = Eigen::VectorXd::Constant(frames, kNaN);

  World w(model, params, SimMode::kDynamics);
  w.set_contacts_enabled(options.contacts && !options.measured_forces && id.distributed_ground.empty());
  w.set_all_motor_limits(0.0);
  w.set_stops_enabled(false);
  w.set_pose(poses[0], poses[1], dt);
  const double z0 = poses[0].root_position_W.z();

  // The recorded torques in their parent segment's frame (and the residual torque in the pelvis
  // frame), so that they turn with the replayed body rather than stay fixed in the world.
  auto record = [&](int k) {
    const Pose p = w.pose();
    const Eigen::VectorXd e = p.q - poses[static_cast<std::size_t>(k)].q;
    out.time_s[static_cast<std::size_t>(k)] = k * dt;
    out.drift_rad.row(k) = e.transpose();
    out.drift_rms_rad[k] = std::sqrt(e.squaredNorm() / D);
    out.pelvis_drift_m[k] = (p.root_position_W - poses[static_cast<std::size_t>(k)].root_position_W).norm();
    out.frames_replayed = k + 1;
    return p;
  };
  record(0);
  for (int k = 0; k + 1 < frames; ++k) {
    const SegmentPoses now = w.segment_poses();
    const SegmentPoses then = forward_kinematics(model, id.achieved[static_cast<std::size_t>(k)]);
    for (int j = 0; j < J; ++j) {
      const Joint& jt = model.joints()[static_cast<std::size_t>(j)];
      const Vec3 T_W = id.actuated_torque_W.block<1, 3>(k, 3 * j).transpose();
      const Mat3& R_then = then.R_W[static_cast<std::size_t>(jt.parent)];
      const Mat3& R_now = now.R_W[static_cast<std::size_t>(jt.parent)];
      w.add_joint_torque(j, R_now * (R_then.transpose() * T_W));
    }
    const Mat3& Rp_then = then.R_W[static_cast<std::size_t>(root)];
    const Mat3& Rp_now = now.R_W[static_cast<std::size_t>(root)];
    w.add_force_at(root, id.residual_force_W.row(k).transpose(), now.p_W[static_cast<std::size_t>(root)]);
    w.add_torque(root, Rp_now * (Rp_then.transpose() * id.residual_torque_W.row(k).transpose()));
    if (options.measured_forces) apply_loads(w, plate_loads(model, options.force_plates, k, now, options.plate_min_force_n));
    if (!id.distributed_ground.empty()) apply_loads(w, plate_loads(model, id.distributed_ground, k, now, kVirtualPlateMinForceN));
    try {
      w.step(dt);
    } catch (const Error&) {
      out.fell_at_s = (k + 1) * dt;
      break;
    }
    const Pose p = record(k + 1);
    if (p.root_position_W.z() < 0.5 * z0) {
      out.fell_at_s = (k + 1) * dt;
      break;
    }
  }
  out.replay_drift_rad = out.drift_rms_rad[out.frames_replayed - 1];
  return out;
}

}  // namespace hdm

namespace hdm {

PlateComparison compare_with_plates(const BodyModel& model, const std::vector<Pose>& poses, const IdResult& id,
                                    const std::vector<ForcePlate>& plates, double min_force_n) {
  const int steps = id.steps();
  if (static_cast<int>(poses.size()) < steps) fail("plate comparison: {} poses for {} steps", poses.size(), steps);
  PlateComparison c;
  const std::size_t feet = id.foot_names.size();
  c.measured_vertical_n.assign(feet, Eigen::VectorXd::Zero(steps));
  std::vector<Eigen::VectorXd> counted(feet, Eigen::VectorXd::Zero(steps));
  SegmentPoses sp;
  for (int k = 0; k < steps; ++k) {
    bool posed = false;
    for (const ForcePlate& plate : plates) {
      if (k >= plate.samples()) continue;
      const Vec3& f = plate.force_W[static_cast<std::size_t>(k)];
      const Vec3& p = plate.cop_W[static_cast<std::size_t>(k)];
      if (!f.allFinite() || !p.allFinite() || !(f.z() > min_force_n)) continue;
      if (!posed) {
        forward_kinematics(model, poses[static_cast<std::size_t>(k)], sp);
        posed = true;
      }
      double best = std::numeric_limits<double>::infinity();
      int foot = -1;
      for (std::size_t g = 0; g < feet && g < model.contact_groups().size(); ++g)
        for (int s : model.contact_groups()[g].segments) {
          const Vec3& o = sp.p_W[static_cast<std::size_t>(s)];
          const double d = std::hypot(o.x() - p.x(), o.y() - p.y());
          if (d < best) best = d, foot = static_cast<int>(g);
        }
      if (foot < 0) continue;
      c.measured_vertical_n[static_cast<std::size_t>(foot)][k] += f.z();
      counted[static_cast<std::size_t>(foot)][k] = 1.0;
    }
  }
  // One comparison per foot and step that a plate loaded.
  double se = 0.0;
  for (std::size_t g = 0; g < feet; ++g)
    for (int k = 0; k < steps; ++k) {
      if (counted[g][k] == 0.0) continue;
      const double e = id.grf_W[g](k, 2) - c.measured_vertical_n[g][k];
      se += e * e;
      ++c.samples;
    }
  if (c.samples > 0) {
    c.vertical_rmse_n = std::sqrt(se / c.samples);
    c.vertical_rmse_over_weight = id.weight_n > 0.0 ? c.vertical_rmse_n / id.weight_n : 0.0;
  }
  return c;
}

}  // namespace hdm
