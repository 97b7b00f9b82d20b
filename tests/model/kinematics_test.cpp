#include "hdm/model/kinematics.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "hdm/model/default_model.h"

namespace hdm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

Pose random_pose(std::mt19937& rng) {
  const BodyModel& m = model();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Pose p;
  p.root_position_W = Vec3(u(rng) * 4 - 2, u(rng) * 4 - 2, 0.5 + u(rng));
  p.root_orientation_W = Quat(Eigen::AngleAxisd(u(rng) * 2 * std::numbers::pi - std::numbers::pi, Vec3::UnitZ()) *
                              Eigen::AngleAxisd(u(rng) - 0.5, Vec3::UnitX()) * Eigen::AngleAxisd(u(rng) - 0.5, Vec3::UnitY()));
  p.q.resize(m.dof_count());
  for (int i = 0; i < m.dof_count(); ++i) {
    const Dof& d = m.dofs()[static_cast<std::size_t>(i)];
    p.q[i] = d.lo_rad + (d.hi_rad - d.lo_rad) * u(rng);
  }
  return p;
}

double max_angle_error(const Pose& a, const Pose& b) { return (a.q - b.q).cwiseAbs().maxCoeff(); }

TEST(Kinematics, RandomPosesWithinLimitsRoundTripTo1e9) {
  std::mt19937 rng(20261213);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Pose p = random_pose(rng);
    const Pose back = pose_from_segments(model(), forward_kinematics(model(), p));
    worst = std::max(worst, max_angle_error(p, back));
    ASSERT_LT(max_angle_error(p, back), 1e-9) << "trial " << trial;
    EXPECT_LT((back.root_position_W - p.root_position_W).norm(), 1e-12);
    EXPECT_LT(back.root_orientation_W.angularDistance(p.root_orientation_W), 1e-12);
  }
  RecordProperty("worst_angle_error_rad", std::to_string(worst));
}

TEST(Kinematics, LimitCornersRoundTrip) {
  // Every DOF at one of its limits (the corners of the range box), where Euler-angle schemes lock.
  std::mt19937 rng(5);
  std::bernoulli_distribution coin(0.5);
  for (int trial = 0; trial < 500; ++trial) {
    Pose p = reference_pose(model());
    for (int i = 0; i < model().dof_count(); ++i) {
      const Dof& d = model().dofs()[static_cast<std::size_t>(i)];
      p.q[i] = (coin(rng) ? d.lo_rad : d.hi_rad) * 0.999;
    }
    const Pose back = pose_from_segments(model(), forward_kinematics(model(), p));
    ASSERT_LT(max_angle_error(p, back), 1e-9) << "trial " << trial;
  }
}

int dof(const char* name) { return *model().find_dof(name); }
Vec3 seg_pos(const SegmentPoses& s, const char* name) { return s.p_W[static_cast<std::size_t>(model().segment_index(name))]; }

TEST(Kinematics, PeopleMoveHereWithoutGimbalLock) {
  Pose p = reference_pose(model());
  p.q[dof("shoulder_abduction_r")] = 120 * kDeg;  // arm above horizontal
  p.q[dof("clavicle_elevation_r")] = 45 * kDeg;
  p.q[dof("shoulder_flexion_r")] = 40 * kDeg;
  p.q[dof("shoulder_rotation_r")] = 55 * kDeg;
  p.q[dof("hip_flexion_l")] = 120 * kDeg;
  p.q[dof("hip_adduction_l")] = 25 * kDeg;
  p.q[dof("hip_rotation_l")] = -50 * kDeg;
  p.q[dof("knee_flexion_l")] = 140 * kDeg;
  const SegmentPoses s = forward_kinematics(model(), p);
  const Pose back = pose_from_segments(model(), s);
  EXPECT_LT(max_angle_error(p, back), 1e-12);
  // The hand is above the shoulder: abduction past 90 deg really happened.
  EXPECT_GT(seg_pos(s, "hand_r").z(), seg_pos(s, "upper_arm_r").z() + 0.1);
}

