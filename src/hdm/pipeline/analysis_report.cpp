// report.html of `hdm analyze`: every figure of the analysis on one self-contained page.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hdm/core/version.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/report/html.h"
#include "hdm/report/svg_plot.h"

namespace hdm {

namespace {

using report::BarChart;
using report::LinePlot;
using report::Series;

std::vector<double> column(const Eigen::MatrixXd& m, Eigen::Index c, double scale = 1.0) {
  std::vector<double> v(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) v[static_cast<std::size_t>(i)] = m(i, c) * scale;
  return v;
}

std::vector<std::pair<double, double>> stance_ranges(const std::vector<double>& t, const Eigen::MatrixXd& grf, double threshold) {
  std::vector<std::pair<double, double>> out;
  bool in = false;
  double start = 0.0;
  for (Eigen::Index k = 0; k < grf.rows(); ++k) {
    const bool on = grf(k, 2) > threshold;
    if (on && !in) start = t[static_cast<std::size_t>(k)];
    if (!on && in) out.emplace_back(start, t[static_cast<std::size_t>(k)]);
    in = on;
  }
  if (in && !t.empty()) out.emplace_back(start, t.back());
  return out;
}

std::string fmt_work(const Work& w) {
  return fmt::format("{:.1f} / {:.1f} / {:.1f} / {:.1f}", w.positive_j, w.negative_j, w.net_j, w.absolute_j);
}

}  // namespace

void write_analysis_report(const std::string& path, const AnalysisResult& r, const Params& params, const std::string& trial_path,
                           const std::string& command_line) {
  const BodyModel& model = *r.model;
  const double mass = model.total_mass_kg();
  report::Html h(fmt::format("hdm analysis: {}", trial_path));
  const double deg = 180.0 / std::numbers::pi;

  if (!r.quality.passed()) {
    std::vector<std::string> lines;
    for (const QualityCheck* c : r.quality.failures()) lines.push_back(fmt::format("{}: {}", c->code, c->message));
    h.alert(r.quality.accepted_poor ? "POOR RESULT, written because of --accept-poor: these numbers fail the quality gate"
                                    : "POOR RESULT: these numbers fail the quality gate",
            lines);
  }
  h.heading("Summary");
  const double total_s = r.total_seconds;
  std::vector<std::pair<std::string, std::string>> kv{
      {"trial", trial_path},
      {"frames", fmt::format("{} at {:g} Hz ({:.2f} s)", r.fit.frames(), r.fit.track.rate_hz, r.fit.frames() / r.fit.track.rate_hz)},
      {"body mass", fmt::format("{:.1f} kg", mass)},
      {"marker RMS", fmt::format("{:.2f} mm (max {:.1f} mm)", r.fit.marker_rms_m * 1e3, r.fit.marker_max_m * 1e3)},
      {"support (what holds the body up)", std::string(support_name(r.dynamics.id.support))},
      {"mean vertical ground force / body weight", fmt::format("{:.3f}", r.dynamics.id.mean_vertical_grf_over_weight)},
      {"peak vertical ground force / body weight", fmt::format("{:.2f}", peak_vertical_grf_over_weight(r.dynamics.id))},
      {"both feet loaded in double support",
       r.dynamics.double_support_frames > 0
           ? fmt::format("{:.0f}% of {} frames", 100.0 * r.dynamics.both_feet_loaded_fraction, r.dynamics.double_support_frames)
           : std::string("no double support found")},
      {"foot events", fmt::format("from the {}; {} complete strides", r.dynamics.events_source, r.dynamics.strides.size())},
      {"force plates cover (every foot in stance on a plate)",
       r.dynamics.plate_coverage && r.dynamics.plate_coverage->window_s
           ? fmt::format("{:.2f}-{:.2f} s", (*r.dynamics.plate_coverage->window_s)[0], (*r.dynamics.plate_coverage->window_s)[1])
           : std::string("no plates or no such window")},
      {"residual force / torque RMS",
       fmt::format("{:.1f} N / {:.1f} N·m", r.dynamics.id.residual_force_rms_n, r.dynamics.id.residual_torque_rms_nm)},
      {"residual at its limit", fmt::format("{:.1f}% of steps", 100.0 * r.dynamics.id.residual_saturated_fraction)},
      {"total joint work (positive / negative / net / absolute)", fmt_work(r.energetics.total_work) + " J"},
      {"per kg",
       mass > 0 ? fmt::format("{:.2f} / {:.2f} J/kg", r.energetics.total_work.positive_j / mass, r.energetics.total_work.negative_j / mass)
                : std::string("n/a")},
      {"strides found", fmt::format("{}", r.energetics.strides.size())},
      {"consistency replay (every recovered load applied again)",
       r.dynamics.consistency ? consistency_replay_text(*r.dynamics.consistency) : std::string("not run")},
      {"replay through the contacts (torques feed-forward, weak residual)",
       r.dynamics.replay ? contact_replay_text(*r.dynamics.replay, (r.dynamics.track.frames() - 1) * r.dynamics.track.dt())
                         : std::string("not run")},
      {"total time", fmt::format("{:.2f} s", total_s)}};
  if (r.calibration)
    kv.insert(kv.begin() + 4, {"marker RMS before calibration", fmt::format("{:.2f} mm", r.calibration->marker_rms_m_start * 1e3)});
  h.key_values(kv);
  report::Table stages{{"stage", "seconds", "frames", "frames/s"}, {}};
  for (const StageTiming& s : r.stages)
    stages.rows.push_back({s.within_previous ? s.name + " (within the previous stage)" : s.name, fmt::format("{:.3f}", s.seconds),
                           fmt::format("{}", s.frames), fmt::format("{:.0f}", s.fps())});
  h.table(stages);

  h.heading("Quality gate");
  h.paragraph("Plausibility checks of the result ([quality] parameters). A failed check means the numbers describe the analysis's "
              "trouble, not the movement: hdm then exits with code 3 and writes nothing unless --accept-poor.");
  report::Table quality{{"check", "result", "value", "limit", "what was found"}, {}};
  for (const QualityCheck& c : r.quality.checks)
    quality.rows.push_back({c.code, c.passed ? "passed" : "FAILED", fmt::format("{:.4g}", c.value), c.limit, c.message});
  h.table(quality);

  h.heading("Diagnostics");
  std::vector<std::string> msgs;
  for (const auto& d : r.diagnostics.items())
    msgs.push_back(fmt::format("{}: {}", d.severity == Severity::kWarning ? "warning" : "note", d.message));
  h.diagnostics(msgs);

  // Joint angles.
  h.heading("Joint angles");
  h.paragraph("Every DOF from pose fitting (deg), in the sign convention of docs/model.md.");
  std::vector<LinePlot> angle_plots;
  for (int i = 0; i < model.dof_count(); ++i) {
    LinePlot p{model.dofs()[static_cast<std::size_t>(i)].name, "time (s)", "deg", {}, {}};
    Series s{"angle", r.fit.track.times_s(), {}, ""};
    for (const Pose& q : r.fit.track.poses) s.y.push_back(q.q[i] * deg);
    p.series.push_back(std::move(s));
    angle_plots.push_back(std::move(p));
  }
  h.raw_svg(report::svg_grid(angle_plots, 6, 180, 130));

  // Torques.
  h.heading("Joint torques");
  h.paragraph("Generalized torque per DOF from inverse dynamics (N·m).");
  std::vector<LinePlot> torque_plots;
  for (int i = 0; i < model.dof_count(); ++i) {
    LinePlot p{model.dofs()[static_cast<std::size_t>(i)].name, "time (s)", "N·m", {}, {}};
    p.series.push_back({"torque", r.dynamics.id.time_s, column(r.dynamics.id.tau_nm, i), ""});
    torque_plots.push_back(std::move(p));
  }
  h.raw_svg(report::svg_grid(torque_plots, 6, 180, 130));

  // Ground forces.
  h.heading("Ground reaction forces");
  const bool residual_support =
      r.dynamics.plates_at_frames.empty() && std::all_of(r.dynamics.id.grf_W.begin(), r.dynamics.id.grf_W.end(),
                                                         [](const Eigen::MatrixXd& g) { return g.cwiseAbs().maxCoeff() < 1e-9; });
  const std::string source = r.dynamics.id.distributed_ground.empty()
                                 ? "from the foot-ground contact forces"
                                 : "from the distributed contact model (the whole-body wrench shared over the sole points near the floor)";
  h.paragraph(residual_support
                  ? "No foot forces: the pelvis residual carried the body (--support residual); its forces are under Residuals."
              : r.dynamics.plate_comparison
                  ? fmt::format("Per foot, {} (N); stance shaded. Dashed: the trial's force plates "
                                "(not used), each given to the foot standing nearest its centre of pressure; per-foot vertical RMSE "
                                "{:.0f} N = {:.1f}% of body weight over {} samples.",
                                source, r.dynamics.plate_comparison->vertical_rmse_n,
                                100.0 * r.dynamics.plate_comparison->vertical_rmse_over_weight, r.dynamics.plate_comparison->samples)
              : r.dynamics.plates_at_frames.empty() ? fmt::format("Per foot, {} (N); stance shaded.", source)
                                                    : std::string("Per foot, the measured force plates applied to the feet (N)."));
  for (std::size_t g = 0; g < r.dynamics.id.foot_names.size(); ++g) {
    LinePlot p{fmt::format("{}", r.dynamics.id.foot_names[g]), "time (s)", "force (N)", {}, {}};
    p.shaded_x = stance_ranges(r.dynamics.id.time_s, r.dynamics.id.grf_W[g], 0.05 * r.dynamics.id.weight_n);
    p.series.push_back({"vertical", r.dynamics.id.time_s, column(r.dynamics.id.grf_W[g], 2), ""});
    p.series.push_back({"anterior-posterior (y)", r.dynamics.id.time_s, column(r.dynamics.id.grf_W[g], 1), ""});
    p.series.push_back({"medio-lateral (x)", r.dynamics.id.time_s, column(r.dynamics.id.grf_W[g], 0), ""});
    if (r.dynamics.plate_comparison && g < r.dynamics.plate_comparison->measured_vertical_n.size()) {
      const Eigen::VectorXd& m = r.dynamics.plate_comparison->measured_vertical_n[g];
      p.series.push_back(
          {"plates, vertical (measured)", r.dynamics.id.time_s, std::vector<double>(m.data(), m.data() + m.size()), "dashed"});
    }
    h.raw_svg(report::svg_line_plot(p, 1000, 280));
  }
  if (!r.dynamics.plates_at_frames.empty()) {
    LinePlot p{"force plates (vertical)", "time (s)", "force (N)", {}, {}};
    for (std::size_t i = 0; i < r.dynamics.plates_at_frames.size(); ++i) {
      Series s{fmt::format("plate {}", i + 1), {}, {}, "dashed"};
      for (int k = 0; k < r.dynamics.plates_at_frames[i].samples(); ++k) {
        s.x.push_back(r.dynamics.track.time_s(k));
        s.y.push_back(r.dynamics.plates_at_frames[i].force_W[static_cast<std::size_t>(k)].z());
      }
      p.series.push_back(std::move(s));
    }
    h.raw_svg(report::svg_line_plot(p, 1000, 280));
  }

  // Residuals.
  h.heading("Residuals");
  h.paragraph(
      "The pelvis-world residual joint: forces (N) along world x, y, z and torques (N·m) about the pelvis axes; limits in the parameters "
      "below.");
  {
    LinePlot f{"residual forces", "time (s)", "N", {}, {}};
    LinePlot t{"residual torques", "time (s)", "N·m", {}, {}};
    for (int i = 0; i < 3; ++i)
      f.series.push_back({kResidualDofNames[static_cast<std::size_t>(i)], r.dynamics.id.time_s, column(r.dynamics.id.residual, i), ""});
    for (int i = 3; i < 6; ++i)
      t.series.push_back({kResidualDofNames[static_cast<std::size_t>(i)], r.dynamics.id.time_s, column(r.dynamics.id.residual, i), ""});
    h.raw_svg(report::svg_line_plot(f, 1000, 240));
    h.raw_svg(report::svg_line_plot(t, 1000, 240));
    LinePlot e{"pelvis distance from its fitted pose", "time (s)", "m / rad", {}, {}};
    const std::vector<double> tt = r.dynamics.track.times_s();
    std::vector<double> pe(r.dynamics.id.pelvis_position_error_m.data(),
                           r.dynamics.id.pelvis_position_error_m.data() + r.dynamics.id.pelvis_position_error_m.size());
    std::vector<double> oe(r.dynamics.id.pelvis_orientation_error_rad.data(),
                           r.dynamics.id.pelvis_orientation_error_rad.data() + r.dynamics.id.pelvis_orientation_error_rad.size());
    e.series.push_back({"position (m)", tt, pe, ""});
    e.series.push_back({"orientation (rad)", tt, oe, ""});
    h.raw_svg(report::svg_line_plot(e, 1000, 240));
  }

  // Power and work.
  h.heading("Joint power");
  {
    LinePlot p{"total joint power", "time (s)", "W", {}, {}};
    std::vector<double> tp(r.energetics.total_power_w.data(), r.energetics.total_power_w.data() + r.energetics.total_power_w.size());
    p.series.push_back({"sum over joints", r.power.time_s, tp, ""});
    if (r.energetics.residual_power_w.size() > 0) {
      std::vector<double> rp(r.energetics.residual_power_w.data(),
                             r.energetics.residual_power_w.data() + r.energetics.residual_power_w.size());
      p.series.push_back({"residual", r.power.time_s, rp, "dashed"});
    }
    h.raw_svg(report::svg_line_plot(p, 1000, 260));
    LinePlot lower{"lower-limb joint power", "time (s)", "W", {}, {}};
    for (std::size_t j = 0; j < r.power.joint_names.size(); ++j) {
      const std::string& n = r.power.joint_names[j];
      if (n.starts_with("hip") || n.starts_with("knee") || n.starts_with("ankle"))
        lower.series.push_back({n, r.power.time_s, column(r.energetics.joint_power_w, static_cast<Eigen::Index>(j)), ""});
    }
    h.raw_svg(report::svg_line_plot(lower, 1000, 300));
  }
  h.heading("Work by joint");
  {
    BarChart b{"work over the trial", "J", r.power.joint_names, {"positive", "negative"}, {{}, {}}};
    report::Table t{{"joint", "positive (J)", "negative (J)", "net (J)", "absolute (J)", "positive (J/kg)"}, {}};
    for (std::size_t j = 0; j < r.power.joint_names.size(); ++j) {
      const Work& w = r.energetics.joint_work[j];
      b.values[0].push_back(w.positive_j);
      b.values[1].push_back(w.negative_j);
      t.rows.push_back({r.power.joint_names[j], fmt::format("{:.2f}", w.positive_j), fmt::format("{:.2f}", w.negative_j),
                        fmt::format("{:.2f}", w.net_j), fmt::format("{:.2f}", w.absolute_j),
                        mass > 0 ? fmt::format("{:.3f}", w.positive_j / mass) : std::string("")});
    }
    h.raw_svg(report::svg_bar_chart(b, 1000, 340));
    h.table(t);
    if (!r.energetics.strides.empty()) {
      report::Table s{{"stride", "side", "start (s)", "end (s)", "positive (J)", "negative (J)", "net (J)"}, {}};
      for (std::size_t i = 0; i < r.energetics.strides.size(); ++i) {
        const Stride& st = r.energetics.strides[i];
        const Work& w = r.energetics.total_work_per_stride[i];
        s.rows.push_back({fmt::format("{}", i + 1), st.side, fmt::format("{:.3f}", st.start_s), fmt::format("{:.3f}", st.end_s),
                          fmt::format("{:.1f}", w.positive_j), fmt::format("{:.1f}", w.negative_j), fmt::format("{:.1f}", w.net_j)});
      }
      h.table(s);
    }
  }

  // Markers.
  h.heading("Marker residuals");
  {
    BarChart b{"per-marker RMS distance, model to measured", "mm", r.fit.marker_names, {"RMS"}, {{}}};
    for (double v : r.fit.per_marker_rms_m) b.values[0].push_back(std::isfinite(v) ? v * 1e3 : 0.0);
    h.raw_svg(report::svg_bar_chart(b, 1000, 320));
    LinePlot p{"marker distance over time (RMS over markers)", "time (s)", "mm", {}, {}};
    Series s{"RMS", r.fit.track.times_s(), {}, ""};
    for (Eigen::Index k = 0; k < r.fit.marker_distance_m.rows(); ++k) {
      double ss = 0.0;
      int n = 0;
      for (Eigen::Index m = 0; m < r.fit.marker_distance_m.cols(); ++m) {
        const double d = r.fit.marker_distance_m(k, m);
        if (std::isfinite(d)) {
          ss += d * d;
          ++n;
        }
      }
      s.y.push_back(n > 0 ? std::sqrt(ss / n) * 1e3 : std::nan(""));
    }
    p.series.push_back(std::move(s));
    h.raw_svg(report::svg_line_plot(p, 1000, 240));
  }

  if (r.dynamics.replay && r.dynamics.consistency) {
    h.heading("Forward replays");
    h.paragraph(
        "The recovered torques replayed from the first frame with no motors (paper steps 3 and 5). Consistency: with the recovered "
        "ground loads and residual applied again where they acted, no contacts, and a servo of at most dynamics.replay_servo_limit_nm per "
        "DOF toward the recovered motion (open loop a loaded toe buckles under a prescribed push); it must follow the whole trial. "
        "Through the contacts: the torques "
        "feed-forward on the real feet with the same weak pelvis residual as contact-mode inverse dynamics.");
    auto drift = [](const ReplayResult& rp, const char* label) {
      const int n = rp.frames_replayed;
      std::vector<double> t(rp.time_s.begin(), rp.time_s.begin() + n);
      std::vector<double> d(rp.drift_rms_rad.data(), rp.drift_rms_rad.data() + n);
      std::vector<double> pd(rp.pelvis_drift_m.data(), rp.pelvis_drift_m.data() + n);
      LinePlot p{label, "time (s)", "rad / m", {}, {}};
      p.series.push_back({"angle drift RMS over DOF (rad)", t, d, ""});
      p.series.push_back({"pelvis drift (m)", t, pd, ""});
      return p;
    };
    h.raw_svg(report::svg_grid({drift(*r.dynamics.consistency, "consistency replay"), drift(*r.dynamics.replay, "through the contacts")}, 2,
                               560, 240));
  }

  h.heading("Model and parameters");
  h.paragraph(fmt::format("{} segments, {} joints, {} DOF, {} markers, {:.1f} kg.", model.segments().size(), model.joints().size(),
                          model.dof_count(), model.markers().size(), mass));
  h.preformatted(format_params(params));
  h.preformatted(format_model(r.spec));
  h.footer(fmt::format("hdm {} — {}", kVersion, command_line));
  h.write(path);
}

}  // namespace hdm
