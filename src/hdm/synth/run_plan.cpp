#include "hdm/synth/run_plan.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/synth/walk_plan.h"

namespace hdm {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
using Knots = std::vector<std::pair<double, double>>;

// Right side, degrees, % of the gait cycle from right foot strike; toe off at kCurveToeOff.
constexpr double kCurveToeOff = 35.0;
const Knots kHipFlexion{{0, 33}, {8, 28}, {17, 19}, {26, 8}, {35, -5}, {42, -9}, {50, -3}, {60, 12}, {70, 28}, {80, 39}, {87, 42}, {94, 38}};
const Knots kKneeFlexion{{0, 18}, {8, 32}, {15, 40}, {25, 33}, {35, 18}, {42, 26}, {52, 56}, {62, 84}, {70, 92}, {80, 84}, {88, 54}, {95, 24}};
const Knots kAnkleRearfoot{{0, 4}, {5, 0}, {15, 18}, {25, 14}, {35, -18}, {42, -16}, {55, -4}, {70, 4}, {85, 5}, {95, 4}};
const Knots kAnkleForefoot{{0, -10}, {8, 4}, {17, 20}, {25, 14}, {35, -18}, {42, -16}, {55, -4}, {70, 2}, {85, -2}, {95, -8}};
const Knots kHipAdduction{{0, 2}, {15, 8}, {35, 3}, {55, -5}, {80, -3}};
const Knots kHipRotation{{0, 2}, {25, 0}, {50, -2}, {75, 0}};
const Knots kTarsal{{0, 0}, {20, 0}, {30, 8}, {35, 10}, {42, 4}, {55, 0}};
// Pelvis, degrees: anterior tilt (two oscillations per cycle, most tilted at toe off), obliquity
// (positive lifts the right side), rotation (positive turns the pelvis to the left: right side
// forward). The left half of the cycle mirrors the right, so obliquity and rotation are odd.
const Knots kPelvisTilt{{0, 12}, {17, 11}, {35, 14}, {50, 12}, {67, 11}, {85, 14}};
const Knots kPelvisObliquity{{0, 0}, {10, 4}, {30, 2}, {50, 0}, {60, -4}, {80, -2}};
const Knots kPelvisRotation{{0, 4}, {25, 0}, {50, -4}, {75, 0}};
constexpr double kTrunkLeanDeg = 8.0;  // forward lean of the trunk in the world

// The foot's pitch in the world in stance (deg, toes up positive) at stance fraction 0..1: smooth steps
// through these knots. Rearfoot: the heel lands toes up, the foot rolls flat, the heel rises from
// mid-stance to toe off. Forefoot: the forefoot lands toes down and the heel stays just clear.
const Knots kPitchRearfoot{{0, 8}, {0.12, 0}, {0.5, 0}, {1, -50}};
const Knots kPitchForefoot{{0, -10}, {0.3, -3}, {0.5, -3}, {1, -50}};
// The centre of pressure's progress along its travel over the stance (fraction of stance, fraction of
// travel). Rearfoot: at the heel while only the heel touches, then quickly under the forefoot (as
// plantar pressure records of heel strikers show), under the toes from heel rise. Forefoot: a little
// forward along the forefoot.
const Knots kCopRearfoot{{0, 0}, {0.12, 0.05}, {0.35, 0.85}, {0.5, 1}, {1, 1}};
const Knots kCopForefoot{{0, 0}, {1, 1}};

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double stepped_curve(const Knots& k, double x) {
  if (x <= k.front().first) return k.front().second;
  for (std::size_t i = 0; i + 1 < k.size(); ++i)
    if (x <= k[i + 1].first)
      return k[i].second + (k[i + 1].second - k[i].second) * smoothstep((x - k[i].first) / (k[i + 1].first - k[i].first));
  return k.back().second;
}

// How far inside its range a joint the stance corrections move stays when they fade into swing.
constexpr double kSwingRangeMarginRad = 3.0 * kDeg;

// Quintic that starts at (value, rate, acceleration) = (p0, v0, a0) and ends at zero with zero rate
// and acceleration after `width` (s); u is the elapsed fraction.
Vec3 fade(const Vec3& p0, const Vec3& v0, const Vec3& a0, double width, double u) {
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h0 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5;
  const double h1 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
  const double h2 = 0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5;
  return h0 * p0 + h1 * width * v0 + h2 * width * width * a0;
}

// Solutions of x'' = a(t) x + b(t) over one stance (t from touchdown), tabulated by fourth-order
// Runge-Kutta and read back by cubic Hermite interpolation.
class StanceSolution {
 public:
  struct State {
    double x = 0.0, dx = 0.0;
  };

  template <typename A, typename B>
  StanceSolution(double stance_s, int nodes, const A& a, const B& b, State start) : step_(stance_s / nodes) {
    const double h = step_;
    nodes_.assign(static_cast<std::size_t>(nodes) + 1, State{});
    nodes_[0] = start;
    auto f = [&](double t, const State& y) { return State{y.dx, a(t) * y.x + b(t)}; };
    for (int i = 0; i < nodes; ++i) {
      const double t = i * h;
      const State y = nodes_[static_cast<std::size_t>(i)];
      const State k1 = f(t, y);
      const State k2 = f(t + 0.5 * h, {y.x + 0.5 * h * k1.x, y.dx + 0.5 * h * k1.dx});
      const State k3 = f(t + 0.5 * h, {y.x + 0.5 * h * k2.x, y.dx + 0.5 * h * k2.dx});
      const State k4 = f(t + h, {y.x + h * k3.x, y.dx + h * k3.dx});
      nodes_[static_cast<std::size_t>(i) + 1] = {y.x + h / 6.0 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
                                                 y.dx + h / 6.0 * (k1.dx + 2 * k2.dx + 2 * k3.dx + k4.dx)};
    }
  }

