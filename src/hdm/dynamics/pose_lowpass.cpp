#include "hdm/dynamics/pose_lowpass.h"

#include "hdm/io/filters.h"

namespace hdm {

PoseTrack lowpass_poses(const PoseTrack& track, double cutoff_hz) {
  if (!(cutoff_hz > 0.0) || track.poses.size() < 2) return track;
  const std::vector<Pose>& poses = track.poses;
  const double rate_hz = track.rate_hz;
  const std::size_t n = poses.size();
  const Eigen::Index D = poses.front().q.size();
  std::vector<Pose> out = poses;
  std::vector<double> x(n);
  auto run = [&](auto get, auto set) {
    for (std::size_t k = 0; k < n; ++k) x[k] = get(poses[k]);
    lowpass_zero_lag(x, rate_hz, cutoff_hz, true);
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
    lowpass_zero_lag(x, rate_hz, cutoff_hz, true);
    for (std::size_t k = 0; k < n; ++k) qs[k][c] = x[k];
  }
  for (std::size_t k = 0; k < n; ++k) {
    Quat q;
    q.coeffs() = qs[k];
    out[k].root_orientation_W = q.normalized();
  }
  return with_poses(track, std::move(out));
}

}  // namespace hdm
