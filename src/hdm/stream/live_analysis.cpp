#include "hdm/stream/live_analysis.h"

#include <fmt/format.h>

#include <cmath>
#include <deque>
#include <numbers>
#include <span>

#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/energetics/work.h"

namespace hdm {
namespace {

// A causal 2nd-order Butterworth low-pass (bilinear transform), one channel, started in the steady
// state of its first sample so that a constant passes unchanged.
class Biquad {
 public:
  Biquad(double rate_hz, double cutoff_hz) {
    const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
    const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
    b0_ = k * k * norm;
    b1_ = 2.0 * b0_;
    b2_ = b0_;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  }
  double operator()(double x) {
    if (!started_) {
      x1_ = x2_ = x, y1_ = y2_ = x;
      started_ = true;
    }
    const double y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_, x1_ = x, y2_ = y1_, y1_ = y;
    return y;
  }

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
  bool started_ = false;
};

struct Entry {
  std::uint64_t frame = 0;
  std::int64_t capture_time_us = 0;
  Pose raw;       // the fit
  Pose filtered;  // what inverse dynamics steps to
  double marker_rms_m = 0.0;
};

}  // namespace

struct LiveAnalyzer::Impl {
  Impl(const BodyModel& m, const Params& p, const LiveOptions& o, const std::vector<std::string>& l, double rate)
      : model(m), params(p), options(o), labels(l), rate_hz(rate), fitter(m, p, o.fit, l, rate) {
    if (o.delay_frames < 0 || o.delay_frames > 100) fail("live analysis: the delay must be 0 to 100 frames, got {}", o.delay_frames);
    if (o.filter_hz < 0 || (o.filter_hz > 0 && o.filter_hz >= 0.5 * rate))
      fail("live analysis: the low-pass cutoff {} Hz must be 0 (off) or below half the frame rate ({} Hz)", o.filter_hz, 0.5 * rate);
    if (o.support == Support::MeasuredForces) fail("live analysis: measured forces are not streamed; use distributed, contact or residual");
    for (const Dof& d : m.dofs()) dof_names.push_back(d.name);
    for (const Joint& j : m.joints()) joint_names.push_back(j.name);
    for (const ContactGroup& g : m.contact_groups()) foot_names.push_back(g.name);
    if (o.filter_hz > 0)
      for (int c = 0; c < m.dof_count() + 7; ++c) filters.emplace_back(rate, o.filter_hz);
    IdOptions io;
    io.support = o.support;
    id_options = io;
  }

  const BodyModel& model;
  Params params;
  LiveOptions options;
  std::vector<std::string> labels;
  double rate_hz;
  PoseFitter fitter;
  IdOptions id_options;
  std::unique_ptr<InverseDynamicsSolver> solver;
  std::vector<Biquad> filters;
  Quat last_quat_in = Quat::Identity();
  std::deque<Entry> history;      // the frames not yet recorded, and the one before them
  std::uint64_t first_index = 0;  // index (0-based count of frames pushed) of history.front()
  int pushed = 0;
  int recorded = 0;
  std::vector<std::string> dof_names, joint_names, foot_names;
  LiveRecord record;
  bool restart = true;  // inverse dynamics (re)starts at the next record
  int gaps = 0;
  double last_power_time = 0.0;
  Eigen::VectorXd last_power;

  Pose filter(const Pose& in) {
    if (filters.empty()) return in;
    Pose out = in;
    const int D = model.dof_count();
    for (int i = 0; i < D; ++i) out.q[i] = filters[static_cast<std::size_t>(i)](in.q[i]);
    for (int c = 0; c < 3; ++c) out.root_position_W[c] = filters[static_cast<std::size_t>(D + c)](in.root_position_W[c]);
    Quat q = in.root_orientation_W;
    if (pushed > 0 && q.coeffs().dot(last_quat_in.coeffs()) < 0) q.coeffs() = -q.coeffs();  // the same sign as before
    last_quat_in = q;
    Eigen::Vector4d c = q.coeffs();
    for (int i = 0; i < 4; ++i) c[i] = filters[static_cast<std::size_t>(D + 3 + i)](c[i]);
    out.root_orientation_W = Quat(c[3], c[0], c[1], c[2]).normalized();
    return out;
  }

  const Entry& at(std::uint64_t index) const { return history[static_cast<std::size_t>(index - first_index)]; }
  bool has(std::uint64_t index) const { return index >= first_index && index < first_index + history.size(); }

