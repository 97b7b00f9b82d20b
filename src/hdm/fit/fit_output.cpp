#include "hdm/fit/fit_output.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/version.h"
#include "hdm/io/sto.h"
#include "hdm/io/table_csv.h"
#include "hdm/io/trc.h"

namespace hdm {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* kPelvisColumns[6] = {"pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_tilt", "pelvis_list", "pelvis_rotation"};

// A heading (rad) shifted by whole turns to lie within half a turn of the previous frame's.
double unwrapped(double angle, double previous) {
  return previous + std::remainder(angle - previous, 2.0 * std::numbers::pi);
}
}  // namespace

// R = Rz(rotation) Rx(tilt) Ry(list): the Z-X-Y Cardan sequence, in the z-up world.
Vec3 pelvis_angles(const Quat& q) {
  const Vec3 zxy = cardan_zxy(q.normalized().toRotationMatrix());
  return {zxy[1], zxy[2], zxy[0]};
}

Quat pelvis_orientation(const Vec3& a) {
  return Quat(from_cardan_zxy(Vec3(a.z(), a.x(), a.y())));
}

TimeSeriesTable joint_angle_table(const BodyModel& model, const PoseTrack& track, bool degrees) {
  const std::vector<Pose>& poses = track.poses;
  TimeSeriesTable t;
  const double k = degrees ? kRadToDeg : 1.0;
  const char* angle_unit = degrees ? "deg" : "rad";
  for (int i = 0; i < 6; ++i) {
    t.columns.emplace_back(kPelvisColumns[i]);
    t.units.emplace_back(i < 3 ? "m" : angle_unit);
  }
  for (const Dof& d : model.dofs()) {
    t.columns.push_back(d.name);
    t.units.emplace_back(angle_unit);
  }
  t.in_degrees = degrees;
  t.time_s = track.times_s();
  t.values.resize(static_cast<Eigen::Index>(poses.size()), static_cast<Eigen::Index>(t.columns.size()));
  double previous_rotation = 0.0;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const Pose& p = poses[f];
    const auto r = static_cast<Eigen::Index>(f);
    for (int i = 0; i < 3; ++i) t.values(r, i) = p.root_position_W[i];
    Vec3 a = pelvis_angles(p.root_orientation_W);
    if (f > 0) a.z() = unwrapped(a.z(), previous_rotation);
    previous_rotation = a.z();
    for (int i = 0; i < 3; ++i) t.values(r, 3 + i) = a[i] * k;
    for (int i = 0; i < model.dof_count(); ++i) t.values(r, 6 + i) = p.q[i] * k;
  }
  t.metadata["frame"] = "world, z up, SI; pelvis angles R = Rz(rotation) Rx(tilt) Ry(list); hdm docs/model.md";
  t.metadata["model"] = model.name();
  return t;
}

TimeSeriesTable opensim_angle_table(const BodyModel& model, const PoseTrack& track) {
  const OpenSimCoordinates map(model);
  TimeSeriesTable t;
  for (int i = 0; i < map.size(); ++i) {
    t.columns.push_back(map.names()[static_cast<std::size_t>(i)]);
    t.units.emplace_back(map.is_translation(i) ? "m" : "deg");
  }
  t.in_degrees = true;
  t.time_s = track.times_s();
  t.values.resize(track.frames(), map.size());
  const int rotation = 2;  // pelvis_rotation, unwrapped over time
  double previous_rotation = 0.0;
  SegmentPoses sp;
  std::vector<double> q(static_cast<std::size_t>(map.size()));
  for (int f = 0; f < track.frames(); ++f) {
    const Pose& p = track.poses[static_cast<std::size_t>(f)];
    forward_kinematics(model, p, sp);
    map.coordinates(p, sp, q.data());
    if (f > 0) q[rotation] = unwrapped(q[rotation], previous_rotation);
    previous_rotation = q[rotation];
    for (int i = 0; i < map.size(); ++i)
      t.values(f, i) = map.is_translation(i) ? q[static_cast<std::size_t>(i)] : q[static_cast<std::size_t>(i)] * kRadToDeg;
  }
  t.metadata["coordinates"] = "opensim";
  t.metadata["frame"] = "OpenSim ground: x forward, y up, z right (the y-up file frame); gait2392/Rajagopal coordinates; hdm docs/model.md";
  t.metadata["model"] = model.name();
  return t;
}