// Each named motion moves the body the way its name says, on both sides (docs/model.md).
TEST(Kinematics, SignConventionIsAnatomicalAndMirrored) {
  const SegmentPoses ref = forward_kinematics(model(), reference_pose(model()));
  auto moved = [&](const char* name, double deg) {
    Pose p = reference_pose(model());
    p.q[dof(name)] = deg * kDeg;
    return forward_kinematics(model(), p);
  };
  auto delta = [&](const SegmentPoses& s, const char* seg) -> Vec3 { return seg_pos(s, seg) - seg_pos(ref, seg); };

  EXPECT_GT(delta(moved("hip_flexion_r", 30), "shank_r").y(), 0.1);     // thigh forward
  EXPECT_GT(delta(moved("hip_flexion_l", 30), "shank_l").y(), 0.1);
  EXPECT_LT(delta(moved("hip_adduction_r", 20), "shank_r").x(), -0.05);  // toward the midline
  EXPECT_GT(delta(moved("hip_adduction_l", 20), "shank_l").x(), 0.05);
  EXPECT_LT(delta(moved("knee_flexion_r", 60), "heel_r").y(), -0.1);     // shank backwards
  EXPECT_LT(delta(moved("knee_flexion_l", 60), "heel_l").y(), -0.1);
  EXPECT_GT(delta(moved("ankle_dorsiflexion_r", 20), "toes_r").z(), 0.02);  // toes up
  EXPECT_GT(delta(moved("ankle_dorsiflexion_l", 20), "toes_l").z(), 0.02);
  EXPECT_GT(delta(moved("shoulder_abduction_r", 60), "hand_r").x(), 0.2);   // arm out to the side
  EXPECT_LT(delta(moved("shoulder_abduction_l", 60), "hand_l").x(), -0.2);
  EXPECT_GT(delta(moved("shoulder_flexion_r", 60), "hand_r").y(), 0.2);     // arm forward
  EXPECT_GT(delta(moved("shoulder_flexion_l", 60), "hand_l").y(), 0.2);
  EXPECT_GT(delta(moved("elbow_flexion_r", 90), "hand_r").y(), 0.2);        // forearm forward
  EXPECT_GT(delta(moved("elbow_flexion_l", 90), "hand_l").y(), 0.2);
  EXPECT_GT(delta(moved("clavicle_elevation_r", 30), "upper_arm_r").z(), 0.02);
  EXPECT_GT(delta(moved("clavicle_elevation_l", 30), "upper_arm_l").z(), 0.02);
  EXPECT_GT(delta(moved("clavicle_protraction_r", 30), "upper_arm_r").y(), 0.02);
  EXPECT_GT(delta(moved("clavicle_protraction_l", 30), "upper_arm_l").y(), 0.02);
  EXPECT_GT(delta(moved("lumbar_flexion", 30), "head").y(), 0.1);           // bend forward
  EXPECT_GT(delta(moved("lumbar_bending", 20), "head").x(), 0.1);           // bend to the right
  EXPECT_GT(delta(moved("sacral_flexion", 30), "head").y(), 0.1);

  // Internal rotation turns the front of the limb toward the midline on both sides.
  auto front_x = [&](const char* name, const char* seg) {
    Pose p = reference_pose(model());
    p.q[dof(name)] = 30 * kDeg;
    const SegmentPoses s = forward_kinematics(model(), p);
    return (s.R_W[static_cast<std::size_t>(model().segment_index(seg))] * Vec3::UnitY()).x();
  };
  EXPECT_LT(front_x("hip_rotation_r", "thigh_r"), -0.3);
  EXPECT_GT(front_x("hip_rotation_l", "thigh_l"), 0.3);
  EXPECT_LT(front_x("shoulder_rotation_r", "upper_arm_r"), -0.3);
  EXPECT_GT(front_x("shoulder_rotation_l", "upper_arm_l"), 0.3);
  EXPECT_LT(front_x("lumbar_rotation", "upper_torso"), -0.3);  // spine rotation positive to the left
  // Inversion turns the sole toward the midline.
  auto sole_x = [&](const char* name, const char* seg) {
    Pose p = reference_pose(model());
    p.q[dof(name)] = 20 * kDeg;
    const SegmentPoses s = forward_kinematics(model(), p);
    return (s.R_W[static_cast<std::size_t>(model().segment_index(seg))] * -Vec3::UnitZ()).x();
  };
  EXPECT_LT(sole_x("ankle_inversion_r", "heel_r"), -0.2);
  EXPECT_GT(sole_x("ankle_inversion_l", "heel_l"), 0.2);
}

// omega_rel (parent frame) = sum_i a_i dq_i for the columns of joint_rate_axes, on every joint.
TEST(Kinematics, RateAxesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose p = random_pose(rng);
    for (const Joint& j : model().joints()) {
      double q[3] = {0, 0, 0}, qd[3] = {0, 0, 0}, qp[3], qm[3];
      for (int k = 0; k < j.dof_count; ++k) {
        q[k] = p.q[j.first_dof + k];
        qd[k] = u(rng);
      }
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        qp[k] = q[k] + h * qd[k];
        qm[k] = q[k] - h * qd[k];
      }
      const Mat3 Rdot = (joint_rotation(model(), j, qp) - joint_rotation(model(), j, qm)) / (2 * h);
      const Mat3 W = Rdot * joint_rotation(model(), j, q).transpose();
      const Vec3 omega(W(2, 1), W(0, 2), W(1, 0));
      const Mat3 A = joint_rate_axes(model(), j, q);
      Vec3 predicted = Vec3::Zero();
      for (int k = 0; k < j.dof_count; ++k) predicted += A.col(k) * qd[k];
      ASSERT_LT((omega - predicted).norm(), 1e-7) << j.name;
    }
  }
}

TEST(Kinematics, MarkersAndJointAnchors) {
  const SegmentPoses s = forward_kinematics(model(), reference_pose(model()));
  const auto mk = marker_positions(model(), s);
  ASSERT_EQ(mk.size(), 41u);
  const int i = *model().find_marker("RHEE");
  const Marker& m = model().markers()[static_cast<std::size_t>(i)];
  EXPECT_LT((mk[static_cast<std::size_t>(i)] - (s.p_W[static_cast<std::size_t>(m.segment)] + m.offset_S)).norm(), 1e-15);
  std::mt19937 rng(2);
  const SegmentPoses r = forward_kinematics(model(), random_pose(rng));
  for (const Joint& j : model().joints())
    EXPECT_LT((joint_anchor_from_parent_W(j, r) - joint_anchor_from_child_W(j, r)).norm(), 1e-14) << j.name;
  // Every foot shape starts on the floor and nothing is below it.
  double lowest = 1e9;
  for (std::size_t k = 0; k < s.p_W.size(); ++k) lowest = std::min(lowest, shape_lowest_z(model().segments()[k].shape, s.p_W[k], s.R_W[k]));
  EXPECT_NEAR(lowest, 0.0, 1e-15);
}

}  // namespace
}  // namespace hdm
