// OpenSim's coordinates of hdm poses: each named motion of OpenSim's models reads as itself (signs,
// sides, the combined trunk and arm), the Cardan sequence is the one OpenSim's CustomJoints use, and
// the moments are generalized forces: their power equals the joint torque's power T . omega_rel,
// computed here from the segments' rotations alone.
#include "hdm/model/opensim_coordinates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numbers>
#include <random>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"

namespace hdm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// The OpenSim coordinates (deg, m) of a pose, by name.
std::map<std::string, double> coordinates_of(const Pose& pose) {
  const OpenSimCoordinates map(model());
  std::vector<double> q(static_cast<std::size_t>(map.size()));
  map.coordinates(pose, forward_kinematics(model(), pose), q.data());
  std::map<std::string, double> out;
  for (int i = 0; i < map.size(); ++i)
    out[map.names()[static_cast<std::size_t>(i)]] =
        map.is_translation(i) ? q[static_cast<std::size_t>(i)] : q[static_cast<std::size_t>(i)] / kDeg;
  return out;
}

Pose with(std::initializer_list<std::pair<const char*, double>> dofs_deg) {
  Pose p = reference_pose(model());
  for (const auto& [name, deg] : dofs_deg) p.q[*model().find_dof(name)] = deg * kDeg;
  return p;
}

TEST(OpenSimCoordinates, NamesFollowOpenSimsModels) {
  const OpenSimCoordinates map(model());
  const std::vector<std::string> first{"pelvis_tilt",   "pelvis_list",      "pelvis_rotation", "pelvis_tx",      "pelvis_ty",
                                       "pelvis_tz",     "hip_flexion_r",    "hip_adduction_r", "hip_rotation_r", "knee_angle_r",
                                       "ankle_angle_r", "subtalar_angle_r", "mtp_angle_r",     "hip_flexion_l"};
  ASSERT_GE(map.size(), static_cast<int>(first.size()));
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(map.names()[i], first[i]);
  for (const char* name : {"lumbar_extension", "lumbar_bending", "lumbar_rotation", "arm_flex_r", "arm_add_r", "arm_rot_r", "elbow_flex_r",
                           "pro_sup_r", "wrist_flex_l", "wrist_dev_l"})
    EXPECT_NE(std::find(map.names().begin(), map.names().end(), name), map.names().end()) << name;
  EXPECT_EQ(map.force_name(0), "pelvis_tilt_moment");
  EXPECT_EQ(map.force_name(3), "pelvis_tx_force");
}

TEST(OpenSimCoordinates, TheReferencePoseStandsAtZero) {
  const auto c = coordinates_of(reference_pose(model()));
  for (const auto& [name, v] : c) {
    if (name == "pelvis_rotation") {
      EXPECT_NEAR(v, 90.0, 1e-9);  // facing the world's +y, which is the ground's -z
    } else if (name.starts_with("pelvis_t")) {
      continue;
    } else {
      EXPECT_NEAR(v, 0.0, 1e-9) << name;
    }
  }
  const Pose ref = reference_pose(model());
  EXPECT_NEAR(c.at("pelvis_ty"), ref.root_position_W.z(), 1e-12);  // y up
  EXPECT_NEAR(c.at("pelvis_tz"), -ref.root_position_W.y(), 1e-12);
}

TEST(OpenSimCoordinates, EachMotionReadsAsItselfOnBothSides) {
  struct Case {
    std::initializer_list<std::pair<const char*, double>> hdm;
    const char* coordinate;
    double expected_deg;
  };
  const Case cases[] = {
      {{{"hip_flexion_r", 30}}, "hip_flexion_r", 30},
      {{{"hip_flexion_l", 30}}, "hip_flexion_l", 30},
      {{{"hip_adduction_r", 10}}, "hip_adduction_r", 10},
      {{{"hip_adduction_l", 10}}, "hip_adduction_l", 10},
      {{{"hip_rotation_r", 15}}, "hip_rotation_r", 15},
      {{{"hip_rotation_l", 15}}, "hip_rotation_l", 15},
      {{{"knee_flexion_r", 50}}, "knee_angle_r", 50},
      {{{"ankle_dorsiflexion_l", 12}}, "ankle_angle_l", 12},
      {{{"ankle_inversion_r", 8}}, "subtalar_angle_r", 8},
      {{{"tarsal_dorsiflexion_r", 9}}, "mtp_angle_r", 9},
      {{{"sacral_flexion", 10}, {"lumbar_flexion", 15}}, "lumbar_extension", -25},
      {{{"sacral_bending", 5}, {"lumbar_bending", 5}}, "lumbar_bending", 10},
      {{{"sacral_rotation", 12}}, "lumbar_rotation", 12},
      {{{"shoulder_flexion_r", 40}}, "arm_flex_r", 40},
      {{{"shoulder_flexion_l", 40}}, "arm_flex_l", 40},
      {{{"shoulder_abduction_r", 30}}, "arm_add_r", -30},
      {{{"shoulder_abduction_l", 30}}, "arm_add_l", -30},
      {{{"shoulder_rotation_r", 20}}, "arm_rot_r", 20},
      {{{"shoulder_rotation_l", 20}}, "arm_rot_l", 20},
      {{{"elbow_flexion_r", 70}}, "elbow_flex_r", 70},
  };
  for (const Case& k : cases) {
    const auto c = coordinates_of(with(k.hdm));
    EXPECT_NEAR(c.at(k.coordinate), k.expected_deg, 1e-6) << k.coordinate;
    // Nothing else moves (but the pelvis' heading and position).
    const OpenSimCoordinates map(model());
    for (int i = 0; i < map.standard_count(); ++i) {
      const std::string& name = map.names()[static_cast<std::size_t>(i)];
      if (name == k.coordinate || name.starts_with("pelvis")) continue;
      EXPECT_NEAR(c.at(name), 0.0, 1e-6) << k.coordinate << " moved " << name;
    }
  }
}

