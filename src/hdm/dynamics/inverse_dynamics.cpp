#include "hdm/dynamics/inverse_dynamics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/dynamics/plate_loads.h"
#include "hdm/sim/world.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;  // no heap allocation
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;

// The tilt error (rad): the rotation from a to b once b is turned to a's heading.
double tilt_error_rad(const Quat& a, const Quat& b) {
  const Mat3 Ra = a.toRotationMatrix();
  return log_so3(with_heading_of(b.toRotationMatrix(), Ra) * Ra.transpose()).norm();
}

double median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// One dynamics world driven through the frames, and the readout of each step into an IdFrame. The
// supports differ only in how it is configured: foot contacts, or loads applied at the feet with the
// full residual holding the pelvis.
class Engine {
 public:
  struct Config {
    bool contacts = true;  // ODE's foot contacts and the limited residual of Params::residual
    double plate_min_force_n = 20.0;
    bool unlimited_motors = true;
    int step_check_every = 0;
    // The step check of a checked step waits for add_loads() of the engine given this one as `held`:
    // the distributed support's held pass, whose world the one-pass frame is checked on.
    bool defer_check = false;
  };

  Engine(const BodyModel& model, const Params& params, const Config& config)
      : model_(model), params_(params), config_(config), world_(model, params, SimMode::kDynamics) {
    const int D = model.dof_count();
    const std::size_t J = model.joints().size(), F = model.contact_groups().size();
    world_.enable_joint_feedback();
    world_.ground().set_enabled(config.contacts);
    limits_ = Eigen::VectorXd::Constant(D, config.unlimited_motors ? kInfinity : params.dynamics.motor_fmax_nm);
    world_.set_motor_limits(limits_);
    // Motors without a limit make the joints follow the angles exactly: a stop could only fight them
    // where the angles leave the range, and its constraint force would enter the torque.
    stops_ = !config.unlimited_motors;
    world_.set_stops_enabled(stops_);
    if (config.contacts) {
      world_.residual().set_dofs(params.residual.enabled, params.residual.limit);
      ankle_strategy_ = params.balance.strategy == "ankle";
      if (ankle_strategy_) {
        world_.residual().set_dead_band(params.balance.fallback_tilt_rad);
        for (const ContactGroup& g : model.contact_groups()) {
          const int j = g.segments.empty() ? -1 : model.segments()[static_cast<std::size_t>(g.segments.front())].parent_joint;
          if (j < 0) fail("balance.strategy = ankle: contact group '{}' has no joint above its first segment to balance with", g.name);
          ankle_joint_.push_back(j);
        }
        offset_.assign(ankle_joint_.size(), Vec3::Zero());
        share_.assign(ankle_joint_.size(), 0.0);
      }
    } else {
      world_.residual().set_dofs({true, true, true, true, true, true}, {0, 0, 0, 0, 0, 0});
      world_.residual().set_springs(false);
    }
    frame_.tau_nm.setZero(D);
    frame_.qdot_rad_s.setZero(D);
    frame_.stop_torque_nm.setZero(D);
    frame_.joint_torque_W.assign(J, Vec3::Zero());
    frame_.joint_force_W.assign(J, Vec3::Zero());
    frame_.actuated_torque_W.assign(J, Vec3::Zero());
    frame_.actuated_torque_P.assign(J, Vec3::Zero());
    frame_.omega_rel_W.assign(J, Vec3::Zero());
    frame_.feet.assign(F, PlateSample{});
    segments_of_ground_ = ground_segments(model);
    for (std::size_t i = 0; i < segments_of_ground_.size(); ++i) ground_index_[segments_of_ground_[i]] = static_cast<int>(i);
    frame_.segment_force_W.assign(segments_of_ground_.size(), Vec3::Zero());
    frame_.segment_torque_W.assign(segments_of_ground_.size(), Vec3::Zero());
    frame_.segment_point_W.assign(segments_of_ground_.size(), Vec3::Zero());
    frame_.achieved.q.setZero(D);
    axes_W_.assign(J, Mat3::Zero());
    anchor_W_.assign(J, Vec3::Zero());
    anchor_parent_W_.assign(J, Vec3::Zero());
    delta_force_.assign(J, Vec3::Zero());
    delta_torque_.assign(J, Vec3::Zero());
    q_pre_.q.setZero(D);
    q_motor_.q.setZero(D);
    q_free_.q.setZero(D);
    const std::size_t max_points = F * static_cast<std::size_t>(std::max(1, params.contact.max_points_per_foot));
    contacts_.reserve(max_points);
    points_.reserve(max_points + 8);
    forces_.reserve(max_points + 8);
    loads_.reserve(8);
  }

  void start(const Pose& first, const Pose& second, double dt) {
    dt_ = dt;
    world_.set_pose(first, second, dt);
    world_.pose(frame_.achieved);
  }

  [[nodiscard]] const IdFrame& frame() const { return frame_; }
  [[nodiscard]] IdFrame& frame() { return frame_; }

