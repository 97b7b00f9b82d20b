#include "hdm/dynamics/ground_forces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>

#include "hdm/core/error.h"
#include "hdm/sim/params.h"

#include <fmt/format.h>

namespace hdm {
namespace {

// Bottom points of a shape placed at (p, R): where it can touch a floor below it.
void sole_points(const ShapeSpec& shape, const Vec3& p, const Mat3& R, std::vector<Vec3>& out) {
  const Vec3 down(0.0, 0.0, -1.0);
  switch (shape.type) {
    case ShapeType::kSphere:
      out.push_back(p + shape.radius_m * down);
      break;
    case ShapeType::kCapsule: {
      const Vec3 half = 0.5 * shape.length_m * R.col(shape.axis);
      out.push_back(p + half + shape.radius_m * down);
      out.push_back(p - half + shape.radius_m * down);
      // The sole under its front half: the plantar surface of a forefoot reaches the front of the
      // capsule (segment +y, anterior), a toe-off pivot that the round bottom alone would not have.
      const Vec3 front = R * Vec3(0.0, shape.radius_m, -shape.radius_m);
      out.push_back(p + half + front);
      out.push_back(p - half + front);
      break;
    }
    case ShapeType::kBox: {
      std::array<Vec3, 8> corners;
      for (int i = 0; i < 8; ++i) {
        const Vec3 s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
        corners[static_cast<std::size_t>(i)] = p + R * s.cwiseProduct(shape.size_m);
      }
      std::sort(corners.begin(), corners.end(), [](const Vec3& a, const Vec3& b) { return a.z() < b.z(); });
      for (int i = 0; i < 4; ++i) out.push_back(corners[static_cast<std::size_t>(i)]);
      break;
    }
  }
}

// 1 at or below `full`, 0 at or above `zero`, linear between.
double ramp(double x, double full, double zero) {
  if (x <= full) return 1.0;
  if (x >= zero) return 0.0;
  return (zero - x) / (zero - full);
}

struct SolePoint {
  int foot = -1;
  int segment = -1;
  int index = 0;  // among its segment's sole points
  Vec3 p_W = Vec3::Zero();
  Vec3 v_W = Vec3::Zero();  // from this frame to the next, against the world
  double availability = 0.0;
};

// The sole points of every foot in each step (frame k to k + 1), with their velocities.
std::vector<std::vector<SolePoint>> sole_motion(const BodyModel& model, const std::vector<Pose>& poses, int steps, double rate_hz) {
  std::vector<std::vector<SolePoint>> out(static_cast<std::size_t>(steps));
  SegmentPoses now, next;
  std::vector<Vec3> here, there;
  for (int k = 0; k < steps; ++k) {
    forward_kinematics(model, poses[static_cast<std::size_t>(k)], now);
    forward_kinematics(model, poses[static_cast<std::size_t>(k + 1)], next);
    for (std::size_t g = 0; g < model.contact_groups().size(); ++g)
      for (int s : model.contact_groups()[g].segments) {
        const auto si = static_cast<std::size_t>(s);
        here.clear();
        there.clear();
        sole_points(model.segments()[si].shape, now.p_W[si], now.R_W[si], here);
        sole_points(model.segments()[si].shape, next.p_W[si], next.R_W[si], there);
        for (std::size_t i = 0; i < here.size() && i < there.size(); ++i)
          out[static_cast<std::size_t>(k)].push_back({static_cast<int>(g), s, static_cast<int>(i), here[i], (there[i] - here[i]) * rate_hz, 0.0});
      }
  }
  return out;
}

// Median horizontal velocity of the sole points within `height` of the floor.
Vec3 ground_velocity(const std::vector<std::vector<SolePoint>>& motion, double height) {
  std::vector<double> vx, vy;
  for (const auto& step : motion)
    for (const SolePoint& sp : step) {
      if (sp.p_W.z() > height) continue;
      vx.push_back(sp.v_W.x());
      vy.push_back(sp.v_W.y());
    }
  if (vx.empty()) return Vec3::Zero();
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  return Vec3(median(vx), median(vy), 0.0);
}

}  // namespace

Eigen::VectorXd nonnegative_least_squares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int max_iterations) {
  const Eigen::Index n = A.cols();
  if (A.rows() != b.size()) fail("nonnegative_least_squares: A has {} rows, b {}", A.rows(), b.size());
  if (max_iterations <= 0) max_iterations = static_cast<int>(3 * n + 10);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(static_cast<std::size_t>(n), 0);
  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::VectorXd Atb = A.transpose() * b;
  const double tol = 1e-12 * std::max(1.0, Atb.cwiseAbs().maxCoeff());
  // Least squares on the passive set: the normal equations restricted to it.
  auto solve_passive = [&](Eigen::VectorXd& z) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    const auto m = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd H(m, m);
    Eigen::VectorXd g(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      g[r] = Atb[idx[static_cast<std::size_t>(r)]];
      for (Eigen::Index c = 0; c < m; ++c) H(r, c) = AtA(idx[static_cast<std::size_t>(r)], idx[static_cast<std::size_t>(c)]);
    }
    const Eigen::VectorXd s = H.ldlt().solve(g);
    z.setZero(n);
    for (Eigen::Index r = 0; r < m; ++r) z[idx[static_cast<std::size_t>(r)]] = s[r];
  };
  Eigen::VectorXd z(n);
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::VectorXd w = Atb - AtA * x;  // minus the gradient
    Eigen::Index best = -1;
    double best_w = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w[j] > best_w) {
        best_w = w[j];
        best = j;
      }
    if (best < 0) break;  // Kuhn-Tucker conditions hold
    passive[static_cast<std::size_t>(best)] = 1;
    for (int inner = 0; inner <= n; ++inner) {
      solve_passive(z);
      double alpha = 1.0;
      bool feasible = true;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0.0) {
          feasible = false;
          alpha = std::min(alpha, x[j] / (x[j] - z[j]));
        }
      if (feasible) {
        x = z;
        break;
      }
      x += alpha * (z - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x[j] <= 1e-15) {
          passive[static_cast<std::size_t>(j)] = 0;
          x[j] = 0.0;
        }
    }
  }
  return x;
}

