#pragma once
// The calibration report (`hdm calibrate --json` and <subject>_calibration.json): iterations,
// marker_rms_m, marker_rms_m_start, per_marker_rms_m, segment_lengths_m, mass_kg and more, with units
// in every key.
#include <nlohmann/json_fwd.hpp>

#include <string>

#include "hdm/calibrate/calibrate.h"

namespace hdm {

nlohmann::json calibration_report_json(const CalibrationResult& result, const std::string& trial, const std::string& static_trial,
                                       const std::string& model_out);

}  // namespace hdm
