#include "hdm/dynamics/floor_alignment.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "hdm/core/error.h"
#include "hdm/io/filters.h"
#include "hdm/model/contact_geometry.h"

namespace hdm {

FloorAlignment align_to_floor(const BodyModel& model, PoseTrack& track) {
  std::vector<Pose>& poses = track.poses;
  FloorAlignment out;
  if (poses.empty() || model.contact_groups().empty()) return out;
  std::vector<Vec3> pts;
  pts.reserve(poses.size());
  SegmentPoses sp;
  for (const Pose& p : poses) {
    forward_kinematics(model, p, sp);
    Vec3 best = Vec3::Constant(std::numeric_limits<double>::infinity());
    for (int g = 0; g < static_cast<int>(model.contact_groups().size()); ++g) {
      const LowestPoint lp = lowest_contact_point(model, sp, g);
      if (lp.point_W.z() < best.z()) best = lp.point_W;
    }
    if (best.allFinite()) pts.push_back(best);
  }
  if (pts.size() < 3) return out;
  std::vector<char> use(pts.size(), 1);
  // z = a + b u + c v over the principal axes (u, v) of the points' horizontal spread about their
  // mean: a direction the standing points do not spread along (a subject standing still stands on the
  // same few points, millimetres of fitting scatter apart) fixes no slope, and gets none.
  constexpr double kMinSpread = 0.03;  // m, standard deviation along an axis
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Vec3& p : pts) mean += p.head<2>();
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec3& p : pts) cov += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
  cov /= static_cast<double>(pts.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(cov);
  const Eigen::Matrix2d U = axes.eigenvectors();  // columns: the principal axes
  std::vector<int> tilted;                        // the axes that fix a slope
  for (int k = 0; k < 2; ++k)
    if (std::sqrt(std::max(0.0, axes.eigenvalues()[k])) >= kMinSpread) tilted.push_back(k);
  Eigen::Vector3d abc = Eigen::Vector3d::Zero();  // z = a + b u + c v
  for (int iter = 0; iter < 4; ++iter) {
    const auto cols = static_cast<Eigen::Index>(1 + tilted.size());
    Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), cols);
    Eigen::VectorXd z(static_cast<Eigen::Index>(pts.size()));
    int n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector2d uv = U.transpose() * (pts[i].head<2>() - mean);
      A(n, 0) = 1.0;
      for (std::size_t t = 0; t < tilted.size(); ++t) A(n, static_cast<Eigen::Index>(1 + t)) = uv[tilted[t]];
      z[n] = pts[i].z();
      ++n;
    }
    if (n < cols) break;
    const Eigen::VectorXd x = A.topRows(n).colPivHouseholderQr().solve(z.head(n));
    abc = Eigen::Vector3d::Zero();
    abc[0] = x[0];
    for (std::size_t t = 0; t < tilted.size(); ++t) abc[1 + tilted[t]] = x[static_cast<Eigen::Index>(1 + t)];
    double ss = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d uv = U.transpose() * (pts[i].head<2>() - mean);
      const double e = pts[i].z() - (abc[0] + abc[1] * uv[0] + abc[2] * uv[1]);
      use[i] = e < 0.01;  // more than 1 cm above the plane: both feet up (a flight phase or a hop)
      if (use[i]) ss += e * e;
    }
    out.stance_samples = static_cast<int>(std::count(use.begin(), use.end(), 1));
    out.rms_m = std::sqrt(ss / std::max(1, out.stance_samples));
  }
  // Back to world x, y: the slopes (dz/dx, dz/dy) and the height at the origin.
  const Eigen::Vector2d slope = U * Eigen::Vector2d(abc[1], abc[2]);
  const double height0 = abc[0] - slope.dot(mean);
  out.normal_W = Vec3(-slope[0], -slope[1], 1.0).normalized();
  out.tilt_rad = std::acos(std::clamp(out.normal_W.z(), -1.0, 1.0));
  if (out.tilt_rad > 5.0 * M_PI / 180.0)
    fail("the feet's lowest points lie on a plane tilted {:.1f} deg from horizontal; that is not a floor (is the up axis right? try --up)",
         out.tilt_rad * 180.0 / M_PI);
  Vec3 c = Vec3::Zero();
  for (const Pose& p : poses) c += p.root_position_W;
  c /= static_cast<double>(poses.size());
  const Vec3 on_plane(c.x(), c.y(), height0 + slope[0] * c.x() + slope[1] * c.y());
  out.height_m = on_plane.z();
  const Quat R = Quat::FromTwoVectors(out.normal_W, Vec3::UnitZ());
  for (Pose& p : poses) {
    p.root_position_W = R * (p.root_position_W - on_plane) + Vec3(on_plane.x(), on_plane.y(), 0.0);
    p.root_orientation_W = (R * p.root_orientation_W).normalized();
  }
  return out;
}