Vec3 estimate_ground_velocity(const BodyModel& model, const std::vector<Pose>& poses, double rate_hz, const GroundForceOptions& o) {
  if (!(rate_hz > 0.0)) fail("ground velocity: the frame rate must be positive, got {} Hz", rate_hz);
  const int steps = poses.empty() ? 0 : static_cast<int>(poses.size()) - 1;
  return ground_velocity(sole_motion(model, poses, steps, rate_hz), o.full_height_m);
}

GroundForceEstimate distribute_ground_forces(const BodyModel& model, const std::vector<Pose>& poses, double rate_hz, const IdResult& held,
                                             const GroundForceOptions& o) {
  const int steps = held.steps();
  if (static_cast<int>(poses.size()) < steps + 1) fail("ground forces: {} poses for {} steps", poses.size(), steps);
  if (!(rate_hz > 0.0)) fail("ground forces: the frame rate must be positive, got {} Hz", rate_hz);
  if (!(o.zero_height_m > o.full_height_m) || !(o.zero_speed_m_s > o.full_speed_m_s))
    fail("ground forces: zero_height_m / zero_speed_m_s must exceed full_height_m / full_speed_m_s");
  const double dt = 1.0 / rate_hz;
  const int feet = static_cast<int>(model.contact_groups().size());
  const int root = model.root_segment();
  const std::vector<std::vector<SolePoint>> motion = sole_motion(model, poses, steps, rate_hz);
  const Vec3 ground_v = o.ground_velocity_W ? *o.ground_velocity_W : ground_velocity(motion, o.full_height_m);
  GroundForceEstimate out;
  out.ground_velocity_W = ground_v;
  out.feet.resize(static_cast<std::size_t>(feet));
  for (ForcePlate& f : out.feet) {
    f.type = 0;
    f.rate_hz = rate_hz;
    f.force_W.assign(static_cast<std::size_t>(steps), Vec3::Zero());
    f.moment_W.assign(static_cast<std::size_t>(steps), Vec3::Zero());
    f.cop_W.assign(static_cast<std::size_t>(steps), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    f.free_moment_nm.assign(static_cast<std::size_t>(steps), 0.0);
  }
  out.unmatched.setZero(steps, 6);

  // Pyramid edges: up plus mu/sqrt(2) along +-x and +-y (inscribed in the cone).
  const double mu = o.friction / std::sqrt(2.0);
  const std::array<Vec3, 4> edges{Vec3(mu, 0, 1), Vec3(-mu, 0, 1), Vec3(0, mu, 1), Vec3(0, -mu, 1)};
  const double wt = 1.0 / o.moment_arm_m;
  SegmentPoses now;
  std::vector<SolePoint> pts;
  double fz_sum = 0.0;
  std::map<std::pair<int, int>, std::array<double, 4>> prev;
  // A point's force may change by about load_change_n_per_s per second before that costs as much as a
  // newton of unmatched wrench: in double support the split is the one free choice, and a newly landed
  // foot takes over its share over the following steps instead of at once.
  const double change_w = o.load_change_n_per_s > 0.0 ? 1.0 / (o.load_change_n_per_s * dt) : 0.0;
  for (int k = 0; k < steps; ++k) {
    forward_kinematics(model, poses[static_cast<std::size_t>(k)], now);
    pts.clear();
    for (SolePoint sp : motion[static_cast<std::size_t>(k)]) {
      const Vec3 v = sp.v_W - ground_v;
      sp.availability =
          ramp(sp.p_W.z(), o.full_height_m, o.zero_height_m) * ramp(std::hypot(v.x(), v.y()), o.full_speed_m_s, o.zero_speed_m_s);
      if (sp.availability <= 0.0) continue;
      sp.p_W.z() = std::max(0.0, sp.p_W.z());
      pts.push_back(sp);
    }
    // The wrench the residual carried, about the pelvis: what the feet should carry instead.
    const Vec3 ref = now.p_W[static_cast<std::size_t>(root)];
    Eigen::Matrix<double, 6, 1> need;
    need << held.residual_force_W.row(k).transpose(), held.residual_torque_W.row(k).transpose();
    const auto np = static_cast<Eigen::Index>(pts.size());
    Eigen::VectorXd beta = Eigen::VectorXd::Zero(4 * np);
    if (np > 0) {
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 + 8 * np, 4 * np);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(6 + 8 * np);
      b.head<3>() = need.head<3>();
      b.segment<3>(3) = wt * need.tail<3>();
      for (Eigen::Index i = 0; i < np; ++i) {
        const SolePoint& sp = pts[static_cast<std::size_t>(i)];
        for (int e = 0; e < 4; ++e) {
          const Eigen::Index c = 4 * i + e;
          A.block<3, 1>(0, c) = edges[static_cast<std::size_t>(e)];
          A.block<3, 1>(3, c) = wt * (sp.p_W - ref).cross(edges[static_cast<std::size_t>(e)]);
          A(6 + c, c) = std::sqrt(o.spread / sp.availability);
          A(6 + 4 * np + c, c) = k > 0 ? change_w : 0.0;  // no history before the first step
          const auto it = prev.find({sp.segment, sp.index});
          if (it != prev.end()) b[6 + 4 * np + c] = change_w * it->second[static_cast<std::size_t>(e)];
        }
      }
      beta = nonnegative_least_squares(A, b);
    }
    prev.clear();
    for (Eigen::Index i = 0; i < np; ++i)
      prev[{pts[static_cast<std::size_t>(i)].segment, pts[static_cast<std::size_t>(i)].index}] = {beta[4 * i], beta[4 * i + 1], beta[4 * i + 2], beta[4 * i + 3]};
    // Per foot: force, centre of pressure on the floor and free moment of its points' forces.
    Eigen::Matrix<double, 6, 1> carried = Eigen::Matrix<double, 6, 1>::Zero();
    for (int g = 0; g < feet; ++g) {
      std::vector<Vec3> p, f;
      for (Eigen::Index i = 0; i < np; ++i) {
        const SolePoint& sp = pts[static_cast<std::size_t>(i)];
        if (sp.foot != g) continue;
        Vec3 fi = Vec3::Zero();
        for (int e = 0; e < 4; ++e) fi += beta[4 * i + e] * edges[static_cast<std::size_t>(e)];
        p.push_back(sp.p_W);
        f.push_back(fi);
        carried.head<3>() += fi;
        carried.tail<3>() += (sp.p_W - ref).cross(fi);
      }
      ForcePlate& plate = out.feet[static_cast<std::size_t>(g)];
      Vec3 cop;
      double tz = 0.0;
      if (centre_of_pressure(p, f, 0.0, cop, tz)) {
        Vec3 total = Vec3::Zero();
        for (const Vec3& fi : f) total += fi;
        plate.force_W[static_cast<std::size_t>(k)] = total;
        plate.cop_W[static_cast<std::size_t>(k)] = cop;
        plate.free_moment_nm[static_cast<std::size_t>(k)] = tz;
        fz_sum += total.z();
      }
    }
    out.unmatched.row(k) = (need - carried).transpose();
  }
  if (steps > 0) {
    out.unmatched_force_rms_n = std::sqrt(out.unmatched.leftCols(3).rowwise().squaredNorm().mean());
    out.unmatched_torque_rms_nm = std::sqrt(out.unmatched.rightCols(3).rowwise().squaredNorm().mean());
    if (held.weight_n > 0.0) out.mean_vertical_over_weight = fz_sum / steps / held.weight_n;
  }
  return out;
}

}  // namespace hdm

