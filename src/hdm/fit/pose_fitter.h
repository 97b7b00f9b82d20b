#pragma once
// Pose fitting (paper §2.3, brief §1.1): every marker is an infinitely massive kinematic body placed at
// its measured position, moving with the velocity of its next frame, and tied to its segment at its
// body-local offset by a soft ball joint (fit.marker_cfm, sim/marker_tethers.h). The internal joints
// (fit.joint_cfm), the range-of-motion stops, weak force-limited pose motors pulling toward the
// preferred pose, and the feet's ground contact act together; one world step per frame drags the body
// along the markers. Joint angles are read from the segments' orientations and projected into the
// model's ranges (the stops are soft, so a segment can stand a little past one); the model markers
// and every distance reported are those of the forward kinematics of those angles, so that the pose
// written is the pose measured: the soft joints' small separations are not hidden in the figures.
//
// A missing marker (NaN) is released for those frames, never tied to a made-up point; a marker that
// moves implausibly fast since it was last tied is flagged and released for that frame; frames in which
// a marked segment has no marker left are flagged. All of this is causal: a frame's fit depends on that
// frame and the ones before it only, so the same solver serves a recorded trial and a live stream.
//
// Two ways in: PoseFitter, one frame at a time with its own world and scratch memory (no allocation
// per step), and fit_poses, the whole trial (a loop over a PoseFitter).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/pose_track.h"
#include "hdm/sim/params.h"

namespace hdm {

// How the pose prior pulls each DOF toward its preferred angle.
enum class PosePrior {
  kMotors,           // the paper's force-limited motors on every DOF (fit.pose_motor_fmax_nm)
  kUnmarkedSprings,  // implicit linear springs (fit.pose_spring_nm_per_rad) only on the joints whose child
                     // segment carries too few of the selected markers to fix them: none for a hinge or
                     // universal joint, fewer than kObservedBallJointMarkers for a ball joint (a lower torso
                     // between pelvis and chest markers, a collar with one acromion marker, whose spin
                     // about the marker's line nothing observes); the markers fix every other DOF, and the
                     // solver saves the motor rows
};

// A ball joint whose child carries fewer markers than this is held by the pose springs. 2 rather than 1
// (only unmarked segments): on subject01 it keeps lumbar bending and clavicle rotation off their stops,
// on BTK the clavicles, with the same or lower marker RMS on CMU 02_01, BTK and subject01. One marker
// fixes a hinge or a universal joint (an ankle with only a heel marker), which stay free.
inline constexpr int kObservedBallJointMarkers = 2;

struct PoseSubspace;  // fit/pose_subspace.h

struct FitOptions {
  bool contacts = true;              // foot-ground contact (off for treadmill trials)
  int substeps = 1;                  // world steps per frame
  std::vector<std::string> markers;  // names or groups (marker_selection.h); empty = all the trial has
  int solver_iterations = 0;         // 0: dense dWorldStep; n > 0: dWorldQuickStep with n iterations
  double over_relaxation = 1.3;      // the quick solver's SOR factor
  // The marker links folded into their segments' masses (sim/marker_tethers.h, the same equations
  // without the 3 solver rows per marker); false: one ball joint per marker, as the paper built it.
  bool fold_marker_links = true;
  PosePrior prior = PosePrior::kUnmarkedSprings;
  double settle_speed_m_s = 1e-3;  // settled when no segment point moves faster than this
  int settle_max_steps = 4000;
  double jump_speed_m_s = 20.0;  // a marker faster than this since it was last tied is flagged
  int first_frame = 0;           // 0-based, inclusive
  int last_frame = -1;           // 0-based, inclusive; -1 = the last frame
  bool strict = false;           // warnings become errors
  // A learned pose prior (fit/pose_subspace.h, `--prior`): every DOF gets an implicit spring of this
  // stiffness toward the subspace point nearest to the pose of the frame before (springs, whatever
  // `prior` says), on top of the unmarked joints' springs. nullptr: none.
  std::shared_ptr<const PoseSubspace> subspace;
  double subspace_stiffness_nm_per_rad = 1000.0;  // on CMU 02_01 (head, hands, feet) 1000 fits closest: 20 gave 9.9 deg, 100 3.6, 300 2.3, 1000 2.0, 3000 2.0
};

// What `hdm ik` ships: the dense default above, the same fit calibration, id, analyze and the
// experiments use, so that `hdm ik` then `hdm id angles.mot` gives the torques `hdm analyze` gives.
// The iterative solver (solver_iterations = 50, `--solver quick`) fits CMU 02_01's markers as well at
// about 2.4x the speed, but its ankle and toe angles differ from the dense fit by a few degrees: fed to
// inverse dynamics from a separate `hdm ik` it lost CMU 02_01 at 1.53 s with the residual at its limit
// in 47% of the steps, which the dense fit follows to the end.
inline FitOptions kinematics_fit_options() {
  return FitOptions{};
}

// A DOF that sits at a stop of its range in more than this fraction of the fitted frames is a warning
// (`dof_at_stop`): the markers pull it past where the model lets it go, or nothing observes it.
inline constexpr double kDofAtStopWarnFraction = 0.10;
// How close to a stop (rad) a fitted angle counts as at it.
inline constexpr double kDofAtStopTolRad = 0.01;

// Per-frame flags (bit mask).
enum FrameFlag : std::uint8_t {
  kFrameMarkerJump = 1,       // a marker jumped and was released this frame
  kFrameSegmentUnmarked = 2,  // a segment that carries markers had none this frame
  kFrameMarkerMissing = 4,    // at least one selected marker was missing (released)
};

// One fitted frame.
struct FitFrame {
  int frame = 0;                      // the caller's frame number (PoseFitter's first_frame + frames stepped)
  Pose pose;                          // root pose and all DOF (rad), each DOF inside its range
  std::vector<Vec3> model_markers_W;  // per used marker: the model's marker point (m, world), by forward kinematics of `pose`
  std::vector<double> distance_m;     // per used marker: model to measured (m); NaN where released
  std::vector<std::uint8_t> tied;     // per used marker: 1 where it held the fit this frame
  std::uint8_t flags = 0;             // FrameFlag bits
};

class PoseFitter {
 public:
  // `labels`: the marker columns of every frame the fitter will be given (a trial's labels, a stream's
  // handshake), in that order. The markers used are the model's (or those of options.markers) found
  // among them. `first_frame` numbers the first frame in messages and FitFrame::frame. Throws
  // hdm::Error when no model marker is among the labels or the rate or options are unusable.
  PoseFitter(const BodyModel& model, const Params& params, const FitOptions& options, const std::vector<std::string>& labels,
             double rate_hz, int first_frame = 0);
  ~PoseFitter();
  PoseFitter(const PoseFitter&) = delete;
  PoseFitter& operator=(const PoseFitter&) = delete;