  [[nodiscard]] State at(double t) const {
    const double x = std::clamp(t / step_, 0.0, static_cast<double>(nodes_.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(x), nodes_.size() - 2);
    const double u = x - static_cast<double>(i), h = step_;
    const State& p = nodes_[i];
    const State& q = nodes_[i + 1];
    const double u2 = u * u, u3 = u2 * u;
    const double v = (2 * u3 - 3 * u2 + 1) * p.x + (u3 - 2 * u2 + u) * h * p.dx + (-2 * u3 + 3 * u2) * q.x + (u3 - u2) * h * q.dx;
    const double dv = ((6 * u2 - 6 * u) * p.x + (3 * u2 - 4 * u + 1) * h * p.dx + (-6 * u2 + 6 * u) * q.x + (3 * u2 - 2 * u) * h * q.dx) / h;
    return {v, dv};
  }
  [[nodiscard]] const State& end() const { return nodes_.back(); }

 private:
  double step_;
  std::vector<State> nodes_;
};

// (x, y) with a x0 + b y0 = e, c x0 + d y0 = f.
Eigen::Vector2d solve2(double a, double b, double c, double d, double e, double f) {
  Eigen::Matrix2d M;
  M << a, b, c, d;
  return M.partialPivLu().solve(Eigen::Vector2d(e, f));
}

// The planned centre of mass. Steps j = 0, 1, ... touch down at first_touchdown + j step, even j with
// the right foot. Step j's foot lands with its centre of pressure at (+-step width / 2, landing_y + j
// step length) and the centre of pressure moves forward by `travel` x P(fraction of stance) along the
// foot. In stance the horizontal offsets u = c - p obey u'' = (F_z / (m c_z)) u: forward, the landing
// offset and speed are those that bring the speed back at take-off and carry the centre of mass one step
// length per step; sideways, those that swing it to the mirror state at the next touchdown.
class ComPath {
 public:
  static constexpr int kNodes = 4000;

  ComPath(const RunTiming& timing, const RunOptions& o, double touchdown_height_m, double cop_travel_m, const Knots& cop_path)
      : t_(timing),
        g_(o.gravity_m_s2),
        z_td_(touchdown_height_m),
        travel_(cop_travel_m),
        path_(cop_path),
        lift_peak_(g_ * kPi * t_.step_s / (2.0 * t_.stance_s)),
        v_td_(-0.5 * g_ * t_.flight_s),
        half_width_(0.5 * o.step_width_m),
        step_length_(o.speed_m_s * t_.step_s),
        k_(t_.stance_s, kNodes, [&](double t) { return stiffness(t); }, [](double) { return 0.0; }, {1.0, 0.0}),
        k1_(t_.stance_s, kNodes, [&](double t) { return stiffness(t); }, [](double) { return 0.0; }, {0.0, 1.0}),
        roll_(t_.stance_s, kNodes, [&](double t) { return stiffness(t); }, [&](double t) { return -stiffness(t) * cop_fraction(t); },
              {0.0, 0.0}) {
    const double tf = t_.flight_s;
    const auto& a = k_.end();
    const auto& b = k1_.end();
    const auto& r = roll_.end();
    // Forward, u = y_c - landing point: u(0) = u0, u'(0) = v0; u'(T) = v0 and u(T) + v0 T_f - u0 = step length.
    const Eigen::Vector2d fwd =
        solve2(a.dx, b.dx - 1.0, a.x - 1.0, b.x + tf, -travel_ * r.dx, step_length_ - travel_ * r.x);
    u0_ = fwd[0];
    v0_ = fwd[1];
    // Sideways, w = x_c - x_p of a right stance: the left stance that follows starts mirrored,
    // w'(T) = -w'(0) and b + w(T) + w'(T) T_f = -(b + w(0)).
    const Eigen::Vector2d side = solve2(a.dx, b.dx + 1.0, a.x + 1.0 + a.dx * tf, b.x + b.dx * tf, 0.0, -2.0 * half_width_);
    w0_ = side[0];
    wv0_ = side[1];
    // Step 0's landing point puts the centre of mass at y = 0 at t = 0, half a flight before it.
    Vec3 p, v, acc;
    at(0.0, p, v, acc);
    landing0_ = -p.y();
  }

  // Step index and the time since its touchdown.
  void step_at(double t, int& j, double& tau) const {
    j = static_cast<int>(std::floor((t - t_.first_touchdown_s) / t_.step_s));
    tau = t - (t_.first_touchdown_s + j * t_.step_s);
  }
  static double side_sign(int j) { return (j % 2 == 0) ? 1.0 : -1.0; }
  [[nodiscard]] double touchdown_s(int j) const { return t_.first_touchdown_s + j * t_.step_s; }
  [[nodiscard]] bool in_stance(double tau) const { return tau < t_.stance_s; }

  // Step j's planned centre of pressure at time tau into it (on the floor).
  [[nodiscard]] Vec3 cop_W(int j, double tau) const {
    return {side_sign(j) * half_width_, landing_y(j) + travel_ * cop_fraction(std::clamp(tau, 0.0, t_.stance_s)), 0.0};
  }
  // Where step j's foot lands: the planned centre of pressure at touchdown.
  [[nodiscard]] Vec3 landing_W(int j) const { return cop_W(j, 0.0); }

  void at(double t, Vec3& p, Vec3& v, Vec3& a) const {
    int j = 0;
    double tau = 0.0;
    step_at(t, j, tau);
    const double sg = side_sign(j), ts = t_.stance_s;
    const double stance = std::min(tau, ts), f = std::max(0.0, tau - ts);
    // Vertical: the half-sine in stance, ballistic after.
    const double w = kPi * stance / ts;
    const double z_s = z_td_ + v_td_ * stance - 0.5 * g_ * stance * stance + lift_peak_ * (ts / kPi) * (stance - (ts / kPi) * std::sin(w));
    const double vz_s = v_td_ - g_ * stance + lift_peak_ * (ts / kPi) * (1.0 - std::cos(w));
    p.z() = z_s + vz_s * f - 0.5 * g_ * f * f;
    v.z() = vz_s - g_ * f;
    // Horizontal: the spring-mass offsets in stance, constant velocity after.
    const auto k = k_.at(stance), k1 = k1_.at(stance), r = roll_.at(stance);
    const double u = u0_ * k.x + v0_ * k1.x + travel_ * r.x, du = u0_ * k.dx + v0_ * k1.dx + travel_ * r.dx;
    const double x = w0_ * k.x + wv0_ * k1.x, dx = w0_ * k.dx + wv0_ * k1.dx;
    p.y() = landing_y(j) + u + du * f;
    v.y() = du;
    p.x() = sg * (half_width_ + x + dx * f);
    v.x() = sg * dx;
    if (in_stance(tau)) {
      const double kz = stiffness(stance);
      a = Vec3(sg * kz * x, kz * (u - travel_ * cop_fraction(stance)), -g_ + lift_peak_ * std::sin(w));
    } else {
      a = Vec3(0.0, 0.0, -g_);
    }
  }