namespace {

// A track with no poses yet, on an angle table's clock: its rate from the time column (rows - 1 over
// the span), its start the first time. Throws naming `name` for fewer than two rows or a time column
// that does not increase.
PoseTrack empty_track_of(const TimeSeriesTable& table, const std::string& name) {
  if (table.rows() < 2 || table.time_s.size() < 2) fail("{}: needs at least 2 rows of joint angles, has {}", name, table.rows());
  const double span_s = table.time_s.back() - table.time_s.front();
  if (!(span_s > 0.0) || !std::isfinite(span_s))
    fail("{}: the time column runs from {} to {} s; it must increase", name, table.time_s.front(), table.time_s.back());
  PoseTrack track;
  track.rate_hz = static_cast<double>(table.time_s.size() - 1) / span_s;
  track.start_s = table.time_s.front();
  return track;
}

// An OpenSim-coordinates table (--coordinates opensim) back to poses: it carries every segment through
// the coordinates that complete hdm's body (opensim_coordinates.h).
PoseTrack track_from_opensim_table(const BodyModel& model, const TimeSeriesTable& table, const std::string& name) {
  const OpenSimCoordinates map(model);
  std::vector<int> column(static_cast<std::size_t>(map.size()), -1);
  std::vector<std::string> missing;
  for (int i = 0; i < map.size(); ++i) {
    const auto c = table.find(map.names()[static_cast<std::size_t>(i)]);
    if (c) column[static_cast<std::size_t>(i)] = *c;
    if (!c && i >= map.standard_count()) missing.push_back(map.names()[static_cast<std::size_t>(i)]);
    if (!c && i < map.standard_count() && !map.names()[static_cast<std::size_t>(i)].starts_with("lumbar_") &&
        !map.names()[static_cast<std::size_t>(i)].starts_with("arm_"))
      missing.push_back(map.names()[static_cast<std::size_t>(i)]);
  }
  if (!missing.empty())
    fail(
        "{}: holds OpenSim coordinates without {} of those that place every hdm segment ({}); an OpenSim model's own IK carries "
        "fewer joints than hdm's body. Give hdm the angles_hdm.mot written beside it, or the marker trial",
        name, missing.size(), fmt::join(missing, ", "));
  PoseTrack track = empty_track_of(table, name);
  const double k = table.in_degrees ? std::numbers::pi / 180.0 : 1.0;
  std::vector<double> v(static_cast<std::size_t>(map.size()), 0.0);
  for (int r = 0; r < table.rows(); ++r) {
    for (int i = 0; i < map.size(); ++i) {
      const int c = column[static_cast<std::size_t>(i)];
      v[static_cast<std::size_t>(i)] = c < 0 ? 0.0 : table.values(r, c) * (map.is_translation(i) ? 1.0 : k);
      if (!std::isfinite(v[static_cast<std::size_t>(i)]))
        fail("{}: row {} (t = {} s) holds a NaN or infinite {}; fill or trim the gap", name, r + 1,
             table.time_s[static_cast<std::size_t>(r)], map.names()[static_cast<std::size_t>(i)]);
    }
    track.poses.push_back(map.pose(v.data()));
  }
  return track;
}

}  // namespace

PoseTrack track_from_angle_table(const BodyModel& model, const TimeSeriesTable& table, const std::string& name, Diagnostics& diagnostics) {
  {
    const auto it = table.metadata.find("coordinates");
    const bool opensim = (it != table.metadata.end() && it->second == "opensim") ||
                         (table.find("knee_angle_r") && !table.find("knee_flexion_r") && model.find_dof("knee_flexion_r"));
    if (opensim) return track_from_opensim_table(model, table, name);
  }
  PoseTrack track = empty_track_of(table, name);
  const double k = table.in_degrees ? std::numbers::pi / 180.0 : 1.0;
  std::vector<int> dof_col(static_cast<std::size_t>(model.dof_count()), -1);
  std::vector<std::string> missing;
  for (int i = 0; i < model.dof_count(); ++i) {
    if (auto c = table.find(model.dofs()[static_cast<std::size_t>(i)].name))
      dof_col[static_cast<std::size_t>(i)] = *c;
    else
      missing.push_back(model.dofs()[static_cast<std::size_t>(i)].name);
  }
  if (missing.size() == static_cast<std::size_t>(model.dof_count()))
    fail("the angle table has no column named after a DOF of model '{}' (such as {}); write columns like hdm ik's angles.mot", model.name(),
         model.dofs()[0].name);
  if (!missing.empty())
    diagnostics.warn("dof_absent", fmt::format("{} DOF have no column in the angle table and are held at 0: {}", missing.size(),
                                               fmt::format("{}", fmt::join(missing, ", "))));
  int pelvis[6];
  bool has_pelvis = true;
  for (int i = 0; i < 6; ++i) {
    auto c = table.find(kPelvisColumns[i]);
    pelvis[i] = c ? *c : -1;
    has_pelvis &= c.has_value();
  }
  std::vector<Pose>& out = track.poses;
  for (int r = 0; r < table.rows(); ++r) {
    Pose p = reference_pose(model);
    for (int i = 0; i < model.dof_count(); ++i) {
      const int c = dof_col[static_cast<std::size_t>(i)];
      if (c >= 0) p.q[i] = table.values(r, c) * k;
    }
    if (has_pelvis) {
      p.root_position_W = Vec3(table.values(r, pelvis[0]), table.values(r, pelvis[1]), table.values(r, pelvis[2]));
      p.root_orientation_W =
          pelvis_orientation(Vec3(table.values(r, pelvis[3]), table.values(r, pelvis[4]), table.values(r, pelvis[5])) * k);
    }
    if (!p.q.allFinite() || !p.root_position_W.allFinite())
      fail("angle table row {} (t = {} s) holds a NaN or infinite value; fill or trim the gap", r + 1,
           table.time_s[static_cast<std::size_t>(r)]);
    out.push_back(std::move(p));
  }
  return track;
}

