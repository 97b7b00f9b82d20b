#include "hdm/pipeline/analysis_output.h"

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/calibrate/calibration_report.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/model/model_file.h"

namespace hdm {

nlohmann::json analysis_summary(const AnalysisResult& r, const AnalysisContext& c) {
  nlohmann::json summary = analysis_summary_json(r, c.trial_path);
  add_provenance(summary, r.provenance);
  return summary;
}

void write_analysis(OutputFolder& out, const AnalysisResult& r, const Params& params, const AnalysisContext& c) {
  const std::string d = out.staging() + "/";
  const std::string named = out.target() + "/";
  write_model_file(r.spec, d + "subject.toml");  // the model used: calibrated, or as given
  if (r.calibration) {
    nlohmann::json cal = calibration_report_json(*r.calibration, c.trial_path, c.static_path, named + "subject.toml");
    add_provenance(cal, r.provenance);
    write_text_file(d + "subject_calibration.json", cal.dump(2) + "\n");
  }
  nlohmann::json ik = fit_summary_json(*r.model, r.fit, c.trial_path);
  add_provenance(ik, r.provenance);
  write_fit_outputs(d + "ik", *r.model, r.fit, c.trial_path, ik, r.coordinates);
  write_params_file(d + "ik", r.provenance);
  const DynamicsResult& dyn = r.dynamics;
  nlohmann::json id = id_summary_json(dyn, c.trial_path);
  add_provenance(id, r.provenance);
  write_id_outputs(d + "id", *r.model, dyn, id, r.coordinates);
  write_params_file(d + "id", r.provenance);
  write_sto(d + "power.sto", power_table(r.energetics, r.power));
  write_gait_cycle_csv(d + "gait_cycle.csv", r.gait);
  write_text_file(d + "summary.json", analysis_summary(r, c).dump(2) + "\n");
  write_params_file(out.staging(), r.provenance);
  write_analysis_report(d + "report.html", r, params, c.trial_path,
                        c.command_line.empty() ? "hdm analyze " + c.trial_path : c.command_line);
}

void write_analysis(const std::string& dir, const AnalysisResult& r, const Params& params, const AnalysisContext& c) {
  OutputFolder out(dir, {c.trial_path, c.static_path}, c.command_line);
  write_analysis(out, r, params, c);
  out.commit();
}

std::string analysis_text(const AnalysisResult& r, const AnalysisContext& c, const std::string& dir) {
  const IdResult& id = r.dynamics.id;
  std::string out = fmt::format("{}: {} frames at {:g} Hz, {:.1f} kg{}\n", c.trial_path, r.fit.frames(), r.fit.track.rate_hz,
                                r.model->total_mass_kg(), mass_source_note(r.body_mass));
  out += mass_check_text(r.diagnostics);
  if (r.calibration)
    out += fmt::format("calibration: marker RMS {:.2f} mm -> {:.2f} mm\n", r.calibration->marker_rms_m_start * 1e3,
                       r.calibration->marker_rms_m * 1e3);
  out += fmt::format("pose fitting: marker RMS {:.2f} mm\n", r.fit.marker_rms_m * 1e3);
  out += fmt::format(
      "inverse dynamics ({}): mean vertical ground force / weight {:.3f}, residual force RMS {:.1f} N, torque RMS {:.1f} N·m, at its "
      "limit {:.1f}% of steps\n",
      support_name(id.support), id.mean_vertical_grf_over_weight, id.residual_force_rms_n, id.residual_torque_rms_nm,
      100.0 * id.residual_saturated_fraction);
  out += ground_text(r.dynamics);
  out += replay_text(r.dynamics);
  out += fmt::format("work: positive {:.1f} J, negative {:.1f} J over {} strides\n", r.energetics.total_work.positive_j,
                     r.energetics.total_work.negative_j, r.energetics.strides.size());
  for (const StageTiming& s : r.stages)
    out += fmt::format("  {:<17} {:7.3f} s  {:8.0f} frames/s{}\n", s.name, s.seconds, s.fps(),
                       s.within_previous ? "  (within the previous stage)" : "");
  out += fmt::format("  {:<17} {:7.3f} s (wall)\n", "total", r.total_seconds);
  out += warnings_digest(r.diagnostics, 6, "report.html, summary.json");
  out += spatiotemporal_text(r.gait);
  out += fmt::format("report: {}\n", std::filesystem::absolute(dir + "/report.html").string());
  return out;
}

}  // namespace hdm