// As in OpenSim, the pelvis' Z-X-Y sequence starts in the ground: tilt is about the ground's z and list
// about its x, which are the subject's right and forward axes when the subject faces the ground's +x
// (the world's +x; the subject's right is then the world's -y).
TEST(OpenSimCoordinates, PelvisTiltListAndRotationInTheGround) {
  const Mat3 facing_x = Eigen::AngleAxisd(-90 * kDeg, Vec3::UnitZ()).toRotationMatrix();
  Pose p = reference_pose(model());
  p.root_orientation_W = Quat(facing_x);
  auto c = coordinates_of(p);
  EXPECT_NEAR(c.at("pelvis_rotation"), 0, 1e-9);
  // A posterior tilt (the front up, about the subject's right) of 10 deg.
  p.root_orientation_W = Quat(Eigen::AngleAxisd(10 * kDeg, -Vec3::UnitY()).toRotationMatrix() * facing_x);
  c = coordinates_of(p);
  EXPECT_NEAR(c.at("pelvis_tilt"), 10, 1e-9);
  EXPECT_NEAR(c.at("pelvis_list"), 0, 1e-9);
  // The right side down (about the forward axis) by 6 deg.
  p.root_orientation_W = Quat(Eigen::AngleAxisd(6 * kDeg, Vec3::UnitX()).toRotationMatrix() * facing_x);
  c = coordinates_of(p);
  EXPECT_NEAR(c.at("pelvis_list"), 6, 1e-9);
  EXPECT_NEAR(c.at("pelvis_tilt"), 0, 1e-9);
  // Turning to the left by 20 deg.
  p.root_orientation_W = Quat(Eigen::AngleAxisd(20 * kDeg, Vec3::UnitZ()).toRotationMatrix() * facing_x);
  EXPECT_NEAR(coordinates_of(p).at("pelvis_rotation"), 20, 1e-9);
}

TEST(OpenSimCoordinates, CardanZxyRoundTrips) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 abc(u(rng) * 3.0, u(rng) * 1.5, u(rng) * 3.0);
    const Mat3 R = from_cardan_zxy(abc);
    EXPECT_LT((cardan_zxy(R) - abc).cwiseAbs().maxCoeff(), 1e-9);
    const Mat3 expected =
        (Eigen::AngleAxisd(abc[0], Vec3::UnitZ()) * Eigen::AngleAxisd(abc[1], Vec3::UnitX()) * Eigen::AngleAxisd(abc[2], Vec3::UnitY()))
            .toRotationMatrix();
    EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The moments are generalized forces: over a smooth random motion, sum_i moment_i * rate_i of a
