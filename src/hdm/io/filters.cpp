#include "hdm/io/filters.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/io/force_plates.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Two passes of an order-2 Butterworth are -3 dB at (sqrt(2) - 1)^(1/4) = 0.802 of the design cutoff.
const double kTwoPassCorrection = std::pow(std::sqrt(2.0) - 1.0, 0.25);

struct Biquad {
  double b0, b1, b2, a1, a2;
};

Biquad butterworth2(double rate_hz, double cutoff_hz) {
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
  Biquad q;
  q.b0 = k * k * norm;
  q.b1 = 2.0 * q.b0;
  q.b2 = q.b0;
  q.a1 = 2.0 * (k * k - 1.0) * norm;
  q.a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  return q;
}

// One pass (direct form II transposed), starting in the steady state of v[0].
void run(const Biquad& q, std::vector<double>& v) {
  const double u = v.front();
  double z2 = (q.b2 - q.a2) * u;
  double z1 = (q.b1 - q.a1) * u + z2;
  for (double& x : v) {
    const double y = q.b0 * x + z1;
    z1 = q.b1 * x - q.a1 * y + z2;
    z2 = q.b2 * x - q.a2 * y;
    x = y;
  }
}

void filter_run(const Biquad& q, double* x, std::size_t n, std::size_t pad_wanted, std::size_t curvature_samples = 0) {
  if (n < 2) return;
  const std::size_t pad = std::min(pad_wanted, n - 1);
  std::vector<double> v(n + 2 * pad);
  const std::size_t m = std::min(curvature_samples, n);
  const double c0 = m >= 5 ? fit_parabola(x, 1, m).curvature : 0.0, c1 = m >= 5 ? fit_parabola(x + n - 1, -1, m).curvature : 0.0;
  const auto bend = [&](double c, std::size_t i) {
    const double u = static_cast<double>(i) / static_cast<double>(2 * std::max<std::size_t>(m, 1));
    return 2.0 * c * static_cast<double>(i * i) * std::exp(-u * u);
  };
  for (std::size_t i = 0; i < pad; ++i) v[i] = 2.0 * x[0] - x[pad - i] + bend(c0, pad - i);
  for (std::size_t i = 0; i < n; ++i) v[pad + i] = x[i];
  for (std::size_t i = 0; i < pad; ++i) v[pad + n + i] = 2.0 * x[n - 1] - x[n - 2 - i] + bend(c1, i + 1);
  run(q, v);
  std::reverse(v.begin(), v.end());
  run(q, v);
  std::reverse(v.begin(), v.end());
  for (std::size_t i = 0; i < n; ++i) x[i] = v[pad + i];
}

void check_cutoff(double rate_hz, double cutoff_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) fail("low-pass filter: the sample rate is {} Hz; it must be positive", rate_hz);
  if (!(cutoff_hz > 0) || !(cutoff_hz / kTwoPassCorrection < 0.5 * rate_hz))
    fail("low-pass filter: cutoff {} Hz must be positive and below {:.4g} Hz (0.802 x Nyquist) at {} Hz sampling", cutoff_hz,
         0.5 * rate_hz * kTwoPassCorrection, rate_hz);
}

// Strided view helpers: filter column c of a frame-major Vec3 array.
template <typename Get>
void filter_strided(std::size_t count, double rate_hz, double cutoff_hz, Get get) {
  std::vector<double> col(count);
  for (std::size_t i = 0; i < count; ++i) col[i] = get(i);
  lowpass_zero_lag(col, rate_hz, cutoff_hz);
  for (std::size_t i = 0; i < count; ++i) get(i) = col[i];
}

}  // namespace

ParabolaFit fit_parabola(const double* x0, std::ptrdiff_t stride, std::size_t n) {
  const auto rows = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd A(rows, 3);
  Eigen::VectorXd b(rows);
  const double mid = 0.5 * static_cast<double>(n - 1);  // centred, for the conditioning
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) - mid;
    A(i, 0) = 1.0;
    A(i, 1) = t;
    A(i, 2) = t * t;
    b(i) = x0[static_cast<std::ptrdiff_t>(i) * stride];
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  return {c(2), std::sqrt((A * c - b).squaredNorm() / static_cast<double>(n))};
}

