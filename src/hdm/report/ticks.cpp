#include "hdm/report/ticks.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <tuple>

namespace hdm::report {
namespace {

bool use_scientific(double max_abs, double step) {
  return max_abs >= 1e6 || step < 1e-3;
}

// Short scientific notation: mantissa without trailing zeros, exponent without '+' or leading zeros.
std::string short_scientific(double value, int mantissa_decimals) {
  std::string s = fmt::format("{:.{}e}", value, mantissa_decimals);
  const std::size_t e = s.find('e');
  std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') != std::string::npos) {
    while (mantissa.back() == '0') mantissa.pop_back();
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  const int exponent = std::atoi(s.c_str() + e + 1);
  if (exponent == 0) return mantissa;
  return fmt::format("{}e{}", mantissa, exponent);
}

std::string format_in_notation(double value, double step, bool scientific) {
  if (value == 0.0 || std::abs(value) < 1e-9 * step) return "0";
  if (scientific) {
    const int value_exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
    const int step_exponent = static_cast<int>(std::floor(std::log10(step)));
    return short_scientific(value, std::clamp(value_exponent - step_exponent, 0, 6));
  }
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9);
  return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace

std::pair<double, double> padded_range(double lo, double hi) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (lo == hi) {
    if (lo == 0) return {-1.0, 1.0};
    const double pad = 0.05 * magnitude;
    return {lo - pad, hi + pad};
  }
  const double min_span = 1e-9 * magnitude;
  if (hi - lo < min_span) {
    const double mid = 0.5 * (lo + hi);
    return {mid - 0.5 * min_span, mid + 0.5 * min_span};
  }
  return {lo, hi};
}

Ticks nice_ticks(double lo, double hi, int target_count, bool expand) {
  std::tie(lo, hi) = padded_range(lo, hi);
  // Halve before subtracting so that spans near the largest double do not overflow.
  const double half_span = 0.5 * hi - 0.5 * lo;
  const double raw = 2.0 * (half_span / std::max(target_count, 1));
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normalized = raw / magnitude;
  double step = 10.0 * magnitude;
  if (normalized <= 1.0) {
    step = magnitude;
  } else if (normalized <= 2.0) {
    step = 2.0 * magnitude;
  } else if (normalized <= 5.0) {
    step = 5.0 * magnitude;
  }
  Ticks t;
  t.step = step;
  constexpr double kSlack = 1e-9;  // tolerate rounding when lo or hi already is a multiple of step
  if (expand) {
    t.lo = std::floor(lo / step + kSlack) * step;
    t.hi = std::ceil(hi / step - kSlack) * step;
    if (!std::isfinite(t.lo) || !std::isfinite(t.hi)) {
      t.lo = lo;
      t.hi = hi;
    }
  } else {
    t.lo = lo;
    t.hi = hi;
  }
  const double first = std::ceil(t.lo / step - kSlack);
  const double last = std::floor(t.hi / step + kSlack);
  for (double k = first; k <= last && t.values.size() < 100; k += 1.0) {
    const double v = k * step;
    t.values.push_back(k == 0.0 ? 0.0 : v);
  }
  return t;
}

std::string format_tick(double value, double step) {
  return format_in_notation(value, step, use_scientific(std::abs(value), step));
}

std::vector<std::string> format_ticks(const std::vector<double>& values, double step) {
  double max_abs = 0;
  for (double v : values) max_abs = std::max(max_abs, std::abs(v));
  const bool scientific = use_scientific(max_abs, step);
  std::vector<std::string> out;
  out.reserve(values.size());
  for (double v : values) out.push_back(format_in_notation(v, step, scientific));
  return out;
}

}  // namespace hdm::report
