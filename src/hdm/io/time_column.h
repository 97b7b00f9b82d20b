#pragma once
// The time column of a text trial (TRC, CSV): its times must increase, and the rate they imply is
// checked against the rate the header states (docs/io.md, "Time columns").
#include <optional>
#include <string>
#include <vector>

namespace hdm {

class TimeColumn {
 public:
  // Adds the next row's time in s (NaN when the row has none). Throws hdm::Error naming `file`, the
  // line and both times when a time is not after the previous row's.
  void add(double time_s, int line, const std::string& file);

  [[nodiscard]] const std::vector<double>& times_s() const { return times_; }
  // The rate the times imply (Hz): when at least 90% of the steps are within 1% of the median step,
  // their count over their sum (exact for uniform times, blind to an odd last row, as in OpenSim's
  // downsampled tables); otherwise rows over the first-to-last span, which the rounding of printed
  // times cannot bias. nullopt with fewer than two times.
  [[nodiscard]] std::optional<double> rate_hz() const;
  // Whether a stated rate fits the times: the span is within one frame (or 1%) of rows / stated rate,
  // or rate_hz() is within 1% of it. True when the times cannot tell.
  [[nodiscard]] bool agrees_with(double stated_hz) const;

 private:
  std::vector<double> times_;
  double last_ = 0;
  int last_line_ = 0;
  bool has_last_ = false;
};

}  // namespace hdm
