// report.html of `hdm analyze`: every figure of the analysis on one self-contained page.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <tuple>

#include "hdm/core/version.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/report/html.h"
#include "hdm/report/stick_figure.h"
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


constexpr const char* kLeftColour = "#D7191C";   // left red
constexpr const char* kRightColour = "#1A9641";  // right green
constexpr const char* kMidlineColour = "#333333";

const char* side_colour(const std::string& side) { return side == "left" ? kLeftColour : kRightColour; }

// The world axis a horizontal direction is nearest, e.g. "+x", or its components when it lies between.
std::string axis_name(const Vec3& d) {
  const char* names[] = {"x", "y"};
  for (int a = 0; a < 2; ++a)
    if (std::abs(d[a]) > 0.97) return fmt::format("{}{}", d[a] > 0 ? "+" : "-", names[a]);
  return fmt::format("({:.2f}, {:.2f}, 0)", d.x(), d.y());
}

std::vector<double> along(const Eigen::MatrixXd& f, const Vec3& axis) {
  std::vector<double> v(static_cast<std::size_t>(f.rows()));
  for (Eigen::Index k = 0; k < f.rows(); ++k) v[static_cast<std::size_t>(k)] = f.row(k).dot(axis);
  return v;
}

// The walking direction: the strides' mean, else the pelvis's travel, else +y (the model's forward).
Vec3 walking_direction(const AnalysisResult& r) {
  Vec3 sum = Vec3::Zero();
  for (const StrideParameters& s : r.gait.strides) sum += s.progression_W;
  if (sum.norm() > 1e-6) return sum.normalized();
  const PoseTrack& t = r.dynamics.track;
  if (t.frames() > 1) {
    Vec3 travel = t.poses.back().root_position_W - t.poses.front().root_position_W;
    travel.z() = 0;
    if (travel.norm() > 0.2) return travel.normalized();
  }
  return Vec3::UnitY();
}

std::string stat_text(const GaitStat& s, const char* spec) {
  if (s.n == 0) return "";
  std::string out = fmt::format(fmt::runtime(spec), s.mean);
  if (std::isfinite(s.sd)) out += " ± " + fmt::format(fmt::runtime(spec), s.sd);
  return out + fmt::format(" ({})", s.n);
}

std::vector<double> percents() {
  std::vector<double> p(kGaitCyclePoints);
  for (int i = 0; i < kGaitCyclePoints; ++i) p[static_cast<std::size_t>(i)] = i;
  return p;
}

// One quantity over the gait cycle: each side's mean with a band of +-1 SD, the vendor's mean dashed,
// each side's mean foot off as a dashed vertical line.
LinePlot gait_plot(const AnalysisResult& r, const std::string& quantity, const std::string& title, const std::string& y_label) {
  LinePlot p{title, "gait cycle (%)", y_label};
  p.x_min = 0;
  p.x_max = 100;
  const std::vector<double> x = percents();
  for (const char* side : {"left", "right"}) {
    const GaitCurve* c = r.gait.find(quantity, side);
    if (c == nullptr) continue;
    Series s{side, x, c->mean, "", side_colour(side)};
    s.band_low.resize(x.size());
    s.band_high.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) s.band_low[i] = c->mean[i] - c->sd[i], s.band_high[i] = c->mean[i] + c->sd[i];
    p.series.push_back(std::move(s));
    const double off = r.gait.side(side).foot_off_percent.mean;
    if (std::isfinite(off)) p.markers.push_back({off, side_colour(side), "FO"});
  }
  if (r.vendor)
    for (const char* side : {"left", "right"})
      if (const VendorCurve* v = r.vendor->find(quantity, side))
        p.series.push_back({fmt::format("{} {}", r.vendor->vendor == "Vicon Plug-in Gait" ? "PiG" : r.vendor->vendor, side), x,
                            v->curve.mean, "dashed", side_colour(side)});
  return p;
}

