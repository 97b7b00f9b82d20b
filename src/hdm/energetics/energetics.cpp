#include "hdm/energetics/energetics.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "hdm/core/error.h"

namespace hdm {
namespace {

// A matrix is "given" when it has columns; given matrices must have `rows` rows and `cols` columns.
void check_matrix(const Eigen::MatrixXd& m, const char* field, Eigen::Index rows, Eigen::Index cols, const std::string& cols_meaning,
                  bool optional) {
  if (optional && m.cols() == 0) return;
  if (m.rows() != rows || m.cols() != cols) {
    fail("energetics input: {} is {} x {} but must be {} x {} ({} samples x {}){}", field, m.rows(), m.cols(), rows, cols, rows,
         cols_meaning, optional ? ", or have no columns when not given" : "");
  }
}

void warn_nonfinite(const Eigen::MatrixXd& m, const char* field, const std::vector<std::string>& column_names, Diagnostics* diagnostics) {
  if (!diagnostics) return;
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    int count = 0;
    Eigen::Index first = -1;
    for (Eigen::Index k = 0; k < m.rows(); ++k) {
      if (!std::isfinite(m(k, c))) {
        if (count == 0) first = k;
        ++count;
      }
    }
    if (count == 0) continue;
    const std::string& name = column_names[static_cast<std::size_t>(c)];
    diagnostics->warn("nonfinite_samples",
                      fmt::format("{} column {} ({}) has {} non-finite sample{} (first at sample {}); the intervals touching them are "
                                  "left out of the work integrals",
                                  field, c, name, count, count == 1 ? "" : "s", first),
                      first, name);
  }
}

std::vector<std::string> vector_column_names(const std::vector<std::string>& joints, const char* suffix) {
  std::vector<std::string> out;
  for (const auto& j : joints) {
    for (const char* axis : {"x", "y", "z"}) out.push_back(fmt::format("{}_{}_{}", j, suffix, axis));
  }
  return out;
}

void validate(const PowerInput& in, const std::vector<Stride>& strides) {
  const auto n = static_cast<Eigen::Index>(in.time_s.size());
  if (n < 2) fail("energetics input: time_s has {} samples; work needs at least 2", n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = in.time_s[static_cast<std::size_t>(k)];
    if (!std::isfinite(t)) fail("energetics input: time_s[{}] is {}; times must be finite", k, t);
    if (k > 0 && !(t > in.time_s[static_cast<std::size_t>(k) - 1])) {
      fail("energetics input: time_s must increase strictly, but time_s[{}] = {} s follows {} s", k, t,
           in.time_s[static_cast<std::size_t>(k) - 1]);
    }
  }
  const auto d = static_cast<Eigen::Index>(in.dof_names.size());
  const auto j = static_cast<Eigen::Index>(in.joint_names.size());
  const std::string dofs = fmt::format("{} dof_names", d);
  check_matrix(in.tau_nm, "tau_nm", n, d, dofs, d == 0);
  check_matrix(in.qdot_rad_s, "qdot_rad_s", n, d, dofs, d == 0);
  const std::string joint_vectors = fmt::format("3 x {} joint_names", j);
  check_matrix(in.joint_torque_W, "joint_torque_W", n, 3 * j, joint_vectors, true);
  check_matrix(in.omega_rel_W, "omega_rel_W", n, 3 * j, joint_vectors, true);
  if ((in.joint_torque_W.cols() == 0) != (in.omega_rel_W.cols() == 0)) {
    fail("energetics input: joint_torque_W has {} columns and omega_rel_W {}; give both (3 per joint) or neither", in.joint_torque_W.cols(),
         in.omega_rel_W.cols());
  }
  check_matrix(in.residual_wrench, "residual_wrench", n, 6, "force xyz, torque xyz", true);
  check_matrix(in.pelvis_twist, "pelvis_twist", n, 6, "linear velocity xyz, angular velocity xyz", true);
  if ((in.residual_wrench.cols() == 0) != (in.pelvis_twist.cols() == 0)) {
    fail("energetics input: residual_wrench has {} columns and pelvis_twist {}; the residual power needs both", in.residual_wrench.cols(),
         in.pelvis_twist.cols());
  }
  if (in.joint_dofs.size() != in.joint_names.size()) {
    fail("energetics input: joint_dofs has {} lists but there are {} joint_names; give one DOF list per joint", in.joint_dofs.size(),
         in.joint_names.size());
  }
  std::vector<int> owner(static_cast<std::size_t>(d), -1);
  for (std::size_t jj = 0; jj < in.joint_dofs.size(); ++jj) {
    if (in.joint_dofs[jj].empty() && in.joint_torque_W.cols() == 0) {
      fail("energetics input: joint {} ({}) has no DOFs and no joint_torque_W/omega_rel_W columns, so it has no power", jj,
           in.joint_names[jj]);
    }
    for (int dof : in.joint_dofs[jj]) {
      if (dof < 0 || dof >= d)
        fail("energetics input: joint {} ({}) lists DOF index {}, outside the {} dof_names", jj, in.joint_names[jj], dof, d);
      int& o = owner[static_cast<std::size_t>(dof)];
      if (o >= 0) {
        fail("energetics input: DOF {} ({}) is listed by joint {} ({}) and joint {} ({}); a DOF belongs to one joint", dof,
             in.dof_names[static_cast<std::size_t>(dof)], o, in.joint_names[static_cast<std::size_t>(o)], jj, in.joint_names[jj]);
      }
      o = static_cast<int>(jj);
    }
  }
  for (std::size_t s = 0; s < strides.size(); ++s) {
    const Stride& st = strides[s];
    if (st.start_index < 0 || st.end_index >= n || st.start_index >= st.end_index) {
      fail("energetics: stride {} ({}) spans samples {} to {}, which is not an increasing range inside the {} samples", s, st.side,
           st.start_index, st.end_index, n);
    }
  }
}

Work sum(const std::vector<Work>& works) {
  Work total;
  for (const Work& w : works) total += w;
  return total;
}

}  // namespace

