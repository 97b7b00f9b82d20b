// Inverse dynamics against physics identities computed independently of ODE: statics of a standing
// body from its mass properties, a swinging arm's shoulder torque from I theta'' plus gravity, the
// power identity, the rewind-and-replay check, and a walk whose feet carry its weight.
#include "hdm/dynamics/inverse_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hdm/core/error.h"
#include "hdm/dynamics/ground_forces.h"
#include "hdm/dynamics/plate_comparison.h"
#include "hdm/dynamics/plate_loads.h"
#include "hdm/dynamics/replay.h"
#include "hdm/model/default_model.h"
#include "hdm/sim/world.h"
#include "hdm/synth/ground_placement.h"
#include "hdm/synth/walk_plan.h"
#include "hdm/synth/weight_shift_plan.h"
#include "support/allocation_counter.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// Segments in the subtree under (and including) `segment`.
std::vector<int> subtree(const BodyModel& m, int segment) {
  std::vector<int> out{segment};
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const Joint& jt : m.joints())
      if (jt.parent == out[i]) out.push_back(jt.child);
  return out;
}

std::vector<Pose> still(const Pose& p, int frames) {
  return std::vector<Pose>(static_cast<std::size_t>(frames), p);
}

// Statics of every joint at step k: the torque on the child's subtree about the joint centre balances
// gravity and the ground forces acting on that subtree (written from the mass properties alone).
struct StaticsCheck {
  double worst_nm = 0.0, largest_nm = 0.0;
};
StaticsCheck statics_check(const BodyModel& m, const Params& params, const IdResult& r, int k) {
  const SegmentPoses sp = forward_kinematics(m, r.achieved[static_cast<std::size_t>(k)]);
  const Vec3 g = params.world.gravity_m_s2;
  StaticsCheck out;
  for (std::size_t j = 0; j < m.joints().size(); ++j) {
    const Joint& jt = m.joints()[j];
    const Vec3 a = joint_anchor_from_child_W(jt, sp);
    Vec3 external = Vec3::Zero();
    const std::vector<int> sub = subtree(m, jt.child);
    // The result gives each foot's ground force as one wrench; a joint inside a foot (the toes) sees
    // only part of it, so its statics cannot be written from these tables.
    bool split = false;
    for (const ContactGroup& cg : m.contact_groups()) {
      int in = 0;
      for (int s : cg.segments) in += std::find(sub.begin(), sub.end(), s) != sub.end();
      split = split || (in > 0 && in < static_cast<int>(cg.segments.size()));
    }
    if (split) continue;
    for (int s : sub)
      external += (sp.p_W[static_cast<std::size_t>(s)] - a).cross(m.segments()[static_cast<std::size_t>(s)].mass.mass_kg * g);
    for (std::size_t f = 0; f < m.contact_groups().size(); ++f) {
      const bool below = std::find(sub.begin(), sub.end(), m.contact_groups()[f].segments.front()) != sub.end();
      if (!below || !r.cop_W[f].row(k).allFinite()) continue;
      const Vec3 F = r.grf_W[f].row(k).transpose();
      const Vec3 c = r.cop_W[f].row(k).transpose();
      external += (c - a).cross(F) + Vec3(0, 0, r.free_moment_nm[f][k]);
    }
    const Vec3 expected = -external;
    const Vec3 got = r.joint_torque_W.block<1, 3>(k, 3 * static_cast<int>(j)).transpose();
    out.worst_nm = std::max(out.worst_nm, (got - expected).norm());
    out.largest_nm = std::max(out.largest_nm, expected.norm());
  }
  return out;
}

TEST(InverseDynamics, StandingWeightAndStaticsFromMassProperties) {
  const BodyModel& m = model();
  const Params params;
  const Pose stand = reference_pose(m);
  const std::vector<Pose> poses = still(stand, 121);
  IdOptions opt;
  const IdResult r = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  ASSERT_EQ(r.steps(), 120);
  // Settled second half: the ground carries the weight.
  double fz = 0.0;
  int n = 0;
  for (int k = 60; k < r.steps(); ++k, ++n)
    for (const auto& g : r.grf_W) fz += g(k, 2);
  fz /= n;
  std::printf("standing: vertical ground force %.2f N, weight %.2f N (ratio %.5f)\n", fz, r.weight_n, fz / r.weight_n);
  EXPECT_NEAR(fz / r.weight_n, 1.0, 0.005);

  const StaticsCheck st = statics_check(m, params, r, r.steps() - 1);
  std::printf("standing statics: worst joint torque error %.4f N m (largest torque %.2f N m)\n", st.worst_nm, st.largest_nm);
  EXPECT_LT(st.worst_nm, 0.01 * st.largest_nm + 0.05);
}