// joint's coordinates equals T . omega_rel, with omega_rel from the segments' rotations.
TEST(OpenSimCoordinates, MomentsTimesRatesAreTheJointsPower) {
  const BodyModel& m = model();
  const OpenSimCoordinates map(m);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int D = m.dof_count(), J = static_cast<int>(m.joints().size());
  Eigen::VectorXd q0(D), dq(D);
  for (int i = 0; i < D; ++i) {
    const Dof& d = m.dofs()[static_cast<std::size_t>(i)];
    q0[i] = 0.5 * (d.lo_rad + d.hi_rad) + 0.25 * (d.hi_rad - d.lo_rad) * u(rng);
    dq[i] = u(rng);
  }
  const Vec3 w_root(u(rng), u(rng), u(rng));
  auto pose_at = [&](double t) {
    Pose p = reference_pose(m);
    p.q = q0 + t * dq;
    p.root_orientation_W = Quat(exp_so3(t * w_root) * exp_so3(Vec3(0.1, -0.2, 0.3)));
    return p;
  };
  Eigen::VectorXd torque_W(3 * J), tau = Eigen::VectorXd::Zero(D);
  for (int i = 0; i < 3 * J; ++i) torque_W[i] = 50 * u(rng);
  const Vec3 residual_torque(5 * u(rng), 5 * u(rng), 5 * u(rng)), residual_force(20 * u(rng), 20 * u(rng), 20 * u(rng));
  const double h = 1e-6;
  const Pose p0 = pose_at(-h), p1 = pose_at(0), p2 = pose_at(h);
  const SegmentPoses s0 = forward_kinematics(m, p0), s1 = forward_kinematics(m, p1), s2 = forward_kinematics(m, p2);
  std::vector<double> c0(static_cast<std::size_t>(map.size())), c2(c0), f(c0);
  map.coordinates(p0, s0, c0.data());
  map.coordinates(p2, s2, c2.data());
  map.forces(s1, torque_W.data(), tau.data(), residual_force, residual_torque, f.data());
  // Group the rotational Cardan coordinates by their three names: hip_*_r, lumbar_*, arm_*_l, ...
  struct Group {
    const char* names[3];
    const char* parent;
    const char* child;
    const char* joint;
  };
  const Group groups[] = {{{"hip_flexion_r", "hip_adduction_r", "hip_rotation_r"}, "pelvis", "thigh_r", "hip_r"},
                          {{"hip_flexion_l", "hip_adduction_l", "hip_rotation_l"}, "pelvis", "thigh_l", "hip_l"},
                          {{"lumbar_extension", "lumbar_bending", "lumbar_rotation"}, "pelvis", "upper_torso", "sacral"},
                          {{"arm_flex_r", "arm_add_r", "arm_rot_r"}, "upper_torso", "upper_arm_r", "shoulder_r"},
                          {{"arm_flex_l", "arm_add_l", "arm_rot_l"}, "upper_torso", "upper_arm_l", "shoulder_l"}};
  auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(map.names().begin(), map.names().end(), name) - map.names().begin());
  };
  for (const Group& g : groups) {
    double power = 0.0;
    for (const char* name : g.names) power += f[index(name)] * (c2[index(name)] - c0[index(name)]) / (2 * h);
    const auto P = static_cast<std::size_t>(*m.find_segment(g.parent)), C = static_cast<std::size_t>(*m.find_segment(g.child));
    const Mat3 R0 = s0.R_W[P].transpose() * s0.R_W[C], R2 = s2.R_W[P].transpose() * s2.R_W[C];
    // Child minus parent angular velocity, world frame: R_P times the spatial rate of R_PC.
    const Vec3 omega_rel_W = s1.R_W[P] * log_so3(R2 * R0.transpose()) / (2 * h);
    const Vec3 T(torque_W.segment<3>(3 * *m.find_joint(g.joint)));
    EXPECT_NEAR(power, T.dot(omega_rel_W), 1e-4 * (1 + std::abs(power))) << g.joint;
  }
  // The pelvis: the residual torque's power with the pelvis' angular velocity in the world.
  double power = 0.0;
  for (const char* name : {"pelvis_tilt", "pelvis_list", "pelvis_rotation"})
    power += f[index(name)] * (c2[index(name)] - c0[index(name)]) / (2 * h);
  const auto root = static_cast<std::size_t>(m.root_segment());
  const Vec3 w_W = log_so3(s2.R_W[root] * s0.R_W[root].transpose()) / (2 * h);
  EXPECT_NEAR(power, residual_torque.dot(w_W), 1e-4 * (1 + std::abs(power)));
}

TEST(OpenSimCoordinates, AModelWithoutTheirSegmentsIsAClearError) {
  ModelSpec spec = default_model_spec();
  for (auto& s : spec.segments)
    if (s.name == "upper_torso") s.name = "chest";
  for (auto& j : spec.joints) {
    if (j.parent == "upper_torso") j.parent = "chest";
    if (j.child == "upper_torso") j.child = "chest";
  }
  for (auto& mk : spec.markers)
    if (mk.segment == "upper_torso") mk.segment = "chest";
  const BodyModel renamed = BodyModel::compile(spec);
  try {
    (void)OpenSimCoordinates(renamed);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("segment upper_torso"), std::string::npos) << e.what();
  }
}

// The completing coordinates make the set whole: from the coordinates of 100 random poses inside the
// ranges, pose() gives back poses whose segments sit where the originals' do.
TEST(OpenSimCoordinates, TheCoordinatesGiveThePoseBack) {
  const OpenSimCoordinates map(model());
  EXPECT_EQ(map.standard_count(), 37);
  EXPECT_EQ(map.size(), 37 + 26);
  for (const char* name : {"sacral_rz", "lumbar_rx", "cervical_ry", "clavicle_rz_r", "shoulder_rx_l", "knee_rotation_r"})
    EXPECT_NE(std::find(map.names().begin(), map.names().end(), name), map.names().end()) << name;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    Pose p = reference_pose(model());
    for (int i = 0; i < model().dof_count(); ++i) {
      const Dof& d = model().dofs()[static_cast<std::size_t>(i)];
      p.q[i] = d.lo_rad + (d.hi_rad - d.lo_rad) * u(rng);
    }
    p.root_orientation_W = Quat(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const SegmentPoses a = forward_kinematics(model(), p);
    std::vector<double> v(static_cast<std::size_t>(map.size()));
    map.coordinates(p, a, v.data());
    const SegmentPoses b = forward_kinematics(model(), map.pose(v.data()));
    for (std::size_t s = 0; s < a.p_W.size(); ++s) worst = std::max({worst, (a.p_W[s] - b.p_W[s]).norm(), (a.R_W[s] - b.R_W[s]).norm()});
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace hdm
