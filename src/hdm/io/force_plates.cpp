#include "hdm/io/force_plates.h"

#include <fmt/format.h>

#include <cassert>
#include <algorithm>
#include <cmath>
#include <limits>

namespace hdm {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Mat3 plate_axes_from_corners(const std::array<Vec3, 4>& c) {
  Vec3 x = c[0] - c[1];
  Vec3 y = c[0] - c[3];
  Vec3 z = x.cross(y);
  y = z.cross(x);
  Mat3 R;
  R.col(0) = x.normalized();
  R.col(1) = y.normalized();
  R.col(2) = z.normalized();
  return R;
}

void set_plate_geometry(ForcePlate& plate) {
  plate.R_WP = plate_axes_from_corners(plate.corners_W);
  plate.centre_W = (plate.corners_W[0] + plate.corners_W[1] + plate.corners_W[2] + plate.corners_W[3]) / 4.0;
}

std::optional<std::string> plate_corners_problem(const std::array<Vec3, 4>& c) {
  for (std::size_t i = 0; i < 4; ++i)
    if (!c[i].allFinite()) return fmt::format("corner {} is not a finite point", i + 1);
  const Vec3 centre = (c[0] + c[1] + c[2] + c[3]) / 4.0;
  if (!(centre.norm() <= kMaxPlateDistanceM))
    return fmt::format("the centre ({:.3g}, {:.3g}, {:.3g}) m is more than {:g} m from the origin", centre.x(), centre.y(), centre.z(),
                       kMaxPlateDistanceM);
  for (std::size_t i = 0; i < 4; ++i) {
    const double edge = (c[(i + 1) % 4] - c[i]).norm();
    if (!(edge >= kMinPlateEdgeM && edge <= kMaxPlateEdgeM))
      return fmt::format("the edge from corner {} to corner {} is {:.3g} m long (a plate's edges are {:g} to {:g} m)", i + 1,
                         (i + 1) % 4 + 1, edge, kMinPlateEdgeM, kMaxPlateEdgeM);
  }
  const Vec3 d13 = c[2] - c[0], d24 = c[3] - c[1];
  const Vec3 n = d13.cross(d24);
  if (!(0.5 * n.norm() >= kMinPlateEdgeM * kMinPlateEdgeM)) return std::string("they do not span a plane (the plate has no area)");
  // The plane through the centre with the diagonals' normal; each corner's distance from it.
  const Vec3 u = n.normalized();
  const double diagonal = std::max(d13.norm(), d24.norm());
  for (std::size_t i = 0; i < 4; ++i) {
    const double off = std::abs((c[i] - centre).dot(u));
    if (off > kMaxPlateWarp * diagonal)
      return fmt::format("corner {} lies {:.3g} m off the plate's plane (more than {:g}% of its {:.3g} m diagonal): they are not a flat plate", i + 1,
                         off, 100 * kMaxPlateWarp, diagonal);
  }
  return std::nullopt;
}

Vec3 sensor_to_surface_P(const Vec3& origin_P, int type) {
  Vec3 r = origin_P;
  if (type == 1 || type == 3) r.head<2>().setZero();
  if (r.z() > 0) r = -r;
  return r;
}

void wrench_from_channels(int type, const double* ch, const Vec3& origin_P, const Eigen::MatrixXd& cal, Vec3& F, Vec3& M) {
  switch (type) {
    case 1: {
      // Fx Fy Fz, COPx COPy (plate frame, from the surface centre), Tz.
      F = Vec3(ch[0], ch[1], ch[2]);
      const Vec3 cop(ch[3], ch[4], 0.0);
      const Vec3 M_C = cop.cross(F) + Vec3(0.0, 0.0, ch[5]);
      M = M_C - F.cross(sensor_to_surface_P(origin_P, type));
      return;
    }
    case 3: {
      // Kistler: fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4 with sensor offsets a = ORIGIN x, b = ORIGIN y.
      const double a = origin_P.x(), b = origin_P.y();
      F = Vec3(ch[0] + ch[1], ch[2] + ch[3], ch[4] + ch[5] + ch[6] + ch[7]);
      M = Vec3(b * (ch[4] + ch[5] - ch[6] - ch[7]), a * (ch[5] + ch[6] - ch[4] - ch[7]), b * (ch[1] - ch[0]) + a * (ch[2] - ch[3]));
      return;
    }
    case 4: {
      Eigen::Matrix<double, 6, 1> v;
      for (int i = 0; i < 6; ++i) v[i] = ch[i];
      assert(cal.rows() == 6 && cal.cols() == 6);
      const Eigen::Matrix<double, 6, 1> w = cal * v;
      F = w.head<3>();
      M = w.tail<3>();
      return;
    }
    default:
      F = Vec3(ch[0], ch[1], ch[2]);
      M = Vec3(ch[3], ch[4], ch[5]);
      return;
  }
}

bool centre_of_pressure(const Vec3& force_W, const Vec3& moment_W, const Vec3& surface_W, const Vec3& normal_W, Vec3& cop_W,
                        double& free_moment_nm) {
  // Moment about a point q on the plane: M_q = M - (q - s) × F. With q - s = d (d · n = 0), requiring
  // M_q parallel to n gives d = n × M / (F · n) for the in-plane solution; the free moment is M_q · n.
  const Vec3 n = normal_W.normalized();
  const double fn = force_W.dot(n);
  if (fn == 0.0 || !std::isfinite(fn)) {
    cop_W = Vec3::Constant(kNaN);
    free_moment_nm = kNaN;
    return false;
  }
  const Vec3 d = n.cross(moment_W) / fn;
  cop_W = surface_W + d;
  free_moment_nm = (moment_W - d.cross(force_W)).dot(n);
  return true;
}

void set_plate_wrench(ForcePlate& plate, const std::vector<Vec3>& F_P, const std::vector<Vec3>& M_S_P) {
  assert(F_P.size() == M_S_P.size());
  const std::size_t n = F_P.size();
  plate.force_W.resize(n);
  plate.moment_W.resize(n);
  plate.cop_W.resize(n);
  plate.free_moment_nm.resize(n);
  const Vec3 r = sensor_to_surface_P(plate.origin_P, plate.type);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& F = F_P[i];
    const Vec3 M_C = M_S_P[i] + F.cross(r);  // moment about the surface centre, plate frame
    plate.force_W[i] = plate.R_WP * F;
    plate.moment_W[i] = plate.R_WP * M_C;
    if (F.z() == 0.0 || !std::isfinite(F.z())) {
      plate.cop_W[i] = Vec3::Constant(kNaN);
      plate.free_moment_nm[i] = kNaN;
      continue;
    }
    const Vec3 cop_P(-M_C.y() / F.z(), M_C.x() / F.z(), 0.0);
    const double tz = M_C.z() + F.x() * cop_P.y() - F.y() * cop_P.x();
    plate.cop_W[i] = plate.centre_W + plate.R_WP * cop_P;
    plate.free_moment_nm[i] = plate.R_WP(2, 2) * tz;
  }
}