  // The step from the current state to input.next, with `plates` applied at the feet when the engine
  // has no contacts.
  const IdFrame& step(int k, const IdStepInput& input, std::span<const PlateSample> plates) {
    const Pose& next = *input.next;
    const double dt = dt_;
    const int J = static_cast<int>(model_.joints().size());
    const int root = model_.root_segment();
    IdFrame& out = frame_;
    out.step = k;
    if (ankle_strategy_) {
      ankle_balance(next, input, dt);
      world_.set_tracking_target(balance_target_);
    } else {
      world_.set_tracking_target(next);
    }
    world_.residual().set_target(next.root_position_W, next.root_orientation_W, input.pelvis_velocity_W, input.pelvis_angular_velocity_W);
    loads_.clear();
    if (!config_.contacts) {
      world_.segment_poses(segments_);
      plate_loads(model_, plates, segments_, config_.plate_min_force_n, loads_);
      apply_loads(world_, loads_);
    }
    const bool check = config_.step_check_every > 0 && k % config_.step_check_every == 0;
    if (check) world_.save_state(before_);
    world_.step(dt);

    pre_ = world_.pre_step_segment_poses();  // a copy: the step check steps the world again
    pose_from_segments(model_, pre_, q_pre_);
    for (int j = 0; j < J; ++j) {
      const Joint& jt = model_.joints()[static_cast<std::size_t>(j)];
      const JointWrench jw = world_.joint_wrench(j);
      const Mat3& R_P = pre_.R_W[static_cast<std::size_t>(jt.parent)];
      const Mat3 A = joint_rate_axes(model_, jt, q_pre_.q.data() + jt.first_dof);
      const Vec3 w_rel = world_.angular_velocity_W(jt.child) - world_.angular_velocity_W(jt.parent);
      const int n = jt.dof_count;
      const Small An = A.leftCols(n);
      const Small G = (An.transpose() * An).inverse() * An.transpose();
      const SmallVec qd = G * (R_P.transpose() * w_rel);
      // The stops' part is reported apart (range-of-motion constraint, not the dynamics of the motion).
      const Vec3 net_W = jw.torque_W - jw.stop_torque_W;
      const auto js = static_cast<std::size_t>(j);
      anchor_W_[js] = joint_anchor_from_child_W(jt, pre_);
      anchor_parent_W_[js] = joint_anchor_from_parent_W(jt, pre_);
      for (int i = 0; i < n; ++i) {
        const Vec3 a = R_P * A.col(i);
        axes_W_[js].col(i) = a;
        out.tau_nm[jt.first_dof + i] = net_W.dot(a);
        out.stop_torque_nm[jt.first_dof + i] = jw.stop_torque_W.dot(a);
        out.qdot_rad_s[jt.first_dof + i] = qd[i];
      }
      out.joint_torque_W[js] = net_W;
      out.joint_force_W[js] = jw.force_W;
      out.actuated_torque_W[js] = jw.actuated_torque_W;
      out.actuated_torque_P[js] = R_P.transpose() * jw.actuated_torque_W;
      out.omega_rel_W[js] = w_rel;
    }

    fill_ground(out);
    if (ankle_strategy_) update_shares(out);

    const ResidualWrench res = world_.residual().wrench();  // a copy: the step check steps the world again
    for (std::size_t i = 0; i < 6; ++i) {
      out.residual[i] = res.component[i];
      out.saturated[i] = res.saturated[i];
    }
    out.residual_force_W = res.force_W;
    out.residual_torque_W = res.torque_W;
    out.pelvis_velocity_W = world_.linear_velocity_W(root);
    out.pelvis_angular_velocity_W = world_.angular_velocity_W(root);
    out.motor_over_limit = config_.unlimited_motors && (out.tau_nm.array().abs() > params_.dynamics.motor_fmax_nm).any();
    out.checked = check;
    out.check_rad = out.check_contact_rad = out.check_contact_grf_n = kNaN;
    pending_check_ = check && config_.defer_check;
    if (check && !config_.defer_check) check_step(out, res, dt);
    world_.pose(out.achieved);
    return out;
  }

