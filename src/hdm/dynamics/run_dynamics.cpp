#include "hdm/dynamics/run_dynamics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "hdm/core/error.h"
#include "hdm/dynamics/pose_lowpass.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/io/text_fields.h"

namespace hdm {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The trial's foot events, or those found from the motion, and the complete strides they make.
void find_gait_events(const BodyModel& model, DynamicsResult& r, const std::vector<Event>& trial_events) {
  const bool from_trial =
      std::any_of(trial_events.begin(), trial_events.end(), [](const Event& e) { return iequals(e.label, "foot strike"); });
  std::vector<double> times = r.track.times_s();
  times.pop_back();  // the steps' times, as IdResult::time_s
  if (from_trial) {
    r.events = trial_events;
    r.events_source = "trial";
    r.strides = strides_from_events(times, trial_events, &r.diagnostics);
  } else {
    KinematicEvents k = kinematic_gait_events(model, r.track);
    r.diagnostics.append(k.diagnostics);
    r.events = std::move(k.events);
    r.events_source = "motion";
    r.strides = std::move(k.strides);
  }
}

// How often both feet carry the body where the markers say both are down: double support from the
// motion's own events (the key's definition), the trial's when the motion's are not gait.
void both_feet_loaded(const BodyModel& model, DynamicsResult& r) {
  const std::vector<double> times(r.id.time_s.begin(), r.id.time_s.end());
  std::vector<Event> from_motion;
  if (r.events_source == "trial") from_motion = kinematic_gait_events(model, r.track).events;
  const std::vector<Event>& events = from_motion.empty() ? r.events : from_motion;
  const std::vector<std::uint8_t> both = double_support_mask(times, events, &r.diagnostics);
  const double min_n = 0.05 * r.id.weight_n;
  int loaded = 0;
  r.double_support_frames = 0;
  for (int k = 0; k < r.id.steps() && k < static_cast<int>(both.size()); ++k) {
    if (!both[static_cast<std::size_t>(k)]) continue;
    ++r.double_support_frames;
    bool all = !r.id.grf_W.empty();
    for (const Eigen::MatrixXd& g : r.id.grf_W) all = all && g(k, 2) >= min_n;
    loaded += all ? 1 : 0;
  }
  r.both_feet_loaded_fraction = r.double_support_frames > 0 ? static_cast<double>(loaded) / r.double_support_frames : 0.0;
}

}  // namespace

std::string consistency_replay_text(const ReplayResult& a) {
  return fmt::format("drift at most {:.2e} rad RMS over {} frames{}; its servo carried at most {:.2g} N m (limit {:.2g}); "
                     "open loop it held {:.2f} s",
                     a.max_drift_rad, a.frames_replayed, a.fell_at_s >= 0 ? fmt::format(", fell at {:.2f} s", a.fell_at_s) : std::string(),
                     a.servo_max_nm, a.servo_limit_nm, a.open_loop_followed_s);
}

std::string contact_replay_text(const ReplayResult& b, double duration_s) {
  return fmt::format("within {:.1f} rad for {:.2f} s of {:.2f} s{}", kReplayFollowRad, b.followed_s, duration_s,
                     b.fell_at_s >= 0 ? fmt::format(", fell at {:.2f} s", b.fell_at_s) : std::string());
}