// The poses' stick figures at four events of one stride, side and front views, with each foot's
// ground force drawn from its centre of pressure (0.5 m per body weight).
std::string body_views(const AnalysisResult& r) {
  const GaitAnalysis& g = r.gait;
  const StrideParameters* stride = nullptr;
  for (const StrideParameters& s : g.strides)
    if (std::isfinite(s.foot_off_percent) && (stride == nullptr || (s.stride.side == "right" && stride->stride.side != "right")))
      stride = &s;
  if (stride == nullptr) return "";
  const BodyModel& model = *r.model;
  const PoseTrack& track = r.dynamics.track;
  const IdResult& id = r.dynamics.id;
  const double t0 = stride->stride.start_s, T = stride->stride_time_s, off = stride->foot_off_percent / 100.0;
  const std::string side = stride->stride.side;
  const std::pair<const char*, double> events[] = {{"foot strike", 0.0},
                                                   {"mid-stance", 0.5 * off},
                                                   {"foot off", off},
                                                   {"mid-swing", off + 0.5 * (1.0 - off)}};
  const Vec3 d = stride->progression_W, left = Vec3::UnitZ().cross(d);
  const double weight = id.weight_n > 0 ? id.weight_n : 1.0;
  std::vector<report::StickPanel> side_views, front_views;
  for (const auto& [name, phase] : events) {
    const int k = std::clamp(static_cast<int>(std::lround((t0 + phase * T - track.start_s) * track.rate_hz)), 0, track.frames() - 1);
    const SegmentPoses sp = forward_kinematics(model, track.poses[static_cast<std::size_t>(k)]);
    // Each segment's proximal point: the centre of the joint it hangs from (the root: its centre).
    std::vector<Vec3> proximal(model.segments().size());
    proximal[static_cast<std::size_t>(model.root_segment())] = sp.p_W[static_cast<std::size_t>(model.root_segment())];
    std::vector<bool> has_child(model.segments().size(), false);
    for (const Joint& j : model.joints()) {
      proximal[static_cast<std::size_t>(j.child)] = joint_anchor_from_child_W(j, sp);
      has_child[static_cast<std::size_t>(j.parent)] = true;
    }
    std::vector<std::pair<Vec3, Vec3>> bones;
    std::vector<std::string> colours;
    auto colour_of = [&](int segment) {
      const std::string& n = model.segments()[static_cast<std::size_t>(segment)].name;
      return n.ends_with("_l") ? kLeftColour : n.ends_with("_r") ? kRightColour : kMidlineColour;
    };
    for (const Joint& j : model.joints()) {
      bones.emplace_back(proximal[static_cast<std::size_t>(j.parent)], proximal[static_cast<std::size_t>(j.child)]);
      colours.push_back(colour_of(j.child));
    }
    for (std::size_t s = 0; s < model.segments().size(); ++s) {
      if (has_child[s] || static_cast<int>(s) == model.root_segment()) continue;  // a leaf: to its far end
      bones.emplace_back(proximal[s], 2.0 * sp.p_W[s] - proximal[s]);
      colours.push_back(colour_of(static_cast<int>(s)));
    }
    const int step = std::clamp(k, 0, id.steps() - 1);
    const Vec3 pelvis = sp.p_W[static_cast<std::size_t>(model.root_segment())];
    report::StickPanel sv{fmt::format("{} ({:.0f}%)", name, 100.0 * phase), {}, {}, pelvis.dot(d)};
    report::StickPanel fv{fmt::format("{}, front", name), {}, {}, pelvis.dot(left)};
    for (std::size_t b = 0; b < bones.size(); ++b) {
      const auto& [a, e] = bones[b];
      sv.lines.push_back({a.dot(d), a.z(), e.dot(d), e.z(), colours[b], 3.0});
      fv.lines.push_back({a.dot(left), a.z(), e.dot(left), e.z(), colours[b], 3.0});
    }
    for (std::size_t f = 0; f < id.foot_names.size() && step >= 0 && id.steps() > 0; ++f) {
      const Vec3 force = id.grf_W[f].row(step).transpose();
      const Vec3 cop = id.cop_W[f].row(step).transpose();
      if (!cop.allFinite() || force.norm() < 0.02 * weight) continue;
      const Vec3 tip = cop + force * (0.5 / weight);
      sv.arrows.push_back({cop.dot(d), cop.z(), tip.dot(d), tip.z(), "#0072B2", 2.0});
      fv.arrows.push_back({cop.dot(left), cop.z(), tip.dot(left), tip.z(), "#0072B2", 2.0});
    }
    side_views.push_back(std::move(sv));
    front_views.push_back(std::move(fv));
  }
  std::vector<report::StickPanel> panels = side_views;
  panels.insert(panels.end(), front_views.begin(), front_views.end());
  return report::svg_stick_figures(panels, 4, 250, 300,
                                   fmt::format("The body at four events of a {} stride ({:.2f}-{:.2f} s)", side, t0, t0 + T));
}

}  // namespace

