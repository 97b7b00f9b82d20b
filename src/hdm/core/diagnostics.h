#pragma once
// Non-fatal data problems (gaps, jumping markers, saturated residuals, settings that were adjusted)
// are collected in a Diagnostics list attached to each result and shown in reports. With strict mode
// on, adding a warning throws hdm::Error instead, so a pipeline can refuse questionable data.
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hdm {

enum class Severity { kInfo, kWarning };

struct Diagnostic {
  Severity severity = Severity::kWarning;
  std::string code;     // stable machine-readable identifier, e.g. "marker_gap"
  std::string message;  // human-readable, names the frame/marker/file concerned
  std::int64_t frame = -1;  // first frame concerned, -1 when not tied to a frame
  std::string subject;      // marker, segment, joint or file concerned (may be empty)
};

class Diagnostics {
 public:
  explicit Diagnostics(bool strict = false) : strict_(strict) {}

  void info(std::string code, std::string message, std::int64_t frame = -1, std::string subject = {});
  // Records a warning; in strict mode throws hdm::Error carrying the message instead.
  void warn(std::string code, std::string message, std::int64_t frame = -1, std::string subject = {});
  // Adds the other's items, skipping any identical to one already here.
  void append(const Diagnostics& other);

  [[nodiscard]] const std::vector<Diagnostic>& items() const { return items_; }
  [[nodiscard]] std::size_t count(Severity severity) const;
  [[nodiscard]] bool strict() const { return strict_; }
  void set_strict(bool strict) { strict_ = strict; }

 private:
  bool strict_ = false;
  std::vector<Diagnostic> items_;
};

// The warnings that matter most, for a console: at most `max_lines` lines, one per code (its first
// message, shortened, with how many more share the code), the codes that put a result most in doubt
// first (torques no person makes, a body leaving its range, a mass the plates contradict, ...), then a
// line "N more warnings: <where>" when some were left out. "" when there are no warnings.
std::string warnings_digest(const Diagnostics& diagnostics, std::size_t max_lines, const std::string& where);

// The warnings grouped by code, most doubtful first (the order warnings_digest prints): each code's
// first message and how many warnings share it.
struct WarningGroup {
  std::string code, first_message;
  std::size_t count = 0;
};
std::vector<WarningGroup> ranked_warnings(const Diagnostics& diagnostics);

// [{"severity": "warning", "code": ..., "message": ..., "frame": ..., "subject": ...}, ...]
nlohmann::json to_json(const Diagnostics& diagnostics);

}  // namespace hdm