std::vector<Flight> hold_flights(std::vector<double>& correction, const std::vector<double>& com_z, double rate_hz) {
  std::vector<Flight> flights;
  const std::size_t n = correction.size();
  std::size_t k = 0;
  while (k < n) {
    if (correction[k] > -kAirborneHeightM) {
      ++k;
      continue;
    }
    std::size_t last = k;  // [k, last] is one stretch with the lower foot up
    while (last + 1 < n && correction[last + 1] <= -kAirborneHeightM) ++last;
    const std::size_t first = k;
    k = last + 1;
    // A fall is told from 3 frames at least; a stretch with no standing frame at either end is all
    // the trial, a body that never stands.
    if (last - first + 1 < 3 || (first == 0 && last + 1 >= n)) continue;
    const ParabolaFit fit = fit_parabola(com_z.data() + first, 1, last - first + 1);
    const double accel = 2.0 * fit.curvature * rate_hz * rate_hz, rms = fit.rms;
    if (std::abs(accel + kGravityM_s2) > kFlightFallToleranceM_s2 || rms > kFlightPathToleranceM) continue;
    // Linear between the standing frames each side; held at the one standing frame at a trial's end.
    const double c0 = first > 0 ? correction[first - 1] : correction[last + 1];
    const double c1 = last + 1 < n ? correction[last + 1] : c0;
    const double span = static_cast<double>(last + 2 - first);
    for (std::size_t j = first; j <= last; ++j) {
      const double u = static_cast<double>(j + 1 - first) / span;
      correction[j] = (1.0 - u) * c0 + u * c1;
    }
    flights.push_back({static_cast<int>(first), static_cast<int>(last), accel});
  }
  return flights;
}

FloorSnap snap_to_floor(const BodyModel& model, PoseTrack& track, double cutoff_hz) {
  std::vector<Pose>& poses = track.poses;
  const double rate_hz = track.rate_hz;
  FloorSnap out;
  if (poses.size() < 2 || model.contact_groups().empty()) return out;
  std::vector<double> d(poses.size()), com_z(poses.size());
  SegmentPoses sp;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    forward_kinematics(model, poses[k], sp);
    double low = std::numeric_limits<double>::infinity();
    for (int g = 0; g < static_cast<int>(model.contact_groups().size()); ++g)
      low = std::min(low, lowest_contact_point(model, sp, g).point_W.z());
    d[k] = std::isfinite(low) ? -low : 0.0;
    com_z[k] = center_of_mass_W(model, sp).z();
  }
  out.flights = hold_flights(d, com_z, rate_hz);
  if (cutoff_hz > 0.0 && cutoff_hz < 0.4 * rate_hz) lowpass_zero_lag(d, rate_hz, cutoff_hz);
  double ss = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    poses[k].root_position_W.z() += d[k];
    ss += d[k] * d[k];
  }
  out.rms_m = std::sqrt(ss / static_cast<double>(poses.size()));
  return out;
}

namespace {

// The lowest point (world) of one segment's contact shape.
Vec3 lowest_point_of(const BodyModel& model, const SegmentPoses& sp, int s) {
  const auto i = static_cast<std::size_t>(s);
  return sp.p_W[i] + sp.R_W[i] * lowest_point_S(model.segments()[i].shape, sp.R_W[i]);
}

}  // namespace

