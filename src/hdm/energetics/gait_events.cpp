#include "hdm/energetics/gait_events.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>

#include "hdm/core/error.h"
#include "hdm/io/filters.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/kinematics.h"

namespace hdm {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Sample indices of the events with this label and side (both matched without regard to case), each
// snapped to the nearest sample of time_s; events outside the trial are left out with a diagnostic.
// Sorted, without duplicates.
std::vector<int> event_samples(const std::vector<double>& time_s, const std::vector<Event>& events, const std::string& label,
                               const std::string& side, Diagnostics* diagnostics) {
  std::vector<int> samples;
  if (time_s.empty()) return samples;
  const std::size_t n = time_s.size();
  const double first_dt = n > 1 ? time_s[1] - time_s[0] : 0.0;
  const double last_dt = n > 1 ? time_s[n - 1] - time_s[n - 2] : 0.0;
  const std::string wanted_label = lower(label);
  const std::string wanted_side = lower(side);
  for (const Event& e : events) {
    if (lower(e.label) != wanted_label || lower(e.context) != wanted_side) continue;
    if (!std::isfinite(e.time_s) || e.time_s < time_s.front() - 0.5 * first_dt || e.time_s > time_s.back() + 0.5 * last_dt) {
      if (diagnostics) {
        diagnostics->warn("event_outside_trial",
                          fmt::format("{} {} at {} s is outside the trial ({} to {} s) and is not used", side, wanted_label, e.time_s,
                                      time_s.front(), time_s.back()),
                          -1, side);
      }
      continue;
    }
    const auto it = std::lower_bound(time_s.begin(), time_s.end(), e.time_s);
    auto k = static_cast<std::size_t>(it - time_s.begin());
    if (k == n || (k > 0 && e.time_s - time_s[k - 1] <= time_s[k] - e.time_s)) --k;
    samples.push_back(static_cast<int>(k));
  }
  std::sort(samples.begin(), samples.end());
  samples.erase(std::unique(samples.begin(), samples.end()), samples.end());
  return samples;
}

// Indices of the maxima of x that stand out by at least min_prominence, no two closer than min_gap
// samples (of two that are, the higher stays). A maximum is a sample above its predecessor and not
// below its successor (the middle of a flat top). Its prominence is how far x falls from it on each
// side before rising past it again; a side that reaches the end of x first is left out, unless both
// do, when the deeper side counts.
std::vector<int> prominent_maxima(const Eigen::VectorXd& x, double min_prominence, int min_gap) {
  const auto n = static_cast<int>(x.size());
  std::vector<int> peaks;
  for (int k = 1; k + 1 < n; ++k) {
    if (!(x[k] > x[k - 1])) continue;
    int end = k;  // last sample of a flat top
    while (end + 1 < n && x[end + 1] == x[k]) ++end;
    if (end + 1 >= n || x[end + 1] > x[k]) {
      k = end;
      continue;
    }
    const int peak = (k + end) / 2;
    double left_min = x[k], right_min = x[k];
    bool left_closed = false, right_closed = false;
    for (int i = k - 1; i >= 0; --i) {
      if (x[i] > x[k]) {
        left_closed = true;
        break;
      }
      left_min = std::min(left_min, x[i]);
    }
    for (int i = end + 1; i < n; ++i) {
      if (x[i] > x[k]) {
        right_closed = true;
        break;
      }
      right_min = std::min(right_min, x[i]);
    }
    double base = 0;
    if (left_closed && right_closed) {
      base = std::max(left_min, right_min);
    } else if (left_closed) {
      base = left_min;
    } else if (right_closed) {
      base = right_min;
    } else {
      base = std::min(left_min, right_min);
    }
    if (x[k] - base >= min_prominence) peaks.push_back(peak);
    k = end;
  }
  std::vector<int> by_height = peaks;
  std::stable_sort(by_height.begin(), by_height.end(), [&](int a, int b) { return x[a] > x[b]; });
  std::vector<int> kept;
  for (int p : by_height) {
    if (std::none_of(kept.begin(), kept.end(), [&](int q) { return std::abs(p - q) < min_gap; })) kept.push_back(p);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd da = a.array() - a.mean();
  const Eigen::VectorXd db = b.array() - b.mean();
  const double den = std::sqrt(da.squaredNorm() * db.squaredNorm());
  return den > 0 ? da.dot(db) / den : 0.0;
}

struct FootEvent {
  int frame = 0;
  bool strike = false;
  int foot = 0;  // 0 left, 1 right
};

const char* side_name(int foot) {
  return foot == 0 ? "left" : "right";
}
const char* event_name(bool strike) {
  return strike ? "foot strike" : "foot off";
}

void check_kinematic_options(const KinematicEventOptions& o, double rate_hz) {
  if (!(o.cutoff_hz > 0 && o.cutoff_hz < 0.802 * rate_hz / 2))
    fail("kinematic gait events: the low-pass cutoff {} Hz must be above 0 and below {:.4g} Hz for a {} Hz track", o.cutoff_hz,
         0.802 * rate_hz / 2, rate_hz);
  if (!(o.min_step_s > 0 && o.max_step_s > o.min_step_s))
    fail("kinematic gait events: steps must satisfy 0 < min_step_s < max_step_s, got {} s and {} s", o.min_step_s, o.max_step_s);
  if (o.min_strikes < 2) fail("kinematic gait events: min_strikes {} must be at least 2 (a stride needs two strikes)", o.min_strikes);
  if (!(o.min_excursion_over_leg >= 0 && std::isfinite(o.min_excursion_over_leg)))
    fail("kinematic gait events: min_excursion_over_leg {} must be zero or positive", o.min_excursion_over_leg);
  if (!(o.treadmill_speed_m_s >= 0 && std::isfinite(o.treadmill_speed_m_s)))
    fail("kinematic gait events: treadmill_speed_m_s {} must be zero or positive", o.treadmill_speed_m_s);
  if (!(o.max_step_time_deviation > 0 && std::isfinite(o.max_step_time_deviation)))
    fail("kinematic gait events: max_step_time_deviation {} must be positive", o.max_step_time_deviation);
  if (!(o.max_side_correlation >= -1 && o.max_side_correlation <= 1))
    fail("kinematic gait events: max_side_correlation {} must be in [-1, 1]", o.max_side_correlation);
  if (!(o.landing_descent >= 0 && o.landing_descent <= 1))
    fail("kinematic gait events: landing_descent {} must be between 0 and 1", o.landing_descent);
  if (!(o.max_landing_delay_s >= 0 && std::isfinite(o.max_landing_delay_s)))
    fail("kinematic gait events: max_landing_delay_s {} must be zero or positive", o.max_landing_delay_s);
}

// The left and right feet: the contact groups named "..._l" and "..._r".
std::array<int, 2> find_feet(const BodyModel& model) {
  std::array<int, 2> feet{-1, -1};
  std::string names;
  for (int g = 0; g < static_cast<int>(model.contact_groups().size()); ++g) {
    const std::string& name = model.contact_groups()[static_cast<std::size_t>(g)].name;
    names += (names.empty() ? "" : ", ") + name;
    const int side = name.ends_with("_l") ? 0 : name.ends_with("_r") ? 1 : -1;
    if (side < 0) continue;
    if (feet[static_cast<std::size_t>(side)] >= 0)
      fail("kinematic gait events: model '{}' has two {} feet ({} and {}); name one contact group '..._l' and one '..._r'", model.name(),
           side_name(side), model.contact_groups()[static_cast<std::size_t>(feet[static_cast<std::size_t>(side)])].name, name);
    feet[static_cast<std::size_t>(side)] = g;
  }
  for (int side = 0; side < 2; ++side) {
    if (feet[static_cast<std::size_t>(side)] < 0)
      fail("kinematic gait events: model '{}' has no {} foot: no contact group named '..._{}' (its groups: {})", model.name(),
           side_name(side), side == 0 ? "l" : "r", names.empty() ? "none" : names);
  }
  return feet;
}

// The gait rule of gait_events.h on the found events; returns the verdict and sets `gait`.
std::string gait_verdict(const KinematicEvents& r, const std::vector<FootEvent>& events, double rate_hz, const KinematicEventOptions& o,
                         bool& gait) {
  gait = false;
  const auto at = [&](const FootEvent& e) {
    return fmt::format("{} {} at frame {} ({:.3f} s)", side_name(e.foot), event_name(e.strike), e.frame, e.frame / rate_hz);
  };
  std::vector<FootEvent> strikes;
  std::copy_if(events.begin(), events.end(), std::back_inserter(strikes), [](const FootEvent& e) { return e.strike; });
  const std::size_t offs = events.size() - strikes.size();
  if (static_cast<int>(strikes.size()) < o.min_strikes) {
    return fmt::format(
        "not cyclic gait: {} foot strike{} (a heel maximum standing {:.3f} m = {} x leg length {:.3f} m ahead of its surroundings), "
        "{} needed",
        strikes.size(), strikes.size() == 1 ? "" : "s", o.min_excursion_over_leg * r.leg_length_m, o.min_excursion_over_leg, r.leg_length_m,
        o.min_strikes);
  }
  for (std::size_t i = 1; i < events.size(); ++i) {
    if (events[i].strike == events[i - 1].strike)
      return fmt::format("not cyclic gait: strikes and offs do not alternate: {} follows {}", at(events[i]), at(events[i - 1]));
  }
  for (bool strike : {true, false}) {
    const FootEvent* last = nullptr;
    for (const FootEvent& e : events) {
      if (e.strike != strike) continue;
      if (last && last->foot == e.foot) return fmt::format("not cyclic gait: the sides do not alternate: {} follows {}", at(e), at(*last));
      last = &e;
    }
  }
  std::vector<double> steps;
  for (std::size_t i = 1; i < strikes.size(); ++i) steps.push_back((strikes[i].frame - strikes[i - 1].frame) / rate_hz);
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size();
  const double median = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i] < o.min_step_s || steps[i] > o.max_step_s || std::abs(steps[i] - median) > o.max_step_time_deviation * median) {
      return fmt::format(
          "not cyclic gait: irregular steps: the step from {} to {} lasts {:.3f} s against a median of {:.3f} s (allowed {}-{} s and "
          "within {:.0f}% of the median)",
          at(strikes[i]), at(strikes[i + 1]), steps[i], median, o.min_step_s, o.max_step_s, 100 * o.max_step_time_deviation);
    }
  }
  if (!(r.side_correlation <= o.max_side_correlation)) {
    return fmt::format(
        "not cyclic gait: the feet do not swing in turn: the left and right heel signals correlate at {:.2f} (at most {} in gait)",
        r.side_correlation, o.max_side_correlation);
  }
  gait = true;
  return fmt::format(
      "cyclic gait: {} foot strikes and {} foot offs alternate, steps {:.3f}-{:.3f} s (median {:.3f} s), left/right heel correlation "
      "{:.2f}",
      strikes.size(), offs, sorted.front(), sorted.back(), median, r.side_correlation);
}

}  // namespace

