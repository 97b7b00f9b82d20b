#include "hdm/dynamics/run_dynamics.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "hdm/core/error.h"
#include "hdm/dynamics/pose_lowpass.h"

namespace hdm {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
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

std::string replay_text(const DynamicsResult& r) {
  std::string out;
  if (r.consistency) out += "consistency replay (every recovered load applied again): " + consistency_replay_text(*r.consistency) + "\n";
  if (r.replay)
    out += "replay through the contacts (torques feed-forward, weak residual): " +
           contact_replay_text(*r.replay, (r.track.frames() - 1) * r.track.dt()) + "\n";
  return out;
}

DynamicsResult run_dynamics(const BodyModel& model, const Params& params, const PoseTrack& fitted, const DynamicsOptions& options,
                            const std::function<void(int, int)>& progress) {
  DynamicsResult r;
  const auto t0 = Clock::now();
  const Support support = options.id.support;
  check_track(model, fitted, "inverse dynamics", 3);
  r.track = lowpass_poses(fitted, options.filter_hz);
  r.id_options = options.id;
  if (!options.plates.empty()) r.plates_at_frames = plates_at_frames(options.plates, r.track.rate_hz, r.track.frames(), r.track.start_s);
  if (support == Support::MeasuredForces) {
    if (options.plates.empty()) fail("measured-force inverse dynamics needs force plates (a trial's own, or an OpenSim GRF file)");
    r.id_options.ground_loads = r.plates_at_frames;
  }
  if (stands_on_floor(support) && options.align_floor) {
    r.floor = prepare_for_contact(model, r.track, options.flatten_feet);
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
  r.id = inverse_dynamics(model, params, r.track, r.id_options, progress);
  if (stands_on_floor(support) && !r.plates_at_frames.empty()) {
    r.plate_comparison = compare_with_plates(model, r.track, r.id, r.plates_at_frames);
    r.diagnostics.info("plates", fmt::format("{} forces against the trial's force plates (not used): per-foot vertical force RMSE "
                                             "{:.0f} N = {:.1f}% of body weight over {} samples",
                                             support_name(support), r.plate_comparison->vertical_rmse_n,
                                             100.0 * r.plate_comparison->vertical_rmse_over_weight, r.plate_comparison->samples));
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
