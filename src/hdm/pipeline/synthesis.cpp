#include "hdm/pipeline/synthesis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/core/output_folder.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/sto.h"
#include "hdm/io/table_csv.h"
#include "hdm/io/trial_io.h"
#include "hdm/sim/params.h"

namespace hdm {

namespace {

std::string stem_of(const std::string& out_path) {
  const std::filesystem::path out(out_path);
  return (out.parent_path() / out.stem()).string();
}

// The poses of the motion, placed on the floor where they have no pelvis path of their own.
PoseTrack planned_motion(const BodyModel& model, const SynthesisOptions& o, PlacementReport& placement, Diagnostics& diagnostics) {
  PoseTrack track;
  track.rate_hz = o.walk.rate_hz;
  if (o.motion == "walk") {
    track.poses = place_on_ground(model, walk_plan(model, o.walk), &placement);
  } else if (o.motion == "rom") {
    RomOptions ro;
    ro.rate_hz = o.walk.rate_hz;
    track.poses = place_on_ground(model, rom_plan(model, ro), &placement);
  } else if (o.motion == "static") {
    JointAngleSequence seq;
    seq.rate_hz = o.walk.rate_hz;
    const int n = std::max(2, static_cast<int>(std::lround(o.static_seconds * seq.rate_hz)));
    for (int i = 0; i < n; ++i) {
      seq.time_s.push_back(i / seq.rate_hz);
      seq.q.push_back(preferred_pose(model).q);
      seq.root_orientation_W.push_back(Quat::Identity());
    }
    track.poses = place_on_ground(model, seq, &placement);
  } else {
    const TimeSeriesTable table = read_sto(o.motion);
    track = track_from_angle_table(model, table, o.motion, diagnostics);
    track.start_s = 0.0;
    if (!table.find("pelvis_tx")) {
      JointAngleSequence seq;
      seq.rate_hz = track.rate_hz;
      seq.time_s = table.time_s;
      for (const Pose& p : track.poses) {
        seq.q.push_back(p.q);
        seq.root_orientation_W.push_back(p.root_orientation_W);
      }
      track.poses = place_on_ground(model, seq, &placement);
    }
  }
  return track;
}

// The run's known forces as one floor-level plate per foot (type 2, C3D corners), each covering the
// whole runway so that a C3D keeps them: corner 1 at (+x, +y), plate x along world y and plate y along
// world x, so plate z points down into the floor as C3D plates do.
std::vector<ForcePlate> known_force_plates(const std::vector<ForcePlate>& ground, const std::vector<Vec3>& com_W) {
  double y_lo = 0.0, y_hi = 0.0;
  for (const ForcePlate& f : ground)
    for (const Vec3& p : f.cop_W)
      if (p.allFinite()) y_lo = std::min(y_lo, p.y()), y_hi = std::max(y_hi, p.y());
  for (const Vec3& c : com_W) y_lo = std::min(y_lo, c.y()), y_hi = std::max(y_hi, c.y());
  y_lo -= 0.5;
  y_hi += 0.5;
  const double x = 0.6;
  std::vector<ForcePlate> plates;
  for (const ForcePlate& foot : ground) {
    ForcePlate p = foot;
    p.type = 2;
    p.corners_W = {Vec3(x, y_hi, 0.0), Vec3(x, y_lo, 0.0), Vec3(-x, y_lo, 0.0), Vec3(-x, y_hi, 0.0)};
    set_plate_geometry(p);
    for (std::size_t k = 0; k < p.force_W.size(); ++k)
      p.moment_W[k] = p.cop_W[k].allFinite() ? Vec3((p.cop_W[k] - p.centre_W).cross(p.force_W[k]) + Vec3(0.0, 0.0, p.free_moment_nm[k]))
                                             : Vec3::Zero();
    plates.push_back(std::move(p));
  }
  return plates;
}

}  // namespace

SynthesisResult synthesize(const BodyModel& model, const SynthesisOptions& o) {
  if (!o.physics.empty() && o.physics != "residual" && o.physics != "contact")
    fail("synth: --physics must be 'residual' or 'contact', got '{}'", o.physics);
  if ((o.motion == "run" || o.motion == "weight-shift") && !o.physics.empty())
    fail("synth: --motion {} is dynamically consistent already and writes its known ground forces (<out>_true_grf.mot); leave out "
         "--physics '{}'",
         o.motion, o.physics);
  SynthesisResult r;
  if (o.motion == "run") {
    RunOptions ro = o.run;
    ro.strides = o.walk.strides;
    ro.rate_hz = o.walk.rate_hz;
    ro.gravity_m_s2 = Params{}.world.gravity_m_s2.norm();
    r.run = run_plan(model, ro);
    r.truth = r.run->track;
    r.placement.max_penetration_m = r.run->report.max_stance_height_m;
    r.placement.max_float_m = r.run->report.max_stance_height_m;
    r.placement.max_stance_slip_m = r.run->report.max_stance_slip_m;
  } else if (o.motion == "weight-shift") {
    WeightShiftOptions wo = o.shift;
    wo.rate_hz = o.walk.rate_hz;
    wo.gravity_m_s2 = Params{}.world.gravity_m_s2.norm();
    r.shift = weight_shift_plan(model, wo);
    r.truth = r.shift->track;
    r.placement.max_stance_slip_m = r.shift->max_foot_slip_m;
  } else if (o.motion == "reach") {
    ReachOptions ro = o.reach;
    ro.rate_hz = o.walk.rate_hz;
    r.reach = reach_plan(model, ro);
    r.truth = r.reach->track;
    r.placement.max_stance_slip_m = r.reach->max_stance_slip_m;
  } else {
    r.truth = planned_motion(model, o, r.placement, r.diagnostics);
  }
  if (!o.physics.empty()) {
    IdOptions io;
    io.support = o.physics == "residual" ? Support::Residual : Support::Contact;
    io.step_check_every = 0;
    r.physics = inverse_dynamics(model, Params{}, r.truth, io);
    r.truth.poses = r.physics->achieved;  // the truth is what the model did
    for (const auto& d : r.physics->diagnostics.items()) r.diagnostics.warn(d.code, d.message);
  }
  r.trial.markers = markers_from_poses(model, r.truth, o.noise_mm * 1e-3, o.seed);
  r.trial.metadata["generator"] = "hdm synth --motion " + o.motion;
  if (r.run) r.trial.force_plates = known_force_plates(r.run->ground, r.run->com_W);
  if (r.shift) r.trial.force_plates = known_force_plates(r.shift->ground, r.shift->com_W);
  r.distance_m = (r.truth.poses.back().root_position_W - r.truth.poses.front().root_position_W).norm();
  return r;
}

TimeSeriesTable known_grf_table(const BodyModel& model, const RunPlan& plan) {
  return known_grf_table(model, plan.ground, plan.track, "hdm synth --motion run: known ground reaction forces");
}

TimeSeriesTable known_grf_table(const BodyModel& model, const std::vector<ForcePlate>& ground, const PoseTrack& track,
                                const std::string& source) {
  if (ground.size() != model.contact_groups().size())
    fail("known ground forces: the plan has {} feet, model '{}' {} contact groups", ground.size(), model.name(),
         model.contact_groups().size());
  TimeSeriesTable t = grf_table(ground, UpAxis::kY, 1e-3);
  t.time_s = track.times_s();
  // OpenSim's per-foot names: r_ground_force_vx .. r_ground_torque_z, then l_...
  for (std::string& c : t.columns) {
    for (std::size_t g = 0; g < ground.size(); ++g) {
      const std::string& foot = model.contact_groups()[g].name;
      const std::string prefix = foot.ends_with("_r") ? "r" : foot.ends_with("_l") ? "l" : foot;
      for (const char* kind : {"ground_force", "ground_torque"}) {
        const std::string from = fmt::format("{}_{}_", kind, g + 1);
        if (c.starts_with(from)) c = prefix + "_" + kind + "_" + c.substr(from.size());
      }
    }
  }
  t.metadata["source"] = source;
  return t;
}

std::vector<std::string> synthesis_files(const std::string& out_path, const SynthesisOptions& o) {
  const std::string stem = stem_of(out_path);
  std::vector<std::string> files{out_path, stem + "_true.mot", stem + "_true.csv"};
  if (!o.physics.empty()) {
    for (const char* suffix : {"_true_torques.sto", "_true_grf.mot", "_true_residuals.sto"}) files.push_back(stem + suffix);
  } else if (o.motion == "run" || o.motion == "weight-shift") {
    files.push_back(stem + "_true_grf.mot");
  }
  return files;
}

void write_synthesis(const std::string& out_path, const BodyModel& model, const SynthesisResult& r, const SynthesisOptions& options) {
  check_output_files(synthesis_files(out_path, options), {options.motion});
  write_trial(out_path, r.trial);
  const std::string stem = stem_of(out_path);
  TimeSeriesTable truth = joint_angle_table(model, r.truth, true);
  truth.metadata["source"] = "hdm synth ground truth";
  write_sto(stem + "_true.mot", truth);
  write_table_csv(stem + "_true.csv", joint_angle_table(model, r.truth, false));
  if (r.physics) {
    write_sto(stem + "_true_torques.sto", joint_torque_table(*r.physics));
    write_sto(stem + "_true_grf.mot", grf_foot_table(*r.physics));
    write_sto(stem + "_true_residuals.sto", residual_table(*r.physics));
  }
  if (r.run) write_sto(stem + "_true_grf.mot", known_grf_table(model, *r.run));
  if (r.shift)
    write_sto(stem + "_true_grf.mot",
              known_grf_table(model, r.shift->ground, r.shift->track, "hdm synth --motion weight-shift: known ground reaction forces"));
}

nlohmann::json synthesis_json(const SynthesisResult& r, const SynthesisOptions& o, const std::string& out_path) {
  nlohmann::json j = {{"trial", out_path},
          {"truth_mot", stem_of(out_path) + "_true.mot"},
          {"frames", r.trial.markers.frames()},
          {"rate_hz", r.truth.rate_hz},
          {"markers", r.trial.markers.markers()},
          {"noise_mm", o.noise_mm},
          {"seed", o.seed},
          {"distance_m", r.distance_m},
          {"max_penetration_m", r.placement.max_penetration_m},
          {"max_float_m", r.placement.max_float_m},
          {"physics", o.physics.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.physics)},
          {"diagnostics", to_json(r.diagnostics)}};
  if (r.run) {
    const RunPlan& p = *r.run;
    nlohmann::json stances = nlohmann::json::array(), flights = nlohmann::json::array();
    for (const FootStance& s : p.stances)
      stances.push_back({{"foot", p.foot_names[static_cast<std::size_t>(s.foot)]}, {"touchdown_s", s.touchdown_s}, {"toe_off_s", s.toe_off_s}});
    for (const auto& [a, b] : p.flights) flights.push_back({{"start_s", a}, {"end_s", b}});
    j["run"] = {{"truth_grf", stem_of(out_path) + "_true_grf.mot"},
                {"speed_m_s", p.options.speed_m_s},
                {"step_frequency_hz", p.options.step_frequency_hz},
                {"duty_factor", p.options.duty_factor},
                {"strike", foot_strike_name(p.options.strike)},
                {"stride_s", p.timing.stride_s},
                {"stance_s", p.timing.stance_s},
                {"flight_s", p.timing.flight_s},
                {"weight_n", p.weight_n},
                {"peak_vertical_force_n", p.peak_vertical_force_n},
                {"stances", stances},
                {"flights", flights},
                {"max_stance_slip_m", p.report.max_stance_slip_m},
                {"max_stance_height_m", p.report.max_stance_height_m},
                {"min_clearance_m", p.report.min_clearance_m},
                {"max_cop_offset_m", p.report.max_cop_offset_m},
                {"max_cop_outside_foot_m", p.report.max_cop_outside_foot_m},
                {"max_flight_moment_nm", p.report.max_flight_moment_nm},
                {"max_flight_tilt_moment_nm", p.report.max_flight_tilt_moment_nm},
                {"max_free_moment_nm", p.report.max_free_moment_nm},
                {"max_turn_rad", p.report.max_turn_rad},
                {"turn_rounds", p.report.turn_rounds},
                {"min_swing_rate_carried", p.report.min_swing_rate_carried}};
  }
  if (r.shift) {
    const WeightShiftPlan& p = *r.shift;
    j["weight_shift"] = {{"truth_grf", stem_of(out_path) + "_true_grf.mot"},
                         {"seconds", p.options.seconds},
                         {"quiet_s", p.options.quiet_s},
                         {"hip_angle_deg", p.options.hip_angle_deg},
                         {"weight_n", p.weight_n},
                         {"max_com_shift_m", p.max_com_shift_m},
                         {"min_foot_share", p.min_foot_share},
                         {"max_foot_slip_m", p.max_foot_slip_m},
                         {"max_cop_offset_m", p.max_cop_offset_m}};
  }
  if (r.reach) {
    const ReachPlan& p = *r.reach;
    j["reach"] = {{"target_forward_m", p.options.target.forward_m},
                  {"target_height_m", p.options.target.height_m},
                  {"target_side_m", p.options.target.side_m},
                  {"target_W_m", {p.target_W.x(), p.target_W.y(), p.target_W.z()}},
                  {"step_m", p.step_m},
                  {"hand_error_m", p.hand_error_m},
                  {"max_stance_slip_m", p.max_stance_slip_m},
                  {"max_com_offset_m", p.max_com_offset_m},
                  {"hold_start_s", p.hold_start_frame / p.track.rate_hz},
                  {"hold_end_s", p.hold_end_frame / p.track.rate_hz}};
  }
  return j;
}