void plate_frame_wrench(const ForcePlate& plate, std::vector<Vec3>& F_P, std::vector<Vec3>& M_S_P) {
  const std::size_t n = plate.force_W.size();
  F_P.resize(n);
  M_S_P.resize(n);
  const Vec3 r = sensor_to_surface_P(plate.origin_P, plate.type);
  const Mat3 R_PW = plate.R_WP.transpose();
  for (std::size_t i = 0; i < n; ++i) {
    F_P[i] = R_PW * plate.force_W[i];
    M_S_P[i] = R_PW * plate.moment_W[i] - F_P[i].cross(r);
  }
}

ForcePlate force_plate_from_cop(const std::vector<Vec3>& force_W, const std::vector<Vec3>& point_W, const std::vector<Vec3>& torque_W,
                                double rate_hz) {
  assert(force_W.size() == point_W.size() && force_W.size() == torque_W.size());
  ForcePlate p;
  p.type = 0;
  p.rate_hz = rate_hz;
  for (auto& c : p.corners_W) c = Vec3::Constant(kNaN);
  p.force_W = force_W;
  p.cop_W = point_W;
  p.moment_W.resize(force_W.size());
  p.free_moment_nm.resize(force_W.size());
  for (std::size_t i = 0; i < force_W.size(); ++i) {
    const Vec3 at = point_W[i].allFinite() ? point_W[i] : Vec3::Zero();
    p.moment_W[i] = at.cross(force_W[i]) + torque_W[i];
    p.free_moment_nm[i] = point_W[i].allFinite() ? torque_W[i].z() : kNaN;
  }
  return p;
}

std::optional<double> standing_weight_n(const std::vector<ForcePlate>& plates, double max_relative_sd) {
  if (plates.empty()) return std::nullopt;
  std::size_t samples = plates.front().force_W.size();
  for (const ForcePlate& p : plates) samples = std::min(samples, p.force_W.size());
  double sum = 0.0, sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < samples; ++k) {
    double fz = 0.0;
    bool finite = true;
    for (const ForcePlate& p : plates) {
      finite = finite && std::isfinite(p.force_W[k].z());
      fz += p.force_W[k].z();
    }
    if (!finite) continue;
    sum += fz;
    sum_sq += fz * fz;
    ++n;
  }
  if (n < 10 || n < samples / 2) return std::nullopt;
  const double mean = sum / static_cast<double>(n);
  const double sd = std::sqrt(std::max(0.0, sum_sq / static_cast<double>(n) - mean * mean));
  if (!(mean > 50.0) || sd > max_relative_sd * mean) return std::nullopt;
  return mean;
}

}  // namespace hdm