  [[nodiscard]] double peak_lift_m_s2() const { return lift_peak_; }
  // The centre of mass's horizontal distance behind the landing foot's centre of pressure (m).
  [[nodiscard]] double landing_offset_m() const { return -u0_; }

 private:
  [[nodiscard]] double landing_y(int j) const { return landing0_ + j * step_length_; }
  // The fraction of its travel the centre of pressure has made tau into the stance.
  [[nodiscard]] double cop_fraction(double tau) const { return stepped_curve(path_, tau / t_.stance_s); }
  // F_z / (m c_z) tau into the stance (1/s^2).
  [[nodiscard]] double stiffness(double tau) const {
    const double ts = t_.stance_s, w = kPi * tau / ts;
    const double z = z_td_ + v_td_ * tau - 0.5 * g_ * tau * tau + lift_peak_ * (ts / kPi) * (tau - (ts / kPi) * std::sin(w));
    return lift_peak_ * std::sin(w) / z;
  }

  RunTiming t_;
  double g_, z_td_, travel_;
  Knots path_;
  double lift_peak_, v_td_, half_width_, step_length_;
  StanceSolution k_, k1_, roll_;
  double u0_ = 0.0, v0_ = 0.0, w0_ = 0.0, wv0_ = 0.0;
  double landing0_ = 0.0;
};

struct Leg {
  int hip_flex, hip_add, hip_rot, knee, ankle, tarsal, shoulder_flex, shoulder_abd, elbow;
  int group;
};

// One frame of the extended plan (the trial plus a stride before and after, so the corrections of the
// trial's first and last steps have their neighbours).
struct PlanFrame {
  double t = 0.0;
  Eigen::VectorXd q;  // the literature curves (ankles set when the pose is built)
  Quat root_orientation_W;  // the curves' pelvis
  // The whole body's turn (rotation vector, rad, world) applied on top of the curves' pelvis so that
  // the angular momentum about the centre of mass stays constant (balance_angular_momentum).
  Vec3 turn = Vec3::Zero();
  double tilt_deg = 0.0;
  std::array<double, 2> ankle_curve_deg{}, ankle_weight{}, pitch_deg{};
  Vec3 com = Vec3::Zero(), com_v = Vec3::Zero(), com_a = Vec3::Zero();
  int step = 0;  // step index
  double tau = 0.0;
  int stance_leg = -1;  // 0 right, 1 left, -1 flight
};

// The correction of one leg: hip flexion, knee flexion, hip adduction (rad).
using Correction = Vec3;

// Newton's method on a smooth 3-vector equation r(x) = 0 with a forward-difference Jacobian, steps of
// at most 0.1 in any component. Returns |r| at the end.
template <typename R>
double solve3(const R& residual, Vec3& x) {
  Vec3 r = residual(x);
  for (int it = 0; it < 60 && r.norm() > 1e-12; ++it) {
    Mat3 J;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = x;
      e[c] += 1e-7;
      J.col(c) = (residual(e) - r) / 1e-7;
    }
    Vec3 step = -J.partialPivLu().solve(r);
    const double big = step.cwiseAbs().maxCoeff();
    if (!(big < 1e6)) break;
    if (big > 0.1) step *= 0.1 / big;
    x += step;
    r = residual(x);
  }
  return r.norm();
}

class Planner {
 public:
  Planner(const BodyModel& model, const RunOptions& o) : model_(model), o_(o), timing_(run_timing(o)) {
    auto need = [&](const std::string& name) {
      auto i = model.find_dof(name);
      if (!i) fail("run plan: model '{}' has no DOF '{}'; the built-in run needs the default model's DOF names", model.name(), name);
      return *i;
    };
    for (int s = 0; s < 2; ++s) {
      const std::string x = s == 0 ? "_r" : "_l";
      Leg& l = legs_[static_cast<std::size_t>(s)];
      l.hip_flex = need("hip_flexion" + x);
      l.hip_add = need("hip_adduction" + x);
      l.hip_rot = need("hip_rotation" + x);
      l.knee = need("knee_flexion" + x);
      l.ankle = need("ankle_dorsiflexion" + x);
      l.tarsal = need("tarsal_dorsiflexion" + x);
      l.shoulder_flex = need("shoulder_flexion" + x);
      l.shoulder_abd = need("shoulder_abduction" + x);
      l.elbow = need("elbow_flexion" + x);
      const auto heel = model.find_segment("heel" + x);
      if (!heel || model.segments()[static_cast<std::size_t>(*heel)].contact_group < 0)
        fail("run plan: model '{}' needs a segment 'heel{}' in a contact group (a foot) to run on", model.name(), x);
      l.group = model.segments()[static_cast<std::size_t>(*heel)].contact_group;
    }
    if (legs_[0].group == legs_[1].group) fail("run plan: model '{}' has both heels in one contact group; each foot needs its own", model.name());
    sacral_flex_ = need("sacral_flexion");
    lumbar_flex_ = need("lumbar_flexion");
    lumbar_rot_ = need("lumbar_rotation");
    thoracic_rot_ = need("thoracic_rotation");
    const double beta = o.duty_factor;
    // Toe off at kCurveToeOff % of the curves' cycle whatever the duty factor: a smooth, monotonic
    // warp of the cycle phase.
    warp_ = (kCurveToeOff - 100.0 * beta) / std::sin(2.0 * kPi * beta);
    // The centre of pressure travels from the heel to under the toes (rearfoot), or a little along
    // the forefoot
    const auto toes = model.find_segment("toes_r");
    double foot = 0.18;
    if (toes) {
      const Segment& ts = model.segments()[static_cast<std::size_t>(*toes)];
      const Joint& tj = model.joints()[static_cast<std::size_t>(ts.parent_joint)];
      foot = (tj.anchor_parent_S - tj.anchor_child_S).y();
    }
    // (the heel and the toes roll forward by about 2 cm over their round soles).
    travel_m_ = o.strike == FootStrike::kRearfoot ? foot + 0.02 : 0.02;
  }

