#include "hdm/core/diagnostics.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <string_view>

#include "hdm/core/error.h"

namespace hdm {

void Diagnostics::info(std::string code, std::string message, std::int64_t frame, std::string subject) {
  items_.push_back({Severity::kInfo, std::move(code), std::move(message), frame, std::move(subject)});
}

void Diagnostics::warn(std::string code, std::string message, std::int64_t frame, std::string subject) {
  if (strict_) throw Error(message + " (strict mode turns this warning into an error)");
  items_.push_back({Severity::kWarning, std::move(code), std::move(message), frame, std::move(subject)});
}

void Diagnostics::append(const Diagnostics& other) {
  for (const auto& d : other.items_) {
    // The same diagnostic from two stages (a calibration's last fit and the fit itself) says nothing new.
    const bool seen = std::any_of(items_.begin(), items_.end(), [&](const Diagnostic& e) {
      return e.severity == d.severity && e.code == d.code && e.message == d.message && e.frame == d.frame && e.subject == d.subject;
    });
    if (seen) continue;
    if (d.severity == Severity::kWarning) {
      warn(d.code, d.message, d.frame, d.subject);
    } else {
      items_.push_back(d);
    }
  }
}

std::size_t Diagnostics::count(Severity severity) const {
  return static_cast<std::size_t>(
      std::count_if(items_.begin(), items_.end(), [&](const Diagnostic& d) { return d.severity == severity; }));
}

std::string warnings_digest(const Diagnostics& diagnostics, std::size_t max_lines, const std::string& where) {
  // Most doubtful first; codes not listed follow in the order they were raised.
  static constexpr std::array<std::string_view, 18> kOrder{
      "id.residual_saturated", "id.torque_bound", "id.beyond_range", "body_mass_vs_plates", "mass_plausibility", "not_settled",
      "marker_absent",         "scale_at_bound",  "plates.foot_missed", "id.motor_limit",  "id.tracking",       "segment_unmarked",
      "marker_jump",           "marker_gap",      "nonfinite_samples", "replay.fell",      "mass_from_volume",  "marker_unplaced"};
  struct Group {
    std::string code, first;
    std::size_t count = 0, rank = 0;
  };
  std::vector<Group> groups;
  std::size_t total = 0;
  for (const Diagnostic& d : diagnostics.items()) {
    if (d.severity != Severity::kWarning) continue;
    ++total;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.code == d.code; });
    if (it == groups.end()) {
      const auto at = std::find(kOrder.begin(), kOrder.end(), d.code);
      groups.push_back({d.code, d.message, 0, static_cast<std::size_t>(at - kOrder.begin())});
      it = groups.end() - 1;
    }
    ++it->count;
  }
  std::stable_sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) { return a.rank < b.rank; });
  std::string out;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < groups.size() && i < max_lines; ++i) {
    const Group& g = groups[i];
    std::string message = g.first;
    if (message.size() > 220) message = message.substr(0, 217) + "...";
    out += "  warning: " + message;
    if (g.count > 1) out += " (and " + std::to_string(g.count - 1) + " more like it)";
    out += "\n";
    shown += g.count;
  }
  if (shown < total) out += "  " + std::to_string(total - shown) + " more warnings: " + where + "\n";
  return out;
}

nlohmann::json to_json(const Diagnostics& diagnostics) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : diagnostics.items()) {
    nlohmann::json j{{"severity", d.severity == Severity::kInfo ? "info" : "warning"},
                     {"code", d.code},
                     {"message", d.message}};
    if (d.frame >= 0) j["frame"] = d.frame;
    if (!d.subject.empty()) j["subject"] = d.subject;
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace hdm
