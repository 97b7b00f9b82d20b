#pragma once
// Axis ticks for the report's plots: "nice" steps of 1, 2 or 5 times a power of ten, and tick labels
// that stay short for any magnitude ("0.25", "12000", "1e-4", "2.5e6").
#include <string>
#include <vector>

namespace hdm::report {

struct Ticks {
  double lo = 0, hi = 1;       // axis range; a multiple of step when the range was expanded
  double step = 1;             // 1, 2 or 5 times a power of ten, > 0
  std::vector<double> values;  // ticks inside [lo, hi], multiples of step, exact zero where zero lies
};

// A finite, non-empty range [lo, hi] covering the given bounds: an empty range (lo > hi, no data)
// becomes [0, 1], a zero-width range is padded (±1 around 0, else ±5 % of the value), and ranges too
// narrow for double precision are widened to a relative 1e-9.
std::pair<double, double> padded_range(double lo, double hi);

// About target_count ticks over [lo, hi] (after padded_range). expand = true moves lo and hi outwards
// to multiples of the step (value axes); false keeps the range and puts ticks inside it (time axes).
Ticks nice_ticks(double lo, double hi, int target_count, bool expand);

// Labels for ticks spaced by step, all in one notation: fixed decimals enough for the step when the
// values lie in [1e-3, 1e6), otherwise short scientific notation ("1e-4", "2.5e6"). Zero is "0".
std::vector<std::string> format_ticks(const std::vector<double>& values, double step);
std::string format_tick(double value, double step);

}  // namespace hdm::report