  RunPlan plan() {
    const double dt = 1.0 / o_.rate_hz;
    const int frames = static_cast<int>(std::lround(o_.strides * timing_.stride_s * o_.rate_hz)) + 1;
    margin_ = static_cast<int>(std::ceil(timing_.stride_s * o_.rate_hz)) + 3;
    const int n = frames + 2 * margin_;
    frames_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) fill_curves(frames_[static_cast<std::size_t>(i)], (i - margin_) * dt);

    plan_path();
    for (PlanFrame& f : frames_) {
      com_->at(f.t, f.com, f.com_v, f.com_a);
      com_->step_at(f.t, f.step, f.tau);
      f.stance_leg = com_->in_stance(f.tau) ? (ComPath::side_sign(f.step) > 0 ? 0 : 1) : -1;
    }
    corrections_.assign(static_cast<std::size_t>(n), {Correction::Zero(), Correction::Zero()});
    solve_corrections();
    balance_angular_momentum();

    RunPlan r;
    r.options = o_;
    r.timing = timing_;
    r.mass_kg = model_.total_mass_kg();
    r.weight_n = r.mass_kg * o_.gravity_m_s2;
    r.peak_vertical_force_n = r.mass_kg * com_->peak_lift_m_s2();
    // Every frame placed, with its segments, for the angular momentum.
    std::vector<Pose> poses(static_cast<std::size_t>(n));
    std::vector<SegmentPoses> segs(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) build(frames_[static_cast<std::size_t>(i)], corrections_[static_cast<std::size_t>(i)], poses[static_cast<std::size_t>(i)], segs[static_cast<std::size_t>(i)]);
    const std::vector<Vec3> h_dot = angular_momentum_rate(segs, dt);

    r.track.rate_hz = o_.rate_hz;
    const int F = static_cast<int>(model_.contact_groups().size());
    r.ground.assign(static_cast<std::size_t>(F), unloaded_plate(frames, o_.rate_hz));
    for (const ContactGroup& cg : model_.contact_groups()) r.foot_names.push_back(cg.name);
    const Vec3 g(0.0, 0.0, -o_.gravity_m_s2);
    RunPlanReport& rep = r.report;
    rep.min_clearance_m = std::numeric_limits<double>::infinity();
    std::vector<Vec3> sole;
    for (int k = 0; k < frames; ++k) {
      const auto i = static_cast<std::size_t>(k + margin_);
      const PlanFrame& f = frames_[i];
      r.track.poses.push_back(poses[i]);
      r.com_W.push_back(f.com);
      r.com_velocity_W.push_back(f.com_v);
      r.com_acceleration_W.push_back(f.com_a);
      if (f.stance_leg < 0) {
        rep.max_flight_moment_nm = std::max(rep.max_flight_moment_nm, h_dot[i].norm());
        rep.max_flight_tilt_moment_nm = std::max(rep.max_flight_tilt_moment_nm, h_dot[i].head<2>().norm());
      } else {
        PlateSample s;
        s.force_W = r.mass_kg * (f.com_a - g);
        if (s.force_W.z() > 0.0) {
          // The centre of pressure is the planned one under the foot; the free moment is the change of
          // the angular momentum about the vertical that the force's own moment leaves. The centre of
          // pressure the placed poses' pitch and roll momentum would need is only measured.
          const Vec3& c = f.com;
          const Vec3& hd = h_dot[i];
          const Vec3& force = s.force_W;
          const Vec3 planned = com_->cop_W(f.step, f.tau);
          s.cop_W = planned;
          s.free_moment_nm = hd.z() - (planned - c).cross(force).z();
          rep.max_free_moment_nm = std::max(rep.max_free_moment_nm, std::abs(s.free_moment_nm));
          r.ground[static_cast<std::size_t>(legs_[static_cast<std::size_t>(f.stance_leg)].group)].moment_W[static_cast<std::size_t>(k)] =
              s.cop_W.cross(force) + Vec3(0.0, 0.0, s.free_moment_nm);
          if (force.z() > 0.2 * r.weight_n) {
            const double dy = (hd.x() - c.z() * force.y()) / force.z();
            const double dx = -(hd.y() + c.z() * force.x()) / force.z();
            rep.max_cop_offset_m = std::max(rep.max_cop_offset_m, std::hypot(c.x() + dx - planned.x(), c.y() + dy - planned.y()));
            sole.clear();
            for (int seg : model_.contact_groups()[static_cast<std::size_t>(legs_[static_cast<std::size_t>(f.stance_leg)].group)].segments)
              sole_points(model_.segments()[static_cast<std::size_t>(seg)].shape, segs[i].p_W[static_cast<std::size_t>(seg)],
                          segs[i].R_W[static_cast<std::size_t>(seg)], sole);
            rep.max_cop_outside_foot_m = std::max(rep.max_cop_outside_foot_m, distance_outside_footprint(s.cop_W, sole));
          }
        }
        set_plate_sample(r.ground[static_cast<std::size_t>(legs_[static_cast<std::size_t>(f.stance_leg)].group)], k, s);
      }
      for (int leg = 0; leg < 2; ++leg) {
        const double z = lowest_contact_point(model_, segs[i], legs_[static_cast<std::size_t>(leg)].group).point_W.z();
        if (leg == f.stance_leg)
          rep.max_stance_height_m = std::max(rep.max_stance_height_m, std::abs(z));
        else
          rep.min_clearance_m = std::min(rep.min_clearance_m, z);
      }
      if (k > 0 && f.stance_leg >= 0 && frames_[i - 1].stance_leg == f.stance_leg) {
        const LowestPoint before = lowest_contact_point(model_, segs[i - 1], legs_[static_cast<std::size_t>(f.stance_leg)].group);
        const auto seg = static_cast<std::size_t>(before.segment);
        const Vec3 now = segs[i].p_W[seg] + segs[i].R_W[seg] * before.point_S;
        rep.max_stance_slip_m = std::max(rep.max_stance_slip_m, std::hypot(now.x() - before.point_W.x(), now.y() - before.point_W.y()));
      }
    }
    for (int k = 0; k < frames; ++k) rep.max_turn_rad = std::max(rep.max_turn_rad, frames_[static_cast<std::size_t>(k + margin_)].turn.norm());
    rep.turn_rounds = turn_rounds_;
    rep.min_swing_rate_carried = min_swing_carry_;
    for (const auto& c : corrections_)
      for (const Correction& d : c) rep.max_correction_rad = std::max(rep.max_correction_rad, d.cwiseAbs().maxCoeff());
    rep.iterations = iterations_;