// The distributed contact model on the same standing body: the feet carry the weight, evenly, and
// the joint torques meet the same statics.
TEST(DistributedContacts, StandingFeetCarryTheWeightEvenlyAndStaticsHold) {
  const BodyModel& m = model();
  const Params params;
  const std::vector<Pose> poses = still(reference_pose(m), 61);
  IdOptions opt;
  opt.support = Support::Distributed;
  const IdResult r = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  ASSERT_EQ(r.distributed_ground.size(), m.contact_groups().size());
  const int k = r.steps() / 2;
  const double left = r.grf_W[0](k, 2), right = r.grf_W[1](k, 2);
  // Settled second half (the first few steps of both passes settle the joints).
  double worst_residual = 0.0;
  for (int j = k; j < r.steps(); ++j) worst_residual = std::max(worst_residual, r.residual_force_W.row(j).norm());
  std::printf("distributed standing: feet %.2f + %.2f N, weight %.2f N; residual force at most %.3f N over the second half\n", left, right,
              r.weight_n, worst_residual);
  EXPECT_NEAR((left + right) / r.weight_n, 1.0, 1e-3);
  EXPECT_NEAR(left / right, 1.0, 0.02);  // the default body is left-right symmetric
  EXPECT_LT(worst_residual, 0.001 * r.weight_n);
  EXPECT_DOUBLE_EQ(r.residual_saturated_fraction, 0.0);
  const StaticsCheck st = statics_check(m, params, r, k);
  std::printf("distributed standing statics: worst joint torque error %.4f N m (largest %.2f N m)\n", st.worst_nm, st.largest_nm);
  EXPECT_LT(st.worst_nm, 0.01 * st.largest_nm + 0.05);
}

// Balance by the feet, not by the pelvis (issue 23, item 4): a body shifting its weight from one foot
// to the other and back, its centre of pressure moving across the support, is held by the ground
// forces the distributed support finds under the soles and the ankle and hip torques they imply; the
// pelvis residual carries no moment, and the feet's total matches the plan's known force.
TEST(DistributedContacts, AWeightShiftIsHeldByTheFeetWithoutPelvisTorque) {
  const BodyModel& m = model();
  const WeightShiftPlan plan = weight_shift_plan(m, WeightShiftOptions{});
  IdOptions opt;
  opt.support = Support::Distributed;
  const IdResult r = inverse_dynamics(m, Params{}, plan.track, opt);
  ASSERT_LT(r.lost_track_frame, 0);
  double torque_ss = 0.0, worst_torque = 0.0, worst_force_error = 0.0;
  const int settle = 10;  // the first steps of both passes settle the joints
  for (int k = settle; k + settle < r.steps(); ++k) {
    const double t = r.residual_torque_W.row(k).norm();
    torque_ss += t * t;
    worst_torque = std::max(worst_torque, t);
    const Vec3 feet = r.grf_W[0].row(k).transpose() + r.grf_W[1].row(k).transpose();
    const Vec3 known = plan.ground[0].force_W[static_cast<std::size_t>(k)] + plan.ground[1].force_W[static_cast<std::size_t>(k)];
    worst_force_error = std::max(worst_force_error, (feet - known).norm());
  }
  const double rms = std::sqrt(torque_ss / (r.steps() - 2 * settle));
  std::printf("weight shift, distributed support: pelvis residual moment RMS %.4f N m (peak %.4f); feet's total within %.2f N of the known "
              "force (weight %.0f N)\n",
              rms, worst_torque, worst_force_error, r.weight_n);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst_force_error, 0.01 * r.weight_n);
}

// On a treadmill the standing feet ride the belt: the belt's velocity is found from the feet, and with
// it they carry the weight; told the ground is still, feet sliding at 1.2 m/s carry nothing.
TEST(DistributedContacts, TreadmillBeltIsFoundAndTheFeetRideIt) {
  const BodyModel& m = model();
  const Params params;
  std::vector<Pose> poses = still(reference_pose(m), 61);
  const Vec3 belt(-1.2, 0.1, 0.0);
  for (std::size_t f = 0; f < poses.size(); ++f) poses[f].root_position_W += belt * (static_cast<double>(f) / 120.0);
  const Vec3 v = estimate_ground_velocity(m, test::track_of(poses, 120.0));
  std::printf("treadmill: belt (%.3f, %.3f) m/s found as (%.3f, %.3f)\n", belt.x(), belt.y(), v.x(), v.y());
  EXPECT_LT((v - belt).norm(), 1e-6);
  IdOptions opt;
  opt.support = Support::Distributed;
  const IdResult riding = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  EXPECT_NEAR(riding.mean_vertical_grf_over_weight, 1.0, 1e-3);
  opt.ground.ground_velocity_W = Vec3::Zero();
  const IdResult sliding = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  EXPECT_LT(sliding.mean_vertical_grf_over_weight, 0.01);
  EXPECT_GT(sliding.residual_force_rms_n, 0.99 * sliding.weight_n);  // the held pelvis carries it instead
}

