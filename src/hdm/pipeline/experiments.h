#pragma once
// The paper's experiments as library calls (what `hdm experiment ...` runs).
//
// Inverse dynamics in these experiments holds the body by the full 6-DOF pelvis residual with the feet
// off the floor (the classic "residual carries the ground" set-up), because contact-mode inverse
// dynamics does not yet keep a calibrated real-data body upright (issue 6 note). Joint torques and
// joint work do not depend on that choice beyond what the ground would add at the feet.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/output_folder.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/fit/pose_subspace.h"
#include "hdm/dynamics/plate_comparison.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/synth/reach_plan.h"
#include "hdm/model/model_spec.h"
#include "hdm/sim/params.h"

namespace hdm {

// Fig. 6/7: ground truth made by physics from the fitted trial, Gaussian marker noise, recovered by
// pose fitting and inverse dynamics.
struct NoiseOptions {
  std::vector<double> sigmas_mm{0, 0.5, 1, 2, 4, 8, 16};
  int seeds = 5;
  double filter_hz = 6.0;
  FitOptions fit;
};
struct NoiseRow {
  double sigma_mm = 0.0;
  int runs = 0;
  int completed = 0;
  double angle_error_rad = 0.0;  // mean absolute joint-angle error over DOF, frames and seeds
  double torque_error_nm = 0.0;  // mean absolute joint-torque error
  double marker_rms_m = 0.0;
  struct Failure {
    int seed = 0;
    std::string error;  // what stopped the run (pose fitting or inverse dynamics)
  };
  std::vector<Failure> failures;  // runs - completed of them
};
struct NoiseResult {
  std::vector<NoiseRow> rows;
  int frames = 0;
  double truth_torque_mean_abs_nm = 0.0;
};
NoiseResult run_noise_experiment(const BodyModel& model, const MarkerData& trial, const Params& params, const NoiseOptions& options);
nlohmann::json noise_to_json(const NoiseResult& r);
std::string noise_svg(const NoiseResult& r);

// Fig. 11/12: per-DOF RMS difference between the angles fitted with a reduced marker set and with all,
// without and with a learned pose prior (fit/pose_subspace.h).
struct ReducedMarkersCase {
  std::string name;                  // "reduced" (the --markers set), "vr_trackers"
  std::vector<std::string> markers;  // the reduced set's markers used
  double marker_rms_m = 0.0, marker_rms_with_prior_m = 0.0;
  std::vector<double> rms_difference_rad;             // per DOF, without the prior
  std::vector<double> rms_difference_with_prior_rad;  // per DOF, with it (empty without a prior)
  double mean_rad = 0.0, mean_with_prior_rad = 0.0;   // over the DOF
  double knee_rad = 0.0, knee_with_prior_rad = 0.0;   // over the knees' flexion
};
enum class ReducedPrior {
  kNone,              // no prior
  kGiven,             // options.prior: a prior file (hdm prior build)
  kLeaveOneStrideOut  // per complete stride of the full fit: a prior from the full fit's other frames, judged on that stride
};
struct ReducedMarkersOptions {
  std::vector<std::string> markers;  // the reduced set: names or groups
  ReducedPrior prior_mode = ReducedPrior::kNone;
  std::shared_ptr<const PoseSubspace> prior;  // kGiven
  PoseSubspaceOptions prior_options;          // kLeaveOneStrideOut
  bool vr_trackers = true;  // also the VR-tracker case: head, both hands, both feet, three markers each
};
struct ReducedMarkersResult {
  std::vector<std::string> dof_names;
  std::vector<double> rms_difference_rad;  // per DOF: the reduced case, with the prior when there is one
  double mean_rms_difference_rad = 0.0;
  int markers_full = 0, markers_reduced = 0;
  double marker_rms_full_m = 0.0, marker_rms_reduced_m = 0.0;
  ReducedPrior prior_mode = ReducedPrior::kNone;
  int prior_components = 0;  // of the prior (the first stride's with leave-one-stride-out)
  int evaluated_frames = 0;  // frames the differences are taken over (the held-out strides' with leave-one-stride-out)
  std::vector<ReducedMarkersCase> cases;  // the reduced set first, then the VR trackers
};
ReducedMarkersResult run_reduced_markers(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit,
                                         const ReducedMarkersOptions& options);
// The VR-tracker set of `model` among `labels`: up to three markers each on the head, each hand and each
// foot (heel and toes).
std::vector<std::string> vr_tracker_markers(const BodyModel& model, const std::vector<std::string>& labels);
nlohmann::json reduced_markers_to_json(const ReducedMarkersResult& r);
std::string reduced_markers_svg(const ReducedMarkersResult& r);

// One walk's cost measures (docs/experiments.md): work per kg, the torque-time integrals over every
// joint DOF, the feet's vertical free moment (summed over the feet) and the whole body's angular
// momentum about the vertical through its centre of mass.
struct StiffArmMeasures {
  double positive_work_j_per_kg = 0.0, absolute_work_j_per_kg = 0.0;
  double positive_work_without_arms_j_per_kg = 0.0;  // the joints but the shoulders, elbows and wrists
  double torque_time_integral_nm_s = 0.0;            // sum over DOFs of the integral of |tau| dt (N m s)
  double torque_squared_integral = 0.0;              // sum over DOFs of the integral of tau^2 dt (N^2 m^2 s)
  double free_moment_rms_nm = 0.0, free_moment_peak_nm = 0.0;
  double residual_absolute_work_j = 0.0;
  double angular_momentum_vertical_rms_kg_m2_s = 0.0, angular_momentum_vertical_peak_kg_m2_s = 0.0;
  double mean_vertical_grf_over_weight = 0.0, residual_saturated_fraction = 0.0;
  std::vector<double> free_moment_nm;  // per step: the feet's vertical free moment (N m)
  std::vector<double> time_s;          // per step
  int lost_track_frame = -1;           // -1: the recording followed to the end
};

// Fig. 10: the same walk with the arm markers replaced by markers that move with the trunk but do not
// swing (the arms held at their mean pose relative to the trunk), against the normal walk; and a third
// walk with the arms bound to the sides (hanging straight, the model's reference pose of the arm
// joints), as in Collins et al. 2009. Every walk must be followed to the end: a walk that loses the
// recording (id.lost_track) makes run_stiff_arm throw, naming it, rather than report its work.
// The arms held a second way, by the joints rather than by markers (the "stiff joints" walk): the arm
// markers left out and every arm DOF given a joint stiffness (DofSpec::stiffness_nm_per_rad, the
// model's own spring-damper) about its mean angle in the normal walk, which then holds the arm in
// pose fitting as the unmarked joints' pose springs do; inverse dynamics reports that spring's share
// of the arm torques (energetics/joint_springs.h).
struct StiffArmResult {
  StiffArmMeasures normal, stiff, bound, stiff_joints;
  double arm_stiffness_nm_per_rad = 0.0;
  double stiff_joints_arm_swing_deg = 0.0, normal_arm_swing_deg = 0.0;  // RMS of the arm DOFs about their mean
  double stiff_joints_spring_share = 0.0;  // the springs' RMS torque over the arm DOFs' RMS net torque
  double positive_work_normal_j = 0.0, positive_work_stiff_j = 0.0;
  double absolute_work_normal_j = 0.0, absolute_work_stiff_j = 0.0;
  double positive_change_percent = 0.0, absolute_change_percent = 0.0;
  double residual_absolute_work_normal_j = 0.0, residual_absolute_work_stiff_j = 0.0;  // what the pelvis residual did
  std::vector<std::string> joint_names;
  std::vector<double> positive_work_by_joint_normal_j, positive_work_by_joint_stiff_j, bound_positive_work_by_joint_j;
  std::vector<double> stiff_joints_positive_work_by_joint_j;
  double marker_rms_normal_m = 0.0, marker_rms_stiff_m = 0.0;
  std::string support = "contact";
  // Contact support: the mean vertical ground force over weight and the residual's saturated share of
  // steps, and the frame each run lost the recording (-1: never), for both walks.
  double grf_over_weight_normal = 0.0, grf_over_weight_stiff = 0.0;
  double residual_saturated_normal = 0.0, residual_saturated_stiff = 0.0;
  int lost_track_frame_normal = -1, lost_track_frame_stiff = -1;
  double mass_kg = 0.0;
};
// support: Contact (the feet carry the body, the limited pitch/roll residual holds it upright: the
// paper's method), Distributed (the feet carry the whole-body wrench shared over their sole points:
// ground_forces.h) or Residual (no floor, the full pelvis residual carries the ground's share).
StiffArmResult run_stiff_arm(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit,
                             double filter_hz = 6.0, Support support = Support::Distributed, double arm_stiffness_nm_per_rad = 1000.0);
// The figures above, with "measures": a list of {name, normal, stiff, bound, stiff_joints,
// change_percent (stiff against normal), bound_change_percent, stiff_joints_change_percent}, and
// "followed" (true: every walk was followed to the end).
nlohmann::json stiff_arm_to_json(const StiffArmResult& r);
std::string stiff_arm_svg(const StiffArmResult& r);

// Fig. 8: a subject standing on two plates shifts the weight from one foot to the other. The
// trial's plates (recorded, or the known forces of hdm synth --motion weight-shift) against the
// per-foot vertical forces inverse dynamics finds from the markers alone, and the pelvis residual's
// moment (the paper held it under 30 N m).
struct WeightShiftResult {
  std::string support;
  int frames = 0;
  double weight_n = 0.0;
  PlateComparison comparison;  // per-foot vertical RMSE (N, over weight), r, and the recording's floor
  double residual_torque_rms_nm = 0.0, residual_torque_peak_nm = 0.0;
  double residual_force_rms_n = 0.0;
  double mean_vertical_grf_over_weight = 0.0;
  std::vector<std::string> foot_names;
  std::vector<double> time_s;                                              // per step
  std::vector<std::vector<double>> estimated_vertical_n, measured_vertical_n;  // per foot, per step
  double measured_share_range = 0.0;  // the largest minus the smallest share of the weight the right foot carried (plates)
};
// Throws hdm::Error for a trial without force plates, a support that does not stand on the floor, or
// a trial the dynamics loses (its message).
WeightShiftResult run_weight_shift(const BodyModel& model, const Trial& trial, const Params& params, const FitOptions& fit,
                                   double filter_hz = 6.0, Support support = Support::Distributed);
nlohmann::json weight_shift_to_json(const WeightShiftResult& r);
std::string weight_shift_svg(const WeightShiftResult& r);
std::string weight_shift_text(const WeightShiftResult& r, const std::string& trial);

// Joint stiffness (the paper's future work, energetics/joint_springs.h): the same walk with a spring of
// each stiffness in `stiffness_nm_per_rad` on the DOFs whose names start with one of `dof_prefixes`,
// about their preferred angles. The net torques do not depend on the stiffness, so one inverse
// dynamics serves the sweep; each row gives what the muscles then do.
struct StiffnessRow {
  double stiffness_nm_per_rad = 0.0;
  double muscle_torque_time_nm_s = 0.0, cocontraction_torque_time_nm_s = 0.0;
  double spring_share = 0.0, spring_net_work_j = 0.0, spring_positive_work_j = 0.0;
};
struct StiffnessResult {
  std::string support;
  std::vector<std::string> dofs;  // the DOFs the springs are on
  double alpha_per_rad = 0.0;
  double net_torque_time_nm_s = 0.0;  // the same for every row
  double positive_work_j = 0.0;       // the joints' positive work, also the same for every row
  std::vector<StiffnessRow> rows;
};
StiffnessResult run_stiffness(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit,
                              const std::vector<std::string>& dof_prefixes, const std::vector<double>& stiffness_nm_per_rad,
                              double filter_hz = 6.0, Support support = Support::Distributed);
nlohmann::json stiffness_to_json(const StiffnessResult& r);
std::string stiffness_svg(const StiffnessResult& r);
std::string stiffness_text(const StiffnessResult& r, const std::string& trial);

// Fig. 9: whole-body reaching. Each target is a reach of the right hand (synth/reach_plan.h: with a
// step when the target is too far to touch with the feet in place), its markers from the model,
// fitted, and its inverse dynamics in `support`; the cost of each is the torque-time integral (the
// paper's "integrated net torque", sum over DOFs of the integral of |tau| dt) and the joints' positive
// work. The paper ranked its targets by distance and height: the one at a comfortable height and
// distance cheapest, the ones that need a step dearer than all that do not.
struct ReachingRow {
  std::string name;  // "forward:height[:side]"
  ReachTarget target;
  double step_m = 0.0;
  double torque_time_integral_nm_s = 0.0, positive_work_j = 0.0;
  double torque_time_integral_truth_nm_s = 0.0;  // inverse dynamics on the plan's own poses (no markers, no fit)
  double hand_error_m = 0.0, marker_rms_m = 0.0;
  double mean_vertical_grf_over_weight = 0.0, residual_force_rms_n = 0.0, residual_torque_rms_nm = 0.0;
  double seconds = 0.0;  // the reach's duration
};
struct ReachingResult {
  std::string support;
  double mass_kg = 0.0;
  std::vector<ReachingRow> rows;
  // The paper's ranking: the cheapest target without a step, and whether every reach with a step costs
  // more than every reach without one; per height, whether the cost grows with the distance.
  std::string cheapest;
  bool steps_cost_more = false, cost_grows_with_distance = false;
};
// The paper's eight targets as this plan places them: four within reach (a comfortable one at chest
// height, one low, one high, one far), four that need a step (as far, at three heights, one farther).
std::vector<ReachTarget> default_reach_targets();
ReachingResult run_reaching(const BodyModel& model, const Params& params, const FitOptions& fit, const std::vector<ReachTarget>& targets,
                            double filter_hz = 6.0, Support support = Support::Distributed);
nlohmann::json reaching_to_json(const ReachingResult& r);
std::string reaching_svg(const ReachingResult& r);
std::string reaching_text(const ReachingResult& r);

// The subject's body for an experiment run without a subject model: `start` calibrated to the trial,
// rescaled to `mass_kg` (unset: the file's recorded mass, else the fitted volumes).
BodyModel calibrated_body(const ModelSpec& start, const Trial& trial, const Params& params, std::optional<double> mass_kg,
                          std::optional<double> height_m, const FitOptions& fit);
// <name>.json and <name>.svg into out.staging(); the caller commits `out` (made before computing).
void write_experiment(OutputFolder& out, const std::string& name, const nlohmann::json& summary, const std::string& svg);
// The same into `dir` through an OutputFolder of its own, committed.
void write_experiment(const std::string& dir, const std::string& name, const nlohmann::json& summary, const std::string& svg);
// What each experiment says on the console.
std::string noise_text(const NoiseResult& r, const std::string& trial, int seeds);
std::string stiff_arm_text(const StiffArmResult& r, const std::string& trial);
std::string reduced_markers_text(const ReducedMarkersResult& r, const std::string& trial, const std::string& markers);

}  // namespace hdm
