#include "hdm/pipeline/quality.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/fit/marker_selection.h"

namespace hdm {

bool QualityReport::passed() const {
  for (const QualityCheck& c : checks)
    if (!c.passed) return false;
  return true;
}

std::vector<const QualityCheck*> QualityReport::failures() const {
  std::vector<const QualityCheck*> out;
  for (const QualityCheck& c : checks)
    if (!c.passed) out.push_back(&c);
  return out;
}

void QualityReport::append(const QualityReport& other) {
  checks.insert(checks.end(), other.checks.begin(), other.checks.end());
  accepted_poor = accepted_poor || other.accepted_poor;
}

namespace {

// A measured value passes when it is finite and inside the bound: NaN never passes.
bool within(double value, double lo, double hi) { return std::isfinite(value) && value >= lo && value <= hi; }

}  // namespace

QualityReport check_fit_quality(const FitResult& fit, int markers_expected, const Params::Quality& q) {
  QualityReport report;
  const int matched = fit.markers();
  {
    const double need = std::max<double>(q.min_markers_matched, std::ceil(q.min_markers_matched_fraction * markers_expected));
    QualityCheck c{"quality.markers_matched", matched >= need, static_cast<double>(matched), fmt::format(">= {:g} markers", need), ""};
    c.message = fmt::format("{} of the marker set's {} markers are among the trial's labels (need {:g}){}", matched, markers_expected, need,
                            c.passed ? "" : ": the marker set does not name this file's markers; give the one that does (--markerset)");
    report.checks.push_back(std::move(c));
  }
  {
    const double rms_mm = fit.marker_rms_m * 1e3;
    QualityCheck c{"quality.marker_rms", within(rms_mm, 0.0, q.max_marker_rms_mm), rms_mm, fmt::format("<= {:g} mm", q.max_marker_rms_mm), ""};
    c.message = std::isfinite(rms_mm)
                    ? fmt::format("pose fitting: marker RMS {:.1f} mm (limit {:g} mm){}", rms_mm, q.max_marker_rms_mm,
                                  c.passed ? "" : ": the body did not follow the markers (wrong marker set, units or model?)")
                    : std::string("pose fitting: no marker held the body in any frame (marker RMS is not a number)");
    report.checks.push_back(std::move(c));
  }
  {
    const int frames = fit.frames();
    const Eigen::Index cols = fit.marker_distance_m.cols();
    int sparse = 0;
    int first = -1;
    for (int k = 0; k < frames && k < fit.marker_distance_m.rows(); ++k) {
      int present = 0;
      for (Eigen::Index m = 0; m < cols; ++m) present += std::isfinite(fit.marker_distance_m(k, m)) ? 1 : 0;
      if (present < q.min_markers_present_fraction * static_cast<double>(cols) || present == 0) {
        ++sparse;
        if (first < 0) first = k;
      }
    }
    const double share = frames > 0 ? static_cast<double>(sparse) / frames : 1.0;
    QualityCheck c{"quality.sparse_frames", within(share, 0.0, q.max_sparse_frames_fraction), share,
                   fmt::format("<= {:g} of the frames", q.max_sparse_frames_fraction), ""};
    c.message = fmt::format("{} of {} frames ({:.0f}%) have fewer than {:.0f}% of the {} matched markers{}", sparse, frames, 100.0 * share,
                            100.0 * q.min_markers_present_fraction, cols,
                            first >= 0 ? fmt::format(" (first: trial frame {})", fit.track.trial_frame(first)) : std::string());
    if (!c.passed) c.message += ": the pose there is invented by the model, not measured; cut the trial to where the markers are";
    report.checks.push_back(std::move(c));
  }
  return report;
}

void check_marker_trial(const std::vector<MarkerSpec>& markers, const MarkerData& trial, const std::string& path) {
  std::vector<int> columns;
  for (const MarkerSpec& m : markers)
    if (const auto c = trial.find(m.name)) columns.push_back(*c);
  if (columns.empty()) return;  // the fit names the labels it expected
  const int frames = trial.frames();
  int with_data = -1;  // first frame with at least 3 matched markers
  bool any = false;
  for (int f = 0; f < frames; ++f) {
    int n = 0;
    for (int c : columns) n += trial.valid(f, c) ? 1 : 0;
    any = any || n > 0;
    if (n >= 3) {
      with_data = f;
      break;
    }
  }
  if (!any)
    fail("{}: none of the {} markers the marker set and the trial share has a position in any of its {} frames (every sample is a "
         "gap); check the export (labelled, not raw, trajectories)",
         path, columns.size(), frames);
  if (with_data < 0) return;
  double span = 0.0;
  for (int a : columns)
    for (int b : columns)
      if (a < b && trial.valid(with_data, a) && trial.valid(with_data, b))
        span = std::max(span, (trial.at(with_data, a) - trial.at(with_data, b)).norm());
  if (span > 5.0 || span < 0.1)
    fail("{}: the markers of frame {} span {:.4g} m, where a body spans 0.3-2.5 m: the file's length unit is wrong (a header that says "
         "m over values in mm, or the reverse); fix the unit in the file's header",
         path, trial.first_frame + with_data, span);
}

int markers_expected(const BodyModel& model, const FitOptions& options) {
  return static_cast<int>(options.markers.empty() ? model.markers().size() : select_markers(model, options.markers).size());
}

QualityReport check_dynamics_quality(const DynamicsResult& dyn, const Params::Quality& q) {
  QualityReport report;
  const IdResult& id = dyn.id;
  {
    const bool lost = id.lost_track_frame >= 0;
    QualityCheck c{"quality.lost_track", !lost, lost ? static_cast<double>(id.lost_track_frame) : -1.0, "the whole recording followed", ""};
    c.message = lost ? fmt::format("inverse dynamics lost the recording at trial frame {} ({:.2f} s): the torques after it are not the "
                                   "subject's; try the default support (--support distributed) or check the floor and the feet",
                                   dyn.track.trial_frame(id.lost_track_frame), dyn.track.time_s(id.lost_track_frame))
                     : std::string("inverse dynamics followed the whole recording");
    report.checks.push_back(std::move(c));
  }
  {
    const double share = id.residual_saturated_fraction;
    QualityCheck c{"quality.residual_at_limit", within(share, 0.0, q.max_residual_at_limit_fraction), share,
                   fmt::format("<= {:g} of the steps", q.max_residual_at_limit_fraction), ""};
    c.message = fmt::format("the residual sat at its limit in {:.0f}% of the steps (limit {:.0f}%){}", 100.0 * share,
                            100.0 * q.max_residual_at_limit_fraction,
                            c.passed ? "" : ": the ground and joints could not carry the motion; check the marker set, mass and floor");
    report.checks.push_back(std::move(c));
  }
  if (id.support == Support::Contact || id.support == Support::Distributed) {
    const double ratio = id.mean_vertical_grf_over_weight;
    QualityCheck c{"quality.grf_weight", within(ratio, q.min_grf_over_weight, q.max_grf_over_weight), ratio,
                   fmt::format("in [{:g}, {:g}]", q.min_grf_over_weight, q.max_grf_over_weight), ""};
    c.message = fmt::format("mean vertical ground force / weight {:.3f} (allowed {:g}-{:g}){}", ratio, q.min_grf_over_weight,
                            q.max_grf_over_weight,
                            c.passed ? "" : ": over a recording the feet carry the body's weight; the mass, the fit or the floor is wrong");
    report.checks.push_back(std::move(c));
  }
  return report;
}

QualityReport check_energetics_quality(const EnergeticsResult& e, const Params::Quality& q) {
  QualityReport report;
  const Work& w = e.total_work;
  const bool finite = std::isfinite(w.positive_j) && std::isfinite(w.negative_j) && std::isfinite(w.net_j) &&
                      std::isfinite(e.residual_work.positive_j) && std::isfinite(e.residual_work.negative_j);
  // Net work is positive plus negative work, and neither has the other's sign.
  const bool signs = finite && w.positive_j >= 0.0 && w.negative_j <= 0.0 &&
                     std::abs(w.net_j - (w.positive_j + w.negative_j)) <= 1e-9 * (1.0 + w.absolute_j);
  double mismatch = 0.0;
  if (e.power_mismatch_checked) mismatch = e.max_power_mismatch_w / std::max(e.peak_joint_power_w, 1e-9);
  const bool identity = !e.power_mismatch_checked || within(mismatch, 0.0, q.max_power_mismatch_fraction);
  QualityCheck c{"quality.energy_identity", finite && signs && identity, mismatch,
                 fmt::format("finite work, power mismatch <= {:g} of the peak", q.max_power_mismatch_fraction), ""};
  if (!finite)
    c.message = "the work is not a finite number: a torque or rate was not finite";
  else if (!signs)
    c.message = fmt::format("net work {:.6g} J is not positive {:.6g} J plus negative {:.6g} J", w.net_j, w.positive_j, w.negative_j);
  else
    c.message = fmt::format("the joints' DOF powers match their torque . rate within {:.2g}% of the peak joint power (limit {:g}%)",
                            100.0 * mismatch, 100.0 * q.max_power_mismatch_fraction);
  report.checks.push_back(std::move(c));
  return report;
}

nlohmann::json quality_json(const QualityReport& report) {
  nlohmann::json checks = nlohmann::json::array();
  nlohmann::json failed = nlohmann::json::array();
  for (const QualityCheck& c : report.checks) {
    checks.push_back({{"code", c.code},
                      {"passed", c.passed},
                      {"value", std::isfinite(c.value) ? nlohmann::json(c.value) : nlohmann::json(nullptr)},
                      {"limit", c.limit},
                      {"message", c.message}});
    if (!c.passed) failed.push_back(c.code);
  }
  return {{"passed", report.passed()}, {"accepted_poor", report.accepted_poor}, {"failed", failed}, {"checks", checks}};
}

std::string quality_text(const QualityReport& report) {
  std::string out;
  for (const QualityCheck* c : report.failures()) out += fmt::format("  {}: {}\n", c->code, c->message);
  return out;
}

}  // namespace hdm