// Wrenches whose centre of pressure lies inside the feet are carried exactly, and where the feet put
// it is where it was asked for; one outside every foot is left, in part, to the residual.
TEST(DistributedContacts, WrenchesInsideTheFeetAreCarriedExactly) {
  const BodyModel& m = model();
  const std::vector<Pose> poses = still(reference_pose(m), 6);
  const SegmentPoses sp = forward_kinematics(m, poses[0]);
  const Vec3 pelvis = sp.p_W[static_cast<std::size_t>(m.root_segment())];
  auto floor_point = [&](const char* segment) {
    Vec3 p = sp.p_W[static_cast<std::size_t>(*m.find_segment(segment))];
    p.z() = 0.0;
    return p;
  };
  const Vec3 heel_r = floor_point("heel_r"), toes_r = floor_point("toes_r"), heel_l = floor_point("heel_l");
  const std::vector<Vec3> targets{0.5 * (heel_r + toes_r), 0.3 * heel_r + 0.7 * heel_l, (heel_r + toes_r + heel_l) / 3.0,
                                  heel_r + Vec3(0.0, -0.5, 0.0)};  // the last: half a metre behind the heels
  IdResult held;
  held.weight_n = 700.0;
  held.time_s.assign(targets.size(), 0.0);
  held.residual_force_W.setZero(static_cast<Eigen::Index>(targets.size()), 3);
  held.residual_torque_W.setZero(static_cast<Eigen::Index>(targets.size()), 3);
  const Vec3 F(20.0, -10.0, 700.0);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    held.residual_force_W.row(static_cast<Eigen::Index>(k)) = F.transpose();
    held.residual_torque_W.row(static_cast<Eigen::Index>(k)) = ((targets[k] - pelvis).cross(F)).transpose();
  }
  GroundForceOptions o;
  o.load_change_n_per_s = 0.0;  // each step on its own
  const GroundForceEstimate est =
      distribute_ground_forces(m, test::track_of(poses, 120.0), held.residual_force_W, held.residual_torque_W, held.weight_n, o);
  for (std::size_t k = 0; k + 1 < targets.size(); ++k) {
    Vec3 total = Vec3::Zero(), moment = Vec3::Zero();
    for (const ForcePlate& f : est.feet) {
      if (!f.cop_W[k].allFinite()) continue;
      total += f.force_W[k];
      moment += f.cop_W[k].cross(f.force_W[k]) + Vec3(0, 0, f.free_moment_nm[k]);
    }
    const Vec3 cop(-moment.y() / total.z(), moment.x() / total.z(), 0.0);
    std::printf("target %zu: centre of pressure asked (%.3f, %.3f), given (%.3f, %.3f); unmatched %.2g N, %.2g N m\n", k, targets[k].x(),
                targets[k].y(), cop.x(), cop.y(), est.unmatched.row(static_cast<Eigen::Index>(k)).head(3).norm(),
                est.unmatched.row(static_cast<Eigen::Index>(k)).tail(3).norm());
    EXPECT_LT((total - F).norm(), 0.05);
    EXPECT_LT((cop - targets[k]).head<2>().norm(), 1e-3);
  }
  // Outside the feet the residual keeps a real part of the wrench (force, or moment at 1 N m = 10 N).
  const double left = est.unmatched.row(3).head(3).norm() + est.unmatched.row(3).tail(3).norm() / o.moment_arm_m;
  std::printf("half a metre behind the heels: unmatched %.0f N, %.1f N m\n", est.unmatched.row(3).head(3).norm(),
              est.unmatched.row(3).tail(3).norm());
  EXPECT_GT(left, 100.0);
}