  // The frame of `held`'s step (the pelvis held on its path, no ground) with the feet's loads `plates`
  // applied: with the motion prescribed, the loads only move what holds it. Each joint above a loaded
  // foot takes the load's moment about its centre (its DOF torques along their axes, the part across
  // a hinge's or a universal joint's free axes in its structural rows), and the residual what the feet
  // leave. The held step's check, if due, runs on its world with this frame's torques and loads.
  const IdFrame& add_loads(Engine& held, std::span<const PlateSample> plates) {
    IdFrame& out = frame_;
    const IdFrame& h = held.frame_;
    const SegmentPoses& pre = held.pre_;
    const int J = static_cast<int>(model_.joints().size());
    const int root = model_.root_segment();
    out.step = h.step;
    out.tau_nm = h.tau_nm;
    out.qdot_rad_s = h.qdot_rad_s;
    out.stop_torque_nm = h.stop_torque_nm;
    out.joint_torque_W = h.joint_torque_W;
    out.joint_force_W = h.joint_force_W;
    out.actuated_torque_W = h.actuated_torque_W;
    out.omega_rel_W = h.omega_rel_W;
    out.pelvis_velocity_W = h.pelvis_velocity_W;
    out.pelvis_angular_velocity_W = h.pelvis_angular_velocity_W;
    out.achieved = h.achieved;
    loads_.clear();
    plate_loads(model_, plates, pre, config_.plate_min_force_n, loads_);
    pre_ = pre;
    // Each load, from its segment up to the root: every joint on the way passes its force on and takes
    // its moment about the joint's centre on the child. A soft joint's two centres stand a little apart,
    // and the force crosses there as a couple: each joint also takes the couples of the joints below it
    // on the way (without them the torques are off by the separation times the force, a few hundredths
    // of a N m at the toes).
    std::fill(delta_force_.begin(), delta_force_.end(), Vec3::Zero());
    std::fill(delta_torque_.begin(), delta_torque_.end(), Vec3::Zero());
    const Vec3& c = pre.p_W[static_cast<std::size_t>(root)];
    Vec3 residual_force = h.residual_force_W, residual_torque = h.residual_torque_W;
    for (const AppliedLoad& l : loads_) {
      const Vec3 moment(0.0, 0.0, l.free_moment_nm);
      Vec3 apart = Vec3::Zero();  // the separations (parent side - child side) of the joints passed
      for (int j = model_.segments()[static_cast<std::size_t>(l.segment)].parent_joint; j >= 0;) {
        const auto js = static_cast<std::size_t>(j);
        delta_force_[js] -= l.force_W;
        delta_torque_[js] -= (l.cop_W - held.anchor_W_[js]).cross(l.force_W) + moment + apart.cross(l.force_W);
        apart += held.anchor_parent_W_[js] - held.anchor_W_[js];
        j = model_.segments()[static_cast<std::size_t>(model_.joints()[js].parent)].parent_joint;
      }
      residual_force -= l.force_W;
      residual_torque -= (l.cop_W - c).cross(l.force_W) + moment + apart.cross(l.force_W);
    }
    for (int j = 0; j < J; ++j) {
      const Joint& jt = model_.joints()[static_cast<std::size_t>(j)];
      const auto js = static_cast<std::size_t>(j);
      const Vec3& df = delta_force_[js];
      const Vec3& dt = delta_torque_[js];
      out.joint_force_W[js] += df;
      out.joint_torque_W[js] += dt;
      const Mat3& axes = held.axes_W_[js];
      for (int i = 0; i < jt.dof_count; ++i) out.tau_nm[jt.first_dof + i] += dt.dot(axes.col(i));
      // The part the DOF rows carry: all of it at a ball joint; at a universal joint all but the part
      // along the cross of its two axes; at a hinge the part along its axis.
      Vec3 actuated = dt;
      if (jt.dof_count == 2) {
        const Vec3 n = axes.col(0).cross(axes.col(1)).normalized();
        actuated -= dt.dot(n) * n;
      } else if (jt.dof_count == 1) {
        const Vec3 a = axes.col(0).normalized();
        actuated = dt.dot(a) * a;
      }
      out.actuated_torque_W[js] += actuated;
      out.actuated_torque_P[js] = pre.R_W[static_cast<std::size_t>(jt.parent)].transpose() * out.actuated_torque_W[js];
    }
    fill_ground(out);
    ResidualWrench res;
    res.force_W = residual_force;
    res.torque_W = residual_torque;
    const Mat3& R = pre.R_W[static_cast<std::size_t>(root)];
    for (std::size_t i = 0; i < 6; ++i) {
      res.component[i] = i < 3 ? res.force_W[static_cast<Eigen::Index>(i)] : res.torque_W.dot(R.col(static_cast<Eigen::Index>(i) - 3));
      out.residual[i] = res.component[i];
      out.saturated[i] = false;  // the caller measures it against the contact-mode limits
    }
    out.residual_force_W = res.force_W;
    out.residual_torque_W = res.torque_W;
    out.motor_over_limit = config_.unlimited_motors && (out.tau_nm.array().abs() > params_.dynamics.motor_fmax_nm).any();
    out.checked = held.pending_check_;
    out.check_rad = out.check_contact_rad = out.check_contact_grf_n = kNaN;
    if (held.pending_check_) {
      held.loads_ = loads_;
      held.check_step(out, res, held.dt_);
      held.pending_check_ = false;
    }
    return out;
  }

 private:
  // Contact mode's ankle strategy (Params::balance, docs/dynamics.md "Balance"). The pelvis's tilt
  // error against the fitted tilt (heading apart) and its rate error give the turn the body should
  // make this step, e dt / T + rate error dt^2 / T. With a foot flat on the floor, turning its ankle
  // turns the body above it: each loaded foot's ankle target moves by that turn (its DOF through the
  // joint's rate map), in proportion to the foot's share of the last step's ground force. The
  // corrections accumulate over the stance and fade with balance.release_s once the foot is off.
  void ankle_balance(const Pose& next, const IdStepInput& input, double dt) {
    const Params::Balance& b = params_.balance;
    const int root = model_.root_segment();
    world_.segment_poses(segments_);
    const Mat3& R = segments_.R_W[static_cast<std::size_t>(root)];
    Vec3 e = log_so3(with_heading_of(next.root_orientation_W.toRotationMatrix(), R) * R.transpose());
    Vec3 e_rate = input.pelvis_angular_velocity_W - world_.angular_velocity_W(root);
    e.z() = 0.0;
    e_rate.z() = 0.0;
    const Vec3 turn = (dt / b.time_constant_s) * (e + dt * e_rate);
    const Pose& now = frame_.achieved;
    balance_target_ = next;
    frame_.ankle_correction_rad = 0.0;
    for (std::size_t f = 0; f < ankle_joint_.size(); ++f) {
      const Joint& jt = model_.joints()[static_cast<std::size_t>(ankle_joint_[f])];
      const int n = jt.dof_count;
      if (share_[f] > b.min_load_share) {
        // The foot stays, the shank turns by `turn`: the child-minus-parent rotation turns by -turn.
        const Mat3& R_P = segments_.R_W[static_cast<std::size_t>(jt.parent)];
        const Mat3 A = joint_rate_axes(model_, jt, now.q.data() + jt.first_dof);
        const Small An = A.leftCols(n);
        const Small G = (An.transpose() * An).inverse() * An.transpose();
        const SmallVec dq = G * (R_P.transpose() * Vec3(-turn)) * share_[f];
        for (int i = 0; i < n; ++i) offset_[f][i] += dq[i];
      } else {
        offset_[f] *= std::exp(-dt / b.release_s);
      }
      for (int i = 0; i < n; ++i) {
        balance_target_.q[jt.first_dof + i] += offset_[f][i];
        frame_.ankle_correction_rad = std::max(frame_.ankle_correction_rad, std::abs(offset_[f][i]));
      }
    }
  }

