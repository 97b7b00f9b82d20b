#include "hdm/dynamics/pose_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/io/filters.h"
#include "hdm/io/sto.h"

namespace hdm {

std::vector<Pose> lowpass_poses(const std::vector<Pose>& poses, double rate_hz, double cutoff_hz) {
  if (!(cutoff_hz > 0.0) || poses.size() < 2) return poses;
  const std::size_t n = poses.size();
  const Eigen::Index D = poses.front().q.size();
  std::vector<Pose> out = poses;
  std::vector<double> x(n);
  auto run = [&](auto get, auto set) {
    for (std::size_t k = 0; k < n; ++k) x[k] = get(poses[k]);
    lowpass_zero_lag(x, rate_hz, cutoff_hz);
    for (std::size_t k = 0; k < n; ++k) set(out[k], x[k]);
  };
  for (Eigen::Index i = 0; i < D; ++i) run([i](const Pose& p) { return p.q[i]; }, [i](Pose& p, double v) { p.q[i] = v; });
  for (int c = 0; c < 3; ++c)
    run([c](const Pose& p) { return p.root_position_W[c]; }, [c](Pose& p, double v) { p.root_position_W[c] = v; });
  // Quaternions on one hemisphere, so that q and -q (the same rotation) do not fight in the filter.
  std::vector<Eigen::Vector4d> qs(n);
  for (std::size_t k = 0; k < n; ++k) {
    qs[k] = poses[k].root_orientation_W.coeffs();
    if (k > 0 && qs[k].dot(qs[k - 1]) < 0.0) qs[k] = -qs[k];
  }
  for (int c = 0; c < 4; ++c) {
    for (std::size_t k = 0; k < n; ++k) x[k] = qs[k][c];
    lowpass_zero_lag(x, rate_hz, cutoff_hz);
    for (std::size_t k = 0; k < n; ++k) qs[k][c] = x[k];
  }
  for (std::size_t k = 0; k < n; ++k) {
    Quat q;
    q.coeffs() = qs[k];
    out[k].root_orientation_W = q.normalized();
  }
  return out;
}

std::vector<ForcePlate> plates_at_frames(const std::vector<ForcePlate>& plates, double plate_start_s, double rate_hz, int frames,
                                         double first_frame_s) {
  if (!(rate_hz > 0.0)) fail("force plates: the angle rate must be positive, got {} Hz", rate_hz);
  if (plates.empty()) return {};
  const double plate_rate = plates.front().rate_hz;
  if (!(plate_rate > 0.0)) fail("force plates: their rate is {} Hz; it must be positive", plate_rate);
  // Resample to the angle rate over the plates' whole recording, then shift to the angle frames.
  const int samples = plates.front().samples();
  const int at_rate = static_cast<int>(std::floor((samples - 1) / plate_rate * rate_hz)) + 1;
  const std::vector<ForcePlate> resampled = force_plates_at_rate(plates, rate_hz, at_rate);
  const int shift = static_cast<int>(std::lround((first_frame_s - plate_start_s) * rate_hz));
  std::vector<ForcePlate> out;
  for (const ForcePlate& p : resampled) {
    ForcePlate q = p;
    q.force_W.assign(static_cast<std::size_t>(frames), Vec3::Zero());
    q.moment_W.assign(static_cast<std::size_t>(frames), Vec3::Zero());
    q.cop_W.assign(static_cast<std::size_t>(frames), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    q.free_moment_nm.assign(static_cast<std::size_t>(frames), 0.0);
    for (int j = 0; j < frames; ++j) {
      const int s = j + shift;
      if (s < 0 || s >= p.samples()) continue;
      const auto js = static_cast<std::size_t>(j), ss = static_cast<std::size_t>(s);
      q.force_W[js] = p.force_W[ss];
      q.moment_W[js] = p.moment_W[ss];
      q.cop_W[js] = p.cop_W[ss];
      q.free_moment_nm[js] = ss < p.free_moment_nm.size() ? p.free_moment_nm[ss] : 0.0;
    }
    q.rate_hz = rate_hz;
    out.push_back(std::move(q));
  }
  return out;
}

std::vector<ForcePlate> grf_file_at_frames(const std::string& path, const ReadOptions& options, double rate_hz, int frames,
                                           double first_frame_s) {
  const TimeSeriesTable table = read_sto(path);
  const Trial grf = grf_trial_from_table(table, path, options);
  return plates_at_frames(grf.force_plates, table.time_s.empty() ? 0.0 : table.time_s.front(), rate_hz, frames, first_frame_s);
}

}  // namespace hdm

#include <Eigen/Dense>

#include "hdm/synth/ground_placement.h"

namespace hdm {

FloorAlignment align_to_floor(const BodyModel& model, std::vector<Pose>& poses) {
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
  Eigen::Vector3d abc = Eigen::Vector3d::Zero();  // z = a + b x + c y
  for (int iter = 0; iter < 4; ++iter) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), 3);
    Eigen::VectorXd z(static_cast<Eigen::Index>(pts.size()));
    int n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      A.row(n) << 1.0, pts[i].x(), pts[i].y();
      z[n] = pts[i].z();
      ++n;
    }
    if (n < 3) break;
    abc = A.topRows(n).colPivHouseholderQr().solve(z.head(n));
    double ss = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double e = pts[i].z() - (abc[0] + abc[1] * pts[i].x() + abc[2] * pts[i].y());
      use[i] = e < 0.01;  // more than 1 cm above the plane: both feet up (a flight phase or a hop)
      if (use[i]) ss += e * e;
    }
    out.stance_samples = static_cast<int>(std::count(use.begin(), use.end(), 1));
    out.rms_m = std::sqrt(ss / std::max(1, out.stance_samples));
  }
  out.normal_W = Vec3(-abc[1], -abc[2], 1.0).normalized();
  out.tilt_rad = std::acos(std::clamp(out.normal_W.z(), -1.0, 1.0));
  if (out.tilt_rad > 5.0 * M_PI / 180.0)
    fail("the feet's lowest points lie on a plane tilted {:.1f} deg from horizontal; that is not a floor (is the up axis right? try --up)",
         out.tilt_rad * 180.0 / M_PI);
  Vec3 c = Vec3::Zero();
  for (const Pose& p : poses) c += p.root_position_W;
  c /= static_cast<double>(poses.size());
  const Vec3 on_plane(c.x(), c.y(), abc[0] + abc[1] * c.x() + abc[2] * c.y());
  out.height_m = on_plane.z();
  const Quat R = Quat::FromTwoVectors(out.normal_W, Vec3::UnitZ());
  for (Pose& p : poses) {
    p.root_position_W = R * (p.root_position_W - on_plane) + Vec3(on_plane.x(), on_plane.y(), 0.0);
    p.root_orientation_W = (R * p.root_orientation_W).normalized();
  }
  return out;
}

}  // namespace hdm