TEST(DistributedContacts, NonnegativeLeastSquaresMeetsItsOptimalityConditions) {
  std::srand(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int rows = 4 + trial % 9, cols = 2 + trial % 11;
    const Eigen::MatrixXd A = Eigen::MatrixXd::Random(rows, cols);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(rows) * 3.0;
    const Eigen::VectorXd x = nonnegative_least_squares(A, b);
    const Eigen::VectorXd grad = A.transpose() * (A * x - b);
    for (int j = 0; j < cols; ++j) {
      EXPECT_GE(x[j], 0.0);
      if (x[j] > 1e-12)
        EXPECT_NEAR(grad[j], 0.0, 1e-8) << "trial " << trial << " column " << j;  // free: stationary
      else
        EXPECT_GE(grad[j], -1e-8) << "trial " << trial << " column " << j;  // at the bound: pushing into it
    }
  }
  // A problem whose least-squares solution is non-negative is solved by it.
  const Eigen::MatrixXd A = (Eigen::MatrixXd(3, 2) << 1, 0, 0, 1, 1, 1).finished();
  const Eigen::VectorXd x = nonnegative_least_squares(A, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(x[0], 1.0, 1e-12);
  EXPECT_NEAR(x[1], 2.0, 1e-12);
  EXPECT_THROW(nonnegative_least_squares(A, Eigen::Vector2d(1, 2)), Error);
}

// The right arm swinging at the shoulder (flexion A sin(w t)) with the elbow held at `elbow_rad`, the
// body in the air held by the full residual: the shoulder flexion torque against I(t) theta'' minus the
// gravity moment of the arm, written from the mass properties alone. Returns its RMS error relative to
// the RMS torque, and the inverse dynamics.
double swinging_arm_error(double elbow_rad, IdResult& r, const Params& params = Params{}) {
  const BodyModel& m = model();
  const int dof = *m.find_dof("shoulder_flexion_r");
  const Joint& jt = m.joints()[static_cast<std::size_t>(m.dofs()[static_cast<std::size_t>(dof)].joint)];
  const double rate = 240.0, A = 0.8, w = 2.0 * M_PI * 0.8;
  std::vector<Pose> poses;
  Pose p = reference_pose(m);
  p.root_position_W.z() += 0.2;  // in the air; the pelvis is held by the full residual
  p.q[*m.find_dof("elbow_flexion_r")] = elbow_rad;
  for (int k = 0; k <= 480; ++k) {
    p.q[dof] = A * std::sin(w * k / rate);
    poses.push_back(p);
  }
  IdOptions opt;
  opt.support = Support::Residual;  // no floor: the full unlimited residual holds the pelvis
  r = inverse_dynamics(m, params, test::track_of(poses, rate), opt);

  const std::vector<int> sub = subtree(m, jt.child);
  double err2 = 0.0, ref2 = 0.0;
  for (int k = 2; k < r.steps() - 2; ++k) {
    const double t = k / rate;
    const double thdd = -A * w * w * std::sin(w * t);
    const SegmentPoses sp = forward_kinematics(m, poses[static_cast<std::size_t>(k)]);
    const Vec3 a = joint_anchor_from_child_W(jt, sp);
    const Mat3 R_P = sp.R_W[static_cast<std::size_t>(jt.parent)];
    const Vec3 u = R_P * joint_rate_axes(m, jt, poses[static_cast<std::size_t>(k)].q.data() + jt.first_dof).col(dof - jt.first_dof);
    double I = 0.0, gravity = 0.0;
    for (int s : sub) {
      const auto& mp = m.segments()[static_cast<std::size_t>(s)].mass;
      const Mat3 R = sp.R_W[static_cast<std::size_t>(s)];
      const Vec3 rr = sp.p_W[static_cast<std::size_t>(s)] - a;
      const Vec3 rperp = rr - rr.dot(u) * u;
      I += u.dot(R * mp.inertia_kg_m2 * R.transpose() * u) + mp.mass_kg * rperp.squaredNorm();
      gravity += u.dot(rr.cross(mp.mass_kg * params.world.gravity_m_s2));
    }
    const double expected = I * thdd - gravity;
    const double got = r.tau_nm(k, dof);
    err2 += (got - expected) * (got - expected);
    ref2 += expected * expected;
  }
  std::printf("swinging arm, elbow at %.2f rad: shoulder flexion torque RMS error %.3f%% of RMS torque %.2f N m\n", elbow_rad,
              100.0 * std::sqrt(err2 / ref2), std::sqrt(ref2 / (r.steps() - 4)));
  return std::sqrt(err2 / ref2);
}

// The whole body in the air, rising with a constant upward acceleration of 3 m/s^2 and held by the
// full residual: its vertical force is m (a + g) at every step, the first ones within 10% (the soft
// servo's ringing). Starting from the velocity that leaves frame 0 (as before) gave the first step no
// acceleration, m g, a 23% error.
TEST(InverseDynamics, TheFirstStepHasTheStartsAcceleration) {
  const BodyModel& m = model();
  const double rate = 120.0, a = 3.0;
  std::vector<Pose> poses;
  Pose p = reference_pose(m);
  const double z0 = p.root_position_W.z() + 0.2;
  for (int k = 0; k <= 60; ++k) {
    const double t = k / rate;
    p.root_position_W.z() = z0 + 0.5 * a * t * t;
    poses.push_back(p);
  }
  IdOptions opt;
  opt.support = Support::Residual;
  const Params params;
  const IdResult r = inverse_dynamics(m, params, test::track_of(poses, rate), opt);
  const double expected = m.total_mass_kg() * (a - params.world.gravity_m_s2.z());
  std::printf("rising body: residual vertical force %.1f, %.1f, %.1f, %.1f N at the first four steps, %.1f N at the tenth, expected "
              "%.1f N\n",
              r.residual_force_W(0, 2), r.residual_force_W(1, 2), r.residual_force_W(2, 2), r.residual_force_W(3, 2), r.residual_force_W(10, 2),
              expected);
  // The residual is a soft servo (residual.cfm): it needs a few steps to build the lag that carries
  // the force, so the first steps ring around it.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.residual_force_W(k, 2), expected, 0.1 * expected) << "step " << k;
  for (int k = 3; k < r.steps(); ++k) EXPECT_NEAR(r.residual_force_W(k, 2), expected, 0.01 * expected) << "step " << k;
}

TEST(InverseDynamics, SwingingArmShoulderTorqueIsInertiaTimesAccelerationPlusGravity) {
  IdResult r;
  EXPECT_LT(swinging_arm_error(0.5, r), 0.01);
}

// The elbow held hyperextended, beyond its stop (0 rad), as noisy kinematics put it: the torques are
// still the dynamics of the motion, the stop holds nothing and the frames are flagged. With the stop
// acting against the tracking motor its constraint force entered the torques (a model sitting at the
// elbow's stop once reported 120,160 N m).
TEST(InverseDynamics, JointBeyondItsStopGivesTheDynamicsNotTheStop) {
  IdResult r;
  EXPECT_LT(swinging_arm_error(-0.3, r), 0.01);
  const int elbow = *model().find_dof("elbow_flexion_r");
  EXPECT_EQ(r.stop_torque_nm.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(r.tau_nm.col(elbow).cwiseAbs().maxCoeff(), 20.0);  // a 1.7 kg forearm and hand swinging
  EXPECT_EQ(r.beyond_range_frames[static_cast<std::size_t>(elbow)], static_cast<int>(r.achieved.size()));
  bool warned = false;
  for (const auto& d : r.diagnostics.items()) warned |= d.code == "id.beyond_range" && d.message.find("elbow_flexion_r") != std::string::npos;
  EXPECT_TRUE(warned);
}

// Torques no person makes are warned about with the DOF and the frames: the arm's swing is about
// 0.2 N m/kg, within the shipped bound and far over a bound of 0.05 N m/kg.
TEST(InverseDynamics, TorqueOverItsPhysiologicalBoundIsAWarning) {
  const int shoulder = *model().find_dof("shoulder_flexion_r");
  auto warned = [](const IdResult& r) {
    for (const auto& d : r.diagnostics.items())
      if (d.code == "id.torque_bound" && d.message.find("shoulder_flexion_r") != std::string::npos) return true;
    return false;
  };
  IdResult shipped, strict;
  swinging_arm_error(0.5, shipped);
  EXPECT_FALSE(warned(shipped));
  EXPECT_EQ(shipped.over_bound_steps[static_cast<std::size_t>(shoulder)], 0);
  Params p;
  p.dynamics.torque_bound_arm_nm_per_kg = 0.03;
  swinging_arm_error(0.5, strict, p);
  std::printf("swinging arm: shoulder torque up to %.3f N m/kg\n", strict.max_torque_nm_per_kg[static_cast<std::size_t>(shoulder)]);
  EXPECT_TRUE(warned(strict));
  EXPECT_GT(strict.over_bound_steps[static_cast<std::size_t>(shoulder)], 10);
  EXPECT_DOUBLE_EQ(strict.torque_bound_nm_per_kg[static_cast<std::size_t>(shoulder)], 0.03);
}

std::vector<Pose> walk(const BodyModel& m, double rate = 120.0) {
  WalkOptions wo;
  wo.strides = 2;
  wo.rate_hz = rate;
  return place_on_ground(m, walk_plan(m, wo));
}

TEST(InverseDynamics, WalkFeetCarryTheWeightAndPowerIdentityHolds) {
  const BodyModel& m = model();
  const Params params;
  const std::vector<Pose> poses = walk(m);
  IdOptions opt;
  opt.support = Support::Contact;  // the synthetic walk's plan is not balanced: the feet alone carry it
  const IdResult r = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  std::printf(
      "synthetic walk: mean vertical GRF / weight %.4f, residual saturated %.1f%% of steps, residual torque RMS %.2f N m, "
      "tracking max %.2e rad, %.0f steps/s\n",
      r.mean_vertical_grf_over_weight, 100.0 * r.residual_saturated_fraction, r.residual_torque_rms_nm, r.tracking_max_rad, r.fps);
  EXPECT_NEAR(r.mean_vertical_grf_over_weight, 1.0, 0.05);
  EXPECT_LT(r.tracking_max_rad, 1e-3);

  // sum_i tau_i qdot_i = T . omega_rel per ball joint and step (a universal or hinge joint's omega_rel
  // also holds its constraint drift, against which its structural torque does no real work).
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < r.steps(); ++k) {
    for (std::size_t j = 0; j < r.joint_names.size(); ++j) {
      if (m.joints()[j].type != JointType::kBall) continue;
      double p_dof = 0.0;
      for (int i : r.joint_dofs[j]) p_dof += r.tau_nm(k, i) * r.qdot_rad_s(k, i);
      const Vec3 T = r.joint_torque_W.block<1, 3>(k, 3 * static_cast<int>(j)).transpose();
      const Vec3 wr = r.omega_rel_W.block<1, 3>(k, 3 * static_cast<int>(j)).transpose();
      worst = std::max(worst, std::abs(p_dof - T.dot(wr)));
      scale = std::max(scale, T.norm() * wr.norm());
    }
  }
  std::printf("power identity: worst |sum tau qdot - T.omega| %.3e W (largest |T||omega| %.1f W)\n", worst, scale);
  EXPECT_LT(worst, 1e-9 * scale);

  // The DOF rates agree with finite differences of the angles the model reached.
  double rate_err = 0.0, rate_scale = 0.0;
  for (int k = 1; k + 1 < r.steps(); ++k) {
    const Eigen::VectorXd fd = (r.achieved[static_cast<std::size_t>(k + 1)].q - r.achieved[static_cast<std::size_t>(k)].q) * 120.0;
    rate_err = std::max(rate_err, (fd - r.qdot_rad_s.row(k).transpose()).cwiseAbs().maxCoeff());
    rate_scale = std::max(rate_scale, fd.cwiseAbs().maxCoeff());
  }
  std::printf("DOF rates vs finite differences of the reached angles: worst %.3e rad/s (largest rate %.2f rad/s)\n", rate_err, rate_scale);
  EXPECT_LT(rate_err, 0.02 * rate_scale);

  // Rewind and replay each checked step with the recovered torques and no motors.
  std::printf("step check: %d steps, worst angle difference %.2e rad, worst ground force difference %.2e N\n", r.steps_checked,
              r.step_check_max_rad, r.step_check_max_grf_n);
  std::printf("step check: median %.2e rad\n", r.step_check_median_rad);
  std::printf("step check with the contacts solved again: median %.2e rad, worst %.2e rad\n", r.step_check_contact_median_rad,
              r.step_check_contact_max_rad);
  EXPECT_GT(r.steps_checked, 10);
  // With the step's own ground forces applied, the recovered torques reproduce every checked step to
  // round-off. (Solving the contacts again need not: where a foot's several contacts share its load
  // in more than one way the solver may pick another split without the motors.)
  EXPECT_LT(r.step_check_max_rad, 1e-9);
  EXPECT_LT(r.step_check_median_rad, 1e-12);
}

TEST(InverseDynamics, ForwardReplayOfStandingTorquesStaysStanding) {
  const BodyModel& m = model();
  const Params params;
  const std::vector<Pose> poses = still(reference_pose(m), 121);
  IdOptions opt;
  opt.support = Support::Contact;  // the replay through the contacts then meets the contacts that made the torques
  const IdResult r = inverse_dynamics(m, params, test::track_of(poses, 120.0), opt);
  const ReplayResult rep = replay_through_contacts(m, params, test::track_of(poses, 120.0), r);
  const ReplayResult all = replay_consistency(m, params, test::track_of(poses, 120.0), r);
  std::printf("consistency replay of standing: largest drift RMS %.2e rad over %d frames, fell at %.2f s\n", all.max_drift_rad,
              all.frames_replayed, all.fell_at_s);
  EXPECT_EQ(all.frames_replayed, 121);
  EXPECT_LT(all.max_drift_rad, 1e-9);
  // The servo only caught round-off, and without it the replay held for a few frames at least.
  std::printf("consistency replay: servo at most %.2e N m, open loop held %.3f s\n", all.servo_max_nm, all.open_loop_followed_s);
  EXPECT_LT(all.servo_max_nm, 1e-6);
  EXPECT_GT(all.open_loop_followed_s, 0.05);
  // Torques that are wrong by more than the servo's limit cannot hide: 5 N m more at the left knee.
  IdResult wrong = r;
  const int knee = m.find_dof("knee_flexion_l").value();
  const int knee_joint = m.dofs()[static_cast<std::size_t>(knee)].joint;
  const Vec3 axis = m.dofs()[static_cast<std::size_t>(knee)].axis;
  for (int k = 0; k < wrong.steps(); ++k) wrong.actuated_torque_P.block<1, 3>(k, 3 * knee_joint) += 5.0 * axis.transpose();
  const ReplayResult off = replay_consistency(m, params, test::track_of(poses, 120.0), wrong);
  std::printf("consistency replay with 5 N m too much at a knee: drift up to %.3f rad RMS, servo at most %.2f N m\n", off.max_drift_rad,
              off.servo_max_nm);
  EXPECT_GT(off.max_drift_rad, 0.01);
  EXPECT_GT(off.servo_max_nm, 0.99 * params.dynamics.replay_servo_limit_nm);
  std::printf("forward replay of standing: drift RMS %.2e rad after 1 s (%d frames), pelvis %.2e m, fell at %.2f s\n", rep.replay_drift_rad,
              rep.frames_replayed, rep.pelvis_drift_m[rep.frames_replayed - 1], rep.fell_at_s);
  for (int f : {1, 10, 20, 30, 60})
    if (f < rep.frames_replayed) std::printf("  frame %d: drift RMS %.3e rad\n", f, rep.drift_rms_rad[f]);
  // Open loop, nothing corrects the round-off: the replay follows for the first frames and then the
  // unstable standing posture (and the light toes on their several contacts) take it away. The drift
  // and the fall time are what the report shows; here the start must be exact.
  ASSERT_GT(rep.frames_replayed, 10);
  EXPECT_LT(rep.drift_rms_rad[10], 1e-5);
}

TEST(InverseDynamics, BadInputIsAnError) {
  const BodyModel& m = model();
  const Params params;
  std::vector<Pose> poses = still(reference_pose(m), 2);
  EXPECT_THROW(inverse_dynamics(m, params, test::track_of(poses, 120.0), {}), Error);
  poses = still(reference_pose(m), 10);
  poses[4].q[3] = std::nan("");
  try {
    inverse_dynamics(m, params, test::track_of(poses, 120.0), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(inverse_dynamics(m, params, test::track_of(still(reference_pose(m), 10), 0.0), {}), Error);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

// The residual tests' world: the body at rest half a metre up, no floor, motors off, so that only
// the residual acts on the pelvis. Returns the pose it was placed in.
Pose float_in_the_air(World& w) {
  w.ground().set_enabled(false);
  Pose p = reference_pose(w.model());
  p.root_position_W.z() += 0.5;
  w.set_pose(p);
  w.set_all_motor_limits(0.0);
  return p;
}

TEST(Residual, PullsThePelvisTowardItsTargetWithinItsLimit) {
  const BodyModel& m = model();
  Params params;
  params.world.gravity_m_s2 = Vec3::Zero();
  World w(m, params, SimMode::kDynamics);
  const Pose p = float_in_the_air(w);
  const Quat target = p.root_orientation_W * Quat(Eigen::AngleAxisd(0.01, Vec3::UnitX()));
  w.residual().set_dofs({false, false, false, true, true, false}, {0, 0, 0, 1e6, 1e6, 0});
  w.residual().set_target(p.root_position_W, target);
  w.residual().set_springs(false);  // servo: reaches the target within the step
  w.step(0.01);
  const Quat got = w.pose().root_orientation_W;
  std::printf("residual: pelvis %.5f rad from its target after one step (started 0.01 rad away)\n", got.angularDistance(target));
  EXPECT_LT(got.angularDistance(target), 1e-3);
  EXPECT_GT(w.residual().wrench().component[3], 0.0);
}

// The spring-damper residual applies kp (error at the end of the step) + kd (target rate - rate), as
// the step's implicit row is built to.
TEST(Residual, SpringDamperTorqueIsStiffnessTimesErrorPlusDampingTimesRateError) {
  const BodyModel& m = model();
  Params params;
  params.world.gravity_m_s2 = Vec3::Zero();
  params.residual.torque_stiffness_nm_per_rad = 600.0;
  params.residual.torque_damping_nm_s_per_rad = 300.0;
  World w(m, params, SimMode::kDynamics);
  const Pose p = float_in_the_air(w);
  const Mat3 R0 = p.root_orientation_W.toRotationMatrix();
  const Vec3 a = R0.col(0);  // the pitch axis at the start of the step
  const double e = 0.01, target_rate = 0.2, dt = 0.01;
  const Quat target = Quat(Eigen::AngleAxisd(e, a)) * p.root_orientation_W;
  w.residual().set_dofs({false, false, false, true, true, false}, {0, 0, 0, 1e6, 1e6, 0});
  w.residual().set_springs(true);
  w.residual().set_target(p.root_position_W, target, Vec3::Zero(), target_rate * a);
  w.step(dt);
  const Vec3 om = w.angular_velocity_W(m.root_segment());
  const double rate_after = Vec3(om[0], om[1], om[2]).dot(a);
  const double want = 600.0 * (e - dt * rate_after) + 300.0 * (target_rate - rate_after);
  std::printf("spring-damper residual: pitch torque %.6f N m, kp (e - dt rate) + kd (rate target - rate) = %.6f N m\n",
              w.residual().wrench().component[3], want);
  EXPECT_NEAR(w.residual().wrench().component[3], want, 1e-6 * std::abs(want));
  EXPECT_GT(rate_after, 0.0);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

// The plate comparison gives each plate to the foot standing on it and measures the difference: with
// plates that carry exactly the feet's contact forces it is zero, with 30 N more on one foot it is 30 N.
TEST(InverseDynamics, PlateComparisonAssignsPlatesToTheFeetStandingOnThem) {
  const BodyModel& m = model();
  const std::vector<Pose> poses = still(reference_pose(m), 31);
  const IdResult r = inverse_dynamics(m, Params{}, test::track_of(poses, 120.0), IdOptions{});
  std::vector<ForcePlate> plates(r.foot_names.size());
  for (std::size_t g = 0; g < plates.size(); ++g) {
    for (int k = 0; k < r.steps(); ++k) {
      const SegmentPoses sp = forward_kinematics(m, poses[static_cast<std::size_t>(k)]);
      const Vec3 under = sp.p_W[static_cast<std::size_t>(m.contact_groups()[g].segments.front())];
      plates[g].force_W.push_back(r.grf_W[g].row(k).transpose());
      plates[g].cop_W.push_back(Vec3(under.x(), under.y(), 0.0));
      plates[g].free_moment_nm.push_back(0.0);
    }
  }
  // Listed the other way round: the comparison must find the feet by position, not by order.
  std::reverse(plates.begin(), plates.end());
  const PlateComparison same = compare_with_plates(m, test::track_of(poses, 120.0), r, plates);
  EXPECT_EQ(same.samples, static_cast<int>(plates.size()) * r.steps());
  EXPECT_LT(same.vertical_rmse_n, 1e-9);
  for (Vec3& f : plates.front().force_W) f.z() += 30.0;
  const PlateComparison off = compare_with_plates(m, test::track_of(poses, 120.0), r, plates);
  EXPECT_NEAR(off.vertical_rmse_n, 30.0 / std::sqrt(2.0), 1e-6);  // one foot of two is 30 N off
  EXPECT_NEAR(off.vertical_rmse_over_weight, off.vertical_rmse_n / r.weight_n, 1e-12);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

// Contacts given in physical units: standing settles where each point's force is stiffness x depth.
// (A body on soft feet tips like an inverted pendulum, so the pitch/roll residual holds it upright;
// it carries no weight.)
TEST(Contact, PhysicalSpringContactsCarryTheWeightAtStiffnessTimesDepth) {
  const BodyModel& m = model();
  Params params;
  params.contact.stiffness_n_per_m = 5e4;
  params.contact.damping_n_s_per_m = 3000.0;
  const std::vector<Pose> poses = still(reference_pose(m), 241);
  World w(m, params, SimMode::kDynamics);
  w.set_all_motor_limits(std::numeric_limits<double>::infinity());
  w.set_pose(poses[0]);
  w.residual().set_dofs(params.residual.enabled, params.residual.limit);
  for (std::size_t k = 1; k < poses.size(); ++k) {
    w.set_tracking_target(poses[k]);
    w.residual().set_target(poses[k].root_position_W, poses[k].root_orientation_W);
    w.step(1.0 / 120.0);
  }
  double fz = 0.0, worst = 0.0;
  for (const ContactPoint& c : w.ground().points()) {
    fz += c.force_W.z();
    worst = std::max(worst, std::abs(c.force_W.z() - 5e4 * c.depth_m));
  }
  const double weight = m.total_mass_kg() * 9.81;
  std::printf("spring contacts: %zu points carry %.1f N of %.1f N; worst |force - k depth| %.2f N\n", w.ground().points().size(), fz,
              weight, worst);
  EXPECT_NEAR(fz / weight, 1.0, 0.01);
  EXPECT_LT(worst, 0.02 * weight);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

// Every support, stepped through the public solver as a stream would (the pelvis rate and the plates'
// samples given per step), is the whole-track call bit for bit; a step allocates nothing, but for the
// distributed support's least-squares split.
TEST(InverseDynamicsSolver, SteppingEachSupportIsTheWholeTrackBitForBit) {
  const BodyModel& m = model();
  const Params params;
  const PoseTrack track = test::track_of(walk(m), 120.0);
  // Plates for the measured-force support: the feet's loads of a contact-mode run.
  IdOptions contact_mode;
  contact_mode.support = Support::Contact;
  const IdResult contact = inverse_dynamics(m, params, track, contact_mode);
  std::vector<ForcePlate> plates(contact.foot_names.size());
  for (std::size_t g = 0; g < plates.size(); ++g) {
    plates[g].type = 0;
    plates[g].rate_hz = track.rate_hz;
    for (int k = 0; k < track.frames(); ++k) {
      const int s = std::min(k, contact.steps() - 1);
      plates[g].force_W.push_back(contact.grf_W[g].row(s).transpose());
      plates[g].moment_W.push_back(Vec3::Zero());
      plates[g].cop_W.push_back(contact.cop_W[g].row(s).transpose());
      plates[g].free_moment_nm.push_back(contact.free_moment_nm[g][s]);
    }
  }
  for (Support support : {Support::Contact, Support::Distributed, Support::Residual, Support::MeasuredForces}) {
    IdOptions o;
    o.support = support;
    if (support == Support::MeasuredForces) o.ground_loads = plates;
    if (support == Support::Distributed) o.ground.ground_velocity_W = estimate_ground_velocity(m, track);
    const IdResult whole = inverse_dynamics(m, params, track, o);
    InverseDynamicsSolver solver(m, params, o);
    solver.start(track.poses[0], start_velocity_pose(track.poses), track.rate_hz);
    std::vector<PlateSample> samples;
    samples.reserve(plates.size());
    long allocations = 0;
    int differing = 0;
    for (int k = 0; k + 1 < track.frames(); ++k) {
      IdStepInput in;
      in.next = &track.poses[static_cast<std::size_t>(k + 1)];
      pelvis_velocity(track, k + 1, in.pelvis_velocity_W, in.pelvis_angular_velocity_W);
      if (support == Support::MeasuredForces) {
        plate_samples(o.ground_loads, k, samples);
        in.plates = samples;
      }
      const IdFrame* f = nullptr;
      if (k < 20) {  // the first steps may still grow the solver's memory
        f = &solver.step(in);
      } else {
        test::AllocationCounter counter;
        f = &solver.step(in);
        allocations += counter.count();
      }
      bool same = (f->tau_nm.transpose().array() == whole.tau_nm.row(k).array()).all() &&
                  (f->qdot_rad_s.transpose().array() == whole.qdot_rad_s.row(k).array()).all() &&
                  (f->residual_force_W.transpose().array() == whole.residual_force_W.row(k).array()).all() &&
                  (f->achieved.q.array() == whole.achieved[static_cast<std::size_t>(k + 1)].q.array()).all();
      for (std::size_t g = 0; g < f->feet.size(); ++g)
        same = same && (f->feet[g].force_W.transpose().array() == whole.grf_W[g].row(k).array()).all();
      differing += !same;
    }
    std::printf("%-15s stepped alone: %d of %d steps differ from the whole track; %ld allocations in %d steps\n",
                std::string(support_name(support)).c_str(), differing, whole.steps(), allocations, whole.steps() - 20);
    EXPECT_EQ(differing, 0) << support_name(support);
    // The distributed split solves a least-squares problem whose size changes with the feet, in Eigen
    // temporaries: it allocates (about 100 times a step); the others must not.
    if (support != Support::Distributed) {
      EXPECT_EQ(allocations, 0) << support_name(support);
    }
  }
}

}  // namespace
}  // namespace hdm
