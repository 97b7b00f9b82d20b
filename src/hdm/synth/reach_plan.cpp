#include "hdm/synth/reach_plan.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/io/text_fields.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

void check_range(const char* name, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) fail("reach: {} must be within [{}, {}], got {}", name, lo, hi, v);
}

// The minimum-jerk profile from 0 to 1 over s in [0, 1] (clamped outside).
double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

Vec3 horizontal(const Vec3& v) {
  return {v.x(), v.y(), 0.0};
}

// What one frame's pose must do.
struct Goals {
  Vec3 foot_p[2];  // the heel segments' frames (right, left), held where they are
  Mat3 foot_R[2];
  Vec3 hand;       // the right hand's centre
  Vec3 com;        // the centre of mass (horizontal part used)
};

// Damped Gauss-Newton inverse kinematics over the root (position, rotation) and every DOF.
class ReachIk {
 public:
  ReachIk(const BodyModel& model, int heel_r, int heel_l, int hand) : model_(model), heel_{heel_r, heel_l}, hand_(hand) {
    n_ = 6 + model.dof_count();
  }

  // Moves `pose` toward the goals by `iterations` steps; returns the hand's distance from its goal.
  double solve(Pose& pose, const Goals& g, int iterations) {
    Eigen::VectorXd r(kResiduals + model_.dof_count()), r1(r.size());
    Eigen::MatrixXd J(r.size(), n_);
    double mu = 1e-4;  // Levenberg-Marquardt's damping: raised when a step does not lower the cost
    residuals(pose, g, r);
    for (int it = 0; it < iterations; ++it) {
      for (int j = 0; j < n_; ++j) {
        Pose p = pose;
        apply(p, j, kStep);
        residuals(p, g, r1);
        J.col(j) = (r1 - r) / kStep;
      }
      const double cost = r.squaredNorm();
      bool better = false;
      for (int tries = 0; tries < 8 && !better; ++tries, mu *= 10.0) {
        Pose next = pose;
        step(next, J, r, mu);
        residuals(next, g, r1);
        if (r1.squaredNorm() < cost) {
          pose = next;
          r = r1;
          better = true;
          mu = std::max(mu * 0.1, 1e-6);
        }
      }
      if (!better) break;
    }
    forward_kinematics(model_, pose, reached_);
    return (reached_.p_W[static_cast<std::size_t>(hand_)] - g.hand).norm();
  }

  // Of the pose the last solve reached: a foot's distance from its goal, and the centre of mass.
  double foot_error(const Goals& g, int foot) const {
    return (reached_.p_W[static_cast<std::size_t>(heel_[foot])] - g.foot_p[foot]).norm();
  }
  Vec3 centre_of_mass() const { return center_of_mass_W(model_, reached_); }

 private:
  static constexpr int kResiduals = 6 + 6 + 3 + 2;
  static constexpr double kStep = 1e-6;
  static constexpr double kFootWeight = 1000.0, kHandWeight = 10.0, kComWeight = 30.0, kPostureWeight = 0.25;

  // One damped Gauss-Newton step of `pose`. A DOF at a limit that the step would push past it is held
  // there (its column left out) and the step solved again, so that clamping does not undo what the
  // other goals asked for.
  void step(Pose& pose, const Eigen::MatrixXd& J, const Eigen::VectorXd& r, double mu) const {
    std::vector<bool> held(static_cast<std::size_t>(n_), false);
    Eigen::VectorXd dx;
    for (int pass = 0; pass < 4; ++pass) {
      Eigen::MatrixXd Jm = J;
      for (int j = 0; j < n_; ++j)
        if (held[static_cast<std::size_t>(j)]) Jm.col(j).setZero();
      Eigen::MatrixXd A = Jm.transpose() * Jm;
      A.diagonal().array() += mu;
      dx = A.ldlt().solve(-Jm.transpose() * r);
      bool more = false;
      for (int d = 0; d < model_.dof_count(); ++d) {
        const Dof& dof = model_.dofs()[static_cast<std::size_t>(d)];
        const double q = pose.q[d] + dx[6 + d];
        if (!held[static_cast<std::size_t>(6 + d)] && (q < dof.lo_rad || q > dof.hi_rad)) {
          held[static_cast<std::size_t>(6 + d)] = true;
          more = true;
        }
      }
      if (!more) break;
    }
    for (int j = 0; j < n_; ++j) apply(pose, j, dx[j]);
    clamp(pose);
  }

  void residuals(const Pose& pose, const Goals& g, Eigen::VectorXd& r) const {
    forward_kinematics(model_, pose, sp_);
    int i = 0;
    for (int f = 0; f < 2; ++f) {
      const auto s = static_cast<std::size_t>(heel_[f]);
      r.segment<3>(i) = kFootWeight * (sp_.p_W[s] - g.foot_p[f]);
      r.segment<3>(i + 3) = kFootWeight * 0.1 * log_so3(sp_.R_W[s] * g.foot_R[f].transpose());  // 0.1 m per rad
      i += 6;
    }
    r.segment<3>(i) = kHandWeight * (sp_.p_W[static_cast<std::size_t>(hand_)] - g.hand);
    i += 3;
    const Vec3 com = center_of_mass_W(model_, sp_);
    r.segment<2>(i) = kComWeight * (com - g.com).head<2>();
    i += 2;
    r.tail(model_.dof_count()) = kPostureWeight * pose.q;
  }