    const double end_s = (frames - 1) * dt;
    for (int j = 0;; ++j) {
      const double td = com_->touchdown_s(j);
      if (td + timing_.stance_s > end_s) break;
      r.stances.push_back({legs_[static_cast<std::size_t>(j % 2)].group, td, td + timing_.stance_s});
    }
    double flight_start = 0.0;
    for (const FootStance& s : r.stances) {
      r.flights.emplace_back(flight_start, s.touchdown_s);
      flight_start = s.toe_off_s;
    }
    r.flights.emplace_back(flight_start, std::min(end_s, flight_start + timing_.flight_s));
    return r;
  }

 private:
  // The curves at time t (s): the cycle phase from the first right touchdown.
  void fill_curves(PlanFrame& f, double t) const {
    f.t = t;
    const double cycle = 100.0 * (t - timing_.first_touchdown_s) / timing_.stride_s;
    Eigen::VectorXd q = preferred_pose(model_).q;
    const double tilt = curve(kPelvisTilt, cycle), obl = curve(kPelvisObliquity, cycle), rot = curve(kPelvisRotation, cycle);
    f.tilt_deg = tilt;
    for (int side = 0; side < 2; ++side) {
      const Leg& l = legs_[static_cast<std::size_t>(side)];
      const double c = cycle + (side == 0 ? 0.0 : 50.0);
      const double hip = curve(kHipFlexion, c);
      q[l.hip_flex] = hip * kDeg;
      q[l.hip_add] = curve(kHipAdduction, c) * kDeg;
      q[l.hip_rot] = curve(kHipRotation, c) * kDeg;
      q[l.knee] = curve(kKneeFlexion, c) * kDeg;
      q[l.tarsal] = curve(kTarsal, c) * kDeg;
      const auto s = static_cast<std::size_t>(side);
      f.ankle_curve_deg[s] = curve(o_.strike == FootStrike::kRearfoot ? kAnkleRearfoot : kAnkleForefoot, c);
      // In stance the ankle keeps the foot at its planned pitch; after toe off and before touchdown it
      // is blended with the curve over `blend` % of the cycle.
      double p = std::fmod(c, 100.0);
      if (p < 0) p += 100.0;
      const double stance = 100.0 * o_.duty_factor, blend = 8.0;
      const Knots& pitch = o_.strike == FootStrike::kRearfoot ? kPitchRearfoot : kPitchForefoot;
      if (p < stance) {
        f.ankle_weight[s] = 1.0;
        f.pitch_deg[s] = stepped_curve(pitch, p / stance);
      } else if (p < stance + blend) {
        f.ankle_weight[s] = 1.0 - smoothstep((p - stance) / blend);
        f.pitch_deg[s] = pitch.back().second;
      } else {
        f.ankle_weight[s] = smoothstep((p - (100.0 - blend)) / blend);
        f.pitch_deg[s] = pitch.front().second;
      }
      // The arm swings against the leg of its own side, the elbow flexed about 90 deg.
      const double arm = -0.7 * (hip - 16.0);
      q[l.shoulder_flex] = arm * kDeg;
      q[l.shoulder_abd] = 10.0 * kDeg;
      q[l.elbow] = (88.0 + 0.3 * arm) * kDeg;
    }
    // The trunk leans forward over the tilted pelvis and counter-rotates.
    q[sacral_flex_] = 0.6 * (kTrunkLeanDeg - tilt) * kDeg;
    q[lumbar_flex_] = 0.4 * (kTrunkLeanDeg - tilt) * kDeg;
    q[lumbar_rot_] = -0.8 * rot * kDeg;
    q[thoracic_rot_] = -0.6 * rot * kDeg;
    f.q = std::move(q);
    f.root_orientation_W = Quat((Eigen::AngleAxisd(rot * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(-obl * kDeg, Vec3::UnitY()) *
                                 Eigen::AngleAxisd(-tilt * kDeg, Vec3::UnitX()))
                                    .toRotationMatrix());
  }

  // A curve at cycle phase c (%), warped so that toe off falls on the curves' kCurveToeOff.
  [[nodiscard]] double curve(const Knots& k, double c) const { return periodic_curve(k, c + warp_ * std::sin(2.0 * kPi * c / 100.0)); }

  // The pose of frame f with the legs' corrections, its centre of mass on the planned path.
  void build(const PlanFrame& f, const std::array<Correction, 2>& d, Pose& p, SegmentPoses& sp) const {
    p.q = f.q;
    for (int side = 0; side < 2; ++side) {
      const Leg& l = legs_[static_cast<std::size_t>(side)];
      const auto s = static_cast<std::size_t>(side);
      p.q[l.hip_flex] += d[s][0];
      p.q[l.knee] += d[s][1];
      p.q[l.hip_add] += d[s][2];
      // Foot pitch in the sagittal plane = -tilt + hip flexion - knee flexion + dorsiflexion, the
      // turn about x (+: toes up) taking off from the tilt.
      const double keep = f.pitch_deg[s] * kDeg + f.tilt_deg * kDeg - f.turn.x() - p.q[l.hip_flex] + p.q[l.knee];
      p.q[l.ankle] = (1.0 - f.ankle_weight[s]) * f.ankle_curve_deg[s] * kDeg + f.ankle_weight[s] * keep;
    }
    const double turn = f.turn.norm();
    p.root_orientation_W = turn > 0.0 ? Quat(Eigen::AngleAxisd(turn, f.turn / turn) * f.root_orientation_W) : f.root_orientation_W;
    p.root_position_W = Vec3::Zero();
    forward_kinematics(model_, p, sp);
    const Vec3 shift = f.com - center_of_mass_W(model_, sp);
    p.root_position_W = shift;
    for (Vec3& x : sp.p_W) x += shift;
  }

  // The centre of mass path. Its height at touchdown is where the landing leg, with the curves' knee
  // flexion and the hip flexion and adduction that put its foot on the planned centre of pressure,
  // holds it; the path's touchdown offset depends a little on that height, so the two are iterated.
  void plan_path() {
    const double t = timing_.first_touchdown_s;
    PlanFrame f;
    fill_curves(f, t);
    f.com = Vec3::Zero();
    Pose p;
    SegmentPoses sp;
    std::array<Correction, 2> d{Correction::Zero(), Correction::Zero()};
    build(f, d, p, sp);
    double height = -lowest_contact_point(model_, sp, legs_[0].group).point_W.z();
    for (int round = 0; round < 30; ++round) {
      com_ = std::make_unique<ComPath>(timing_, o_, height, travel_m_, o_.strike == FootStrike::kRearfoot ? kCopRearfoot : kCopForefoot);
      Vec3 v, a;
      com_->at(t, f.com, v, a);
      const Vec3 target = com_->landing_W(0);
      // Unknowns: hip flexion, hip adduction, centre of mass height change.
      Vec3 x(d[0][0], d[0][2], 0.0);
      const double off = solve3(
          [&](const Vec3& u) {
            PlanFrame g = f;
            g.com.z() += u[2];
            std::array<Correction, 2> dd{Correction(u[0], 0.0, u[1]), Correction::Zero()};
            build(g, dd, p, sp);
            return Vec3(lowest_contact_point(model_, sp, legs_[0].group).point_W - target);
          },
          x);
      if (!(off < 1e-9))
        fail("run plan: the landing foot cannot reach its centre of pressure {:.3f} m ahead of the centre of mass; try a higher step "
             "frequency or a lower speed",
             target.y() - f.com.y());
      d[0] = Correction(x[0], 0.0, x[1]);
      height += x[2];
      if (std::abs(x[2]) < 1e-10) break;
    }
    landing_correction_ = d[0];
  }

  // Each stance's corrections frame by frame (the foot lands on its planned centre of pressure, then
  // its contact point holds and its lowest point stays on the floor), then the fades into swing; both
  // legs in turn until neither changes (each moves the other's centre of mass offset a little).
  void solve_corrections() {
    const int n = static_cast<int>(frames_.size());
    for (iterations_ = 1; iterations_ <= 50; ++iterations_) {
      const auto before = corrections_;
      for (int i = 0; i < n;) {
        const int leg = frames_[static_cast<std::size_t>(i)].stance_leg;
        if (leg < 0) {
          ++i;
          continue;
        }
        int end = i;
        while (end < n && frames_[static_cast<std::size_t>(end)].stance_leg == leg &&
               frames_[static_cast<std::size_t>(end)].step == frames_[static_cast<std::size_t>(i)].step)
          ++end;
        // A stance cut by the extended window's start has no landing; it keeps no corrections.
        const bool whole = i > 0 || frames_[0].tau == 0.0;
        if (whole && end < n) solve_stance(leg, i, end);
        i = end;
      }
      min_swing_carry_ = 1.0;
      for (int leg = 0; leg < 2; ++leg) fill_swing(leg);
      double change = 0.0;
      for (int i = 0; i < n; ++i)
        for (std::size_t s = 0; s < 2; ++s)
          change = std::max(change, (corrections_[static_cast<std::size_t>(i)][s] - before[static_cast<std::size_t>(i)][s]).cwiseAbs().maxCoeff());
      // Newton's tolerance (1e-12 m) and its difference Jacobian leave a floor of about 1e-9 rad.
      if (change < 1e-8) return;
    }
    fail("run plan: the two legs' stance corrections did not settle in 50 rounds; try a lower speed or a higher step frequency");
  }

  void solve_stance(int leg, int first, int end) {
    const auto ls = static_cast<std::size_t>(leg);
    const int group = legs_[ls].group;
    const PlanFrame& landing = frames_[static_cast<std::size_t>(first)];
    const Vec3 target = com_->landing_W(landing.step);
    LowestPoint anchor;
    Pose p;
    SegmentPoses sp;
    for (int k = first; k < end; ++k) {
      const PlanFrame& f = frames_[static_cast<std::size_t>(k)];
      std::array<Correction, 2> d = corrections_[static_cast<std::size_t>(k)];
      if (k > first) d[ls] = corrections_[static_cast<std::size_t>(k - 1)][ls];
      auto residual = [&](const std::array<Correction, 2>& dd) {
        build(f, dd, p, sp);
        const LowestPoint low = lowest_contact_point(model_, sp, group);
        if (k == first) return Vec3(low.point_W - target);
        const auto seg = static_cast<std::size_t>(anchor.segment);
        const Vec3 held = sp.p_W[seg] + sp.R_W[seg] * anchor.point_S;
        return Vec3(held.x() - anchor.point_W.x(), held.y() - anchor.point_W.y(), low.point_W.z());
      };
      Vec3 x = d[ls];
      const double off = solve3(
          [&](const Vec3& c) {
            std::array<Correction, 2> dd = d;
            dd[ls] = c;
            return residual(dd);
          },
          x);
      d[ls] = x;
      if (!(off < 1e-9))
        fail("run plan: the {} foot cannot be kept on the floor at t = {:.4f} s ({:.2e} m off); try a lower speed, a higher step frequency "
             "or the other foot strike",
             leg == 0 ? "right" : "left", f.t, off);
      corrections_[static_cast<std::size_t>(k)][ls] = d[ls];
      build(f, d, p, sp);
      anchor = lowest_contact_point(model_, sp, group);
      if (k == first) anchor.point_W.head<2>() = target.head<2>();
    }
  }

  // The ground force points from the centre of pressure at the centre of mass, so it has no moment
  // about it, and in flight nothing else acts: the angular momentum about the centre of mass must stay
  // constant in pitch and roll all through the trial (about the vertical the stance foot's free moment
  // supplies the change, run_plan.h). The curves' limbs change it (by up to 13 kg m^2/s about a
  // horizontal axis within a step, hundreds of N m), so the whole body pitches and rolls against them,
  // as a runner's trunk and pelvis do: each frame's extra turn rate is I_c^-1 (H - H_placed) in the
  // horizontal axes, I_c the body's inertia about its centre of mass, integrated over the frames; H is
  // the constant that leaves no net turn over the plan (the turns' mean is removed). The stance
  // corrections are then solved again under the turned body, which holds the stance foot and so takes
  // back part of the turn's momentum: 0.7 of each round's turn is applied (a whole turn oscillates),
  // until H varies by less than kMomentumTolerance over the plan (a few tens of rounds; the report
  // measures what is left). A round worse than twice the best so far ends the rounds at the best.
  void balance_angular_momentum() {
    constexpr double kMomentumTolerance = 0.1;  // kg m^2/s
    constexpr double kRelaxation = 0.7;
    const int n = static_cast<int>(frames_.size());
    const double dt = 1.0 / o_.rate_hz;
    Pose pose;
    std::vector<SegmentPoses> segs(static_cast<std::size_t>(n));
    // Per frame: the inverse of the body's inertia about its centre of mass in the horizontal axes
    // (pitch and roll only: the turn about the vertical is left to the ground's free moment in stance).
    std::vector<Eigen::Matrix2d> inertia_inv(static_cast<std::size_t>(n));
    std::vector<Vec3> rate(static_cast<std::size_t>(n), Vec3::Zero()), turn(static_cast<std::size_t>(n), Vec3::Zero());
    std::vector<Vec3> best_turns;
    double best = std::numeric_limits<double>::infinity();
    for (turn_rounds_ = 1; turn_rounds_ <= 200; ++turn_rounds_) {
      for (int i = 0; i < n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        build(frames_[u], corrections_[u], pose, segs[u]);
        const Vec3 c = center_of_mass_W(model_, segs[u]);
        Mat3 ic = Mat3::Zero();
        for (std::size_t s = 0; s < model_.segments().size(); ++s) {
          const MassProperties& m = model_.segments()[s].mass;
          const Vec3 r = segs[u].p_W[s] - c;
          ic += segs[u].R_W[s] * m.inertia_kg_m2 * segs[u].R_W[s].transpose() + m.mass_kg * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
        }
        inertia_inv[u] = ic.topLeftCorner<2, 2>().inverse();
      }
      const std::vector<Vec3> h = angular_momentum_W(model_, segs, dt);
      Eigen::Matrix2d w = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i) {
        w += inertia_inv[static_cast<std::size_t>(i)];
        b += inertia_inv[static_cast<std::size_t>(i)] * h[static_cast<std::size_t>(i)].head<2>();
      }
      const Eigen::Vector2d target = w.inverse() * b;
      double worst = 0.0;
      for (int i = 0; i < n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const Eigen::Vector2d off = target - h[u].head<2>();
        worst = std::max(worst, off.norm());
        rate[u].head<2>() = inertia_inv[u] * off;
      }
      if (worst < best) {
        best = worst;
        best_turns.clear();
        for (const PlanFrame& f : frames_) best_turns.push_back(f.turn);
      }
      if (worst < kMomentumTolerance) return;
      if (worst > 2.0 * best) break;
      Vec3 mean = Vec3::Zero();
      for (int i = 1; i < n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        turn[u] = turn[u - 1] + 0.5 * dt * (rate[u - 1] + rate[u]);
        mean += turn[u];
      }
      mean /= n;
      for (int i = 0; i < n; ++i) frames_[static_cast<std::size_t>(i)].turn += kRelaxation * (turn[static_cast<std::size_t>(i)] - mean);
      solve_corrections();
    }
    for (int i = 0; i < n; ++i) frames_[static_cast<std::size_t>(i)].turn = best_turns[static_cast<std::size_t>(i)];
    solve_corrections();
  }