  // Each foot's share of the last step's vertical ground force, when the foot stood flat: every one of
  // its segments carrying at least balance.min_load_share of the foot's load (a foot on its heel or its
  // toes alone turns about them, and its ankle would turn the foot, not the body).
  void update_shares(const IdFrame& out) {
    const double min_share = params_.balance.min_load_share;
    double total = 0.0;
    for (const PlateSample& f : out.feet) total += std::max(0.0, f.force_W.z());
    frame_.flat_feet = frame_.loaded_feet = 0;
    for (std::size_t f = 0; f < out.feet.size(); ++f) {
      const double fz = std::max(0.0, out.feet[f].force_W.z());
      bool flat = fz > 0.0;
      for (int seg : model_.contact_groups()[f].segments)
        flat = flat && out.segment_force_W[static_cast<std::size_t>(ground_index_.at(seg))].z() >= min_share * fz;
      share_[f] = total > 0.0 && flat ? fz / total : 0.0;
      if (flat) ++frame_.flat_feet;
      if (fz > 0.0) ++frame_.loaded_feet;
    }
  }

  // The frame's ground forces per foot and per contact segment, from the contacts or the applied loads.
  void fill_ground(IdFrame& out) {
    const int F = static_cast<int>(model_.contact_groups().size());
    // Ground forces per foot.
    for (int g = 0; g < F; ++g) {
      points_.clear();
      forces_.clear();
      double extra_free = 0.0;
      if (!config_.contacts) {
        for (const AppliedLoad& l : loads_) {
          if (l.foot != g) continue;
          points_.push_back(l.cop_W);
          forces_.push_back(l.force_W);
          extra_free += l.free_moment_nm;
        }
      } else {
        for (const ContactPoint& c : world_.ground().points()) {
          if (c.group != g) continue;
          points_.push_back(c.position_W);
          forces_.push_back(c.force_W);
        }
      }
      PlateSample& foot = out.feet[static_cast<std::size_t>(g)];
      foot = PlateSample{};
      Vec3 total = Vec3::Zero();
      for (const Vec3& f : forces_) total += f;
      foot.force_W = total;
      double height = 0.0;
      for (const Vec3& p : points_) height += p.z();
      if (!points_.empty()) height /= static_cast<double>(points_.size());
      Vec3 cop;
      double tz = 0.0;
      if (centre_of_pressure(points_, forces_, height, cop, tz)) {
        foot.cop_W = cop;
        foot.free_moment_nm = tz + extra_free;
      }
    }

    // Per contact segment: the ground's force and its torque about the segment's centre of mass.
    std::fill(out.segment_force_W.begin(), out.segment_force_W.end(), Vec3::Zero());
    std::fill(out.segment_torque_W.begin(), out.segment_torque_W.end(), Vec3::Zero());
    for (std::size_t i = 0; i < segments_of_ground_.size(); ++i) out.segment_point_W[i] = pre_.p_W[static_cast<std::size_t>(segments_of_ground_[i])];
    if (config_.contacts) {
      for (const ContactPoint& c : world_.ground().points()) {
        const auto i = static_cast<std::size_t>(ground_index_.at(c.segment));
        out.segment_force_W[i] += c.force_W;
        out.segment_torque_W[i] += c.torque_W;
      }
    } else {
      for (const AppliedLoad& l : loads_) {
        const auto i = static_cast<std::size_t>(ground_index_.at(l.segment));
        const Vec3& com = pre_.p_W[static_cast<std::size_t>(l.segment)];
        out.segment_force_W[i] += l.force_W;
        out.segment_torque_W[i] += (l.cop_W - com).cross(l.force_W) + Vec3(0.0, 0.0, l.free_moment_nm);
      }
    }
  }

  // Rewind, switch the motors off, apply what they did as plain torques, step again: once with the
  // ground forces of the step applied as plain loads too (contacts off: an identity, round-off only),
  // and in contact mode once more with the contacts solved again (where a foot's several contacts can
  // share its load in more than one way the solver may pick another split).
  void check_step(IdFrame& out, const ResidualWrench& res, double dt) {
    const int J = static_cast<int>(model_.joints().size());
    const int root = model_.root_segment();
    world_.save_state(after_);
    world_.pose(q_motor_);
    const Vec3 grf_motor = world_.ground().total_force_W();
    contacts_ = world_.ground().points();
    const bool contacts_on = world_.ground().enabled();
    auto replay_step = [&](bool resolve_contacts) {
      world_.restore_state(before_);
      world_.clear_tracking_target();
      world_.set_all_motor_limits(0.0);
      world_.set_stops_enabled(false);
      world_.residual().clear();
      for (int j = 0; j < J; ++j) world_.add_joint_torque(j, out.actuated_torque_W[static_cast<std::size_t>(j)]);
      world_.add_force_at(root, res.force_W, pre_.p_W[static_cast<std::size_t>(root)]);
      world_.add_torque(root, res.torque_W);
      apply_loads(world_, loads_);
      if (!resolve_contacts) {
        world_.ground().set_enabled(false);
        for (const ContactPoint& c : contacts_) {
          world_.add_force_at(c.segment, c.force_W, world_.position_W(c.segment));
          world_.add_torque(c.segment, c.torque_W);
        }
      }
      world_.step(dt);
      world_.ground().set_enabled(contacts_on);
      world_.pose(q_free_);
      double worst = (q_free_.q - q_motor_.q).cwiseAbs().maxCoeff();
      worst = std::max(worst,
                       2.0 * std::asin(std::min(1.0, (q_free_.root_orientation_W.inverse() * q_motor_.root_orientation_W).vec().norm())));
      return worst;
    };
    out.check_rad = replay_step(false);
    if (contacts_on) {
      out.check_contact_rad = replay_step(true);
      out.check_contact_grf_n = (world_.ground().total_force_W() - grf_motor).norm();
    }
    world_.restore_state(after_);
    world_.set_motor_limits(limits_);
    world_.set_stops_enabled(stops_);
    // The residual target is set again at the next step; the contact forces of the motor-driven step
    // are what the frame already holds.
  }

