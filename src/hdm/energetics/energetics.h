#pragma once
// Joint power and work (the energetics stage, after inverse dynamics). Power is computed two ways
// that must agree: per DOF, tau_i * qdot_i; per joint, T . omega_rel, with T the torque the parent
// exerts on the child about the joint and omega_rel the child's angular velocity minus the parent's,
// both in the world frame. Since tau_i = T . a_i with a_i the columns of the rate map
// (joint_rate_axes in model/kinematics.h, omega_rel = sum_i a_i qdot_i), sum_i tau_i qdot_i = T . omega_rel
// whatever the joint parameterization; their largest difference is reported as a consistency check.
// Work is the time integral of power (work.h), over the trial and per stride (gait_events.h). The
// residual joint between pelvis and world is reported on its own and never enters the totals.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/energetics/work.h"
#include "hdm/io/motion_data.h"

namespace hdm {

// Everything sampled at the same N instants. A matrix with 0 columns means "not given".
struct PowerInput {
  std::vector<double> time_s;                // N samples (s), strictly increasing
  std::vector<std::string> dof_names;        // D
  Eigen::MatrixXd tau_nm;                    // N x D generalized torques (N·m)
  Eigen::MatrixXd qdot_rad_s;                // N x D DOF rates (rad/s)
  std::vector<std::string> joint_names;      // J
  std::vector<std::vector<int>> joint_dofs;  // J lists of DOF indices (into dof_names); a DOF in at most one joint
  Eigen::MatrixXd joint_torque_W;            // N x 3J: T of joint j in columns 3j..3j+2 (N·m, world), or 0 columns
  Eigen::MatrixXd omega_rel_W;               // N x 3J: omega_child - omega_parent (rad/s, world), or 0 columns
  Eigen::MatrixXd residual_wrench;           // N x 6: force xyz (N) at the pelvis origin, torque xyz (N·m), or 0 columns
  Eigen::MatrixXd pelvis_twist;              // N x 6: pelvis origin velocity xyz (m/s), angular velocity xyz (rad/s)
  double body_mass_kg = 0.0;                 // for J/kg; <= 0 leaves J/kg out
};

struct EnergeticsResult {
  Eigen::MatrixXd dof_power_w;       // N x D: tau_i * qdot_i
  Eigen::MatrixXd joint_power_w;     // N x J: T . omega_rel when given, else the sum of the joint's DOF powers
  Eigen::VectorXd total_power_w;     // N: sum of the joint powers (no residual)
  Eigen::VectorXd residual_power_w;  // N: F . v + M . omega of the residual joint (empty when no residual)
  std::vector<Work> dof_work;        // D, over the trial
  std::vector<Work> joint_work;      // J, over the trial
  Work residual_work;
  // Sum over joints of each joint's work: positive_j is the sum of the joints' positive work, so power
  // one joint absorbs while another generates it is counted in both (not the integral of total_power_w).
  Work total_work;
  std::vector<Stride> strides;
  std::vector<std::vector<Work>> joint_work_per_stride;  // [stride][joint]
  std::vector<Work> total_work_per_stride;               // [stride], sum over joints
  std::vector<Work> residual_work_per_stride;            // [stride], empty when no residual
  // max |sum of the joint's DOF powers - T . omega_rel| (W) over samples and joints with DOFs, when
  // both are given (power_mismatch_checked); the joint and sample where it occurs.
  bool power_mismatch_checked = false;
  double max_power_mismatch_w = 0;
  int power_mismatch_joint = -1;
  int power_mismatch_sample = -1;
  double peak_joint_power_w = 0;  // max |T . omega_rel| over the samples checked
  double body_mass_kg = 0;  // as given; J/kg are reported only when > 0
};

// A mismatch above this fraction of the peak |T . omega_rel| (plus 1e-9 W) is reported as a warning.
inline constexpr double kPowerMismatchWarnFraction = 0.01;

// Powers and work of one trial. Throws hdm::Error naming the field when sizes disagree, time is not
// strictly increasing, a DOF index is out of range or shared, or a stride is outside the samples.
// Non-finite inputs make the powers at those samples NaN, and the intervals touching them are left
// out of the integrals, with a warning per input column naming it and the count. A missing body mass
// and a large power mismatch are warnings too.
EnergeticsResult compute_energetics(const PowerInput& input, const std::vector<Stride>& strides, Diagnostics* diagnostics = nullptr);

// Work per DOF and per joint, residual, totals and per stride, in J and (when the body mass is known)
// J/kg, with the power mismatch. A work is {"positive_j", "negative_j", "net_j", "absolute_j"} plus
// the same keys with "_per_kg" appended when the mass is known. Layout:
//   {"samples", "start_s", "end_s", "body_mass_kg" (null when unknown),
//    "dofs": [{"name", "work"}], "joints": [{"name", "dofs": [names], "work"}],
//    "total": {"work"}, "residual": {"work"} or null,
//    "strides": [{"side", "start_s", "end_s", "start_index", "end_index", "joints": [{"name", "work"}],
//                 "total": {"work"}, "residual": {"work"} or null}],
//    "power_mismatch": {"max_w", "joint", "sample", "time_s"} or null when not checked}
nlohmann::json energetics_to_json(const EnergeticsResult& result, const PowerInput& input);

// Power time series for STO/CSV writers (io/sto.h, io/table_csv.h): columns "<dof>_power" (D), then
// "<joint>_power" (J), "total_power", and "residual_power" when there is a residual; units W.
TimeSeriesTable power_table(const EnergeticsResult& result, const PowerInput& input);

}  // namespace hdm
