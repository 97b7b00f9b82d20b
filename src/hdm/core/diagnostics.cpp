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

std::vector<WarningGroup> ranked_warnings(const Diagnostics& diagnostics) {
  // Most doubtful first; codes not listed follow in the order they were raised. A replay that fell
  // and joints pinned at their stops come right after the torques no person makes: they say the
  // motion or the model is not what the numbers assume.
  static constexpr std::array<std::string_view, 19> kOrder{
      "id.residual_saturated", "id.torque_bound",   "id.beyond_range",  "replay.fell",      "dof_at_stop",
      "body_mass_vs_plates",   "mass_plausibility", "not_settled",      "marker_absent",    "scale_at_bound",
      "plates.foot_missed",    "id.motor_limit",    "id.tracking",      "segment_unmarked", "marker_jump",
      "marker_gap",            "nonfinite_samples", "mass_from_volume", "marker_unplaced"};
  std::vector<WarningGroup> groups;
  std::vector<std::size_t> rank;
  for (const Diagnostic& d : diagnostics.items()) {
    if (d.severity != Severity::kWarning) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const WarningGroup& g) { return g.code == d.code; });
    if (it == groups.end()) {
      groups.push_back({d.code, d.message, 0});
      rank.push_back(static_cast<std::size_t>(std::find(kOrder.begin(), kOrder.end(), d.code) - kOrder.begin()));
      it = groups.end() - 1;
    }
    ++it->count;
  }
  std::vector<std::size_t> order(groups.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rank[a] < rank[b]; });
  std::vector<WarningGroup> out;
  for (std::size_t i : order) out.push_back(groups[i]);
  return out;
}

std::string warnings_digest(const Diagnostics& diagnostics, std::size_t max_lines, const std::string& where) {
  const std::vector<WarningGroup> groups = ranked_warnings(diagnostics);
  const std::size_t total = diagnostics.count(Severity::kWarning);
  std::string out;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < groups.size() && i < max_lines; ++i) {
    const WarningGroup& g = groups[i];
    std::string message = g.first_message;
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