  const BodyModel& model_;
  const Params& params_;
  Config config_;
  World world_;
  double dt_ = 0.0;
  bool stops_ = true;
  Eigen::VectorXd limits_;
  IdFrame frame_;
  SegmentPoses segments_, pre_;
  Pose q_pre_, q_motor_, q_free_;
  WorldState before_, after_;
  std::vector<AppliedLoad> loads_;
  std::vector<ContactPoint> contacts_;
  std::vector<Vec3> points_, forces_;
  std::vector<int> segments_of_ground_;
  std::map<int, int> ground_index_;  // segment -> its place in segments_of_ground_
  std::vector<Mat3> axes_W_;              // per joint, the last step's DOF rate axes in world (columns)
  std::vector<Vec3> anchor_W_;            // per joint, its centre on the child at the last step's start
  std::vector<Vec3> anchor_parent_W_;     // per joint, its centre on the parent then
  std::vector<Vec3> delta_force_, delta_torque_;  // add_loads: per joint, what the loads change
  bool pending_check_ = false;            // defer_check: this step's check waits for add_loads
  bool ankle_strategy_ = false;           // contacts with Params::balance.strategy "ankle"
  Pose balance_target_;                   // the step's target with the ankle corrections
  std::vector<int> ankle_joint_;          // per foot: the joint above its first segment
  std::vector<Vec3> offset_;              // per foot: the ankle DOF corrections (rad)
  std::vector<double> share_;             // per foot: its share of the last step's vertical ground force
};

bool arm_joint(const Joint& j) {
  for (const char* name : {"clavicle", "shoulder", "elbow", "wrist"})
    if (j.name.starts_with(name)) return true;
  return false;
}

// "knee_flexion_r (12 frames from frame 40), ..." for the DOF whose count is positive.
std::string dof_list(const BodyModel& model, const std::vector<int>& count, const std::vector<int>& first, const std::vector<double>* value,
                     const char* value_unit) {
  std::string out;
  int listed = 0, more = 0;
  for (std::size_t i = 0; i < count.size(); ++i) {
    if (count[i] == 0) continue;
    if (listed == 6) {
      ++more;
      continue;
    }
    out += fmt::format("{}{} ({} from frame {}{})", listed ? ", " : "", model.dofs()[i].name, count[i], first[i],
                       value ? fmt::format(", up to {:.1f} {}", (*value)[i], value_unit) : std::string());
    ++listed;
  }
  if (more) out += fmt::format(" and {} more", more);
  return out;
}

// The earliest of the frames given (-1: none).
int first_of(const std::vector<int>& frames) {
  int first = -1;
  for (int f : frames)
    if (f >= 0 && (first < 0 || f < first)) first = f;
  return first;
}

// Angles outside the model's range of motion, and torques no person makes: counted per DOF and warned
// about with the DOF and frames.
void check_ranges_and_bounds(const BodyModel& model, const Params& params, const PoseTrack& track, IdResult& r) {
  const auto D = static_cast<std::size_t>(model.dof_count());
  const double mass = model.total_mass_kg();
  r.beyond_range_frames.assign(D, 0);
  r.over_bound_steps.assign(D, 0);
  r.max_torque_nm_per_kg.assign(D, 0.0);
  r.torque_bound_nm_per_kg.assign(D, params.dynamics.torque_bound_leg_nm_per_kg);
  std::vector<int> first_beyond(D, -1), first_over(D, -1);
  for (const Joint& jt : model.joints())
    if (arm_joint(jt))
      for (int k = 0; k < jt.dof_count; ++k) r.torque_bound_nm_per_kg[static_cast<std::size_t>(jt.first_dof + k)] = params.dynamics.torque_bound_arm_nm_per_kg;
  constexpr double kTolerance = 1e-9;
  for (int f = 0; f < track.frames(); ++f)
    for (std::size_t i = 0; i < D; ++i) {
      const double q = track.poses[static_cast<std::size_t>(f)].q[static_cast<Eigen::Index>(i)];
      const Dof& dof = model.dofs()[i];
      if (q >= dof.lo_rad - kTolerance && q <= dof.hi_rad + kTolerance) continue;
      if (r.beyond_range_frames[i]++ == 0) first_beyond[i] = f;
    }
  for (int k = 0; k < r.steps(); ++k)
    for (std::size_t i = 0; i < D; ++i) {
      const double per_kg = std::abs(r.tau_nm(k, static_cast<Eigen::Index>(i))) / mass;
      r.max_torque_nm_per_kg[i] = std::max(r.max_torque_nm_per_kg[i], per_kg);
      if (!(per_kg > r.torque_bound_nm_per_kg[i])) continue;
      if (r.over_bound_steps[i]++ == 0) first_over[i] = k;
    }
  const int beyond = static_cast<int>(std::count_if(r.beyond_range_frames.begin(), r.beyond_range_frames.end(), [](int c) { return c > 0; }));
  if (beyond > 0)
    r.diagnostics.warn("id.beyond_range",
                       fmt::format("the angles leave the model's range of motion at {} DOF: {}; the torques there are the dynamics of the "
                                   "recorded motion (no stop acts in them), but check the fit or the ranges (docs/model.md)",
                                   beyond, dof_list(model, r.beyond_range_frames, first_beyond, nullptr, "")),
                       first_of(first_beyond));
  const int over = static_cast<int>(std::count_if(r.over_bound_steps.begin(), r.over_bound_steps.end(), [](int c) { return c > 0; }));
  if (over > 0)
    r.diagnostics.warn("id.torque_bound",
                       fmt::format("torques no person makes at {} DOF (over {} N m/kg on a leg or trunk DOF, {} on an arm DOF): {}; "
                                   "the kinematics, the model or the support is wrong there",
                                   over, params.dynamics.torque_bound_leg_nm_per_kg, params.dynamics.torque_bound_arm_nm_per_kg,
                                   dof_list(model, r.over_bound_steps, first_over, &r.max_torque_nm_per_kg, "N m/kg")),
                       first_of(first_over));
}

}  // namespace

