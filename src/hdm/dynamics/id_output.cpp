#include "hdm/dynamics/id_output.h"

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/energetics/joint_springs.h"
#include "hdm/io/sto.h"

namespace hdm {

namespace {

TimeSeriesTable table_with_time(const std::vector<double>& time_s, double rate_hz) {
  TimeSeriesTable t;
  t.time_s = time_s;
  t.metadata["DataRate"] = fmt::format("{:g}", rate_hz);
  return t;
}

void add_column(TimeSeriesTable& t, std::string name, std::string unit) {
  t.columns.push_back(std::move(name));
  t.units.push_back(std::move(unit));
}

// "foot_r" -> "r", "foot_l" -> "l", otherwise the name itself.
std::string foot_prefix(const std::string& foot) {
  if (foot.ends_with("_r")) return "r";
  if (foot.ends_with("_l")) return "l";
  return foot;
}

}  // namespace

PowerInput power_input(const IdResult& id, double body_mass_kg) {
  PowerInput p;
  p.time_s = id.time_s;
  p.dof_names = id.dof_names;
  p.tau_nm = id.tau_nm;
  p.qdot_rad_s = id.qdot_rad_s;
  p.joint_names = id.joint_names;
  p.joint_dofs = id.joint_dofs;
  p.joint_torque_W = id.joint_torque_W;
  p.omega_rel_W = id.omega_rel_W;
  p.residual_wrench.resize(id.steps(), 6);
  p.residual_wrench << id.residual_force_W, id.residual_torque_W;
  p.pelvis_twist = id.pelvis_twist;
  p.body_mass_kg = body_mass_kg;
  return p;
}

TimeSeriesTable joint_torque_table(const IdResult& id) {
  TimeSeriesTable t = table_with_time(id.time_s, id.rate_hz);
  for (const std::string& d : id.dof_names) add_column(t, d + "_moment", "N.m");
  t.values = id.tau_nm;
  t.metadata["inDegrees"] = "no";
  return t;
}

TimeSeriesTable opensim_moment_table(const BodyModel& model, const DynamicsResult& dynamics) {
  const IdResult& id = dynamics.id;
  const OpenSimCoordinates map(model);
  TimeSeriesTable t = table_with_time(id.time_s, id.rate_hz);
  for (int i = 0; i < map.size(); ++i) add_column(t, map.force_name(i), map.is_translation(i) ? "N" : "N.m");
  const int n = std::min(id.steps(), dynamics.track.frames());
  t.time_s.resize(static_cast<std::size_t>(n));
  t.values.resize(n, map.size());
  SegmentPoses sp;
  Eigen::VectorXd torque_W(id.joint_torque_W.cols()), tau(id.tau_nm.cols());
  std::vector<double> out(static_cast<std::size_t>(map.size()));
  for (int k = 0; k < n; ++k) {
    const Pose& p = dynamics.track.poses[static_cast<std::size_t>(k)];
    forward_kinematics(model, p, sp);
    torque_W = id.joint_torque_W.row(k).transpose();
    tau = id.tau_nm.row(k).transpose();
    map.forces(sp, torque_W.data(), tau.data(), id.residual_force_W.row(k).transpose(), id.residual_torque_W.row(k).transpose(),
               out.data());
    for (int i = 0; i < map.size(); ++i) t.values(k, i) = out[static_cast<std::size_t>(i)];
  }
  t.metadata["inDegrees"] = "no";
  t.metadata["coordinates"] = "opensim";
  return t;
}

TimeSeriesTable grf_foot_table(const IdResult& id) {
  std::vector<ForcePlate> feet;
  for (std::size_t g = 0; g < id.foot_names.size(); ++g) {
    ForcePlate p;
    p.type = 0;
    p.rate_hz = id.rate_hz;
    const int n = id.steps();
    for (int k = 0; k < n; ++k) {
      p.force_W.push_back(id.grf_W[g].row(k).transpose());
      p.cop_W.push_back(id.cop_W[g].row(k).transpose());
      p.moment_W.push_back(Vec3::Zero());
      p.free_moment_nm.push_back(id.free_moment_nm[g][k]);
    }
    feet.push_back(std::move(p));
  }
  TimeSeriesTable t = grf_table(feet, UpAxis::kY, 1e-3);
  t.time_s = id.time_s;
  // OpenSim's per-foot names: r_ground_force_vx .. r_ground_torque_z, then l_...
  for (std::string& c : t.columns) {
    for (std::size_t g = 0; g < id.foot_names.size(); ++g) {
      const std::string tag = fmt::format("_{}_", g + 1);
      for (const char* kind : {"ground_force", "ground_torque"}) {
        const std::string from = std::string(kind) + tag;
        if (c.starts_with(from)) c = foot_prefix(id.foot_names[g]) + "_" + kind + "_" + c.substr(from.size());
      }
    }
  }
  t.metadata["source"] =
      id.distributed_ground.empty() ? "hdm inverse dynamics (foot contact)" : "hdm inverse dynamics (foot contact, distributed model)";
  return t;
}

TimeSeriesTable joint_reaction_table(const BodyModel& model, const IdResult& id) {
  TimeSeriesTable t = table_with_time(id.time_s, id.rate_hz);
  const int J = static_cast<int>(model.joints().size());
  for (const Joint& jt : model.joints()) {
    const std::string base = jt.name + "_on_" + model.segments()[static_cast<std::size_t>(jt.child)].name + "_in_ground_";
    for (const char* c : {"fx", "fy", "fz"}) add_column(t, base + c, "N");
    for (const char* c : {"mx", "my", "mz"}) add_column(t, base + c, "N.m");
  }
  t.values.resize(id.steps(), 6 * J);
  for (int j = 0; j < J; ++j) {
    t.values.middleCols(6 * j, 3) = id.joint_force_W.middleCols(3 * j, 3);
    t.values.middleCols(6 * j + 3, 3) = id.joint_torque_W.middleCols(3 * j, 3);
  }
  t.metadata["frame"] = "world, z up";
  return t;
}

TimeSeriesTable residual_table(const IdResult& id) {
  TimeSeriesTable t = table_with_time(id.time_s, id.rate_hz);
  for (int i = 0; i < 6; ++i)
    add_column(t, fmt::format("residual_{}_{}", kResidualDofNames[static_cast<std::size_t>(i)], i < 3 ? "force" : "moment"),
               i < 3 ? "N" : "N.m");
  for (int i = 0; i < 6; ++i) add_column(t, fmt::format("residual_{}_saturated", kResidualDofNames[static_cast<std::size_t>(i)]), "");
  add_column(t, "pelvis_position_error", "m");
  add_column(t, "pelvis_orientation_error", "rad");
  add_column(t, "pelvis_tilt_error", "rad");
  add_column(t, "pelvis_height_error", "m");
  t.values.resize(id.steps(), 16);
  t.values.leftCols(6) = id.residual;
  t.values.middleCols(6, 6) = id.residual_saturated.cast<double>();
  // Error at the end of each step (frame k + 1).
  t.values.col(12) = id.pelvis_position_error_m.tail(id.steps());
  t.values.col(13) = id.pelvis_orientation_error_rad.tail(id.steps());
  t.values.col(14) = id.pelvis_tilt_error_rad.tail(id.steps());
  t.values.col(15) = id.pelvis_height_error_m.tail(id.steps());
  return t;
}

nlohmann::json dynamics_summary_json(const DynamicsResult& dynamics) {
  const auto or_null = [](bool have, double v) { return have ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const ReplayResult* b = dynamics.replay ? &*dynamics.replay : nullptr;
  const ReplayResult* a = dynamics.consistency ? &*dynamics.consistency : nullptr;
  nlohmann::json out = {{"replay_drift_rad", or_null(b, b ? b->replay_drift_rad : 0.0)},
          {"replay_contact_followed_s", or_null(b, b ? b->followed_s : 0.0)},
          {"replay_consistency_drift_rad", or_null(a, a ? a->max_drift_rad : 0.0)},
          {"replay_consistency_servo_max_nm", or_null(a, a ? a->servo_max_nm : 0.0)},
          {"replay_consistency_open_loop_followed_s", or_null(a, a ? a->open_loop_followed_s : 0.0)},
          {"filter_hz", dynamics.filter_hz},
          {"flights", dynamics.flights.size()},
          {"events_source", dynamics.events_source},
          {"strides", dynamics.strides.size()},
          {"both_feet_loaded_fraction", or_null(dynamics.double_support_frames > 0, dynamics.both_feet_loaded_fraction)},
          {"plates_cover_s", dynamics.plate_coverage && dynamics.plate_coverage->window_s
                                 ? nlohmann::json{(*dynamics.plate_coverage->window_s)[0], (*dynamics.plate_coverage->window_s)[1]}
                                 : nlohmann::json(nullptr)}};
  nlohmann::json events = nlohmann::json::array();
  for (const Event& e : dynamics.events) events.push_back({{"time_s", e.time_s}, {"label", e.label}, {"context", e.context}});
  out["events"] = events;
  out["double_support_frames"] = dynamics.double_support_frames;
  if (const auto& c = dynamics.plate_comparison)
    out["contact_vs_plates"] = {{"vertical_rmse_n", c->vertical_rmse_n},
                                {"vertical_rmse_over_weight", c->vertical_rmse_over_weight},
                                {"vertical_r", c->vertical_r},
                                {"floor_rmse_over_weight", c->floor_rmse_over_weight},
                                {"samples", c->samples}};
  return out;
}

TimeSeriesTable replay_table(const BodyModel& model, const ReplayResult& replay) {
  const int n = replay.frames_replayed;
  std::vector<double> time(replay.time_s.begin(), replay.time_s.begin() + n);
  TimeSeriesTable t = table_with_time(time, n > 1 ? 1.0 / (time[1] - time[0]) : 0.0);
  add_column(t, "drift_rms", "rad");
  add_column(t, "pelvis_drift", "m");
  for (const Dof& d : model.dofs()) add_column(t, d.name + "_drift", "rad");
  t.values.resize(n, 2 + model.dof_count());
  t.values.col(0) = replay.drift_rms_rad.head(n);
  t.values.col(1) = replay.pelvis_drift_m.head(n);
  t.values.rightCols(model.dof_count()) = replay.drift_rad.topRows(n);
  return t;
}

nlohmann::json id_summary_json(const DynamicsResult& dynamics, const std::string& source) {
  const IdResult& id = dynamics.id;
  const ReplayResult* replay = dynamics.replay ? &*dynamics.replay : nullptr;
  nlohmann::json feet = nlohmann::json::object();
  for (std::size_t g = 0; g < id.foot_names.size(); ++g)
    feet[id.foot_names[g]] = {{"mean_vertical_n", id.grf_W[g].col(2).mean()}, {"max_vertical_n", id.grf_W[g].col(2).maxCoeff()}};
  nlohmann::json sat = nlohmann::json::object();
  for (int i = 0; i < 6; ++i) sat[kResidualDofNames[static_cast<std::size_t>(i)]] = id.residual_saturated.col(i).cast<double>().mean();
  nlohmann::json bounds = nlohmann::json::object(), beyond = nlohmann::json::object();
  for (std::size_t i = 0; i < id.over_bound_steps.size(); ++i)
    if (id.over_bound_steps[i] > 0)
      bounds[id.dof_names[i]] = {{"steps", id.over_bound_steps[i]},
                                 {"max_nm_per_kg", id.max_torque_nm_per_kg[i]},
                                 {"bound_nm_per_kg", id.torque_bound_nm_per_kg[i]}};
  for (std::size_t i = 0; i < id.beyond_range_frames.size(); ++i)
    if (id.beyond_range_frames[i] > 0) beyond[id.dof_names[i]] = id.beyond_range_frames[i];
  nlohmann::json j = {{"source", source},
                      {"support", support_name(id.support)},
                      {"peak_vertical_grf_over_weight", peak_vertical_grf_over_weight(id)},
                      {"frames", id.steps() + 1},
                      {"steps", id.steps()},
                      {"rate_hz", id.rate_hz},
                      {"weight_n", id.weight_n},
                      {"mean_vertical_grf_over_weight", id.mean_vertical_grf_over_weight},
                      {"feet", feet},
                      {"residual_force_rms_n", id.residual_force_rms_n},
                      {"residual_torque_rms_nm", id.residual_torque_rms_nm},
                      {"residual_saturated_fraction", id.residual_saturated_fraction},
                      {"residual_saturated_fraction_by_dof", sat},
                      {"tracking_max_rad", id.tracking_max_rad},
                      {"balance", id.balance.empty() ? nlohmann::json(nullptr) : nlohmann::json(id.balance)},
                      {"ankle_correction_max_rad", id.ankle_correction_max_rad},
                      {"ankle_flat_fraction", id.ankle_flat_fraction},
                      {"tracking_rms_rad", id.tracking_rms_rad},
                      {"pelvis_position_error_max_m", id.pelvis_position_error_m.maxCoeff()},
                      {"pelvis_position_error_mean_m", id.pelvis_position_error_m.mean()},
                      {"pelvis_orientation_error_max_rad", id.pelvis_orientation_error_rad.maxCoeff()},
                      {"pelvis_tilt_error_max_rad", id.pelvis_tilt_error_rad.size() ? id.pelvis_tilt_error_rad.maxCoeff() : 0.0},
                      {"pelvis_height_error_max_m", id.pelvis_height_error_m.size() ? id.pelvis_height_error_m.cwiseAbs().maxCoeff() : 0.0},
                      {"lost_track_frame", id.lost_track_frame >= 0 ? nlohmann::json(id.lost_track_frame) : nlohmann::json(nullptr)},
                      {"step_check",
                       {{"steps", id.steps_checked},
                        {"max_angle_rad", id.step_check_max_rad},
                        {"max_grf_n", id.step_check_max_grf_n},
                        {"median_angle_rad", id.step_check_median_rad},
                        {"contacts_resolved_max_angle_rad", id.step_check_contact_max_rad},
                        {"contacts_resolved_median_angle_rad", id.step_check_contact_median_rad}}},
                      {"max_abs_torque_nm", id.tau_nm.size() ? id.tau_nm.cwiseAbs().maxCoeff() : 0.0},
                      {"stop_torque_max_nm", id.stop_torque_nm.size() ? id.stop_torque_nm.cwiseAbs().maxCoeff() : 0.0},
                      {"torque_over_bound", bounds},
                      {"beyond_range_frames", beyond},
                      {"motor_over_limit_steps", id.motor_over_limit_steps},
                      {"seconds", id.seconds},
                      {"fps", id.fps},
                      {"diagnostics", to_json(id.diagnostics)}};
  if (replay) {
    j["replay"] = {
        {"frames", replay->frames_replayed},
        {"fell_at_s", replay->fell_at_s >= 0 ? nlohmann::json(replay->fell_at_s) : nlohmann::json(nullptr)},
        {"drift_rms_rad_after_0_1_s",
         replay->drift_rms_rad[std::min<Eigen::Index>(replay->frames_replayed - 1, static_cast<Eigen::Index>(0.1 * id.rate_hz + 0.5))]}};
  }
  j.update(dynamics_summary_json(dynamics));
  if (!id.distributed_ground.empty())
    j["distributed_contacts"] = {{"ground_velocity_m_s", {id.ground_velocity_W.x(), id.ground_velocity_W.y()}}};
  return j;
}

void write_id_outputs(const std::string& dir, const BodyModel& model, const DynamicsResult& dynamics, const nlohmann::json& summary,
                      CoordinateConvention coordinates) {
  const IdResult& id = dynamics.id;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail("{}: cannot create the output folder: {}", dir, ec.message());
  const std::string d = dir + "/";
  if (coordinates == CoordinateConvention::kOpenSim) {
    write_sto(d + "joint_torques.sto", opensim_moment_table(model, dynamics));
    write_sto(d + "joint_torques_hdm.sto", joint_torque_table(id));
  } else {
    write_sto(d + "joint_torques.sto", joint_torque_table(id));
  }
  write_sto(d + "grf.mot", grf_foot_table(id));
  write_sto(d + "joint_reactions.sto", joint_reaction_table(model, id));
  write_sto(d + "residuals.sto", residual_table(id));
  if (dynamics.replay) write_sto(d + "replay.sto", replay_table(model, *dynamics.replay));
  if (dynamics.consistency) write_sto(d + "replay_consistency.sto", replay_table(model, *dynamics.consistency));
  if (!has_joint_springs(model)) {
    write_text_file(d + "id_summary.json", summary.dump(2) + "\n");
    return;
  }
  // The model's joint springs (energetics/joint_springs.h): each spring's share of the net torque, and
  // the co-contraction's cost beside the summary's figures.
  const JointSpringResult springs = joint_springs(model, id);
  TimeSeriesTable t = table_with_time(id.time_s, id.rate_hz);
  t.values.resize(id.steps(), static_cast<Eigen::Index>(springs.dofs.size()));
  for (std::size_t c = 0; c < springs.dofs.size(); ++c) {
    add_column(t, id.dof_names[static_cast<std::size_t>(springs.dofs[c])] + "_spring_moment", "N.m");
    t.values.col(static_cast<Eigen::Index>(c)) = springs.spring_nm.col(springs.dofs[c]);
  }
  t.metadata["inDegrees"] = "no";
  write_sto(d + "joint_springs.sto", t);
  nlohmann::json with = summary;
  nlohmann::json names = nlohmann::json::array();
  for (int k : springs.dofs) names.push_back(id.dof_names[static_cast<std::size_t>(k)]);
  with["joint_springs"] = {{"dofs", names},
                           {"alpha_per_rad", JointSpringOptions{}.alpha_per_rad},
                           {"spring_share", springs.spring_share},
                           {"spring_net_work_j", springs.spring_net_work_j},
                           {"spring_positive_work_j", springs.spring_positive_work_j},
                           {"spring_negative_work_j", springs.spring_negative_work_j},
                           {"net_torque_time_nm_s", springs.net_torque_time_nm_s},
                           {"muscle_torque_time_nm_s", springs.muscle_torque_time_nm_s},
                           {"cocontraction_torque_time_nm_s", springs.cocontraction_torque_time_nm_s}};
  write_text_file(d + "id_summary.json", with.dump(2) + "\n");
}

}  // namespace hdm