std::vector<int> foot_strikes_from_force(const std::vector<double>& time_s, const Eigen::Ref<const Eigen::VectorXd>& fz_n,
                                         double threshold_n, double min_swing_s) {
  const auto n = static_cast<Eigen::Index>(time_s.size());
  if (fz_n.size() != n) fail("foot_strikes_from_force: force has {} samples but time has {}", fz_n.size(), n);
  if (!(threshold_n > 0)) fail("foot_strikes_from_force: threshold {} N must be positive (e.g. 5% of body weight)", threshold_n);
  if (!(min_swing_s >= 0)) fail("foot_strikes_from_force: minimum swing {} s must be zero or positive", min_swing_s);

  enum class Phase { kUnknown, kStance, kSwing };
  Phase phase = Phase::kUnknown;
  double swing_start_s = 0;
  const double release_n = 0.5 * threshold_n;
  std::vector<int> strikes;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double f = fz_n[k];
    if (!std::isfinite(f)) continue;
    const double t = time_s[static_cast<std::size_t>(k)];
    switch (phase) {
      case Phase::kUnknown:
        if (f < release_n) {
          phase = Phase::kSwing;
          swing_start_s = -std::numeric_limits<double>::infinity();
        } else {
          phase = Phase::kStance;
        }
        break;
      case Phase::kStance:
        if (f < release_n) {
          phase = Phase::kSwing;
          swing_start_s = t;
        }
        break;
      case Phase::kSwing:
        if (f >= threshold_n) {
          if (t - swing_start_s >= min_swing_s) strikes.push_back(static_cast<int>(k));
          phase = Phase::kStance;
        }
        break;
    }
  }
  return strikes;
}