std::string_view support_name(Support support) {
  switch (support) {
    case Support::Contact:
      return "contact";
    case Support::Distributed:
      return "distributed";
    case Support::Residual:
      return "residual";
    case Support::MeasuredForces:
      return "measured-forces";
  }
  return "contact";
}

Support parse_support(std::string_view name) {
  for (Support s : {Support::Contact, Support::Distributed, Support::Residual, Support::MeasuredForces})
    if (support_name(s) == name) return s;
  fail("unknown support '{}': give contact, distributed, residual or measured-forces", name);
}

bool stands_on_floor(Support support) {
  return support == Support::Contact || support == Support::Distributed;
}

std::vector<int> ground_segments(const BodyModel& model) {
  std::vector<int> out;
  for (const ContactGroup& g : model.contact_groups()) out.insert(out.end(), g.segments.begin(), g.segments.end());
  return out;
}

// The solver: one engine, and for the distributed support a second that holds the pelvis and finds
// the wrench the feet must carry, with the distributor sharing it out (a source of plate loads, like
// a recording).
struct InverseDynamicsSolver::Impl {
  Impl(const BodyModel& m, const Params& p, const IdOptions& o) : model(m), params(p), options(o) {}

  const BodyModel& model;
  Params params;
  IdOptions options;
  std::unique_ptr<Engine> engine;
  std::unique_ptr<Engine> held;                         // Support::Distributed
  std::unique_ptr<GroundForceDistributor> distributor;  // Support::Distributed
  bool one_pass = false;                                // Support::Distributed: the loads added to the held pass
  Pose current;                                         // the target of the last step (frame k)
  int steps = 0;
  double rate_hz = 0.0;
  bool started = false;
};

InverseDynamicsSolver::InverseDynamicsSolver(const BodyModel& model, const Params& params, const IdOptions& options)
    : impl_(std::make_unique<Impl>(model, params, options)) {
  Impl& m = *impl_;
  if (options.step_check_every < 0) fail("inverse dynamics: step_check_every must be >= 0, got {}", options.step_check_every);
  Engine::Config c;
  c.unlimited_motors = options.unlimited_motors;
  c.step_check_every = options.step_check_every;
  c.contacts = options.support == Support::Contact;
  c.plate_min_force_n = options.support == Support::Distributed ? kVirtualPlateMinForceN : options.plate_min_force_n;
  if (options.support == Support::Distributed) {
    // One pass (the default): the held pass's world carries the step check of the loaded frame.
    Engine::Config h = c;
    m.one_pass = options.unlimited_motors && !options.distributed_second_pass;
    h.step_check_every = m.one_pass ? c.step_check_every : 0;
    h.defer_check = m.one_pass;
    m.held = std::make_unique<Engine>(model, m.params, h);
  }
  m.engine = std::make_unique<Engine>(model, m.params, c);
  m.current.q.setZero(model.dof_count());
}

InverseDynamicsSolver::~InverseDynamicsSolver() = default;

int InverseDynamicsSolver::steps_done() const {
  return impl_->steps;
}
const Pose& InverseDynamicsSolver::achieved() const {
  return impl_->engine->frame().achieved;
}

Pose start_velocity_pose(const std::vector<Pose>& poses) {
  if (poses.size() < 3) return poses.size() > 1 ? poses[1] : poses.front();
  const Pose &a = poses[0], &b = poses[1], &c = poses[2];
  Pose out = b;
  out.q = 3.0 * b.q - c.q - a.q;
  out.root_position_W = 3.0 * b.root_position_W - c.root_position_W - a.root_position_W;
  const Mat3 Ra = a.root_orientation_W.toRotationMatrix(), Rb = b.root_orientation_W.toRotationMatrix();
  const Vec3 ab = log_so3(Rb * Ra.transpose()), bc = log_so3(c.root_orientation_W.toRotationMatrix() * Rb.transpose());
  out.root_orientation_W = Quat(exp_so3(2.0 * ab - bc) * Ra).normalized();
  return out;
}

void InverseDynamicsSolver::start(const Pose& first, const Pose& second, double rate_hz) {
  Impl& m = *impl_;
  if (!(rate_hz > 0.0 && std::isfinite(rate_hz))) fail("inverse dynamics: the frame rate must be positive, got {} Hz", rate_hz);
  if (m.options.support == Support::Distributed) {
    m.held->start(first, second, 1.0 / rate_hz);
    m.distributor = std::make_unique<GroundForceDistributor>(m.model, m.options.ground, rate_hz);
  }
  m.engine->start(first, second, 1.0 / rate_hz);
  m.current = first;
  m.rate_hz = rate_hz;
  m.steps = 0;
  m.started = true;
}

const IdFrame& InverseDynamicsSolver::step(const IdStepInput& input) {
  Impl& m = *impl_;
  if (!m.started) fail("inverse dynamics: call start() before step()");
  if (!input.next) fail("inverse dynamics: step {} has no target pose", m.steps);
  const int k = m.steps;
  const IdFrame* out = nullptr;
  if (m.options.support == Support::Distributed) {
    // 1. The pelvis held on its path, no ground: the residual carries the whole external wrench.
    const IdFrame& h = m.held->step(k, input, {});
    // 2. That wrench shared out over the sole points.
    m.distributor->step(m.current, *input.next, h.residual_force_W, h.residual_torque_W);
    // 3. The feet's loads applied (added to the held pass's frame, or the step again with them); the
    // residual keeps what they could not carry.
    IdFrame& f = m.engine->frame();
    f.virtual_plates = m.distributor->feet();
    f.unmatched = m.distributor->unmatched();
    if (m.one_pass)
      m.engine->add_loads(*m.held, m.distributor->feet());
    else
      m.engine->step(k, input, m.distributor->feet());
    // Saturated: beyond the contact-mode residual's limit on one of its enabled DOF.
    for (std::size_t i = 0; i < 6; ++i) {
      const double lim = m.params.residual.limit[i];
      f.saturated[i] = m.params.residual.enabled[i] && lim > 0.0 && std::isfinite(lim) && std::abs(f.residual[i]) > lim;
    }
    out = &f;
  } else {
    out = &m.engine->step(k, input, m.options.support == Support::MeasuredForces ? input.plates : std::span<const PlateSample>{});
  }
  m.current = *input.next;
  ++m.steps;
  return *out;
}