namespace hdm {

double snap_to_floor(const BodyModel& model, std::vector<Pose>& poses, double rate_hz, double cutoff_hz) {
  if (poses.size() < 2 || model.contact_groups().empty()) return 0.0;
  std::vector<double> d(poses.size());
  SegmentPoses sp;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    forward_kinematics(model, poses[k], sp);
    double low = std::numeric_limits<double>::infinity();
    for (int g = 0; g < static_cast<int>(model.contact_groups().size()); ++g)
      low = std::min(low, lowest_contact_point(model, sp, g).point_W.z());
    d[k] = std::isfinite(low) ? -low : 0.0;
  }
  if (cutoff_hz > 0.0 && cutoff_hz < 0.4 * rate_hz) lowpass_zero_lag(d, rate_hz, cutoff_hz);
  double ss = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    poses[k].root_position_W.z() += d[k];
    ss += d[k] * d[k];
  }
  return std::sqrt(ss / static_cast<double>(poses.size()));
}

}  // namespace hdm

namespace hdm {

namespace {

// The lowest point (world) of one segment's contact shape.
Vec3 lowest_point_of(const BodyModel& model, const SegmentPoses& sp, int s) {
  const auto i = static_cast<std::size_t>(s);
  return sp.p_W[i] + sp.R_W[i] * lowest_point_S(model.segments()[i].shape, sp.R_W[i]);
}

}  // namespace

std::vector<FootFlattening> flatten_feet(const BodyModel& model, std::vector<Pose>& poses, double rate_hz) {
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

}  // namespace hdm

namespace hdm {

ContactPreparation prepare_for_contact(const BodyModel& model, std::vector<Pose>& poses, double rate_hz, bool flatten) {
  ContactPreparation out;
  out.floor = align_to_floor(model, poses);
  if (flatten) {
    out.feet = flatten_feet(model, poses, rate_hz);
    align_to_floor(model, poses);
  }
  out.snap_rms_m = snap_to_floor(model, poses, rate_hz);
  return out;
}

}  // namespace hdm
