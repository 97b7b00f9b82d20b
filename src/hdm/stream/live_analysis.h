#pragma once
// The live analysis of `hdm stream` (docs/stream.md): frame by frame, causally, pose fitting, a causal
// low-pass, inverse dynamics, joint power and the work done so far. Built on the library's per-frame
// solvers (PoseFitter, InverseDynamicsSolver); no look-ahead beyond a fixed delay of k frames.
//
// The record of frame j holds the angles of frame j and the torques, ground forces and residual of the
// step from frame j - 1 to frame j (the loads that brought the body there; none for frame 0). With
// delay 0 it is made as frame j arrives, with the pelvis velocity at j from the backward difference of
// frames j - 1 and j; with delay k >= 1 it is made when frame j + k arrives, with the central difference
// of frames j - 1 and j + 1, as the offline inverse dynamics takes it. The filter is causal whatever
// the delay. Frames are numbered by the sender: where the numbers skip (frames dropped or lost), the
// record after the gap has no dynamics, inverse dynamics starts again from it, and no work is counted
// across the gap (the step would span several frame times).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/sim/params.h"
#include "hdm/stream/frame_protocol.h"

namespace hdm {

struct LiveOptions {
  int delay_frames = 0;    // k >= 0
  double filter_hz = 8.0;  // causal 2nd-order Butterworth of the angles and the root before inverse
                           // dynamics (0: off); docs/stream.md gives what it costs against the offline run
  Support support = Support::Distributed;
  FitOptions fit;  // the offline fit's defaults
};

// One published frame.
struct LiveRecord {
  std::uint64_t frame = 0;
  std::int64_t capture_time_us = 0;
  Pose pose;                           // the fitted pose of the frame (not filtered): the angles published
  bool has_dynamics = false;           // false for frame 0 (no step into it yet)
  Eigen::VectorXd tau_nm;              // D: the step into this frame
  std::vector<PlateSample> feet;       // per foot: ground force (N), centre of pressure (m; NaN unloaded)
  std::array<double, 6> residual{};    // tx ty tz (N), pitch roll yaw (N m)
  Eigen::VectorXd joint_power_w;       // J: T . omega_rel
  Eigen::VectorXd positive_work_j;     // J: the joint's positive work since the start
  Eigen::VectorXd negative_work_j;     // J: its negative work (<= 0)
  double total_positive_work_j = 0.0;  // the sum over joints
  double total_negative_work_j = 0.0;
  double marker_rms_m = 0.0;  // over the markers held this frame
};

class LiveAnalyzer {
 public:
  // `labels`: the marker order of the frames to come. Throws hdm::Error for unusable options or no model
  // marker among the labels.
  LiveAnalyzer(const BodyModel& model, const Params& params, const LiveOptions& options, const std::vector<std::string>& labels,
               double rate_hz);
  ~LiveAnalyzer();
  LiveAnalyzer(const LiveAnalyzer&) = delete;
  LiveAnalyzer& operator=(const LiveAnalyzer&) = delete;

  // Feeds the next frame (its markers in the labels' order); returns the record now complete, or null
  // while the delay fills. The record stays valid until the next push.
  const LiveRecord* push(const MarkerFrame& frame);
  // The records still held back by the delay at the end of a stream, made with the last frames as
  // they are (the backward difference where no later frame came).
  std::vector<LiveRecord> flush();

  [[nodiscard]] const std::vector<std::string>& dof_names() const;
  [[nodiscard]] const std::vector<std::string>& joint_names() const;
  [[nodiscard]] const std::vector<std::string>& foot_names() const;
  [[nodiscard]] const std::vector<std::string>& labels() const;
  [[nodiscard]] int frames_pushed() const;
  // Frames that did not follow the one before (a gap in the numbering): each record after one has no
  // dynamics, and inverse dynamics starts again there.
  [[nodiscard]] int gaps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The offline causal run of a trial: every frame through a LiveAnalyzer in order, the markers rounded
// to float32 as the wire carries them. A stream of the same trial gives these records exactly.
std::vector<LiveRecord> live_analyze_trial(const BodyModel& model, const Params& params, const LiveOptions& options, const Trial& trial);

}  // namespace hdm