void lowpass_zero_lag(std::span<double> x, double rate_hz, double cutoff_hz, bool keep_edge_curvature) {
  check_cutoff(rate_hz, cutoff_hz);
  const double design = cutoff_hz / kTwoPassCorrection;
  const Biquad q = butterworth2(rate_hz, design);
  // Pad by six periods of the design cutoff: a start-up transient decays by e^(-2 pi zeta) = 0.012 per
  // period, so what is left of it when the real samples begin is below 1e-11 of the signal's slope.
  const auto pad = static_cast<std::size_t>(std::clamp(std::ceil(6.0 * rate_hz / design), 9.0, 1e9));
  std::size_t i = 0;
  while (i < x.size()) {
    if (!std::isfinite(x[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < x.size() && std::isfinite(x[j])) ++j;
    // The edge parabola is fitted over one period of the cutoff, 5 samples at least: over half of one,
    // 2 mm of marker noise on a synthetic run made its edge accelerations noisy enough to cost 2% of
    // body weight per foot (docs/dynamics.md).
    const std::size_t m = keep_edge_curvature ? std::max<std::size_t>(5, static_cast<std::size_t>(std::lround(rate_hz / cutoff_hz))) : 0;
    filter_run(q, x.data() + i, j - i, pad, m);
    i = j;
  }
}

MarkerData lowpass_markers(const MarkerData& markers, double cutoff_hz) {
  MarkerData out = markers;
  const auto frames = static_cast<std::size_t>(out.frames());
  const auto nm = static_cast<std::size_t>(out.markers());
  for (std::size_t k = 0; k < nm; ++k)
    for (int c = 0; c < 3; ++c)
      filter_strided(frames, out.rate_hz, cutoff_hz, [&](std::size_t f) -> double& { return out.positions_W[f * nm + k][c]; });
  return out;
}

AnalogData lowpass_analog(const AnalogData& analog, double cutoff_hz) {
  AnalogData out = analog;
  for (Eigen::Index c = 0; c < out.values.cols(); ++c) {
    std::vector<double> col(out.values.col(c).data(), out.values.col(c).data() + out.values.rows());
    lowpass_zero_lag(col, out.rate_hz, cutoff_hz);
    out.values.col(c) = Eigen::Map<Eigen::VectorXd>(col.data(), static_cast<Eigen::Index>(col.size()));
  }
  return out;
}

namespace {

// Recomputes cop_W and free_moment_nm from force_W and moment_W (plates with geometry).
void recompute_cop(ForcePlate& p) {
  if (p.type == 0) return;
  const Vec3 n = p.R_WP.col(2);
  p.cop_W.resize(p.force_W.size());
  p.free_moment_nm.resize(p.force_W.size());
  for (std::size_t s = 0; s < p.force_W.size(); ++s) {
    double tz = kNaN;
    Vec3 cop;
    centre_of_pressure(p.force_W[s], p.moment_W[s], p.centre_W, n, cop, tz);
    p.cop_W[s] = cop;
    // centre_of_pressure measures the free moment about n; report it about world z like the readers.
    p.free_moment_nm[s] = tz * n.z();
  }
}

}  // namespace

std::vector<ForcePlate> lowpass_force_plates(const std::vector<ForcePlate>& plates, double cutoff_hz) {
  std::vector<ForcePlate> out = plates;
  for (ForcePlate& p : out) {
    const std::size_t n = p.force_W.size();
    for (int c = 0; c < 3; ++c) {
      filter_strided(n, p.rate_hz, cutoff_hz, [&](std::size_t s) -> double& { return p.force_W[s][c]; });
      filter_strided(n, p.rate_hz, cutoff_hz, [&](std::size_t s) -> double& { return p.moment_W[s][c]; });
      if (p.type == 0) filter_strided(n, p.rate_hz, cutoff_hz, [&](std::size_t s) -> double& { return p.cop_W[s][c]; });
    }
    if (p.type == 0) lowpass_zero_lag(p.free_moment_nm, p.rate_hz, cutoff_hz);
    recompute_cop(p);
  }
  return out;
}

Eigen::MatrixXd resample_linear(const Eigen::MatrixXd& x, double in_rate_hz, double out_rate_hz, int out_count) {
  if (!(in_rate_hz > 0) || !(out_rate_hz > 0)) fail("resample: rates {} Hz and {} Hz must be positive", in_rate_hz, out_rate_hz);
  Eigen::MatrixXd y(std::max(out_count, 0), x.cols());
  const Eigen::Index n = x.rows();
  for (int j = 0; j < out_count; ++j) {
    if (n == 0) {
      y.row(j).setConstant(kNaN);
      continue;
    }
    const double pos = j * (in_rate_hz / out_rate_hz);
    if (!(pos < static_cast<double>(n - 1))) {
      y.row(j) = x.row(n - 1);
      continue;
    }
    const auto i0 = static_cast<Eigen::Index>(std::floor(pos));
    const double w = pos - static_cast<double>(i0);
    y.row(j) = w == 0.0 ? Eigen::RowVectorXd(x.row(i0)) : Eigen::RowVectorXd((1.0 - w) * x.row(i0) + w * x.row(i0 + 1));
  }
  return y;
}

namespace {

double antialias(double requested, double out_rate_hz) {
  return requested < 0 ? 0.4 * out_rate_hz : requested;
}

}  // namespace

AnalogData analog_at_rate(const AnalogData& analog, double rate_hz, int frames, double antialias_cutoff_hz) {
  const double cutoff = antialias(antialias_cutoff_hz, rate_hz);
  AnalogData src = analog;
  if (cutoff > 0 && analog.rate_hz > rate_hz && analog.samples() > 1) src = lowpass_analog(analog, cutoff);
  AnalogData out = src;
  out.rate_hz = rate_hz;
  out.values = resample_linear(src.values, src.rate_hz, rate_hz, frames);
  return out;
}

std::vector<ForcePlate> force_plates_at_rate(const std::vector<ForcePlate>& plates, double rate_hz, int frames,
                                             double antialias_cutoff_hz) {
  const double cutoff = antialias(antialias_cutoff_hz, rate_hz);
  std::vector<ForcePlate> out;
  for (const ForcePlate& p0 : plates) {
    ForcePlate p = p0;
    if (cutoff > 0 && p.rate_hz > rate_hz && p.samples() > 1) p = lowpass_force_plates({p0}, cutoff).front();
    auto resample_vec = [&](const std::vector<Vec3>& v) {
      Eigen::MatrixXd m(static_cast<Eigen::Index>(v.size()), 3);
      for (std::size_t i = 0; i < v.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
      const Eigen::MatrixXd r = resample_linear(m, p.rate_hz, rate_hz, frames);
      std::vector<Vec3> outv(static_cast<std::size_t>(frames));
      for (int i = 0; i < frames; ++i) outv[static_cast<std::size_t>(i)] = r.row(i).transpose();
      return outv;
    };
    ForcePlate q = p;
    q.force_W = resample_vec(p.force_W);
    q.moment_W = resample_vec(p.moment_W);
    if (p.type == 0) {
      q.cop_W = resample_vec(p.cop_W);
      Eigen::MatrixXd t = Eigen::Map<const Eigen::VectorXd>(p.free_moment_nm.data(), static_cast<Eigen::Index>(p.free_moment_nm.size()));
      const Eigen::MatrixXd r = resample_linear(t, p.rate_hz, rate_hz, frames);
      q.free_moment_nm.assign(r.data(), r.data() + r.size());
    }
    q.rate_hz = rate_hz;
    recompute_cop(q);
    out.push_back(std::move(q));
  }
  return out;
}

}  // namespace hdm
