// Fitted motion put on the floor for contact-mode inverse dynamics: alignment, snapping, feet flattening;
// checked on a synthetic walk whose feet meet a level floor by construction.
#include "hdm/dynamics/floor_alignment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/model/default_model.h"
#include "hdm/synth/ground_placement.h"
#include "hdm/synth/walk_plan.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

PoseTrack walk() {
  WalkOptions w;
  w.strides = 2;
  PoseTrack t;
  t.rate_hz = w.rate_hz;
  t.poses = place_on_ground(model(), walk_plan(model(), w));
  return t;
}

TEST(FloorAlignment, FloorAlignmentFindsATiltedRaisedFloorAndUndoesIt) {
  PoseTrack poses = walk();
  const PoseTrack truth = poses;
  const Quat tilt(Eigen::AngleAxisd(2.0 * M_PI / 180.0, Vec3(1, 1, 0).normalized()));
  for (Pose& p : poses.poses) {
    p.root_position_W = tilt * p.root_position_W + Vec3(0, 0, 0.01);
    p.root_orientation_W = tilt * p.root_orientation_W;
  }
  const FloorAlignment f = align_to_floor(model(), poses);
  std::printf("floor: tilt %.3f deg (made 2), height %.2f mm, scatter %.2f mm\n", f.tilt_rad * 180 / M_PI, f.height_m * 1e3, f.rms_m * 1e3);
  EXPECT_NEAR(f.tilt_rad * 180 / M_PI, 2.0, 0.05);
  EXPECT_LT(f.rms_m, 3e-3);  // the tilt changes which point of a foot is lowest by about a millimetre
  double worst = 0.0;
  SegmentPoses sp;
  for (const Pose& p : poses.poses) {
    forward_kinematics(model(), p, sp);
    double low = 1e9;
    for (int g = 0; g < 2; ++g) low = std::min(low, lowest_contact_point(model(), sp, g).point_W.z());
    worst = std::max(worst, std::abs(low));
  }
  EXPECT_LT(worst, 2e-3);
}

// The lower foot's height per frame (m).
std::vector<double> lower_foot(const PoseTrack& track) {
  std::vector<double> out;
  SegmentPoses sp;
  for (const Pose& p : track.poses) {
    forward_kinematics(model(), p, sp);
    double low = 1e9;
    for (int g = 0; g < 2; ++g) low = std::min(low, lowest_contact_point(model(), sp, g).point_W.z());
    out.push_back(low);
  }
  return out;
}

// The walk, every frame 3 mm too low as a fit's scatter leaves it, with the whole body lifted by
// lift(t) over frames first..last (t from first, s).
template <typename Lift>
PoseTrack lifted_walk(int first, int last, const Lift& lift, std::vector<double>& added) {
  PoseTrack poses = walk();
  added.assign(poses.poses.size(), -0.003);
  for (int k = first; k <= last; ++k) added[static_cast<std::size_t>(k)] += lift((k - first) / poses.rate_hz);
  for (std::size_t k = 0; k < poses.poses.size(); ++k) poses.poses[k].root_position_W.z() += added[k];
  return poses;
}

// A hop in the middle of a walk: the body lifted along a parabola of gravity for 0.2 s (4.9 cm at
// the top), so that its centre of mass falls freely while its feet are up. The frames whose lower
// foot is more than kAirborneHeightM up are a flight: they are not pulled down but take the
// correction of the standing frames on either side, linear between them, and the flight is reported
// with its fall. Every standing frame is put on the floor. Pulling the flight down onto the floor, as
// the snap did before, bent a run's ballistic centre of mass (docs/dynamics.md).
TEST(FloorAlignment, SnapLeavesAFlightInTheAir) {
  const double T = 0.2;
  const int first = 40, last = first + static_cast<int>(std::lround(T * walk().rate_hz));
  std::vector<double> added;
  PoseTrack poses = lifted_walk(first, last, [&](double t) { return 0.5 * kGravityM_s2 * t * (T - t); }, added);
  const std::vector<double> before = lower_foot(poses);
  const FloorSnap snap = snap_to_floor(model(), poses, 0.0);
  ASSERT_EQ(snap.flights.size(), 1u);
  const Flight& f = snap.flights.front();
  std::printf("flight frames %d-%d (lifted %d-%d), centre of mass falling at %.2f m/s^2\n", f.first_frame, f.last_frame, first, last,
              f.fall_m_s2);
  EXPECT_GT(f.first_frame, first);
  EXPECT_LT(f.last_frame, last);
  EXPECT_NEAR(f.fall_m_s2, -kGravityM_s2, 3.0);  // the walk's own vertical acceleration added
  const std::vector<double> after = lower_foot(poses);
  const double c0 = -before[static_cast<std::size_t>(f.first_frame - 1)], c1 = -before[static_cast<std::size_t>(f.last_frame + 1)];
  for (int k = 0; k < static_cast<int>(after.size()); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k >= f.first_frame && k <= f.last_frame) {
      const double u = static_cast<double>(k - f.first_frame + 1) / (f.last_frame - f.first_frame + 2);
      EXPECT_NEAR(after[i], before[i] + (1.0 - u) * c0 + u * c1, 1e-9) << "frame " << k;
      EXPECT_GT(after[i], kAirborneHeightM - 0.004) << "frame " << k;
    } else {
      EXPECT_NEAR(after[i], 0.0, 1e-9) << "frame " << k;
    }
  }
}

// The same height held for 0.4 s, the body rising and sinking over 0.05 s at its ends: its feet are
// up but its centre of mass does not fall freely, so it is not a flight but a fit floating off the
// floor, and every frame is put on the floor as before.
TEST(FloorAlignment, SnapPutsAFloatingBodyOnTheFloor) {
  const double T = 0.4, ramp = 0.05;
  const int first = 40, last = first + static_cast<int>(std::lround(T * walk().rate_hz));
  const auto smooth = [](double u) {
    u = std::clamp(u, 0.0, 1.0);
    return u * u * (3.0 - 2.0 * u);
  };
  std::vector<double> added;
  PoseTrack poses = lifted_walk(first, last, [&](double t) { return 0.049 * smooth(t / ramp) * smooth((T - t) / ramp); }, added);
  const FloorSnap snap = snap_to_floor(model(), poses, 0.0);
  EXPECT_TRUE(snap.flights.empty());
  for (double low : lower_foot(poses)) EXPECT_NEAR(low, 0.0, 1e-9);
}

TEST(FloorAlignment, FlattenFeetUndoesAConstantAnkleError) {
  PoseTrack poses = walk();
  const int dof = *model().find_dof("ankle_dorsiflexion_r");
  PoseTrack clean = poses;
  const std::vector<FootFlattening> before = flatten_feet(model(), clean);
  for (Pose& p : poses.poses) p.q[dof] += 0.15;  // the fitted foot turned 8.6 deg
  const std::vector<FootFlattening> f = flatten_feet(model(), poses);
  ASSERT_EQ(f.size(), 2u);
  std::printf("flatten: right foot offset %.4f rad (made -0.15 relative to %.4f on the clean walk), %d stance frames\n", f[0].offset_rad,
              before[0].offset_rad, f[0].stance_frames);
  EXPECT_GT(f[0].stance_frames, 20);
  EXPECT_NEAR(f[0].offset_rad - before[0].offset_rad, -0.15, 0.02);
  EXPECT_NEAR(f[1].offset_rad, before[1].offset_rad, 1e-9);
}

}  // namespace
}  // namespace hdm
