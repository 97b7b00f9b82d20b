#include "hdm/core/diagnostics.h"

#include <nlohmann/json.hpp>

#include <algorithm>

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