std::vector<int> foot_strikes_from_events(const std::vector<double>& time_s, const std::vector<Event>& events, const std::string& side,
                                          Diagnostics* diagnostics) {
  return event_samples(time_s, events, "Foot Strike", side, diagnostics);
}

std::vector<Stride> strides_from_strikes(const std::vector<double>& time_s, const std::string& side, const std::vector<int>& strikes) {
  const auto n = static_cast<int>(time_s.size());
  for (std::size_t i = 0; i < strikes.size(); ++i) {
    if (strikes[i] < 0 || strikes[i] >= n) fail("{} foot strike {} is at sample {}, outside the {} samples", side, i, strikes[i], n);
    if (i > 0 && strikes[i] <= strikes[i - 1]) {
      fail("{} foot strikes must increase: strike {} is at sample {} after sample {}", side, i, strikes[i], strikes[i - 1]);
    }
  }
  std::vector<Stride> strides;
  for (std::size_t i = 1; i < strikes.size(); ++i) {
    const int a = strikes[i - 1];
    const int b = strikes[i];
    strides.push_back({side, time_s[static_cast<std::size_t>(a)], time_s[static_cast<std::size_t>(b)], a, b});
  }
  return strides;
}

std::vector<Stride> strides_from_events(const std::vector<double>& time_s, const std::vector<Event>& events, Diagnostics* diagnostics) {
  std::vector<Stride> strides;
  for (const char* side : {"left", "right"}) {
    const auto s = strides_from_strikes(time_s, side, foot_strikes_from_events(time_s, events, side, diagnostics));
    strides.insert(strides.end(), s.begin(), s.end());
  }
  std::stable_sort(strides.begin(), strides.end(), [](const Stride& a, const Stride& b) { return a.start_index < b.start_index; });
  return strides;
}

