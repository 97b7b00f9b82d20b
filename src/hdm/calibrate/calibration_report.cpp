#include "hdm/calibrate/calibration_report.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "hdm/core/version.h"

namespace hdm {

nlohmann::json calibration_report_json(const CalibrationResult& r, const std::string& trial, const std::string& static_trial,
                                       const std::string& model_out) {
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json per_marker = nlohmann::json::object();
  for (const auto& [name, v] : r.per_marker_rms_m) per_marker[name] = finite_or_null(v);
  nlohmann::json by_round = nlohmann::json::array();
  for (double v : r.rms_by_round_m) by_round.push_back(finite_or_null(v));
  nlohmann::json centres = nlohmann::json::array();
  for (const JointCentreFit& c : r.joint_centres)
    centres.push_back({{"joint", c.joint}, {"rule", c.rule}, {"frames", c.frames}, {"rms_m", finite_or_null(c.rms_m)}, {"max_m", finite_or_null(c.max_m)}});
  nlohmann::json pulls = nlohmann::json::object();
  for (const auto& [factor, sources] : r.bound_pulls) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [source, share] : sources) list.push_back({{"source", source}, {"share", share}});
    pulls[factor] = list;
  }
  return {{"hdm_version", kVersion},
          {"trial", trial},
          {"static_trial", static_trial.empty() ? nlohmann::json(nullptr) : nlohmann::json(static_trial)},
          {"model", model_out},
          {"iterations", r.iterations},
          {"marker_rms_m_start", finite_or_null(r.marker_rms_m_start)},
          {"marker_rms_m", finite_or_null(r.marker_rms_m)},
          {"marker_rms_m_by_round", by_round},
          {"marker_max_m", r.final_fit.marker_max_m},
          {"per_marker_rms_m", per_marker},
          {"segment_lengths_m", r.segment_lengths_m},
          {"segment_lengths_m_start", r.segment_lengths_m_start},
          {"scale_factors", r.scale_factors},
          {"mass_kg", r.mass_kg},
          {"height_m", r.height_m},
          {"unplaced_markers", r.unplaced_markers},
          {"static_marker_rms_m", finite_or_null(r.static_marker_rms_m)},
          {"joint_centres", centres},
          {"released_joints", r.released_joints},
          {"bound_pulls", pulls},
          {"seconds", r.seconds},
          {"diagnostics", to_json(r.diagnostics)}};
}

}  // namespace hdm