TimeSeriesTable root_pose_table(const FitResult& fit) {
  TimeSeriesTable t;
  t.columns = {"pelvis_x", "pelvis_y", "pelvis_z", "pelvis_qw", "pelvis_qx", "pelvis_qy", "pelvis_qz"};
  t.units = {"m", "m", "m", "", "", "", ""};
  t.time_s = fit.track.times_s();
  t.values.resize(fit.frames(), 7);
  for (int f = 0; f < fit.frames(); ++f) {
    const Pose& p = fit.track.poses[static_cast<std::size_t>(f)];
    const Quat q = canonical(p.root_orientation_W);
    t.values.row(f) << p.root_position_W.x(), p.root_position_W.y(), p.root_position_W.z(), q.w(), q.x(), q.y(), q.z();
  }
  return t;
}

MarkerData model_marker_data(const FitResult& fit) {
  MarkerData md;
  md.labels = fit.marker_names;
  md.rate_hz = fit.track.rate_hz;
  md.first_frame = fit.track.file_first_frame;
  md.positions_W = fit.model_markers_W;
  return md;
}

TimeSeriesTable marker_distance_table(const FitResult& fit) {
  TimeSeriesTable t;
  for (const auto& n : fit.marker_names) {
    t.columns.push_back(n + "_distance");
    t.units.emplace_back("m");
  }
  t.time_s = fit.track.times_s();
  t.values = fit.marker_distance_m;
  return t;
}

nlohmann::json fit_summary_json(const BodyModel& model, const FitResult& fit, const std::string& trial_path) {
  nlohmann::json per_marker = nlohmann::json::object();
  for (int i = 0; i < fit.markers(); ++i) {
    const double v = fit.per_marker_rms_m[static_cast<std::size_t>(i)];
    per_marker[fit.marker_names[static_cast<std::size_t>(i)]] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  }
  nlohmann::json flags = nlohmann::json::object();
  int jump = 0, unmarked = 0, missing = 0;
  for (auto f : fit.track.flags) {
    jump += (f & kFrameMarkerJump) != 0;
    unmarked += (f & kFrameSegmentUnmarked) != 0;
    missing += (f & kFrameMarkerMissing) != 0;
  }
  return {{"hdm_version", kVersion},
          {"trial", trial_path},
          {"model", model.name()},
          {"frames", fit.frames()},
          {"rate_hz", fit.track.rate_hz},
          {"first_frame", fit.track.first_frame},
          {"markers_used", fit.markers()},
          {"frames_flagged", fit.frames_flagged},
          {"frames_with_marker_jump", jump},
          {"frames_with_unmarked_segment", unmarked},
          {"frames_with_missing_marker", missing},
          {"marker_rms_m", std::isfinite(fit.marker_rms_m) ? nlohmann::json(fit.marker_rms_m) : nlohmann::json(nullptr)},
          {"marker_max_m", fit.marker_max_m},
          {"per_marker_rms_m", per_marker},
          {"settle_steps", fit.settle_steps},
          {"settled", fit.settled},
          {"settle_seconds", fit.settle_seconds},
          {"fit_seconds", fit.fit_seconds},
          {"fps", fit.fps},
          {"diagnostics", to_json(fit.diagnostics)}};
}

void write_fit_outputs(const std::string& dir, const BodyModel& model, const FitResult& fit, const std::string& trial_path,
                       const nlohmann::json& summary, CoordinateConvention coordinates) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail("{}: cannot create the output folder: {}", dir, ec.message());
  const std::string d = dir + "/";
  TimeSeriesTable deg = joint_angle_table(model, fit.track, true);
  deg.metadata["source"] = trial_path;
  if (coordinates == CoordinateConvention::kOpenSim) {
    TimeSeriesTable os = opensim_angle_table(model, fit.track);
    os.metadata["source"] = trial_path;
    write_sto(d + "angles.mot", os);
    write_sto(d + "angles_hdm.mot", deg);
  } else {
    write_sto(d + "angles.mot", deg);
  }
  write_table_csv(d + "angles.csv", joint_angle_table(model, fit.track, false));
  write_table_csv(d + "root_pose.csv", root_pose_table(fit));
  write_trc(d + "model_markers.trc", model_marker_data(fit));
  write_table_csv(d + "marker_distances.csv", marker_distance_table(fit));
  write_text_file(d + "ik_summary.json", summary.dump(2) + "\n");
}

}  // namespace hdm
