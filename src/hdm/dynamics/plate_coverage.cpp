#include "hdm/dynamics/plate_coverage.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "hdm/core/error.h"
#include "hdm/dynamics/plate_loads.h"
#include "hdm/io/text_fields.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

// "left"/"right" for a contact group named "..._l"/"..._r", "" otherwise.
std::string side_of_group(const std::string& name) {
  if (name.size() >= 2 && name.compare(name.size() - 2, 2, "_l") == 0) return "left";
  if (name.size() >= 2 && name.compare(name.size() - 2, 2, "_r") == 0) return "right";
  return {};
}

// Frames as a short list: "12-40, 96-120".
std::string frame_ranges(const std::vector<int>& frames, int offset) {
  std::string out;
  int shown = 0;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (shown == 6) {
      out += ", ...";
      break;
    }
    if (!out.empty()) out += ", ";
    out += j == i ? fmt::format("{}", frames[i] + offset) : fmt::format("{}-{}", frames[i] + offset, frames[j] + offset);
    ++shown;
    i = j + 1;
  }
  return out;
}

}  // namespace

std::vector<std::vector<std::uint8_t>> stance_from_events(const BodyModel& model, const PoseTrack& track, int steps,
                                                          const std::vector<Event>& events, int edge_steps) {
  const auto& groups = model.contact_groups();
  std::vector<std::vector<std::uint8_t>> stance(groups.size(), std::vector<std::uint8_t>(static_cast<std::size_t>(std::max(steps, 0)), 0));
  const auto step_of = [&](double t) {
    return std::clamp(static_cast<int>(std::lround((t - track.start_s) * track.rate_hz)), 0, std::max(steps, 0));
  };
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::string side = side_of_group(groups[g].name);
    if (side.empty()) continue;
    struct Mark {
      double t;
      bool strike;
    };
    std::vector<Mark> marks;
    for (const Event& e : events) {
      if (!iequals(e.context, side)) continue;
      if (iequals(e.label, "foot strike")) marks.push_back({e.time_s, true});
      if (iequals(e.label, "foot off")) marks.push_back({e.time_s, false});
    }
    std::sort(marks.begin(), marks.end(), [](const Mark& a, const Mark& b) { return a.t < b.t; });
    if (marks.empty() || steps <= 0) continue;
    // Before the first event the foot is in the state the first event ends.
    bool on = !marks.front().strike;
    int from = 0;
    auto fill = [&](int a, int b) {
      if (a > 0) a += edge_steps;
      if (b < steps) b -= edge_steps;
      for (int k = std::max(a, 0); k < std::min(b, steps); ++k) stance[g][static_cast<std::size_t>(k)] = 1;
    };
    for (const Mark& m : marks) {
      const int k = step_of(m.t);
      if (m.strike && !on) {
        on = true;
        from = k;
      } else if (!m.strike && on) {
        fill(from, k);
        on = false;
      }
    }
    if (on) fill(from, steps);
  }
  return stance;
}

std::vector<std::uint8_t> PlateCoverage::window_mask() const {
  std::vector<std::uint8_t> m(covered.size(), 0);
  for (int k = std::max(window_first, 0); k <= window_last && k < static_cast<int>(m.size()); ++k) m[static_cast<std::size_t>(k)] = 1;
  return m;
}

PlateCoverage plate_coverage(const BodyModel& model, const PoseTrack& track, const std::vector<ForcePlate>& plates,
                             const std::vector<std::vector<std::uint8_t>>& stance, double weight_n, bool plates_used,
                             Diagnostics& diagnostics, double min_force_n) {
  const std::size_t feet = model.contact_groups().size();
  if (stance.size() != feet) fail("plate coverage: stance for {} feet, the model has {}", stance.size(), feet);
  const int steps = stance.empty() ? 0 : static_cast<int>(stance.front().size());
  if (track.frames() < steps) fail("plate coverage: {} poses for {} steps", track.frames(), steps);
  PlateCoverage c;
  c.covered.assign(static_cast<std::size_t>(steps), 0);
  std::vector<double> carried(feet, 0.0);
  SegmentPoses sp;
  double share = 0.0, share_uncovered = 0.0;
  int standing = 0;
  int run_first = -1, best_first = -1, best_last = -2;
  for (int k = 0; k < steps; ++k) {
    std::fill(carried.begin(), carried.end(), 0.0);
    bool posed = false;
    double total = 0.0;
    for (const ForcePlate& plate : plates) {
      if (k >= plate.samples()) continue;
      const Vec3& f = plate.force_W[static_cast<std::size_t>(k)];
      const Vec3& p = plate.cop_W[static_cast<std::size_t>(k)];
      if (!f.allFinite() || !p.allFinite() || !(f.z() > min_force_n)) continue;
      total += f.z();
      if (!posed) {
        forward_kinematics(model, track.poses[static_cast<std::size_t>(k)], sp);
        posed = true;
      }
      const int foot = nearest_foot(model, sp, p).foot;
      if (foot >= 0) carried[static_cast<std::size_t>(foot)] += f.z();
    }
    bool any = false, all = true;
    for (std::size_t g = 0; g < feet; ++g) {
      if (!stance[g][static_cast<std::size_t>(k)]) continue;
      any = true;
      all = all && carried[g] > min_force_n;
    }
    if (any) {
      ++standing;
      share += total;
      if (!all) {
        c.uncovered_steps.push_back(k);
        share_uncovered += total;
      }
    }
    const bool ok = any && all;
    c.covered[static_cast<std::size_t>(k)] = ok ? 1 : 0;
    if (ok && run_first < 0) run_first = k;
    if (ok && k - run_first > best_last - best_first) best_first = run_first, best_last = k;
    if (!ok) run_first = -1;
  }
  if (weight_n > 0.0 && standing > 0) c.plates_share_of_weight = share / standing / weight_n;
  if (weight_n > 0.0 && !c.uncovered_steps.empty())
    c.plates_share_of_weight_uncovered = share_uncovered / static_cast<double>(c.uncovered_steps.size()) / weight_n;
  if (best_first >= 0) {
    c.window_first = best_first;
    c.window_last = best_last;
    c.window_s = std::array<double, 2>{track.time_s(best_first), track.time_s(best_last)};
  }
  if (!c.uncovered_steps.empty() && !plates.empty()) {
    const std::string msg = fmt::format(
        "{} of {} frames with a foot on the ground have no plate under that foot (frames {}); the plates carry {:.0f}% of body weight "
        "there and {:.0f}% on average{}",
        c.uncovered_steps.size(), standing, frame_ranges(c.uncovered_steps, track.first_frame), 100.0 * c.plates_share_of_weight_uncovered,
        100.0 * c.plates_share_of_weight,
        c.window_s ? fmt::format("; every foot in stance is on a plate from {:.2f} to {:.2f} s (plates_cover_s)", (*c.window_s)[0],
                                 (*c.window_s)[1])
                   : std::string("; no frame has every foot in stance on a plate"));
    if (plates_used)
      diagnostics.warn("plates.foot_missed", msg + ": the measured forces miss that foot's load; energetics use the covered window "
                                                   "(--window plates)",
                       c.uncovered_steps.front() + track.first_frame);
    else
      diagnostics.info("plates.foot_missed", msg + ": the comparison with the plates uses the covered window",
                       c.uncovered_steps.front() + track.first_frame);
  }
  return c;
}

}  // namespace hdm