  // Makes the record of frame index j (all frames up to j + delay pushed, or the stream ended).
  void make_record(std::uint64_t j) {
    const Entry& e = at(j);
    LiveRecord& r = record;
    r.frame = e.frame;
    r.capture_time_us = e.capture_time_us;
    r.pose = e.raw;
    r.marker_rms_m = e.marker_rms_m;
    r.has_dynamics = j > 0;
    const int J = static_cast<int>(joint_names.size());
    if (r.positive_work_j.size() != J) {
      r.positive_work_j = Eigen::VectorXd::Zero(J);
      r.negative_work_j = Eigen::VectorXd::Zero(J);
      r.joint_power_w = Eigen::VectorXd::Zero(J);
    }
    // A frame that does not follow the one before (frames were dropped or lost on the way) has no
    // step into it: inverse dynamics starts again from it, and no work is counted across the gap.
    if (j == 0 || at(j).frame != at(j - 1).frame + 1) {
      r.has_dynamics = false;
      r.tau_nm = Eigen::VectorXd::Zero(model.dof_count());
      r.feet.assign(foot_names.size(), PlateSample{});
      r.residual.fill(0.0);
      r.joint_power_w.setZero();
      restart = true;
      last_power.resize(0);
      if (j > 0) ++gaps;
      return;
    }
    if (restart) {
      if (!solver) solver = std::make_unique<InverseDynamicsSolver>(model, params, id_options);
      solver->start(at(j - 1).filtered, e.filtered, rate_hz);
      restart = false;
    }
    const Pose& prev = at(j - 1).filtered;
    const Pose& cur = e.filtered;
    const bool central = options.delay_frames > 0 && has(j + 1) && at(j + 1).frame == e.frame + 1;
    const Pose& next = central ? at(j + 1).filtered : cur;
    const double h = (central ? 2.0 : 1.0) / rate_hz;
    IdStepInput in;
    in.next = &cur;
    in.pelvis_velocity_W = (next.root_position_W - prev.root_position_W) / h;
    in.pelvis_angular_velocity_W =
        log_so3(next.root_orientation_W.toRotationMatrix() * prev.root_orientation_W.toRotationMatrix().transpose()) / h;
    const IdFrame& f = solver->step(in);
    r.tau_nm = f.tau_nm;
    r.feet = f.feet;
    r.residual = f.residual;
    for (int k = 0; k < J; ++k)
      r.joint_power_w[k] = f.joint_torque_W[static_cast<std::size_t>(k)].dot(f.omega_rel_W[static_cast<std::size_t>(k)]);
    // Work over the interval from the last record with dynamics, as the offline energetics integrate
    // (trapezoid, split at a zero crossing).
    const double t = static_cast<double>(e.frame) / rate_hz;
    if (last_power.size() == J) {
      r.total_positive_work_j = r.total_negative_work_j = 0.0;
      const std::vector<double> times{last_power_time, t};
      for (int k = 0; k < J; ++k) {
        const Eigen::Vector2d p(last_power[k], r.joint_power_w[k]);
        const Work w = integrate_work(times, p);
        r.positive_work_j[k] += w.positive_j;
        r.negative_work_j[k] += w.negative_j;
      }
    }
    r.total_positive_work_j = r.positive_work_j.sum();
    r.total_negative_work_j = r.negative_work_j.sum();
    last_power = r.joint_power_w;
    last_power_time = t;
  }

  void trim() {
    // Keep the frame before the next record (its previous pose) and everything after.
    const std::uint64_t next = static_cast<std::uint64_t>(recorded);
    while (!history.empty() && first_index + 1 < next) {
      history.pop_front();
      ++first_index;
    }
  }
};

LiveAnalyzer::LiveAnalyzer(const BodyModel& model, const Params& params, const LiveOptions& options, const std::vector<std::string>& labels,
                           double rate_hz)
    : impl_(std::make_unique<Impl>(model, params, options, labels, rate_hz)) {}

LiveAnalyzer::~LiveAnalyzer() = default;

const LiveRecord* LiveAnalyzer::push(const MarkerFrame& frame) {
  Impl& m = *impl_;
  if (frame.markers_W.size() != m.labels.size())
    fail("live frame {}: {} markers, the labels name {}", frame.frame, frame.markers_W.size(), m.labels.size());
  const std::span<const Vec3> markers(frame.markers_W);
  const FitFrame& fitted = m.pushed == 0 ? m.fitter.start(markers) : m.fitter.step(markers);
  Entry e;
  e.frame = frame.frame;
  e.capture_time_us = frame.capture_time_us;
  e.raw = fitted.pose;
  e.filtered = m.filter(fitted.pose);
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < fitted.distance_m.size(); ++i)
    if (fitted.tied[i]) sum += fitted.distance_m[i] * fitted.distance_m[i], ++n;
  e.marker_rms_m = n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
  m.history.push_back(std::move(e));
  ++m.pushed;
  const long j = static_cast<long>(m.pushed - 1) - m.options.delay_frames;
  if (j < 0) return nullptr;
  m.make_record(static_cast<std::uint64_t>(j));
  ++m.recorded;
  m.trim();
  return &m.record;
}

std::vector<LiveRecord> LiveAnalyzer::flush() {
  Impl& m = *impl_;
  std::vector<LiveRecord> out;
  while (m.recorded < m.pushed) {
    m.make_record(static_cast<std::uint64_t>(m.recorded));
    ++m.recorded;
    m.trim();
    out.push_back(m.record);
  }
  return out;
}

const std::vector<std::string>& LiveAnalyzer::dof_names() const {
  return impl_->dof_names;
}
const std::vector<std::string>& LiveAnalyzer::joint_names() const {
  return impl_->joint_names;
}
const std::vector<std::string>& LiveAnalyzer::foot_names() const {
  return impl_->foot_names;
}
const std::vector<std::string>& LiveAnalyzer::labels() const {
  return impl_->labels;
}
int LiveAnalyzer::frames_pushed() const {
  return impl_->pushed;
}
int LiveAnalyzer::gaps() const {
  return impl_->gaps;
}

std::vector<LiveRecord> live_analyze_trial(const BodyModel& model, const Params& params, const LiveOptions& options, const Trial& trial) {
  LiveAnalyzer live(model, params, options, trial.markers.labels, trial.markers.rate_hz);
  std::vector<LiveRecord> out;
  StreamPacket packet;
  std::string error;
  for (int k = 0; k < trial.markers.frames(); ++k) {
    const MarkerFrame f = trial_frame(trial.markers, static_cast<std::uint64_t>(k), trial.markers.rate_hz);
    // Through the wire's own encoding (float32 metres, a non-finite coordinate making the marker missing).
    if (!decode_packet(encode_frame(f), packet, error)) fail("live analysis of {}: frame {}: {}", trial.source_path, k, error);
    if (const LiveRecord* r = live.push(packet.frame)) out.push_back(*r);
  }
  for (LiveRecord& r : live.flush()) out.push_back(std::move(r));
  return out;
}

}  // namespace hdm