std::string ground_text(const DynamicsResult& r) {
  const IdResult& id = r.id;
  const double body_mass_kg = id.body_mass_kg;
  std::string out = fmt::format("ground: peak vertical force {:.2f} body weights", peak_vertical_grf_over_weight(id));
  if (r.double_support_frames > 0)
    out += fmt::format("; both feet loaded in {:.0f}% of the {} double-support frames", 100.0 * r.both_feet_loaded_fraction,
                       r.double_support_frames);
  out += fmt::format("; {} complete strides (events from the {})", r.strides.size(), r.events_source);
  if (!r.flights.empty())
    out += fmt::format("; {} flight phase{}, angles low-passed at {:g} Hz", r.flights.size(), r.flights.size() == 1 ? "" : "s", r.filter_hz);
  out += "\n";
  // The sagittal leg moments a gait lab reads first, as peaks per kg of body mass.
  std::string moments;
  for (const char* dof : {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"}) {
    std::string pair;
    for (const char* side : {"_l", "_r"}) {
      const auto it = std::find(id.dof_names.begin(), id.dof_names.end(), std::string(dof) + side);
      if (it == id.dof_names.end() || !(body_mass_kg > 0.0)) continue;
      const auto c = static_cast<Eigen::Index>(it - id.dof_names.begin());
      pair += fmt::format("{}{:.2f}", pair.empty() ? "" : " / ", id.tau_nm.col(c).cwiseAbs().maxCoeff() / body_mass_kg);
    }
    if (!pair.empty()) moments += fmt::format("{}{} {}", moments.empty() ? "" : ", ", dof, pair);
  }
  if (!moments.empty()) out += "peak joint moments (left / right, N·m/kg): " + moments + "\n";
  if (const auto& c = r.plate_comparison)
    out += fmt::format("against the force plates (not used): per-foot vertical RMSE {:.1f}% of body weight, r {:.3f} (the best split of the "
                       "same total: {:.1f}%) over {} samples\n",
                       100.0 * c->vertical_rmse_over_weight, c->vertical_r, 100.0 * c->floor_rmse_over_weight, c->samples);
  if (r.plate_coverage && r.plate_coverage->window_s)
    out += fmt::format("force plates: every foot in stance on a plate from {:.2f} to {:.2f} s (plates_cover_s)\n",
                       (*r.plate_coverage->window_s)[0], (*r.plate_coverage->window_s)[1]);
  return out;
}

std::string replay_text(const DynamicsResult& r) {
  std::string out;
  if (r.consistency) out += "consistency replay (every recovered load applied again): " + consistency_replay_text(*r.consistency) + "\n";
  if (r.replay)
    out += "replay through the contacts (torques feed-forward, weak residual): " +
           contact_replay_text(*r.replay, (r.track.frames() - 1) * r.track.dt()) + "\n";
  return out;
}

void check_dynamics_rate(double rate_hz, const std::string& what) {
  if (rate_hz < kMinDynamicsRateHz)
    fail("{}: the trial is sampled at {:g} Hz; joint torques need the accelerations of at least {:g} Hz capture (gait labs "
         "record at 100-200 Hz)",
         what, rate_hz, kMinDynamicsRateHz);
}

namespace {

double mean_fall(const std::vector<Flight>& flights) {
  double sum = 0.0;
  for (const Flight& f : flights) sum += f.fall_m_s2;
  return flights.empty() ? 0.0 : sum / static_cast<double>(flights.size());
}

}  // namespace

DynamicsResult run_dynamics(const BodyModel& model, const Params& params, const PoseTrack& fitted, const DynamicsOptions& options,
                            const std::function<void(int, int)>& progress) {
  DynamicsResult r;
  const auto t0 = Clock::now();
  const Support support = options.id.support;
  check_track(model, fitted, "inverse dynamics", 3);
  if (!(options.filter_hz >= 0.0) || !std::isfinite(options.filter_hz))
    fail("--filter-hz {}: the low-pass cutoff of the angles must be 0 (off) or a positive frequency in Hz", options.filter_hz);
  if (!(options.flight_filter_hz >= 0.0) || !std::isfinite(options.flight_filter_hz))
    fail("--flight-filter-hz {}: the low-pass cutoff of a motion with flights must be 0 (off) or a positive frequency in Hz",
         options.flight_filter_hz);
  check_dynamics_rate(fitted.rate_hz, "inverse dynamics");
  r.track = lowpass_poses(fitted, options.filter_hz);
  r.filter_hz = options.filter_hz;
  r.id_options = options.id;
  if (!options.plates.empty()) r.plates_at_frames = plates_at_frames(options.plates, r.track.rate_hz, r.track.frames(), r.track.start_s);
  if (support == Support::MeasuredForces) {
    if (options.plates.empty()) fail("measured-force inverse dynamics needs force plates (a trial's own, or an OpenSim GRF file)");
    r.id_options.ground_loads = r.plates_at_frames;
  }
  if (stands_on_floor(support) && options.align_floor) {
    r.floor = prepare_for_contact(model, r.track, options.flatten_feet);
    r.flights = r.floor->flights;
    if (!r.flights.empty() && options.flight_filter_hz != options.filter_hz) {
      // A run or a hop: its impacts and its flights need the higher cutoff (DynamicsOptions).
      r.track = lowpass_poses(fitted, options.flight_filter_hz);
      r.filter_hz = options.flight_filter_hz;
      r.floor = prepare_for_contact(model, r.track, options.flatten_feet);
    }
    if (!r.flights.empty())
      r.diagnostics.info("flights",
                         fmt::format("the motion has {} flight phase{} (both feet off the floor, the centre of mass falling at "
                                     "{:.1f} m/s^2 on average): angles low-passed at {:g} Hz",
                                     r.flights.size(), r.flights.size() == 1 ? "" : "s", mean_fall(r.flights), r.filter_hz));
    const FloorAlignment& floor = r.floor->floor;
    for (const FootFlattening& f : r.floor->feet)
      r.diagnostics.info("feet_flattened",
                         fmt::format("{}: sole tilted {:+.1f} deg along, {:+.1f} deg across over {} stance frames; foot turned {:+.1f} / "
                                     "{:+.1f} deg at the ankle",
                                     f.foot, f.tilt_before_rad * 180.0 / M_PI, f.roll_before_rad * 180.0 / M_PI, f.stance_frames,
                                     f.offset_rad * 180.0 / M_PI, f.roll_offset_rad * 180.0 / M_PI),
                         -1, f.foot);
    r.diagnostics.info("floor",
                       fmt::format("the stance feet lay {:.1f} mm from z = 0, tilted {:.2f} deg (scatter {:.1f} mm RMS); "
                                   "aligned, lower foot kept on the floor ({:.1f} mm RMS correction)",
                                   floor.height_m * 1e3, floor.tilt_rad * 180.0 / M_PI, floor.rms_m * 1e3, r.floor->snap_rms_m * 1e3));
  }
  if (support == Support::Distributed && !r.id_options.ground.ground_velocity_W)
    r.id_options.ground.ground_velocity_W = estimate_ground_velocity(model, r.track, r.id_options.ground);
  find_gait_events(model, r, options.events);
  r.id = inverse_dynamics(model, params, r.track, r.id_options, progress);
  both_feet_loaded(model, r);
  if (!r.plates_at_frames.empty())
    r.plate_coverage = plate_coverage(
        model, r.track, r.plates_at_frames,
        stance_from_events(model, r.track, r.id.steps(), r.events, std::max(2, static_cast<int>(std::lround(0.02 * r.track.rate_hz)))),
        r.id.weight_n, support == Support::MeasuredForces, r.diagnostics);
  if (stands_on_floor(support) && !r.plates_at_frames.empty()) {
    const bool windowed = options.window_plates && r.plate_coverage && r.plate_coverage->window_s;
    const std::vector<std::uint8_t> window = windowed ? r.plate_coverage->window_mask() : std::vector<std::uint8_t>{};
    r.plate_comparison = compare_with_plates(model, r.track, r.id, r.plates_at_frames, 20.0, windowed ? &window : nullptr);
    r.diagnostics.info("plates", fmt::format("{} forces against the trial's force plates (not used): per-foot vertical force RMSE "
                                             "{:.0f} N = {:.1f}% of body weight (r {:.3f}; the best split of that total {:.1f}%) over {} samples{}",
                                             support_name(support), r.plate_comparison->vertical_rmse_n,
                                             100.0 * r.plate_comparison->vertical_rmse_over_weight, r.plate_comparison->vertical_r,
                                             100.0 * r.plate_comparison->floor_rmse_over_weight, r.plate_comparison->samples,
                                             windowed ? fmt::format(" ({:.2f}-{:.2f} s, every foot in stance on a plate)",
                                                                    (*r.plate_coverage->window_s)[0], (*r.plate_coverage->window_s)[1])
                                                      : std::string()));
  }
  r.diagnostics.append(r.id.diagnostics);
  r.id_seconds = since(t0);
  if (options.replay) {
    const auto t1 = Clock::now();
    r.consistency = replay_consistency(model, params, r.track, r.id);
    r.diagnostics.append(r.consistency->diagnostics);
    r.replay = replay_through_contacts(model, params, r.track, r.id);
    r.diagnostics.append(r.replay->diagnostics);
    r.replay_seconds = since(t1);
  }
  return r;
}

}  // namespace hdm