EnergeticsResult compute_energetics(const PowerInput& in, const std::vector<Stride>& strides, Diagnostics* diagnostics) {
  validate(in, strides);
  const auto n = static_cast<Eigen::Index>(in.time_s.size());
  const auto d = static_cast<Eigen::Index>(in.dof_names.size());
  const auto nj = static_cast<Eigen::Index>(in.joint_names.size());
  const bool have_joint_vectors = in.joint_torque_W.cols() > 0;
  const bool have_residual = in.residual_wrench.cols() > 0;

  warn_nonfinite(in.tau_nm, "tau_nm", in.dof_names, diagnostics);
  warn_nonfinite(in.qdot_rad_s, "qdot_rad_s", in.dof_names, diagnostics);
  if (have_joint_vectors) {
    warn_nonfinite(in.joint_torque_W, "joint_torque_W", vector_column_names(in.joint_names, "torque"), diagnostics);
    warn_nonfinite(in.omega_rel_W, "omega_rel_W", vector_column_names(in.joint_names, "omega_rel"), diagnostics);
  }
  if (have_residual) {
    warn_nonfinite(in.residual_wrench, "residual_wrench", {"force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"},
                   diagnostics);
    warn_nonfinite(in.pelvis_twist, "pelvis_twist", {"velocity_x", "velocity_y", "velocity_z", "omega_x", "omega_y", "omega_z"},
                   diagnostics);
  }

  EnergeticsResult r;
  r.body_mass_kg = in.body_mass_kg;
  r.strides = strides;
  r.dof_power_w = d > 0 ? Eigen::MatrixXd(in.tau_nm.cwiseProduct(in.qdot_rad_s)) : Eigen::MatrixXd(n, 0);

  r.joint_power_w.resize(n, nj);
  double peak_vector_power = 0;
  for (Eigen::Index j = 0; j < nj; ++j) {
    const auto& dofs = in.joint_dofs[static_cast<std::size_t>(j)];
    for (Eigen::Index k = 0; k < n; ++k) {
      double from_dofs = 0;
      for (int dof : dofs) from_dofs += r.dof_power_w(k, dof);
      if (!have_joint_vectors) {
        r.joint_power_w(k, j) = from_dofs;
        continue;
      }
      const double from_vectors = in.joint_torque_W.row(k).segment<3>(3 * j).dot(in.omega_rel_W.row(k).segment<3>(3 * j));
      r.joint_power_w(k, j) = from_vectors;
      if (dofs.empty() || !std::isfinite(from_dofs) || !std::isfinite(from_vectors)) continue;
      r.power_mismatch_checked = true;
      peak_vector_power = std::max(peak_vector_power, std::abs(from_vectors));
      const double mismatch = std::abs(from_dofs - from_vectors);
      if (mismatch > r.max_power_mismatch_w || r.power_mismatch_joint < 0) {
        r.max_power_mismatch_w = mismatch;
        r.power_mismatch_joint = static_cast<int>(j);
        r.power_mismatch_sample = static_cast<int>(k);
      }
    }
  }
  r.peak_joint_power_w = peak_vector_power;
  r.total_power_w = nj > 0 ? Eigen::VectorXd(r.joint_power_w.rowwise().sum()) : Eigen::VectorXd::Zero(n);
  if (have_residual) {
    r.residual_power_w = (in.residual_wrench.leftCols<3>().cwiseProduct(in.pelvis_twist.leftCols<3>()) +
                          in.residual_wrench.rightCols<3>().cwiseProduct(in.pelvis_twist.rightCols<3>()))
                             .rowwise()
                             .sum();
  }

  for (Eigen::Index c = 0; c < d; ++c) r.dof_work.push_back(integrate_work(in.time_s, r.dof_power_w.col(c)));
  for (Eigen::Index j = 0; j < nj; ++j) r.joint_work.push_back(integrate_work(in.time_s, r.joint_power_w.col(j)));
  r.total_work = sum(r.joint_work);
  if (have_residual) r.residual_work = integrate_work(in.time_s, r.residual_power_w);

  for (const Stride& st : strides) {
    std::vector<Work> per_joint;
    for (Eigen::Index j = 0; j < nj; ++j) {
      per_joint.push_back(integrate_work(in.time_s, r.joint_power_w.col(j), st.start_index, st.end_index));
    }
    r.total_work_per_stride.push_back(sum(per_joint));
    r.joint_work_per_stride.push_back(std::move(per_joint));
    if (have_residual) r.residual_work_per_stride.push_back(integrate_work(in.time_s, r.residual_power_w, st.start_index, st.end_index));
  }

  if (diagnostics) {
    if (!(in.body_mass_kg > 0) || !std::isfinite(in.body_mass_kg)) {
      diagnostics->warn(
          "no_body_mass",
          fmt::format("body mass is {} kg, so work per kilogram (J/kg) is not reported; give the subject's mass", in.body_mass_kg));
    }
    if (r.power_mismatch_checked && r.max_power_mismatch_w > kPowerMismatchWarnFraction * peak_vector_power + 1e-9) {
      const auto& joint = in.joint_names[static_cast<std::size_t>(r.power_mismatch_joint)];
      diagnostics->warn(
          "power_mismatch",
          fmt::format("joint {}: the sum of its DOF powers differs from T . omega_rel by {:.6g} W at sample {} ({:.6g} s), more "
                      "than {}% of the peak joint power {:.6g} W; the DOF torques or rates do not match the joint's torque "
                      "and angular velocity",
                      joint, r.max_power_mismatch_w, r.power_mismatch_sample, in.time_s[static_cast<std::size_t>(r.power_mismatch_sample)],
                      100 * kPowerMismatchWarnFraction, peak_vector_power),
          r.power_mismatch_sample, joint);
    }
  }
  return r;
}

