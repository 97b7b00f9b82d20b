#include "hdm/io/time_column.h"

#include <algorithm>
#include <cmath>

#include "hdm/core/error.h"

namespace hdm {

namespace {

struct Span {
  std::size_t first = 0, last = 0;  // rows of the first and last finite time
  double t0 = 0, t1 = 0;
};

std::optional<Span> finite_span(const std::vector<double>& t) {
  Span s;
  bool any = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) continue;
    if (!any) {
      s.first = i;
      s.t0 = t[i];
      any = true;
    }
    s.last = i;
    s.t1 = t[i];
  }
  if (!any || s.last == s.first || !(s.t1 > s.t0)) return std::nullopt;
  return s;
}

// The rate of the regular steps: when at least 90% of the steps are within 1% of the median step,
// their count over their sum (exact for uniform times, blind to an odd last row); nullopt otherwise.
std::optional<double> regular_rate(const std::vector<double>& t) {
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (std::isfinite(t[i]) && std::isfinite(t[i - 1]) && t[i] > t[i - 1]) dt.push_back(t[i] - t[i - 1]);
  if (dt.empty()) return std::nullopt;
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double sum = 0;
  std::size_t n = 0;
  for (double d : dt)
    if (std::abs(d - median) <= 0.01 * median) {
      sum += d;
      ++n;
    }
  if (10 * n < 9 * dt.size()) return std::nullopt;
  return static_cast<double>(n) / sum;
}

bool within(double a, double b, double relative) {
  return std::abs(a - b) <= relative * std::abs(b);
}

}  // namespace

void TimeColumn::add(double time_s, int line, const std::string& file) {
  times_.push_back(time_s);
  if (!std::isfinite(time_s)) return;
  if (has_last_ && !(time_s > last_))
    fail("{}:{}: the time {} s is not after {} s on line {}; the rows must be in increasing time order (was the file spliced or "
         "sorted?); remove or reorder the rows",
         file, line, time_s, last_, last_line_);
  last_ = time_s;
  last_line_ = line;
  has_last_ = true;
}

std::optional<double> TimeColumn::rate_hz() const {
  const auto span = finite_span(times_);
  if (!span) return std::nullopt;
  if (const auto regular = regular_rate(times_)) return regular;
  return static_cast<double>(span->last - span->first) / (span->t1 - span->t0);
}

bool TimeColumn::agrees_with(double stated_hz) const {
  const auto span = finite_span(times_);
  if (!span) return true;
  const double rows = static_cast<double>(span->last - span->first);
  if (std::abs((span->t1 - span->t0) * stated_hz - rows) <= std::max(1.0, 0.01 * rows)) return true;
  const auto rate = rate_hz();
  return rate && within(*rate, stated_hz, 0.01);
}

}  // namespace hdm