std::vector<FootFlattening> flatten_feet(const BodyModel& model, PoseTrack& track) {
  std::vector<Pose>& poses = track.poses;
  const double rate_hz = track.rate_hz;
  std::vector<FootFlattening> out;
  const auto& groups = model.contact_groups();
  if (groups.empty() || poses.size() < 3) return out;
  SegmentPoses sp, sp_next;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const ContactGroup& grp = groups[g];
    FootFlattening f;
    f.foot = grp.name;
    const int first = grp.segments.front(), last = grp.segments.back();
    const Joint* ankle = nullptr;
    for (const Joint& jt : model.joints())
      if (jt.child == first) ankle = &jt;
    if (grp.segments.size() < 2 || !ankle) {
      out.push_back(f);
      continue;
    }
    // Stance: the foot's lowest point within 1 cm of the floor and nearly still (under 0.3 m/s).
    std::vector<std::size_t> stance;
    for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
      forward_kinematics(model, poses[k], sp);
      forward_kinematics(model, poses[k + 1], sp_next);
      const Vec3 a = lowest_contact_point(model, sp, static_cast<int>(g)).point_W;
      // Nearly still: the foot's first segment moves slower than 0.3 m/s.
      const double moved = (sp_next.p_W[static_cast<std::size_t>(first)] - sp.p_W[static_cast<std::size_t>(first)]).norm();
      if (a.z() < 0.01 && moved * rate_hz < 0.3) stance.push_back(k);
    }
    f.stance_frames = static_cast<int>(stance.size());
    if (stance.size() < 5) {
      out.push_back(f);
      continue;
    }
    // Tilt of the sole in the foot's sagittal direction (first to last segment's lowest points) and,
    // when the last segment is a capsule across the foot, across it (its two ends' lowest points).
    auto tilts = [&](const Pose& p, double& pitch, double& roll) {
      forward_kinematics(model, p, sp);
      const Vec3 a = lowest_point_of(model, sp, first), b = lowest_point_of(model, sp, last);
      pitch = std::atan2(b.z() - a.z(), std::hypot(b.x() - a.x(), b.y() - a.y()));
      roll = 0.0;
      const Segment& seg = model.segments()[static_cast<std::size_t>(last)];
      if (seg.shape.type == ShapeType::kCapsule) {
        const Vec3 c = sp.p_W[static_cast<std::size_t>(last)];
        const Vec3 h = sp.R_W[static_cast<std::size_t>(last)].col(seg.shape.axis) * (seg.shape.length_m / 2);
        const Vec3 e1 = c + h, e2 = c - h;
        roll = std::atan2(e1.z() - e2.z(), std::hypot(e1.x() - e2.x(), e1.y() - e2.y()));
      }
    };
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    auto measure = [&](const Eigen::Vector2d& off, Eigen::Vector2d& m) {
      std::vector<double> ps, rs;
      for (std::size_t k : stance) {
        Pose p = poses[k];
        p.q[ankle->first_dof] += off[0];
        if (ankle->dof_count > 1) p.q[ankle->first_dof + 1] += off[1];
        double pitch = 0, roll = 0;
        tilts(p, pitch, roll);
        ps.push_back(pitch);
        rs.push_back(roll);
      }
      m = Eigen::Vector2d(median(ps), ankle->dof_count > 1 ? median(rs) : 0.0);
    };
    Eigen::Vector2d off = Eigen::Vector2d::Zero(), m;
    measure(off, m);
    f.tilt_before_rad = m[0];
    f.roll_before_rad = m[1];
    // Newton steps with a finite-difference Jacobian of the two median tilts.
    for (int it = 0; it < 6 && m.cwiseAbs().maxCoeff() > 1e-4; ++it) {
      Eigen::Matrix2d Jm = Eigen::Matrix2d::Identity();
      for (int c = 0; c < (ankle->dof_count > 1 ? 2 : 1); ++c) {
        Eigen::Vector2d o2 = off, m2;
        o2[c] += 0.01;
        measure(o2, m2);
        Jm.col(c) = (m2 - m) / 0.01;
      }
      if (ankle->dof_count < 2) Jm(1, 1) = 1.0;
      if (std::abs(Jm.determinant()) < 1e-6) break;
      off = (off - Jm.inverse() * m).cwiseMax(-0.6).cwiseMin(0.6);
      measure(off, m);
    }
    f.offset_rad = off[0];
    f.roll_offset_rad = off[1];
    f.tilt_after_rad = m[0];
    f.roll_after_rad = m[1];
    for (Pose& p : poses) {
      p.q[ankle->first_dof] += off[0];
      if (ankle->dof_count > 1) p.q[ankle->first_dof + 1] += off[1];
    }
    out.push_back(f);
  }
  return out;
}

ContactPreparation prepare_for_contact(const BodyModel& model, PoseTrack& track, bool flatten) {
  ContactPreparation out;
  out.floor = align_to_floor(model, track);
  if (flatten) {
    out.feet = flatten_feet(model, track);
    align_to_floor(model, track);
  }
  FloorSnap snap = snap_to_floor(model, track);
  out.snap_rms_m = snap.rms_m;
  out.flights = std::move(snap.flights);
  return out;
}

}  // namespace hdm