std::string synthesis_text(const SynthesisResult& r, const SynthesisOptions& o, const std::string& out_path) {
  const std::string stem = stem_of(out_path);
  std::string out = fmt::format("wrote {} ({} frames at {:g} Hz, {} markers, noise {:g} mm) and {}_true.mot/.csv\n", out_path,
                                r.trial.markers.frames(), r.truth.rate_hz, r.trial.markers.markers(), o.noise_mm, stem);
  if (r.physics)
    out +=
        fmt::format("physics ({}): truth torques, ground forces and residuals in {}_true_torques.sto, _true_grf.mot, _true_residuals.sto\n",
                    o.physics, stem);
  if (r.run) {
    const RunPlan& p = *r.run;
    out += fmt::format(
        "run at {:g} m/s, {:g} steps/s, duty factor {:g} ({}): stance {:.3f} s, flight {:.3f} s, {} stances; known ground forces (peak "
        "{:.2f} x weight) in {}_true_grf.mot\n",
        p.options.speed_m_s, p.options.step_frequency_hz, p.options.duty_factor, foot_strike_name(p.options.strike), p.timing.stance_s,
        p.timing.flight_s, p.stances.size(), p.peak_vertical_force_n / p.weight_n, stem);
    out += fmt::format(
        "pelvis travels {:.2f} m; stance foot {:.1e} m from the floor and slides {:.1e} m a frame at worst; feet out of stance {:.1e} m "
        "above it at least{}{}\n",
        r.distance_m, p.report.max_stance_height_m, p.report.max_stance_slip_m, p.report.min_clearance_m,
        p.report.min_clearance_m < 0.0
            ? fmt::format(" (warning: a swing foot passes {:.1f} mm under the floor; try a lower speed or a higher step frequency)",
                          -1e3 * p.report.min_clearance_m)
            : std::string(),
        p.report.min_swing_rate_carried < 1.0
            ? fmt::format("; {:.0f}% of a toe off's joint rate carried into swing at least, to keep the hip and knee in their ranges",
                          100.0 * p.report.min_swing_rate_carried)
            : std::string());
    out += fmt::format(
        "angular momentum about the centre of mass kept in pitch and roll by turning the whole body up to {:.1f} deg ({:.1f} N m of "
        "change left in flight, the centre of pressure {:.1f} mm from where the moments need it); about the vertical the free moment "
        "carries up to {:.0f} N m in stance and {:.0f} N m is left in flight\n",
        p.report.max_turn_rad * 180.0 / std::numbers::pi, p.report.max_flight_tilt_moment_nm, 1e3 * p.report.max_cop_offset_m,
        p.report.max_free_moment_nm, p.report.max_flight_moment_nm);
  } else if (r.shift) {
    const WeightShiftPlan& p = *r.shift;
    out += fmt::format(
        "weight shift over {:g} s (hips {:g} deg): the centre of mass moves {:.3f} m sideways, a foot carries {:.0f}% of the weight at "
        "least; known ground forces per foot in {}_true_grf.mot; feet move {:.1e} m at most, the angular momentum would move the centre "
        "of pressure {:.1e} m\n",
        p.options.seconds, p.options.hip_angle_deg, p.max_com_shift_m, 100.0 * p.min_foot_share, stem, p.max_foot_slip_m,
        p.max_cop_offset_m);
  } else if (r.reach) {
    const ReachPlan& p = *r.reach;
    out += fmt::format(
        "reach with the right hand to {:g} m forward, {:g} m high, {:g} m sideways{}: the hand within {:.1f} mm of it while it holds; "
        "standing feet move {:.1e} m, the centre of mass {:.1e} m from over the support at most\n",
        p.options.target.forward_m, p.options.target.height_m, p.options.target.side_m,
        p.step_m > 0.0 ? fmt::format(" after a step of {:.2f} m", p.step_m) : std::string(), p.hand_error_m * 1e3, p.max_stance_slip_m,
        p.max_com_offset_m);
  } else {
    out += fmt::format("pelvis travels {:.2f} m; lowest point {:.1e} m below / {:.1e} m above the floor at worst\n", r.distance_m,
                       r.placement.max_penetration_m, r.placement.max_float_m);
  }
  for (const auto& d : r.diagnostics.items()) out += fmt::format("  warning: {}\n", d.message);
  return out;
}

}  // namespace hdm
