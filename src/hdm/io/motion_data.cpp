#include "hdm/io/motion_data.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace hdm {

namespace {

template <typename Labels>
std::optional<int> find_label(const Labels& labels, std::string_view label) {
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return static_cast<int>(i);
  return std::nullopt;
}

}  // namespace

int MarkerData::frames() const {
  if (labels.empty()) return 0;
  return static_cast<int>(positions_W.size() / labels.size());
}

const Vec3& MarkerData::at(int frame, int marker) const {
  assert(frame >= 0 && frame < frames() && marker >= 0 && marker < markers());
  return positions_W[static_cast<std::size_t>(frame) * labels.size() + static_cast<std::size_t>(marker)];
}

Vec3& MarkerData::at(int frame, int marker) {
  assert(frame >= 0 && frame < frames() && marker >= 0 && marker < markers());
  return positions_W[static_cast<std::size_t>(frame) * labels.size() + static_cast<std::size_t>(marker)];
}

bool MarkerData::valid(int frame, int marker) const {
  return at(frame, marker).allFinite();
}

double MarkerData::residual(int frame, int marker) const {
  if (residuals.empty()) return std::numeric_limits<double>::quiet_NaN();
  return residuals[static_cast<std::size_t>(frame) * labels.size() + static_cast<std::size_t>(marker)];
}

std::optional<int> MarkerData::find(std::string_view label) const {
  return find_label(labels, label);
}

double MarkerData::time_s(int frame) const {
  return rate_hz > 0 ? frame / rate_hz : 0.0;
}

double MarkerData::start_time_s() const {
  return rate_hz > 0 ? static_cast<double>(first_frame - 1) / rate_hz : 0.0;
}

double MarkerData::duration_s() const {
  return frames() > 1 ? time_s(frames() - 1) : 0.0;
}

void MarkerData::resize(int frame_count, int marker_count, bool with_residuals) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (static_cast<int>(labels.size()) != marker_count) labels.resize(static_cast<std::size_t>(marker_count));
  const std::size_t n = static_cast<std::size_t>(frame_count) * static_cast<std::size_t>(marker_count);
  positions_W.assign(n, Vec3::Constant(nan));
  if (with_residuals)
    residuals.assign(n, nan);
  else
    residuals.clear();
}

MarkerGaps marker_gaps(const MarkerData& markers, int marker) {
  MarkerGaps g;
  int run = 0;
  for (int f = 0; f < markers.frames(); ++f) {
    if (markers.valid(f, marker)) {
      run = 0;
      continue;
    }
    if (run == 0) ++g.gaps;
    ++run;
    ++g.missing_frames;
    g.longest_gap = std::max(g.longest_gap, run);
  }
  return g;
}

std::optional<int> AnalogData::find(std::string_view label) const {
  return find_label(labels, label);
}

std::optional<int> DerivedPoints::find(std::string_view label) const {
  return find_label(labels, label);
}

std::optional<int> TimeSeriesTable::find(std::string_view column) const {
  return find_label(columns, column);
}

}  // namespace hdm
