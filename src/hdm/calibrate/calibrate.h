#pragma once
// Subject calibration (the paper's "Update Anchor", automated): fits segment sizes and marker offsets
// to the person. Rounds alternate
//   1. physics pose fitting of the trial with the current model (soft marker links, pose_fitter.h),
//   2. an anchor update (each marker's offset moved to where the marker sits on its segment),
//   3. a joint least-squares update of segment sizes, marker offsets and the poses of a spread of
//      frames (Levenberg-Marquardt; joint centres come out where the markers' motion puts them),
// until the marker RMS of the pose fit stops improving. Sizes are scale factors of the starting model
// (segment_scaling.h), shared left/right by default: the overall size comes from the markers' height
// (or the given height) and each segment may then differ from it by the spread of adult proportions
// ([proportion_min, proportion_max], a prior scale_prior wide); offsets are pulled weakly toward their
// template, which grows with its segment. A static trial's frames are taken as standing in the neutral
// (preferred) pose within static_pose_sigma_rad: markers alone cannot tell a turned segment frame from
// a turned joint, and the static pose settles that; but arms the static frame clearly holds away from
// neutral (out in a T- or A-pose, static_free_angle_rad) are fitted freely there. In the
// static frames, the marker set's joint-centre rules (joint_centres.h: lateral/medial midpoints, virtual
// markers, hip regressions) draw each ruled joint's centre toward the point they locate. Markers only
// the static trial has get their offsets from its frames. Mass follows the fitted shapes and is
// rescaled to the body mass.
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_spec.h"
#include "hdm/sim/params.h"

namespace hdm {

// A given body mass outside this factor of the fitted body's volume mass (at tissue density) is a
// warning (mass_plausibility).
inline constexpr double kMassPlausibleMin = 0.6;
inline constexpr double kMassPlausibleMax = 1.6;

struct CalibrationOptions {
  bool symmetric = true;
  std::optional<double> mass_kg;    // subject mass; without it the mass follows the fitted volumes
  std::optional<double> height_m;   // subject height, used for the starting size
  int frames = 40;                  // movement frames in each size/offset update. Which frames are drawn
                                    // matters more than how many: 40/50/60 give CMU 4.11-4.13 mm, but the
                                    // synthetic walk 0.46/0.21/0.21 mm, and with 50 subject01's right hip
                                    // moment r fell to 0.77 (0.87 with 40); 60 is 20% slower.
  int static_frames = 10;           // static-trial frames in each update
  int max_rounds = 4;
  int max_lm_iterations = 25;
  double improvement = 0.01;        // stop when a round improves the marker RMS by less than this fraction
  double marker_sigma_m = 0.002;    // weight of a marker residual
  double offset_prior_m = 0.03;     // how far offsets may wander from their template before it costs
  double scale_prior = 0.15;        // likewise for size factors
  double limit_sigma_rad = 0.02;    // penalty on angles outside their range during the update
  double static_pose_sigma_rad = 0.1;  // static-trial frames: how far angles may sit from the neutral pose
  double static_free_angle_rad = 0.35; // a side limb without a foot (an arm) that a static frame swings farther than
                                       // this from neutral (a T- or A-pose) is fitted freely there, not pulled to neutral
  bool joint_centres = true;           // use the marker set's joint-centre rules in the static frames
  double scale_min = 0.6;            // bounds of the overall size factor against the starting model
  double scale_max = 1.5;
  double proportion_min = 0.8;       // each segment's factors stay within these multiples of the overall
  double proportion_max = 1.2;       // size factor (the spread of adult body proportions)
  bool sole_floor = true;           // a standing foot's sole lies on the floor (pins the feet's frames)
  // Threads for the size updates' per-frame work: 2 runs the two halves of the frames on two cores,
  // 1 one after the other. The halves are summed in the same order either way, so the result does not
  // depend on it. `hdm batch`, which runs trials in parallel already, uses 1.
  int threads = 2;
  FitOptions fit;                   // pose fitting used in each round
};

// How the calibrated model's joint centre sits against the one a rule locates in the static trial
// (the static trial fitted with the calibrated model).
struct JointCentreFit {
  std::string joint;
  std::string rule;  // "midpoint of R.Knee.Lat, R.Knee.Med"
  int frames = 0;    // static frames in which the rule located the centre (0: its markers are not in the trial)
  double rms_m = std::numeric_limits<double>::quiet_NaN();
  double max_m = std::numeric_limits<double>::quiet_NaN();
};

struct CalibrationResult {
  ModelSpec spec;                      // the calibrated subject model
  int iterations = 0;                  // rounds run
  double marker_rms_m_start = 0.0;     // pose fit of the movement trial with the starting model
  double marker_rms_m = 0.0;           // with the calibrated model
  std::vector<double> rms_by_round_m;  // after each round
  std::map<std::string, double> per_marker_rms_m;
  std::map<std::string, double> segment_lengths_m;        // calibrated (segment_scaling.h)
  std::map<std::string, double> segment_lengths_m_start;
  std::map<std::string, double> scale_factors;            // per size parameter
  double mass_kg = 0.0;
  double height_m = 0.0;               // reference-pose height of the calibrated model
  std::vector<std::string> unplaced_markers;  // never seen (movement nor static trial): kept at their template offsets
  double static_marker_rms_m = std::numeric_limits<double>::quiet_NaN();  // the static trial fitted with the calibrated model
  std::vector<JointCentreFit> joint_centres;   // the marker set's rules, with a static trial
  std::vector<std::string> released_joints;    // joints of the limbs a static frame held away from neutral (fitted freely there)
  // Factors that reached a proportion bound: every source that pushed outward with its share (0-1), most first.
  std::map<std::string, std::vector<std::pair<std::string, double>>> bound_pulls;
  double seconds = 0.0;
  FitResult final_fit;                 // the movement trial fitted with the calibrated model
  Diagnostics diagnostics;
};

// `start` is the model to adapt (usually the default model with the lab's marker set). `static_trial`
// may be null. `progress` gets (round, rounds at most, text).
CalibrationResult calibrate_subject(const ModelSpec& start, const MarkerData& motion, const MarkerData* static_trial, const Params& params,
                                    const CalibrationOptions& options,
                                    const std::function<void(int, int, const std::string&)>& progress = {});

// Derivatives of a model marker's world position (3 rows) with respect to the pose (6 root columns:
// position, then a world-frame rotation increment exp([delta]) R_root; then every DOF) and to the size
// factors of `scaling` (last columns), at segment poses `sp` placed from `pose` with `anchors`. The
// analytic Jacobian the size update uses; exposed for its test.
void marker_jacobian(const BodyModel& model, const class SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                     const Pose& pose, int marker, const Vec3& offset_S, Eigen::MatrixXd& J);
// The same for any body-local point of a segment.
void point_jacobian(const BodyModel& model, const class SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                    const Pose& pose, int segment, const Vec3& offset_S, Eigen::MatrixXd& J);
// The same for a joint's centre (its anchor on the parent segment, which the parent's size factors
// move too), for the static trial's joint-centre rules.
void joint_centre_jacobian(const BodyModel& model, const class SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                           const Pose& pose, int joint, Eigen::MatrixXd& J);

// One anchor update: every marker's offset becomes the median, over the tied frames of `fit`, of the
// measured marker position in its segment's frame (fit.poses placed with `model`). Markers never tied
// keep their offsets. Returns the new offsets in model.markers() order.
std::vector<Vec3> update_marker_offsets(const BodyModel& model, const FitResult& fit, const MarkerData& trial);

}  // namespace hdm