  [[nodiscard]] const std::vector<std::string>& marker_names() const;  // markers used, in model order
  [[nodiscard]] const std::vector<int>& model_markers() const;         // per used marker: index in model.markers()
  [[nodiscard]] const std::vector<int>& label_columns() const;         // per used marker: its column in `labels`

  // The first frame: the reference pose moved rigidly onto its markers, settled under them until the
  // body stops moving (dense solver, at most options.settle_max_steps steps). `markers_W` holds one
  // position per label (m, world; NaN = missing).
  const FitFrame& start(std::span<const Vec3> markers_W);
  // Every following frame: one world step (per substep) toward its markers.
  const FitFrame& step(std::span<const Vec3> markers_W);

  [[nodiscard]] int frames_done() const;
  [[nodiscard]] int settle_steps() const;
  [[nodiscard]] bool settled() const;
  [[nodiscard]] double settle_seconds() const;
  // Notes and warnings so far: markers absent from the labels, the start, and per marker its gaps and
  // jumps and per segment the frames it had no marker (those summed over the frames stepped).
  [[nodiscard]] Diagnostics diagnostics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FitResult {
  PoseTrack track;                        // the fitted poses, their clock, frame flags and tie mask
  std::vector<std::string> marker_names;  // markers used, in model order
  std::vector<int> model_marker;          // per used marker: index in model.markers()
  std::vector<int> trial_marker;          // per used marker: column in the trial
  std::vector<Vec3> model_markers_W;      // frames x used markers, frame-major: the model's marker points
  Eigen::MatrixXd marker_distance_m;      // frames x used markers; NaN where the marker was released
  int frames_flagged = 0;
  int settle_steps = 0;
  bool settled = false;
  double marker_rms_m = 0.0;  // over every tied (frame, marker) sample
  double marker_max_m = 0.0;
  std::vector<double> per_marker_rms_m;  // per used marker, NaN when never tied
  double fit_seconds = 0.0;              // wall time of the frame loop (settling excluded)
  double settle_seconds = 0.0;
  double fps = 0.0;  // frames / fit_seconds
  Diagnostics diagnostics;

  [[nodiscard]] int frames() const { return track.frames(); }
  [[nodiscard]] int markers() const { return static_cast<int>(marker_names.size()); }
};

// Fits the model to every frame of the trial (options.first_frame .. last_frame). Throws hdm::Error for
// unusable input (no markers in common with the model, no frames, a non-positive frame rate) or a
// diverging solver; `progress` is called with (frames done, frames total).
FitResult fit_poses(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& options,
                    const std::function<void(int, int)>& progress = {});

}  // namespace hdm
