#include "hdm/dynamics/replay.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/sim/world.h"

namespace hdm {

namespace {

enum class Replay { kConsistency, kThroughContacts };

ReplayResult replay(const BodyModel& model, const Params& params, const PoseTrack& track, const IdResult& id, Replay kind,
                    double servo_limit_nm) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const char* name = kind == Replay::kConsistency ? "consistency replay" : "replay through the contacts";
  check_track(model, track, "replay", 3);
  if (id.steps() + 1 != track.frames()) fail("replay: the inverse dynamics has {} steps for {} frames", id.steps(), track.frames());
  const std::vector<Pose>& poses = track.poses;
  const double dt = track.dt();
  const int frames = track.frames();
  const int D = model.dof_count();
  const int J = static_cast<int>(model.joints().size());
  const int root = model.root_segment();

  ReplayResult out;
  out.time_s = track.times_s();
  out.drift_rad = Eigen::MatrixXd::Constant(frames, D, kNaN);
  out.drift_rms_rad = Eigen::VectorXd::Constant(frames, kNaN);
  out.pelvis_drift_m = Eigen::VectorXd::Constant(frames, kNaN);

  World w(model, params, SimMode::kDynamics);
  w.ground().set_enabled(kind == Replay::kThroughContacts);
  if (kind == Replay::kThroughContacts) w.residual().set_dofs(params.residual.enabled, params.residual.limit);
  const bool servo = kind == Replay::kConsistency && servo_limit_nm > 0.0;
  w.set_all_motor_limits(servo ? servo_limit_nm : 0.0);
  if (servo) w.enable_joint_feedback();
  out.servo_limit_nm = servo ? servo_limit_nm : 0.0;
  double servo_sq = 0.0;
  long servo_n = 0;
  w.set_stops_enabled(false);
  w.set_pose(poses[0], start_velocity_pose(poses), dt);
  const double z0 = poses[0].root_position_W.z();

  // The consistency replay is measured against what inverse dynamics reached (the motion its loads
  // produced), the replay through the contacts against the recording.
  const std::vector<Pose>& reference = kind == Replay::kConsistency ? id.achieved : poses;
  Pose p;
  bool following = true;
  auto record = [&](int k) {
    w.pose(p);
    const Eigen::VectorXd e = p.q - reference[static_cast<std::size_t>(k)].q;
    out.drift_rad.row(k) = e.transpose();
    out.drift_rms_rad[k] = std::sqrt(e.squaredNorm() / D);
    out.max_drift_rad = std::max(out.max_drift_rad, out.drift_rms_rad[k]);
    following = following && out.drift_rms_rad[k] <= kReplayFollowRad;
    if (following) out.followed_s = k * dt;
    out.pelvis_drift_m[k] = (p.root_position_W - reference[static_cast<std::size_t>(k)].root_position_W).norm();
    out.frames_replayed = k + 1;
  };
  record(0);
  SegmentPoses now, then;
  for (int k = 0; k + 1 < frames; ++k) {
    // The recorded torques in their parent segment's frame (and the residual torque in the pelvis
    // frame), so that they turn with the replayed body rather than stay fixed in the world.
    w.segment_poses(now);
    for (int j = 0; j < J; ++j) {
      const Joint& jt = model.joints()[static_cast<std::size_t>(j)];
      w.add_joint_torque(j, now.R_W[static_cast<std::size_t>(jt.parent)] * id.actuated_torque_P.block<1, 3>(k, 3 * j).transpose());
    }
    if (kind == Replay::kConsistency) {
      forward_kinematics(model, id.achieved[static_cast<std::size_t>(k)], then);
      const Mat3& Rp_then = then.R_W[static_cast<std::size_t>(root)];
      const Mat3& Rp_now = now.R_W[static_cast<std::size_t>(root)];
      w.add_force_at(root, id.residual_force_W.row(k).transpose(), now.p_W[static_cast<std::size_t>(root)]);
      w.add_torque(root, Rp_now * (Rp_then.transpose() * id.residual_torque_W.row(k).transpose()));
      for (std::size_t i = 0; i < id.ground_segments.size(); ++i) {
        const int s = id.ground_segments[i];
        const auto c = static_cast<Eigen::Index>(3 * i);
        // Where the ground pushed, fixed in the world (the segment's centre of mass when inverse
        // dynamics took the step), whatever the replayed segment does: a push carried along by a
        // light foot or toe is a pendulum with hundreds of newtons for gravity.
        w.add_force_at(s, id.ground_force_W.block<1, 3>(k, c).transpose(), id.ground_point_W.block<1, 3>(k, c).transpose());
        w.add_torque(s, id.ground_torque_W.block<1, 3>(k, c).transpose());
      }
    } else {
      const Pose& next = poses[static_cast<std::size_t>(k + 1)];
      Vec3 v, omega;
      pelvis_velocity(track, k + 1, v, omega);
      w.residual().set_target(next.root_position_W, next.root_orientation_W, v, omega);
    }
    if (servo) w.set_tracking_target(id.achieved[static_cast<std::size_t>(k + 1)]);
    try {
      w.step(dt);
    } catch (const Error& e) {
      out.fell_at_frame = k + 1;
      out.failure = e.what();
      out.diagnostics.warn("replay.failed",
                           fmt::format("the {} failed at frame {} ({:.2f} s): {}; its drift is measured up to frame {}", name, k + 1,
                                       track.time_s(k + 1), out.failure, k),
                           k + 1);
      break;
    }
    if (servo) {
      for (int j = 0; j < J; ++j) {
        const double t = w.joint_wrench(j).actuated_torque_W.norm();
        out.servo_max_nm = std::max(out.servo_max_nm, t);
        servo_sq += t * t;
        ++servo_n;
      }
    }
    record(k + 1);
    if (p.root_position_W.z() < 0.5 * z0) {
      out.fell_at_frame = k + 1;
      break;
    }
  }
  if (out.fell_at_frame >= 0) out.fell_at_s = track.time_s(out.fell_at_frame);
  if (out.fell_at_frame >= 0 && out.failure.empty())
    out.diagnostics.warn("replay.fell",
                         fmt::format("the {} of the recovered torques fell at frame {} ({:.2f} s): the body did not carry itself through "
                                     "the recording; its drift is measured up to there",
                                     name, out.fell_at_frame, out.fell_at_s),
                         out.fell_at_frame);
  out.replay_drift_rad = out.drift_rms_rad[out.frames_replayed - 1];
  if (servo_n > 0) out.servo_rms_nm = std::sqrt(servo_sq / static_cast<double>(servo_n));
  return out;
}

}  // namespace

ReplayResult replay_consistency(const BodyModel& model, const Params& params, const PoseTrack& track, const IdResult& id) {
  ReplayResult out = replay(model, params, track, id, Replay::kConsistency, params.dynamics.replay_servo_limit_nm);
  out.open_loop_followed_s =
      out.servo_limit_nm > 0.0 ? replay(model, params, track, id, Replay::kConsistency, 0.0).followed_s : out.followed_s;
  return out;
}

ReplayResult replay_through_contacts(const BodyModel& model, const Params& params, const PoseTrack& track, const IdResult& id) {
  return replay(model, params, track, id, Replay::kThroughContacts, 0.0);
}

}  // namespace hdm