KinematicEvents kinematic_gait_events(const BodyModel& model, const PoseTrack& track, const KinematicEventOptions& options) {
  check_track(model, track, "kinematic gait events", 3);
  check_kinematic_options(options, track.rate_hz);
  const std::array<int, 2> groups = find_feet(model);
  const int n = track.frames();
  const auto root = static_cast<std::size_t>(model.root_segment());

  KinematicEvents r;
  r.leg_length_m = model.reference_root_position_W().z();
  std::vector<Vec3> pelvis_W(static_cast<std::size_t>(n)), heel_W[2], toe_W[2];
  std::vector<double> sole_z_m[2];  // height of each foot's lowest contact point
  for (int side = 0; side < 2; ++side) {
    FootExcursion& foot = r.feet[static_cast<std::size_t>(side)];
    const ContactGroup& g = model.contact_groups()[static_cast<std::size_t>(groups[static_cast<std::size_t>(side)])];
    foot.side = side_name(side);
    foot.contact_group = groups[static_cast<std::size_t>(side)];
    foot.heel_segment = g.segments.front();
    foot.toe_segment = g.segments.back();
    heel_W[side].resize(static_cast<std::size_t>(n));
    toe_W[side].resize(static_cast<std::size_t>(n));
    sole_z_m[side].resize(static_cast<std::size_t>(n));
  }
  Vec3 heading_W = Vec3::Zero();
  SegmentPoses sp;
  for (int k = 0; k < n; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    forward_kinematics(model, track.poses[kk], sp);
    pelvis_W[kk] = sp.p_W[root];
    const Vec3 forward_W = sp.R_W[root] * Vec3::UnitY();
    heading_W += Vec3(forward_W.x(), forward_W.y(), 0.0);
    for (int side = 0; side < 2; ++side) {
      const FootExcursion& foot = r.feet[static_cast<std::size_t>(side)];
      heel_W[side][kk] = sp.p_W[static_cast<std::size_t>(foot.heel_segment)];
      toe_W[side][kk] = sp.p_W[static_cast<std::size_t>(foot.toe_segment)];
      sole_z_m[side][kk] = lowest_contact_point(model, sp, foot.contact_group).point_W.z();
    }
  }

  const Vec3 travel_W = pelvis_W.back() - pelvis_W.front();
  const Vec3 travel_h_W(travel_W.x(), travel_W.y(), 0.0);
  const double duration_s = (n - 1) * track.dt();
  r.pelvis_speed_m_s = travel_h_W.norm() / duration_s;
  if (r.pelvis_speed_m_s >= options.treadmill_speed_m_s && travel_h_W.norm() > 0) {
    r.progression_W = travel_h_W.normalized();
  } else {
    if (!(heading_W.norm() > 1e-9 * n))
      fail("kinematic gait events: the pelvis's forward axis is vertical in every frame, so the motion has no forward direction");
    r.progression_W = heading_W.normalized();
    r.progression_from_heading = true;
  }

  for (int side = 0; side < 2; ++side) {
    FootExcursion& foot = r.feet[static_cast<std::size_t>(side)];
    foot.heel_m.resize(n);
    foot.toe_m.resize(n);
    for (int k = 0; k < n; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      foot.heel_m[k] = (heel_W[side][kk] - pelvis_W[kk]).dot(r.progression_W);
      foot.toe_m[k] = (toe_W[side][kk] - pelvis_W[kk]).dot(r.progression_W);
    }
    lowpass_zero_lag(std::span<double>(foot.heel_m.data(), static_cast<std::size_t>(n)), track.rate_hz, options.cutoff_hz);
    lowpass_zero_lag(std::span<double>(foot.toe_m.data(), static_cast<std::size_t>(n)), track.rate_hz, options.cutoff_hz);
  }
  r.side_correlation = correlation(r.feet[0].heel_m, r.feet[1].heel_m);

  const double min_prominence_m = options.min_excursion_over_leg * r.leg_length_m;
  const int min_gap = std::max(1, static_cast<int>(std::floor(2 * options.min_step_s * track.rate_hz)));
  std::vector<FootEvent> found;
  for (int side = 0; side < 2; ++side) {
    FootExcursion& foot = r.feet[static_cast<std::size_t>(side)];
    foot.strikes = prominent_maxima(foot.heel_m, min_prominence_m, min_gap);
    // The foot's floor level: the 10th percentile of its sole heights (a foot is on the floor for more
    // than 10 % of a walk).
    std::vector<double> sorted_z = sole_z_m[side];
    const auto p10 = sorted_z.begin() + static_cast<std::ptrdiff_t>(sorted_z.size() / 10);
    std::nth_element(sorted_z.begin(), p10, sorted_z.end());
    foot.floor_z_m = *p10;
    // The landing: the first pose from the heel's maximum whose sole has come down landing_descent of
    // the way from its height there to its lowest within max_landing_delay_s (its early-stance level,
    // whatever the floor's height and the sole's offset from it).
    const int max_delay = static_cast<int>(std::floor(options.max_landing_delay_s * track.rate_hz + 1e-9));
    for (int& k : foot.strikes) {
      const auto& z = sole_z_m[side];
      const int last = std::min(n - 1, k + max_delay);
      double lowest = z[static_cast<std::size_t>(k)];
      for (int j = k; j <= last; ++j) lowest = std::min(lowest, z[static_cast<std::size_t>(j)]);
      const double level = lowest + (1.0 - options.landing_descent) * (z[static_cast<std::size_t>(k)] - lowest);
      for (int j = k; j <= last; ++j) {
        if (z[static_cast<std::size_t>(j)] <= level) {
          k = j;
          break;
        }
      }
    }
    foot.offs = prominent_maxima(-foot.toe_m, min_prominence_m, min_gap);
    for (int k : foot.strikes) found.push_back({k, true, side});
    for (int k : foot.offs) found.push_back({k, false, side});
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const FootEvent& a, const FootEvent& b) { return a.frame != b.frame ? a.frame < b.frame : a.strike > b.strike; });

  r.verdict = gait_verdict(r, found, track.rate_hz, options, r.gait);
  const std::string direction = r.progression_from_heading ? fmt::format("the pelvis's heading (it moved {:.2f} m/s, below {} m/s)",
                                                                         r.pelvis_speed_m_s, options.treadmill_speed_m_s)
                                                           : fmt::format("the pelvis's mean velocity ({:.2f} m/s)", r.pelvis_speed_m_s);
  if (!r.gait) {
    for (FootExcursion& foot : r.feet) {
      foot.strikes.clear();
      foot.offs.clear();
    }
    r.diagnostics.info("not_gait", fmt::format("kinematic gait events: {}; no foot events or strides are reported (progression from {})",
                                               r.verdict, direction));
    return r;
  }
  r.diagnostics.info("gait_events", fmt::format("kinematic gait events (Zeni et al. 2008): {}; progression from {}", r.verdict, direction));
  for (const FootEvent& e : found) {
    r.events.push_back({e.strike ? "Foot Strike" : "Foot Off", e.foot == 0 ? "Left" : "Right", track.time_s(e.frame),
                        e.strike ? "heel farthest ahead of the pelvis" : "toes farthest behind the pelvis", "", 0});
    r.event_frames.push_back(e.frame);
  }
  const std::vector<double> times = track.times_s();
  for (int side = 0; side < 2; ++side) {
    const auto s = strides_from_strikes(times, side_name(side), r.feet[static_cast<std::size_t>(side)].strikes);
    r.strides.insert(r.strides.end(), s.begin(), s.end());
  }
  std::stable_sort(r.strides.begin(), r.strides.end(), [](const Stride& a, const Stride& b) { return a.start_index < b.start_index; });
  return r;
}

std::vector<std::uint8_t> double_support_mask(const std::vector<double>& time_s, const std::vector<Event>& events,
                                              Diagnostics* diagnostics) {
  std::vector<std::uint8_t> mask(time_s.size(), 0);
  std::vector<FootEvent> all;
  for (int side = 0; side < 2; ++side) {
    for (int k : event_samples(time_s, events, "Foot Strike", side_name(side), diagnostics)) all.push_back({k, true, side});
    for (int k : event_samples(time_s, events, "Foot Off", side_name(side), diagnostics)) all.push_back({k, false, side});
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const FootEvent& a, const FootEvent& b) { return a.frame != b.frame ? a.frame < b.frame : a.strike > b.strike; });
  for (std::size_t i = 0; i + 1 < all.size(); ++i) {
    const FootEvent& strike = all[i];
    const FootEvent& off = all[i + 1];
    if (!strike.strike || off.strike || off.foot == strike.foot) continue;
    for (int k = strike.frame; k < off.frame; ++k) mask[static_cast<std::size_t>(k)] = 1;
  }
  return mask;
}

}  // namespace hdm