  // The corrections out of stance: each stance's last value, rate and acceleration faded to zero over
  // part of the swing after toe off; before touchdown the first value alone is faded in (with the
  // first stance frame's rate it overshoots by tens of degrees and the foot strikes the floor early),
  // so the joint angles turn a corner at touchdown, as a landing foot stops. The centre of mass does
  // not: the pelvis is placed on its path whatever the legs do.
  void fill_swing(int leg) {
    const auto ls = static_cast<std::size_t>(leg);
    const int n = static_cast<int>(frames_.size());
    const double dt = 1.0 / o_.rate_hz;
    const double width = 0.45 * (timing_.stride_s - timing_.stance_s);
    auto value = [&](int k) { return corrections_[static_cast<std::size_t>(k)][ls]; };
    std::vector<std::pair<int, int>> stances;  // [first, end) frames
    for (int i = 0; i < n;) {
      if (frames_[static_cast<std::size_t>(i)].stance_leg != leg) {
        ++i;
        continue;
      }
      int end = i;
      while (end < n && frames_[static_cast<std::size_t>(end)].stance_leg == leg) ++end;
      if (end - i >= 3) stances.emplace_back(i, end);
      i = end;
    }
    for (int k = 0; k < n; ++k)
      if (frames_[static_cast<std::size_t>(k)].stance_leg != leg) corrections_[static_cast<std::size_t>(k)][ls].setZero();
    for (const auto& [first, end] : stances) {
      const int last = end - 1;
      const Vec3 v_out = (3.0 * value(last) - 4.0 * value(last - 1) + value(last - 2)) / (2.0 * dt);
      const Vec3 a_out = (value(last) - 2.0 * value(last - 1) + value(last - 2)) / (dt * dt);
      const Vec3 p_out = value(last), p_in = value(first);
      // The stance's rate and acceleration carried on, scaled down where they would take a corrected
      // joint out of its range (a stance leg leaving the floor nearly straight, as a forefoot strike's
      // does, straightens fast at toe off, and carried on that bent the knee 54 deg past straight).
      const auto within_range = [&](double carry) {
        for (int k = end; k < n && (k - last) * dt < width; ++k) {
          const Vec3 c = corrections_[static_cast<std::size_t>(k)][ls] + fade(p_out, carry * v_out, carry * a_out, width, (k - last) * dt / width);
          const Eigen::VectorXd& q = frames_[static_cast<std::size_t>(k)].q;
          const Leg& l = legs_[ls];
          const std::array<std::pair<int, double>, 3> moved{{{l.hip_flex, c[0]}, {l.knee, c[1]}, {l.hip_add, c[2]}}};
          for (const auto& [dof, add] : moved) {
            const Dof& d = model_.dofs()[static_cast<std::size_t>(dof)];
            if (q[dof] + add < d.lo_rad + kSwingRangeMarginRad || q[dof] + add > d.hi_rad - kSwingRangeMarginRad) return false;
          }
        }
        return true;
      };
      double carry = 1.0;
      if (!within_range(carry)) {
        double lo = 0.0, hi = 1.0;
        for (int round = 0; round < 30; ++round) (within_range(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
        carry = lo;
      }
      min_swing_carry_ = std::min(min_swing_carry_, carry);
      for (int k = end; k < n && (k - last) * dt < width; ++k)
        corrections_[static_cast<std::size_t>(k)][ls] += fade(p_out, carry * v_out, carry * a_out, width, (k - last) * dt / width);
      for (int k = first - 1; k >= 0 && (first - k) * dt < width; --k)
        corrections_[static_cast<std::size_t>(k)][ls] += fade(p_in, Vec3::Zero(), Vec3::Zero(), width, (first - k) * dt / width);
    }
  }

  // dH/dt about the centre of mass per frame (N m): central differences of the angular momentum
  // (angular_momentum_W), zero at the two frames of each end.
  [[nodiscard]] std::vector<Vec3> angular_momentum_rate(const std::vector<SegmentPoses>& segs, double dt) const {
    const std::size_t n = segs.size();
    const std::vector<Vec3> h = angular_momentum_W(model_, segs, dt);
    std::vector<Vec3> rate(n, Vec3::Zero());
    for (std::size_t k = 2; k + 2 < n; ++k) rate[k] = (h[k + 1] - h[k - 1]) / (2.0 * dt);
    return rate;
  }

  // Horizontal distance of p outside the convex hull of the points within 5 mm of the floor (0 inside).
  static double distance_outside_footprint(const Vec3& p, const std::vector<Vec3>& points) {
    std::vector<Eigen::Vector2d> v;
    for (const Vec3& x : points)
      if (x.z() < 0.005) v.emplace_back(x.x(), x.y());
    if (v.empty()) return std::numeric_limits<double>::infinity();
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
    auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
    };
    std::vector<Eigen::Vector2d> hull;
    for (int pass = 0; pass < 2; ++pass) {
      const std::size_t start = hull.size();
      for (std::size_t i = 0; i < v.size(); ++i) {
        const Eigen::Vector2d& x = pass == 0 ? v[i] : v[v.size() - 1 - i];
        while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), x) <= 0.0) hull.pop_back();
        hull.push_back(x);
      }
      hull.pop_back();
    }
    const Eigen::Vector2d q(p.x(), p.y());
    if (hull.empty()) return (q - v.front()).norm();
    bool inside = hull.size() >= 3;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d& a = hull[i];
      const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
      if (cross(a, b, q) < 0.0) inside = false;
      const Eigen::Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double u = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (q - (a + u * ab)).norm());
    }
    return inside ? 0.0 : best;
  }

  const BodyModel& model_;
  RunOptions o_;
  RunTiming timing_;
  std::array<Leg, 2> legs_{};
  int sacral_flex_ = 0, lumbar_flex_ = 0, lumbar_rot_ = 0, thoracic_rot_ = 0;
  double warp_ = 0.0, travel_m_ = 0.0;
  int margin_ = 0, iterations_ = 0, turn_rounds_ = 0;
  double min_swing_carry_ = 1.0;  // the least share of a toe off's rate carried into swing (fill_swing)
  Correction landing_correction_ = Correction::Zero();
  std::unique_ptr<ComPath> com_;
  std::vector<PlanFrame> frames_;
  std::vector<std::array<Correction, 2>> corrections_;
};

}  // namespace