namespace hdm {

IdResult distributed_inverse_dynamics(const BodyModel& model, const Params& params, const std::vector<Pose>& poses, double rate_hz,
                                      const IdOptions& options, const std::function<void(int, int)>& progress) {
  // 1. The pelvis held on its path, no ground: the residual carries the whole external wrench.
  IdOptions held = options;
  held.distributed = false;
  held.measured_forces = true;
  held.force_plates.clear();
  held.step_check_every = 0;
  auto half = [&](int pass) -> std::function<void(int, int)> {
    if (!progress) return {};
    return [&progress, pass](int done, int total) { progress(pass * total + done, 2 * total); };
  };
  const IdResult h = inverse_dynamics(model, params, poses, rate_hz, held, half(0));
  // 2. That wrench shared out over the sole points.
  const GroundForceEstimate est = distribute_ground_forces(model, poses, rate_hz, h, options.ground);
  // 3. The motion again with the feet's loads applied; the residual keeps what they could not carry.
  IdOptions applied = options;
  applied.distributed = false;
  applied.measured_forces = true;
  applied.force_plates = est.feet;
  applied.plate_min_force_n = kVirtualPlateMinForceN;
  IdResult r = inverse_dynamics(model, params, poses, rate_hz, applied, half(1));
  r.distributed_ground = est.feet;
  r.ground_velocity_W = est.ground_velocity_W;
  // Saturation against the contact-mode residual's limits.
  int saturated = 0;
  for (int k = 0; k < r.steps(); ++k) {
    bool any = false;
    for (int i = 0; i < 6; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const double v = std::abs(r.residual(k, i));
      const double lim = params.residual.limit[ii];
      const bool over = params.residual.enabled[ii] && lim > 0.0 && std::isfinite(lim) && v > lim;
      r.residual_saturated(k, i) = over;
      any = any || over;
    }
    if (any) ++saturated;
  }
  r.residual_saturated_fraction = r.steps() ? static_cast<double>(saturated) / r.steps() : 0.0;
  r.seconds += h.seconds;
  r.fps = r.seconds > 0.0 ? r.steps() / r.seconds : 0.0;
  r.diagnostics.info("distributed_contacts",
                     fmt::format("distributed contact model: the feet carry the whole-body wrench but {:.1f} N and {:.1f} N m RMS "
                                 "(left to the residual); ground velocity ({:.2f}, {:.2f}) m/s{}",
                                 est.unmatched_force_rms_n, est.unmatched_torque_rms_nm, est.ground_velocity_W.x(), est.ground_velocity_W.y(),
                                 est.ground_velocity_W.norm() > 0.2 ? " (a treadmill belt)" : ""));
  return r;
}

}  // namespace hdm