  void apply(Pose& p, int j, double d) const {
    if (j < 3) {
      p.root_position_W[j] += d;
    } else if (j < 6) {
      Vec3 w = Vec3::Zero();
      w[j - 3] = d;
      p.root_orientation_W = Quat(exp_so3(w) * p.root_orientation_W.toRotationMatrix()).normalized();
    } else {
      p.q[j - 6] += d;
    }
  }

  void clamp(Pose& p) const {
    for (int d = 0; d < model_.dof_count(); ++d) {
      const Dof& dof = model_.dofs()[static_cast<std::size_t>(d)];
      p.q[d] = std::clamp(p.q[d], dof.lo_rad, dof.hi_rad);
    }
  }

  const BodyModel& model_;
  int heel_[2];
  int hand_;
  int n_ = 0;
  mutable SegmentPoses sp_;
  SegmentPoses reached_;
};

int segment(const BodyModel& model, const char* name) {
  const auto s = model.find_segment(name);
  if (!s) fail("reach: model '{}' has no segment {} (the plan needs the default model's heel_r, heel_l and hand_r)", model.name(), name);
  return *s;
}

}  // namespace

ReachTarget parse_reach_target(const std::string& text) {
  std::vector<double> v;
  for (std::string_view part : split_fields(text, ':')) {
    double x = 0.0;
    if (parse_field(part, x) != FieldKind::kNumber)
      fail("reach target '{}': '{}' is not a number of metres; give forward:height[:side], e.g. 0.45:1.1", text, part);
    v.push_back(x);
  }
  if (v.size() < 2 || v.size() > 3) fail("reach target '{}': give forward:height[:side] in metres, e.g. 0.45:1.1", text);
  return {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
}

ReachPlan reach_plan(const BodyModel& model, const ReachOptions& o) {
  check_range("the target's forward distance (m)", o.target.forward_m, -0.5, 2.0);
  check_range("the target's height (m)", o.target.height_m, 0.0, 2.5);
  check_range("the target's sideways offset (m)", o.target.side_m, -1.0, 1.0);
  check_range("the rate (Hz)", o.rate_hz, 30.0, 2000.0);
  check_range("the quiet standing (s)", o.quiet_s, 0.0, 10.0);
  check_range("the reach (s)", o.reach_s, 0.2, 10.0);
  check_range("the hold (s)", o.hold_s, 0.0, 10.0);
  check_range("the weight shift (s)", o.shift_s, 0.2, 10.0);
  check_range("the step (s)", o.step_s, 0.2, 10.0);
  check_range("the longest step (m)", o.max_step_m, 0.0, 1.2);
  check_range("the tolerance (m)", o.tolerance_m, 0.001, 0.2);
  if (model.contact_groups().size() != 2) fail("reach: model '{}' has {} contact groups; the plan needs two feet", model.name(), model.contact_groups().size());
  const int heel_r = segment(model, "heel_r"), heel_l = segment(model, "heel_l"), hand = segment(model, "hand_r");
  std::optional<int> shoulder_seg = model.find_segment("upper_arm_r");

  ReachPlan r;
  r.options = o;
  const Pose reference = reference_pose(model);
  SegmentPoses sp;
  forward_kinematics(model, reference, sp);
  const auto R = static_cast<std::size_t>(heel_r), L = static_cast<std::size_t>(heel_l), H = static_cast<std::size_t>(hand);
  r.forward_W = horizontal(sp.R_W[R] * Vec3::UnitY()).normalized();
  const Vec3 up = Vec3::UnitZ(), right = r.forward_W.cross(up);  // +: the subject's right
  const Vec3 centre_r = sole_centre_W(model, sp, 0), centre_l = sole_centre_W(model, sp, 1);
  const Vec3 mid = 0.5 * (centre_r + centre_l);
  // Which contact group is the right foot: the one that holds heel_r.
  const auto& g0 = model.contact_groups()[0].segments;
  const bool group0_right = std::find(g0.begin(), g0.end(), heel_r) != g0.end();
  const Vec3 sole_r = group0_right ? centre_r : centre_l, sole_l = group0_right ? centre_l : centre_r;
  const double shoulder_side = shoulder_seg ? (sp.p_W[static_cast<std::size_t>(*shoulder_seg)] - mid).dot(right) : 0.0;
  r.target_W = horizontal(mid) + o.target.forward_m * r.forward_W + (shoulder_side + o.target.side_m) * right + o.target.height_m * up;
  const Vec3 com0 = center_of_mass_W(model, sp);
  const Vec3 hand_rest = sp.p_W[H];

  ReachIk ik(model, heel_r, heel_l, hand);
  Goals g;
  g.foot_p[0] = sp.p_W[R];
  g.foot_R[0] = sp.R_W[R];
  g.foot_p[1] = sp.p_W[L];
  g.foot_R[1] = sp.R_W[L];

  // Can the hand touch the target with the feet where they stand? If not, step by the shortfall.
  auto reach_from = [&](double step, Pose& pose) {
    Goals t = g;
    t.foot_p[0] += step * r.forward_W;
    t.com = step > 0.0 ? Vec3(horizontal(0.5 * (sole_r + step * r.forward_W + sole_l))) : com0;
    t.hand = r.target_W;
    pose = reference;
    return ik.solve(pose, t, 60);
  };
  Pose probe;
  double error = reach_from(0.0, probe);
  if (error > o.tolerance_m) {
    // The step grows by the hand's shortfall until it touches (the centre of mass, kept over the
    // feet, moves half as far as the foot).
    for (int tries = 0; tries < 6 && error > o.tolerance_m && r.step_m < o.max_step_m; ++tries) {
      r.step_m = std::clamp(r.step_m + 2.0 * error + 0.05, 0.2, o.max_step_m);
      error = reach_from(r.step_m, probe);
    }
    if (error > o.tolerance_m)
      fail("reach: the target {:.2f} m forward, {:.2f} m high, {:.2f} m sideways is out of reach: after a step of {:.2f} m the hand is "
           "{:.0f} mm short of it (more than {:.0f} mm); bring it closer",
           o.target.forward_m, o.target.height_m, o.target.side_m, r.step_m, error * 1e3, o.tolerance_m * 1e3);
  }

  // The phases' times.
  const bool step = r.step_m > 0.0;
  const double t_shift = o.quiet_s, t_swing = t_shift + (step ? o.shift_s : 0.0), t_back = t_swing + (step ? o.step_s : 0.0),
               t_reach = t_back + (step ? o.shift_s : 0.0), t_hold = t_reach + o.reach_s, t_return = t_hold + o.hold_s,
               t_quiet = t_return + o.reach_s, t_end = t_quiet + o.quiet_s;
  const int frames = static_cast<int>(std::lround(t_end * o.rate_hz)) + 1;
  const Vec3 step_vec = r.step_m * r.forward_W;
  const Vec3 com_start = horizontal(com0), com_stance = horizontal(sole_l), com_after = horizontal(com0 + 0.5 * step_vec);
  const Vec3 hand_rest_after = hand_rest + 0.5 * step_vec;
  r.reach_start_frame = static_cast<int>(std::lround(t_reach * o.rate_hz));
  r.hold_start_frame = static_cast<int>(std::lround(t_hold * o.rate_hz));
  r.hold_end_frame = static_cast<int>(std::lround(t_return * o.rate_hz));
  r.track.rate_hz = o.rate_hz;
  Pose pose = reference;
  for (int k = 0; k < frames; ++k) {
    const double t = k / o.rate_hz;
    Goals f = g;
    // The right foot's step: a minimum-jerk path forward with a lift.
    const double s_step = step ? std::clamp((t - t_swing) / o.step_s, 0.0, 1.0) : 0.0;
    f.foot_p[0] += step_vec * min_jerk(s_step) + 0.05 * std::sin(std::numbers::pi * s_step) * up;
    // The centre of mass over the support.
    if (!step)
      f.com = com_start;
    else if (t < t_swing)
      f.com = com_start + (com_stance - com_start) * min_jerk((t - t_shift) / o.shift_s);
    else if (t < t_back)
      f.com = com_stance;
    else
      f.com = com_stance + (com_after - com_stance) * min_jerk((t - t_back) / o.shift_s);
    // The hand: out to the target, held, back to where it hangs.
    const Vec3 rest = step ? Vec3(hand_rest + (hand_rest_after - hand_rest) * min_jerk((t - t_swing) / (t_reach - t_swing))) : hand_rest;
    if (t < t_reach)
      f.hand = rest;
    else if (t < t_hold)
      f.hand = rest + (r.target_W - rest) * min_jerk((t - t_reach) / o.reach_s);
    else if (t < t_return)
      f.hand = r.target_W;
    else
      f.hand = r.target_W + (hand_rest_after - r.target_W) * min_jerk((t - t_return) / o.reach_s);
    const double hand_error = ik.solve(pose, f, k == 0 ? 30 : 10);
    if (k >= r.hold_start_frame && k < r.hold_end_frame) r.hand_error_m = std::max(r.hand_error_m, hand_error);
    // A standing foot that slid, and the centre of mass away from its target.
    r.max_stance_slip_m = std::max(r.max_stance_slip_m, ik.foot_error(f, 1));
    if (!step || t < t_swing || t >= t_back) r.max_stance_slip_m = std::max(r.max_stance_slip_m, ik.foot_error(f, 0));
    r.max_com_offset_m = std::max(r.max_com_offset_m, horizontal(ik.centre_of_mass() - f.com).norm());
    r.track.poses.push_back(pose);
  }
  return r;
}

}  // namespace hdm