void write_analysis_report(const std::string& path, const AnalysisResult& r, const Params& params, const std::string& trial_path,
                           const std::string& command_line) {
  const BodyModel& model = *r.model;
  const double mass = model.total_mass_kg();
  report::Html h(fmt::format("hdm gait analysis: {}", std::filesystem::path(trial_path).filename().string()));
  const double deg = 180.0 / std::numbers::pi;
  const Vec3 forward = walking_direction(r), leftward = Vec3::UnitZ().cross(forward);

  if (!r.quality.passed()) {
    std::vector<std::string> lines;
    for (const QualityCheck* c : r.quality.failures()) lines.push_back(fmt::format("{}: {}", c->code, c->message));
    h.alert(r.quality.accepted_poor ? "POOR RESULT, written because of --accept-poor: these numbers fail the quality gate"
                                    : "POOR RESULT: these numbers fail the quality gate",
            lines);
  }

  // 1. One screen: who, what, the verdict, the gait numbers, the warnings that matter.
  h.heading("Summary");
  {
    const std::size_t failed = r.quality.failures().size();
    std::vector<std::pair<std::string, std::string>> kv{
        {"trial", trial_path},
        {"subject", fmt::format("{:.1f} kg ({}), model height {:.2f} m", mass, r.body_mass.source, model.reference_height_m())},
        {"recording", fmt::format("{} frames at {:g} Hz ({:.2f} s), marker RMS {:.1f} mm", r.fit.frames(), r.fit.track.rate_hz,
                                  r.fit.frames() / r.fit.track.rate_hz, r.fit.marker_rms_m * 1e3)},
        {"quality", failed == 0 ? fmt::format("passed all {} checks of the quality gate", r.quality.checks.size())
                                : fmt::format("FAILED {} of {} checks (see Quality gate)", failed, r.quality.checks.size())},
        {"ground forces", fmt::format("{} support; mean vertical force / body weight {:.3f}", support_name(r.dynamics.id.support),
                                      r.dynamics.id.mean_vertical_grf_over_weight)},
        {"foot events", r.dynamics.events_source.empty() ? std::string("none (the motion is not gait)")
                                                          : fmt::format("from the {} ({}); {} complete strides ({} left, {} right)",
                                                                        r.dynamics.events_source,
                                                                        r.dynamics.events_source == "trial" ? "the C3D's events"
                                                                                                            : "kinematics, Zeni et al. 2008",
                                                                        r.gait.strides.size(), r.gait.left.stride_time_s.n,
                                                                        r.gait.right.stride_time_s.n)},
        {"walking direction", fmt::format("{} (world frame, z up)", axis_name(forward))}};
    h.key_values(kv);
    if (r.gait.strides.empty()) {
      h.paragraph(fmt::format("No gait numbers: {}.", r.gait.note));
    } else {
      report::Table st{{"spatiotemporal (mean ± SD (strides))", "left", "right", "both"}, {}};
      const struct {
        const char* label;
        GaitStat Spatiotemporal::* field;
        const char* spec;
      } rows[] = {{"walking speed (m/s)", &Spatiotemporal::speed_m_s, "{:.2f}"},
                  {"cadence (steps/min)", &Spatiotemporal::cadence_steps_per_min, "{:.1f}"},
                  {"stride time (s)", &Spatiotemporal::stride_time_s, "{:.3f}"},
                  {"stride length (m)", &Spatiotemporal::stride_length_m, "{:.3f}"},
                  {"step length (m)", &Spatiotemporal::step_length_m, "{:.3f}"},
                  {"step width (m)", &Spatiotemporal::step_width_m, "{:.3f}"},
                  {"stance (% of stride)", &Spatiotemporal::stance_percent, "{:.1f}"},
                  {"swing (% of stride)", &Spatiotemporal::swing_percent, "{:.1f}"},
                  {"double support (% of stride)", &Spatiotemporal::double_support_percent, "{:.1f}"},
                  {"foot progression (deg, toe-out +)", &Spatiotemporal::foot_progression_deg, "{:.1f}"}};
      for (const auto& row : rows)
        st.rows.push_back({row.label, stat_text(r.gait.left.*row.field, row.spec), stat_text(r.gait.right.*row.field, row.spec),
                           stat_text(r.gait.both.*row.field, row.spec)});
      h.table(st);
    }
    const std::vector<WarningGroup> groups = ranked_warnings(r.diagnostics);
    if (!groups.empty()) {
      std::vector<std::string> lines;
      for (std::size_t i = 0; i < groups.size() && i < 5; ++i) {
        std::string line = groups[i].first_message;
        if (groups[i].count > 1) line += fmt::format(" (and {} more like it)", groups[i].count - 1);
        lines.push_back(line);
      }
      const std::size_t total = r.diagnostics.count(Severity::kWarning);
      h.warnings(fmt::format("The warnings that matter most ({} of {}; all under Diagnostics)", std::min<std::size_t>(5, groups.size()),
                             total),
                 lines);
    }
  }

  // 2. The sagittal page.
  const std::string cycle_note = fmt::format(
      "Normalised to the gait cycle (0% = foot strike, 100% = the next strike of the same foot): mean ± 1 SD over {} left and {} right "
      "strides; left red, right green; the dashed vertical lines are each side's mean foot off (FO).{}",
      r.gait.left.stride_time_s.n, r.gait.right.stride_time_s.n,
      r.vendor ? fmt::format(" Dashed curves: {} from the C3D (PiG).", r.vendor->vendor) : std::string());
  if (!r.gait.strides.empty()) {
    h.heading("Sagittal plane: hip, knee, ankle");
    h.paragraph("Angles (deg; flexion and dorsiflexion +), moments (N·m/kg: the generalized torque of the flexion or dorsiflexion DOF "
                "over body mass, flexion +, so an extensor or plantarflexor moment is negative) and joint powers (W/kg, T·ω over all "
                "axes of the joint: generation +).");
    std::vector<LinePlot> plots;
    for (const auto& [joint, dof, label] : {std::tuple{"hip", "hip_flexion", "hip flexion"}, std::tuple{"knee", "knee_flexion", "knee flexion"},
                                            std::tuple{"ankle", "ankle_dorsiflexion", "ankle dorsiflexion"}}) {
      plots.push_back(gait_plot(r, fmt::format("{}_angle", dof), fmt::format("{} angle", label), "deg"));
      plots.push_back(gait_plot(r, fmt::format("{}_moment", dof), fmt::format("{} moment", label), "N·m/kg"));
      plots.push_back(gait_plot(r, fmt::format("{}_joint_power", joint), fmt::format("{} power", joint), "W/kg"));
    }
    h.raw_svg(report::svg_grid(plots, 3, 340, 250), cycle_note);
    if (r.vendor) {
      h.heading(fmt::format("Beside {}", r.vendor->vendor), 3);
      h.paragraph(r.vendor->convention);
      h.paragraph("r and RMSE over every (stride, % of cycle) pair where both have a value; Plug-in Gait's kinetics exist only while a "
                  "foot is on a force plate.");
      report::Table t{{"quantity", "side", "their point", "r", "RMSE", "unit", "pairs"}, {}};
      for (const VendorCurve& v : r.vendor->curves)
        t.rows.push_back({v.quantity, v.side, fmt::format("{} {}{}", v.label, static_cast<char>('X' + v.component), v.sign < 0 ? " (sign flipped)" : ""),
                          std::isfinite(v.r) ? fmt::format("{:.3f}", v.r) : std::string("n/a"),
                          std::isfinite(v.rmse) ? fmt::format("{:.3f}", v.rmse) : std::string("n/a"), v.curve.unit,
                          fmt::format("{}", v.pairs)});
      h.table(t);
    }

    // 3. Ground forces over the cycle.
    h.heading("Ground reaction forces");
    h.paragraph(fmt::format("Each foot's ground reaction force over its own stride, in % of body weight: vertical, anterior-posterior "
                            "(along the stride's walking direction, + forward: braking is negative, propulsion positive) and "
                            "medio-lateral (+ toward the other foot, medial). {}",
                            cycle_note));
    h.raw_svg(report::svg_grid({gait_plot(r, "grf_vertical", "vertical", "%BW"), gait_plot(r, "grf_anterior", "anterior-posterior", "%BW"),
                                gait_plot(r, "grf_medial", "medio-lateral (+ medial)", "%BW")},
                               3, 340, 250));
  } else {
    h.heading("Ground reaction forces");
  }
  // Ground forces over time.
  h.heading("Ground reaction forces over time", 3);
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
    p.series.push_back({fmt::format("anterior-posterior (+ forward, {})", axis_name(forward)), r.dynamics.id.time_s,
                        along(r.dynamics.id.grf_W[g], forward), ""});
    p.series.push_back({fmt::format("medio-lateral (+ to the walker's left, {})", axis_name(leftward)), r.dynamics.id.time_s,
                        along(r.dynamics.id.grf_W[g], leftward), ""});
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


  if (!r.gait.strides.empty()) {
    h.heading("Frontal and transverse planes");
    h.paragraph("Pelvis angles in the world frame (fit_output.h: tilt = posterior tilt +, list = right side down +, rotation = to the "
                "left +, relative to each stride's walking direction); joint angles in hdm's convention (docs/model.md).");
    h.raw_svg(report::svg_grid({gait_plot(r, "pelvis_list_angle", "pelvis list", "deg"), gait_plot(r, "hip_adduction_angle", "hip adduction", "deg"),
                                gait_plot(r, "hip_adduction_moment", "hip adduction moment", "N·m/kg"),
                                gait_plot(r, "pelvis_rotation_angle", "pelvis rotation", "deg"),
                                gait_plot(r, "hip_rotation_angle", "hip rotation", "deg"), gait_plot(r, "knee_rotation_angle", "knee rotation", "deg")},
                               3, 340, 230),
              cycle_note);
    h.heading("Trunk and upper body");
    h.raw_svg(report::svg_grid({gait_plot(r, "pelvis_tilt_angle", "pelvis tilt", "deg"), gait_plot(r, "lumbar_flexion_angle", "lumbar flexion", "deg"),
                                gait_plot(r, "lumbar_rotation_angle", "lumbar rotation", "deg"),
                                gait_plot(r, "shoulder_flexion_angle", "shoulder flexion", "deg"),
                                gait_plot(r, "shoulder_abduction_angle", "shoulder abduction", "deg"),
                                gait_plot(r, "elbow_flexion_angle", "elbow flexion", "deg")},
                               3, 340, 230),
              cycle_note);
    const std::string views = body_views(r);
    if (!views.empty()) {
      h.heading("The body at key events");
      h.paragraph("The fitted poses drawn from the model's joint centres: side view (walking to the right) on top, front view (the walker "
                  "facing you) below; left red, right green; blue: each foot's ground reaction force from its centre of pressure, 0.5 m "
                  "per body weight.");
      h.raw_svg(views);
    }
    h.heading("Strides");
    report::Table t{{"side", "start (s)", "end (s)", "stride time (s)", "speed (m/s)", "stride length (m)", "step length (m)", "step width (m)",
                     "stance (%)", "double support (%)", "foot progression (deg)"},
                    {}};
    auto f = [](double v, const char* spec) { return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("n/a"); };
    for (const StrideParameters& s : r.gait.strides)
      t.rows.push_back({s.stride.side, f(s.stride.start_s, "{:.3f}"), f(s.stride.end_s, "{:.3f}"), f(s.stride_time_s, "{:.3f}"),
                        f(s.speed_m_s, "{:.2f}"), f(s.stride_length_m, "{:.3f}"), f(s.step_length_m, "{:.3f}"), f(s.step_width_m, "{:.3f}"),
                        f(s.stance_percent, "{:.1f}"), f(s.double_support_percent, "{:.1f}"), f(s.foot_progression_deg, "{:.1f}")});
    h.table(t);
    if (!r.gait.peaks.empty()) {
      report::Table pk{{"peak (mean ± SD (strides))", "left", "right"}, {}};
      std::vector<std::string> names;
      for (const GaitPeak& p : r.gait.peaks)
        if (std::find(names.begin(), names.end(), p.name) == names.end()) names.push_back(p.name);
      for (const std::string& n : names) {
        std::vector<std::string> row{n, "", ""};
        for (const GaitPeak& p : r.gait.peaks)
          if (p.name == n) row[p.side == "left" ? 1 : 2] = stat_text(p.value, "{:.2f}");
        pk.rows.push_back(row);
      }
      h.table(pk);
    }
  }

  // 4. The analysis's own figures.
  h.heading("Analysis figures");
  {
    const double total_s = r.total_seconds;
    std::vector<std::pair<std::string, std::string>> kv{
        {"marker RMS", fmt::format("{:.2f} mm (max {:.1f} mm)", r.fit.marker_rms_m * 1e3, r.fit.marker_max_m * 1e3)},
        {"support (what holds the body up)", std::string(support_name(r.dynamics.id.support))},
        {"mean vertical ground force / body weight", fmt::format("{:.3f}", r.dynamics.id.mean_vertical_grf_over_weight)},
        {"peak vertical ground force / body weight", fmt::format("{:.2f}", peak_vertical_grf_over_weight(r.dynamics.id))},
        {"both feet loaded in double support",
         r.dynamics.double_support_frames > 0
             ? fmt::format("{:.0f}% of {} frames", 100.0 * r.dynamics.both_feet_loaded_fraction, r.dynamics.double_support_frames)
             : std::string("no double support found")},
        {"force plates cover (every foot in stance on a plate)",
         r.dynamics.plate_coverage && r.dynamics.plate_coverage->window_s
             ? fmt::format("{:.2f}-{:.2f} s", (*r.dynamics.plate_coverage->window_s)[0], (*r.dynamics.plate_coverage->window_s)[1])
             : std::string("no plates or no such window")},
        {"residual force / torque RMS",
         fmt::format("{:.1f} N / {:.1f} N·m", r.dynamics.id.residual_force_rms_n, r.dynamics.id.residual_torque_rms_nm)},
        {"residual at its limit", fmt::format("{:.1f}% of steps", 100.0 * r.dynamics.id.residual_saturated_fraction)},
        {"total joint work (positive / negative / net / absolute)", fmt_work(r.energetics.total_work) + " J"},
        {"per kg", mass > 0 ? fmt::format("{:.2f} / {:.2f} J/kg", r.energetics.total_work.positive_j / mass,
                                          r.energetics.total_work.negative_j / mass)
                            : std::string("n/a")},
        {"consistency replay (every recovered load applied again)",
         r.dynamics.consistency ? consistency_replay_text(*r.dynamics.consistency) : std::string("not run")},
        {"replay through the contacts (torques feed-forward, weak residual)",
         r.dynamics.replay ? contact_replay_text(*r.dynamics.replay, (r.dynamics.track.frames() - 1) * r.dynamics.track.dt())
                           : std::string("not run")},
        {"total time", fmt::format("{:.2f} s", total_s)}};
    if (r.calibration)
      kv.insert(kv.begin() + 1, {"marker RMS before calibration", fmt::format("{:.2f} mm", r.calibration->marker_rms_m_start * 1e3)});
    h.key_values(kv);
    report::Table stages{{"stage", "seconds", "frames", "frames/s"}, {}};
    for (const StageTiming& s : r.stages)
      stages.rows.push_back({s.within_previous ? s.name + " (within the previous stage)" : s.name, fmt::format("{:.3f}", s.seconds),
                             fmt::format("{}", s.frames), fmt::format("{:.0f}", s.fps())});
    h.table(stages);
  }
  // Joint angles over time.
  h.heading("Every DOF over time");
  h.heading("Joint angles", 3);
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
  h.heading("Joint torques", 3);
  h.paragraph("Generalized torque per DOF from inverse dynamics (N·m).");
  std::vector<LinePlot> torque_plots;
  for (int i = 0; i < model.dof_count(); ++i) {
    LinePlot p{model.dofs()[static_cast<std::size_t>(i)].name, "time (s)", "N·m", {}, {}};
    p.series.push_back({"torque", r.dynamics.id.time_s, column(r.dynamics.id.tau_nm, i), ""});
    torque_plots.push_back(std::move(p));
  }
  h.raw_svg(report::svg_grid(torque_plots, 6, 180, 130));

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

  h.heading("Quality gate");
  h.paragraph("Plausibility checks of the result ([quality] parameters). A failed check means the numbers describe the analysis's "
              "trouble, not the movement: hdm then exits with code 3 and writes nothing unless --accept-poor.");
  report::Table quality{{"check", "result", "value", "limit", "what was found"}, {}};
  for (const QualityCheck& c : r.quality.checks)
    quality.rows.push_back({c.code, c.passed ? "passed" : "FAILED", fmt::format("{:.4g}", c.value), c.limit, c.message});
  h.table(quality);


  h.heading("Diagnostics");
  {
    std::vector<std::string> warnings, notes;
    for (const auto& d : r.diagnostics.items()) (d.severity == Severity::kWarning ? warnings : notes).push_back(d.message);
    h.diagnostics(warnings, notes);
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