double peak_vertical_grf_over_weight(const IdResult& id) {
  if (id.steps() == 0 || !(id.weight_n > 0.0)) return 0.0;
  Eigen::VectorXd fz = Eigen::VectorXd::Zero(id.steps());
  for (const Eigen::MatrixXd& g : id.grf_W) fz += g.col(2);
  return fz.maxCoeff() / id.weight_n;
}

IdResult inverse_dynamics(const BodyModel& model, const Params& params, const PoseTrack& track, const IdOptions& options,
                          const std::function<void(int, int)>& progress) {
  check_track(model, track, "inverse dynamics", 3);
  if (options.step_check_every < 0) fail("inverse dynamics: step_check_every must be >= 0, got {}", options.step_check_every);
  const Support support = options.support;
  IdOptions o = options;
  if (support == Support::Distributed && !o.ground.ground_velocity_W)
    o.ground.ground_velocity_W = estimate_ground_velocity(model, track, o.ground);
  const std::vector<Pose>& poses = track.poses;
  const int frames = track.frames();
  const int steps = frames - 1;
  const int D = model.dof_count();
  const int J = static_cast<int>(model.joints().size());
  const int F = static_cast<int>(model.contact_groups().size());

  IdResult r;
  r.support = support;
  r.balance = support == Support::Contact ? params.balance.strategy : "";
  r.rate_hz = track.rate_hz;
  r.weight_n = model.total_mass_kg() * params.world.gravity_m_s2.norm();
  r.body_mass_kg = model.total_mass_kg();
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
  r.stop_torque_nm.setZero(steps, D);
  r.joint_torque_W.setZero(steps, 3 * J);
  r.joint_force_W.setZero(steps, 3 * J);
  r.actuated_torque_W.setZero(steps, 3 * J);
  r.actuated_torque_P.setZero(steps, 3 * J);
  r.omega_rel_W.setZero(steps, 3 * J);
  r.grf_W.assign(static_cast<std::size_t>(F), Eigen::MatrixXd::Zero(steps, 3));
  r.cop_W.assign(static_cast<std::size_t>(F), Eigen::MatrixXd::Constant(steps, 3, kNaN));
  r.free_moment_nm.assign(static_cast<std::size_t>(F), Eigen::VectorXd::Zero(steps));
  r.ground_segments = ground_segments(model);
  const int S = static_cast<int>(r.ground_segments.size());
  r.ground_force_W.setZero(steps, 3 * S);
  r.ground_torque_W.setZero(steps, 3 * S);
  r.ground_point_W.setZero(steps, 3 * S);
  r.residual.setZero(steps, 6);
  r.residual_force_W.setZero(steps, 3);
  r.residual_torque_W.setZero(steps, 3);
  r.residual_saturated.setConstant(steps, 6, false);
  r.pelvis_twist.setZero(steps, 6);
  r.achieved.resize(static_cast<std::size_t>(frames));
  if (support == Support::Distributed) {
    r.distributed_ground.assign(static_cast<std::size_t>(F), unloaded_plate(steps, track.rate_hz));
    r.unmatched.setZero(steps, 6);
    r.ground_velocity_W = *o.ground.ground_velocity_W;
  }

  InverseDynamicsSolver solver(model, params, o);
  solver.start(poses[0], start_velocity_pose(poses), track.rate_hz);
  r.achieved[0] = solver.achieved();

  int saturated_steps = 0;
  std::vector<double> check_errors, contact_check_errors;
  double grf_z_sum = 0.0;
  std::vector<PlateSample> samples;
  const auto t0 = std::chrono::steady_clock::now();
  long flat_feet = 0, loaded_feet = 0;
  for (int k = 0; k < steps; ++k) {
    r.time_s[static_cast<std::size_t>(k)] = track.time_s(k);
    IdStepInput in;
    in.next = &poses[static_cast<std::size_t>(k + 1)];
    pelvis_velocity(track, k + 1, in.pelvis_velocity_W, in.pelvis_angular_velocity_W);
    if (support == Support::MeasuredForces) {
      plate_samples(o.ground_loads, k, samples);
      in.plates = samples;
    }
    const IdFrame& f = solver.step(in);
    r.tau_nm.row(k) = f.tau_nm.transpose();
    r.qdot_rad_s.row(k) = f.qdot_rad_s.transpose();
    r.stop_torque_nm.row(k) = f.stop_torque_nm.transpose();
    for (int j = 0; j < J; ++j) {
      const auto js = static_cast<std::size_t>(j);
      r.joint_torque_W.block<1, 3>(k, 3 * j) = f.joint_torque_W[js].transpose();
      r.joint_force_W.block<1, 3>(k, 3 * j) = f.joint_force_W[js].transpose();
      r.actuated_torque_W.block<1, 3>(k, 3 * j) = f.actuated_torque_W[js].transpose();
      r.actuated_torque_P.block<1, 3>(k, 3 * j) = f.actuated_torque_P[js].transpose();
      r.omega_rel_W.block<1, 3>(k, 3 * j) = f.omega_rel_W[js].transpose();
    }
    double fz = 0.0;
    for (int g = 0; g < F; ++g) {
      const auto gs = static_cast<std::size_t>(g);
      const PlateSample& foot = f.feet[gs];
      r.grf_W[gs].row(k) = foot.force_W.transpose();
      fz += foot.force_W.z();
      if (foot.cop_W.allFinite()) {
        r.cop_W[gs].row(k) = foot.cop_W.transpose();
        r.free_moment_nm[gs][k] = foot.free_moment_nm;
      }
    }
    grf_z_sum += fz;
    for (int i = 0; i < S; ++i) {
      r.ground_force_W.block<1, 3>(k, 3 * i) = f.segment_force_W[static_cast<std::size_t>(i)].transpose();
      r.ground_torque_W.block<1, 3>(k, 3 * i) = f.segment_torque_W[static_cast<std::size_t>(i)].transpose();
      r.ground_point_W.block<1, 3>(k, 3 * i) = f.segment_point_W[static_cast<std::size_t>(i)].transpose();
    }
    bool sat = false;
    for (int i = 0; i < 6; ++i) {
      r.residual(k, i) = f.residual[static_cast<std::size_t>(i)];
      r.residual_saturated(k, i) = f.saturated[static_cast<std::size_t>(i)];
      sat = sat || f.saturated[static_cast<std::size_t>(i)];
    }
    if (sat) ++saturated_steps;
    r.residual_force_W.row(k) = f.residual_force_W.transpose();
    r.residual_torque_W.row(k) = f.residual_torque_W.transpose();
    r.pelvis_twist.block<1, 3>(k, 0) = f.pelvis_velocity_W.transpose();
    r.pelvis_twist.block<1, 3>(k, 3) = f.pelvis_angular_velocity_W.transpose();
    if (f.motor_over_limit) ++r.motor_over_limit_steps;
    r.ankle_correction_max_rad = std::max(r.ankle_correction_max_rad, f.ankle_correction_rad);
    flat_feet += f.flat_feet;
    loaded_feet += f.loaded_feet;
    if (f.checked) {
      r.step_check_max_rad = std::max(r.step_check_max_rad, f.check_rad);
      check_errors.push_back(f.check_rad);
      if (std::isfinite(f.check_contact_rad)) {
        r.step_check_contact_max_rad = std::max(r.step_check_contact_max_rad, f.check_contact_rad);
        contact_check_errors.push_back(f.check_contact_rad);
        r.step_check_max_grf_n = std::max(r.step_check_max_grf_n, f.check_contact_grf_n);
      }
      ++r.steps_checked;
    }
    if (support == Support::Distributed) {
      for (int g = 0; g < F; ++g) {
        const auto gs = static_cast<std::size_t>(g);
        if (f.virtual_plates[gs].cop_W.allFinite()) set_plate_sample(r.distributed_ground[gs], k, f.virtual_plates[gs]);
      }
      r.unmatched.row(k) = f.unmatched.transpose();
    }
    r.achieved[static_cast<std::size_t>(k + 1)] = f.achieved;
    if (progress) progress(k + 1, steps);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.fps = r.seconds > 0.0 ? steps / r.seconds : 0.0;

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
    const Eigen::VectorXd e = a.q - t.q;
    r.tracking_max_rad = std::max(r.tracking_max_rad, e.cwiseAbs().maxCoeff());
    sq += e.squaredNorm();
  }
  r.tracking_rms_rad = std::sqrt(sq / (static_cast<double>(frames) * D));
  if (loaded_feet > 0) r.ankle_flat_fraction = static_cast<double>(flat_feet) / static_cast<double>(loaded_feet);
  if (support == Support::Contact && r.balance == "ankle" && steps > 0 && r.ankle_flat_fraction < 0.5)
    r.diagnostics.warn("id.balance_not_flat",
                       fmt::format("the ankle strategy can balance only on a foot standing flat (heel and toes loaded), and the feet "
                                   "stood flat in {:.0f}% of their loaded steps: elsewhere the residual beyond balance.fallback_tilt_rad "
                                   "held the body (hdm id --flatten-feet and softer contacts, contact.stiffness_n_per_m, flatten them)",
                                   100.0 * r.ankle_flat_fraction));

  const double dt = track.dt();
  const double fmax = params.dynamics.motor_fmax_nm;
  check_ranges_and_bounds(model, params, track, r);
  if (support == Support::Contact) {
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
  // (The distributed support's saturation is measured against the contact-mode limits its own
  // unlimited residual does not have; it is reported, not warned about.)
  if (support != Support::Distributed && r.residual_saturated_fraction > 0.05)
    r.diagnostics.warn("id.residual_saturated",
                       fmt::format("the residual sat at its limit in {:.1f}% of steps: the motion needs more support than the feet give "
                                   "(check the model's mass, the contact, or raise residual.*_limit)",
                                   100.0 * r.residual_saturated_fraction));
  if (r.tracking_max_rad > 0.05)
    r.diagnostics.warn("id.tracking",
                       fmt::format("the model followed the angles within {:.3f} rad at worst (motors at their limits or stops in the way)",
                                   r.tracking_max_rad));
  if (support == Support::Distributed) {
    const double unmatched_f = steps ? std::sqrt(r.unmatched.leftCols(3).rowwise().squaredNorm().mean()) : 0.0;
    const double unmatched_t = steps ? std::sqrt(r.unmatched.rightCols(3).rowwise().squaredNorm().mean()) : 0.0;
    const Vec3& v = r.ground_velocity_W;
    r.diagnostics.info("distributed_contacts",
                       fmt::format("distributed contact model: the feet carry the whole-body wrench but {:.1f} N and {:.1f} N m RMS "
                                   "(left to the residual); ground velocity ({:.2f}, {:.2f}) m/s{}",
                                   unmatched_f, unmatched_t, v.x(), v.y(), v.norm() > 0.2 ? " (a treadmill belt)" : ""));
  }
  return r;
}

}  // namespace hdm