namespace {

nlohmann::json work_json(const Work& w, double mass_kg) {
  nlohmann::json j{{"positive_j", w.positive_j}, {"negative_j", w.negative_j}, {"net_j", w.net_j}, {"absolute_j", w.absolute_j}};
  if (mass_kg > 0 && std::isfinite(mass_kg)) {
    const Work k = w.scaled(1.0 / mass_kg);
    j["positive_j_per_kg"] = k.positive_j;
    j["negative_j_per_kg"] = k.negative_j;
    j["net_j_per_kg"] = k.net_j;
    j["absolute_j_per_kg"] = k.absolute_j;
  }
  return j;
}

}  // namespace

nlohmann::json energetics_to_json(const EnergeticsResult& r, const PowerInput& in) {
  const double m = r.body_mass_kg;
  const bool have_mass = m > 0 && std::isfinite(m);
  const bool have_residual = r.residual_power_w.size() > 0;
  nlohmann::json out;
  out["samples"] = in.time_s.size();
  out["start_s"] = in.time_s.empty() ? 0.0 : in.time_s.front();
  out["end_s"] = in.time_s.empty() ? 0.0 : in.time_s.back();
  out["body_mass_kg"] = have_mass ? nlohmann::json(m) : nlohmann::json(nullptr);

  nlohmann::json dofs = nlohmann::json::array();
  for (std::size_t i = 0; i < r.dof_work.size(); ++i) dofs.push_back({{"name", in.dof_names[i]}, {"work", work_json(r.dof_work[i], m)}});
  out["dofs"] = std::move(dofs);

  nlohmann::json joints = nlohmann::json::array();
  for (std::size_t j = 0; j < r.joint_work.size(); ++j) {
    nlohmann::json names = nlohmann::json::array();
    for (int dof : in.joint_dofs[j]) names.push_back(in.dof_names[static_cast<std::size_t>(dof)]);
    joints.push_back({{"name", in.joint_names[j]}, {"dofs", std::move(names)}, {"work", work_json(r.joint_work[j], m)}});
  }
  out["joints"] = std::move(joints);
  out["total"] = {{"work", work_json(r.total_work, m)}};
  out["residual"] = have_residual ? nlohmann::json{{"work", work_json(r.residual_work, m)}} : nlohmann::json(nullptr);

  nlohmann::json strides = nlohmann::json::array();
  for (std::size_t s = 0; s < r.strides.size(); ++s) {
    const Stride& st = r.strides[s];
    nlohmann::json per_joint = nlohmann::json::array();
    for (std::size_t j = 0; j < r.joint_work_per_stride[s].size(); ++j) {
      per_joint.push_back({{"name", in.joint_names[j]}, {"work", work_json(r.joint_work_per_stride[s][j], m)}});
    }
    strides.push_back(
        {{"side", st.side},
         {"start_s", st.start_s},
         {"end_s", st.end_s},
         {"start_index", st.start_index},
         {"end_index", st.end_index},
         {"joints", std::move(per_joint)},
         {"total", {{"work", work_json(r.total_work_per_stride[s], m)}}},
         {"residual", have_residual ? nlohmann::json{{"work", work_json(r.residual_work_per_stride[s], m)}} : nlohmann::json(nullptr)}});
  }
  out["strides"] = std::move(strides);

  if (r.power_mismatch_checked) {
    const auto joint = static_cast<std::size_t>(r.power_mismatch_joint);
    const auto sample = static_cast<std::size_t>(r.power_mismatch_sample);
    out["power_mismatch"] = {{"max_w", r.max_power_mismatch_w},
                             {"joint", in.joint_names[joint]},
                             {"sample", r.power_mismatch_sample},
                             {"time_s", in.time_s[sample]}};
  } else {
    out["power_mismatch"] = nullptr;
  }
  return out;
}

TimeSeriesTable power_table(const EnergeticsResult& r, const PowerInput& in) {
  TimeSeriesTable t;
  t.time_s = in.time_s;
  const auto n = static_cast<Eigen::Index>(in.time_s.size());
  const Eigen::Index d = r.dof_power_w.cols();
  const Eigen::Index nj = r.joint_power_w.cols();
  const bool have_residual = r.residual_power_w.size() > 0;
  for (const auto& name : in.dof_names) t.columns.push_back(name + "_power");
  for (const auto& name : in.joint_names) t.columns.push_back(name + "_power");
  t.columns.push_back("total_power");
  if (have_residual) t.columns.push_back("residual_power");
  t.units.assign(t.columns.size(), "W");
  t.values.resize(n, static_cast<Eigen::Index>(t.columns.size()));
  t.values.leftCols(d) = r.dof_power_w;
  t.values.middleCols(d, nj) = r.joint_power_w;
  t.values.col(d + nj) = r.total_power_w;
  if (have_residual) t.values.col(d + nj + 1) = r.residual_power_w;
  t.metadata["source"] = "hdm energetics";
  return t;
}

}  // namespace hdm