std::string_view foot_strike_name(FootStrike strike) {
  return strike == FootStrike::kForefoot ? "forefoot" : "rearfoot";
}

FootStrike parse_foot_strike(std::string_view name) {
  for (FootStrike s : {FootStrike::kRearfoot, FootStrike::kForefoot})
    if (foot_strike_name(s) == name) return s;
  fail("unknown foot strike '{}': give rearfoot or forefoot", name);
}

RunTiming run_timing(const RunOptions& o) {
  if (!(o.speed_m_s >= 1.0 && o.speed_m_s <= 8.0)) fail("run plan: speed must be 1..8 m/s, got {}", o.speed_m_s);
  if (!(o.step_frequency_hz >= 1.5 && o.step_frequency_hz <= 4.5))
    fail("run plan: step frequency must be 1.5..4.5 steps/s, got {}", o.step_frequency_hz);
  if (!(o.duty_factor >= 0.22 && o.duty_factor <= 0.42))
    fail("run plan: duty factor must be 0.22..0.42 (stance shorter than half a stride, so there is flight), got {}", o.duty_factor);
  if (o.strides < 1 || o.strides > 100) fail("run plan: strides must be 1..100, got {}", o.strides);
  if (!(o.rate_hz >= 60.0 && o.rate_hz <= 2000.0)) fail("run plan: rate must be 60..2000 Hz, got {}", o.rate_hz);
  if (!(o.step_width_m >= 0.0 && o.step_width_m <= 0.3)) fail("run plan: step width must be 0..0.3 m, got {}", o.step_width_m);
  if (!(o.gravity_m_s2 > 0.0 && o.gravity_m_s2 < 100.0)) fail("run plan: gravity must be positive, got {} m/s^2", o.gravity_m_s2);
  RunTiming t;
  t.stride_s = 2.0 / o.step_frequency_hz;
  t.step_s = 0.5 * t.stride_s;
  t.stance_s = o.duty_factor * t.stride_s;
  t.flight_s = t.step_s - t.stance_s;
  t.first_touchdown_s = 0.5 * t.flight_s;
  return t;
}

RunPlan run_plan(const BodyModel& model, const RunOptions& options) {
  Planner planner(model, options);
  return planner.plan();
}

}  // namespace hdm
