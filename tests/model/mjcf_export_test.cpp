// The MJCF export checked by MuJoCo itself (Debian's libmujoco 2.2.2), independently of ODE: the file
// loads, the masses and inertias are hdm's, and at 100 random poses MuJoCo's forward kinematics puts
// every body and every marker site where hdm's does, to 1e-6 m.
#include "hdm/model/mjcf_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "hdm/calibrate/calibrate.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/pose_lowpass.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, MjDeleter> load(const BodyModel& model, const std::string& name) {
  const std::string path = test::temp_dir("mjcf_" + name) + "/model.xml";
  write_mjcf(path, model);
  std::array<char, 1000> error{};
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error.data(), static_cast<int>(error.size()));
  EXPECT_NE(m, nullptr) << "MuJoCo refused " << path << ": " << error.data();
  return std::unique_ptr<mjModel, MjDeleter>(m);
}

// Random poses inside the DOF ranges, with a random root pose.
Pose random_pose(const BodyModel& model, std::mt19937& rng) {
  Pose p = reference_pose(model);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < model.dof_count(); ++i) {
    const Dof& d = model.dofs()[static_cast<std::size_t>(i)];
    p.q[i] = d.lo_rad + (d.hi_rad - d.lo_rad) * u(rng);
  }
  p.root_position_W = Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 0.5 + u(rng));
  p.root_orientation_W = Quat(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  return p;
}

// MuJoCo's bodies and sites against hdm's forward kinematics; returns the largest position error (m)
// and orientation error (Frobenius norm of the difference of rotation matrices).
std::pair<double, double> kinematics_error(const BodyModel& model, const mjModel* m, mjData* d, const Pose& pose) {
  const std::vector<double> qpos = mjcf_qpos(model, pose);
  EXPECT_EQ(static_cast<int>(qpos.size()), m->nq);
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos[static_cast<std::size_t>(i)];
  mj_kinematics(m, d);
  const SegmentPoses sp = forward_kinematics(model, pose);
  double worst_p = 0.0, worst_r = 0.0;
  for (std::size_t s = 0; s < model.segments().size(); ++s) {
    const int b = mj_name2id(m, mjOBJ_BODY, model.segments()[s].name.c_str());
    EXPECT_GE(b, 0) << model.segments()[s].name;
    if (b < 0) continue;
    const Vec3 p(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
    Mat3 R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = d->xmat[9 * b + 3 * r + c];  // row-major
    worst_p = std::max(worst_p, (p - sp.p_W[s]).norm());
    worst_r = std::max(worst_r, (R - sp.R_W[s]).norm());
  }
  const std::vector<Vec3> markers = marker_positions(model, sp);
  for (std::size_t k = 0; k < model.markers().size(); ++k) {
    const int site = mj_name2id(m, mjOBJ_SITE, ("marker_" + model.markers()[k].name).c_str());
    EXPECT_GE(site, 0) << model.markers()[k].name;
    if (site < 0) continue;
    const Vec3 p(d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]);
    worst_p = std::max(worst_p, (p - markers[k]).norm());
  }
  return {worst_p, worst_r};
}

void expect_model_agrees(const BodyModel& model, const std::string& name) {
  const auto m = load(model, name);
  ASSERT_NE(m, nullptr);
  const std::unique_ptr<mjData, MjDeleter> d(mj_makeData(m.get()));
  int balls = 0;
  for (const Joint& j : model.joints()) balls += j.type == JointType::kBall;
  EXPECT_EQ(m->nbody, static_cast<int>(model.segments().size()) + 1);  // and the world
  EXPECT_EQ(m->nv, 6 + model.dof_count());
  EXPECT_EQ(m->nq, 7 + balls * 4 + (model.dof_count() - 3 * balls));
  EXPECT_NEAR(mj_getTotalmass(m.get()), model.total_mass_kg(), 1e-9);
  // MuJoCo keeps inertias in their principal frame: compare the eigenvalues and the mass per body.
  for (const Segment& s : model.segments()) {
    const int b = mj_name2id(m.get(), mjOBJ_BODY, s.name.c_str());
    ASSERT_GE(b, 0) << s.name;
    EXPECT_NEAR(m->body_mass[b], s.mass.mass_kg, 1e-12) << s.name;
    Eigen::SelfAdjointEigenSolver<Mat3> eig(s.mass.inertia_kg_m2);
    std::array<double, 3> ours{eig.eigenvalues()[0], eig.eigenvalues()[1], eig.eigenvalues()[2]};
    std::array<double, 3> theirs{m->body_inertia[3 * b], m->body_inertia[3 * b + 1], m->body_inertia[3 * b + 2]};
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(theirs[k], ours[k], 1e-9 * (1 + ours[2])) << s.name;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->body_ipos[3 * b + k], 0.0, 1e-12) << s.name;  // the frame sits at the centre of mass
  }
  std::mt19937 rng(17);
  double worst_p = 0.0, worst_r = 0.0;
  for (int i = 0; i < 100; ++i) {
    const auto [p, r] = kinematics_error(model, m.get(), d.get(), random_pose(model, rng));
    worst_p = std::max(worst_p, p);
    worst_r = std::max(worst_r, r);
  }
  const auto [p0, r0] = kinematics_error(model, m.get(), d.get(), reference_pose(model));
  std::printf(
      "%s: MuJoCo against hdm's forward kinematics over 100 random poses: bodies and %zu marker sites within %.2e m, "
      "orientations within %.2e; reference pose %.2e m\n",
      name.c_str(), model.markers().size(), worst_p, worst_r, p0);
  EXPECT_LT(worst_p, 1e-6);
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_LT(p0, 1e-9);
}

// CMU 02_01 and the subject calibrated from it at 70 kg, made once for the tests that need them.
struct CmuSubject {
  Trial trial;
  ModelSpec spec;
};
const CmuSubject& cmu_subject(const std::string& path) {
  static const CmuSubject subject = [&] {
    CmuSubject c{read_trial(path), {}};
    CalibrationOptions co;
    co.mass_kg = 70.0;
    c.spec = calibrate_subject(default_model_spec(), c.trial.markers, nullptr, Params{}, co).spec;
    return c;
  }();
  return subject;
}

TEST(MjcfExport, MuJoCoPlacesTheDefaultModelAsHdmDoes) {
  expect_model_agrees(BodyModel::compile(default_model_spec()), "default");
}

// A calibrated subject: scaled segments, moved joint centres and marker offsets.
TEST(MjcfExport, MuJoCoPlacesACalibratedSubjectAsHdmDoes) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  expect_model_agrees(BodyModel::compile(cmu_subject(path).spec), "cmu_subject");
}

// hdm's inverse dynamics (no floor: --support residual, the full 6-DOF residual at the pelvis) against
// MuJoCo's mj_inverse on the exported model, fed the poses hdm's model reached with velocities and
// accelerations by the finite differences of hdm's stepper: step k goes from frame k to k + 1, the body
// arrives at frame k with v_k = diff(q_{k-1}, q_k) / dt and leaves with v_{k+1}, so
// a_k = (v_{k+1} - v_k) / dt (mj_differentiatePos on each joint's own manifold). MuJoCo's ball-joint
// force is the torque on the child in its own frame; hdm's DOF torques are that torque in the parent's
// frame along the rate axes (tau_i = T_P . a_i); the free joint's is the world force and the torque in
// the pelvis frame, hdm's residual.
struct GroupAgreement {
  std::string name;
  double rms_difference = 0.0, rms_torque = 0.0;
  int samples = 0;
};

std::vector<GroupAgreement> torque_agreement(const BodyModel& model, const PoseTrack& track) {
  const Params params;
  IdOptions o;
  o.support = Support::Residual;
  const IdResult id = inverse_dynamics(model, params, track, o);
  const auto m = load(model, "torques");
  EXPECT_NE(m, nullptr);
  if (m == nullptr) return {};
  // hdm's torques never include a range-of-motion stop (inverse_dynamics.h: the stops are off with the
  // shipped motors), so neither do MuJoCo's: no limit constraints where a recorded pose leaves a range.
  m->opt.disableflags |= mjDSBL_LIMIT;
  const std::unique_ptr<mjData, MjDeleter> d(mj_makeData(m.get()));
  const double dt = track.dt();
  const int nv = m->nv;
  std::vector<double> q0, q1, q2, v0(static_cast<std::size_t>(nv)), v1(static_cast<std::size_t>(nv));
  // hdm DOF -> (MuJoCo dof address, or the ball joint's first address and the component).
  std::vector<GroupAgreement> groups{{"legs"}, {"trunk and head"}, {"arms"}, {"root force (N)"}, {"root torque (N m)"}};
  auto group_of = [&](const Joint& j) {
    for (const char* leg : {"hip", "knee", "ankle", "tarsal"})
      if (j.name.rfind(leg, 0) == 0) return 0;
    for (const char* trunk : {"sacral", "lumbar", "thoracic", "cervical"})
      if (j.name.rfind(trunk, 0) == 0) return 1;
    return 2;
  };
  const int frames = static_cast<int>(id.achieved.size());
  for (int k = 1; k + 1 < frames && k < id.steps(); ++k) {
    const Pose& pose = id.achieved[static_cast<std::size_t>(k)];
    q0 = mjcf_qpos(model, id.achieved[static_cast<std::size_t>(k - 1)]);
    q1 = mjcf_qpos(model, pose);
    q2 = mjcf_qpos(model, id.achieved[static_cast<std::size_t>(k + 1)]);
    mj_differentiatePos(m.get(), v0.data(), dt, q0.data(), q1.data());
    mj_differentiatePos(m.get(), v1.data(), dt, q1.data(), q2.data());
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = q1[static_cast<std::size_t>(i)];
    for (int i = 0; i < nv; ++i) {
      d->qvel[i] = v0[static_cast<std::size_t>(i)];
      d->qacc[i] = (v1[static_cast<std::size_t>(i)] - v0[static_cast<std::size_t>(i)]) / dt;
    }
    mj_inverse(m.get(), d.get());
    const double* f = d->qfrc_inverse;
    for (const Joint& j : model.joints()) {
      const double* angles = pose.q.data() + j.first_dof;
      GroupAgreement& g = groups[static_cast<std::size_t>(group_of(j))];
      if (j.type == JointType::kBall) {
        const int adr = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, j.name.c_str())];
        const Vec3 T_P = joint_rotation(model, j, angles) * Vec3(f[adr], f[adr + 1], f[adr + 2]);
        const Mat3 a = joint_rate_axes(model, j, angles);
        for (int i = 0; i < 3; ++i) {
          const double theirs = T_P.dot(a.col(i)), ours = id.tau_nm(k, j.first_dof + i);
          g.rms_difference += (ours - theirs) * (ours - theirs);
          g.rms_torque += theirs * theirs;
          ++g.samples;
        }
      } else {
        for (int i = 0; i < j.dof_count; ++i) {
          const Dof& dof = model.dofs()[static_cast<std::size_t>(j.first_dof + i)];
          const double theirs = f[m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, dof.name.c_str())]], ours = id.tau_nm(k, j.first_dof + i);
          g.rms_difference += (ours - theirs) * (ours - theirs);
          g.rms_torque += theirs * theirs;
          ++g.samples;
        }
      }
    }
    const Mat3 R = pose.root_orientation_W.toRotationMatrix();
    const Vec3 F(f[0], f[1], f[2]), M = R * Vec3(f[3], f[4], f[5]);
    for (int i = 0; i < 3; ++i) {
      groups[3].rms_difference += std::pow(id.residual_force_W(k, i) - F[i], 2);
      groups[3].rms_torque += F[i] * F[i];
      groups[4].rms_difference += std::pow(id.residual_torque_W(k, i) - M[i], 2);
      groups[4].rms_torque += M[i] * M[i];
      ++groups[3].samples;
      ++groups[4].samples;
    }
  }
  for (GroupAgreement& g : groups) {
    g.rms_difference = std::sqrt(g.rms_difference / std::max(1, g.samples));
    g.rms_torque = std::sqrt(g.rms_torque / std::max(1, g.samples));
  }
  return groups;
}

// Per group, the RMS difference over the RMS torque (printed, and below `limit` when limit > 0).
std::vector<GroupAgreement> expect_torques_agree(const BodyModel& model, const PoseTrack& track, const std::string& what, double limit) {
  const std::vector<GroupAgreement> groups = torque_agreement(model, track);
  EXPECT_EQ(groups.size(), 5u);
  std::printf("%s (%d frames at %.0f Hz), hdm (--support residual) against MuJoCo's mj_inverse:\n", what.c_str(), track.frames(),
              track.rate_hz);
  for (const GroupAgreement& g : groups) {
    std::printf("  %-18s RMS difference %9.4f of RMS %9.3f = %.3f%% (%d samples)\n", g.name.c_str(), g.rms_difference, g.rms_torque,
                100.0 * g.rms_difference / g.rms_torque, g.samples);
    if (limit > 0) {
      EXPECT_LT(g.rms_difference, limit * g.rms_torque) << what << ": " << g.name;
    }
  }
  return groups;
}

// The same smooth motion at `factor` times the rate: every DOF, the root position and the root's
// rotation vector from the first frame's orientation through a Catmull-Rom spline of the frames.
PoseTrack upsample(const PoseTrack& track, int factor) {
  const int n = track.frames();
  std::vector<Eigen::VectorXd> x(static_cast<std::size_t>(n));
  const Quat q0 = track.poses.front().root_orientation_W;
  for (int k = 0; k < n; ++k) {
    const Pose& p = track.poses[static_cast<std::size_t>(k)];
    Eigen::VectorXd v(p.q.size() + 6);
    v << p.q, p.root_position_W, log_so3((q0.conjugate() * p.root_orientation_W).toRotationMatrix());
    x[static_cast<std::size_t>(k)] = v;
  }
  PoseTrack out = track;
  out.rate_hz = track.rate_hz * factor;
  out.poses.clear();
  for (int k = 0; k + 1 < n; ++k) {
    const auto at = [&](int i) { return x[static_cast<std::size_t>(std::clamp(i, 0, n - 1))]; };
    const Eigen::VectorXd p0 = at(k - 1), p1 = at(k), p2 = at(k + 1), p3 = at(k + 2);
    for (int s = 0; s < factor; ++s) {
      const double t = static_cast<double>(s) / factor, t2 = t * t, t3 = t2 * t;
      const Eigen::VectorXd v =
          0.5 * (2.0 * p1 + (p2 - p0) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3);
      Pose p = track.poses[static_cast<std::size_t>(k)];
      const Eigen::Index d = p.q.size();
      p.q = v.head(d);
      p.root_position_W = v.segment<3>(d);
      p.root_orientation_W = q0 * Quat(exp_so3(v.tail<3>()));
      out.poses.push_back(p);
    }
  }
  out.poses.push_back(track.poses.back());
  return out;
}

TEST(MjcfExport, MuJoCoInverseDynamicsGivesHdmsTorquesOnTheRangeOfMotionTrial) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const SyntheticTrial rom = synthesize_rom(model, RomOptions{});
  expect_torques_agree(model, rom.truth, "synthetic range of motion", 0.01);
}

// CMU 02_01, calibrated, fitted and low-passed as hdm id does. At the recording's 120 Hz hdm's step (a
// semi-implicit Euler step of the bodies, maximal coordinates) and MuJoCo's continuous-time inverse
// dynamics differ by a first-order discretisation term: on this walk the legs' torques, small with no
// floor (the legs swing from the held pelvis), differ by 2.6% of their RMS and the root torque by 2.7%.
// The difference halves each time the rate doubles (the same motion resampled), which is what a
// discretisation term does and a modelling error (a wrong mass, axis, lever or projection) does not;
// at 4 x 120 Hz every group is within the 1%.
TEST(MjcfExport, MuJoCoInverseDynamicsGivesHdmsTorquesOnTheCmuWalk) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const CmuSubject& cmu = cmu_subject(path);
  const BodyModel model = BodyModel::compile(cmu.spec);
  const FitResult fit = fit_poses(model, cmu.trial.markers, Params{}, FitOptions{});
  const PoseTrack filtered = lowpass_poses(fit.track, 6.0);
  const std::vector<GroupAgreement> at_1 = expect_torques_agree(model, filtered, "CMU 02_01 walk at its 120 Hz", 0.0);
  const std::vector<GroupAgreement> at_2 = expect_torques_agree(model, upsample(filtered, 2), "the same at 240 Hz", 0.0);
  const std::vector<GroupAgreement> at_4 = expect_torques_agree(model, upsample(filtered, 4), "the same at 480 Hz", 0.01);
  ASSERT_EQ(at_1.size(), at_4.size());
  for (std::size_t g = 0; g < at_1.size(); ++g) {
    // First order: each doubling of the rate takes at least a third off the difference.
    EXPECT_LT(at_2[g].rms_difference, 0.67 * at_1[g].rms_difference) << at_1[g].name;
    EXPECT_LT(at_4[g].rms_difference, 0.67 * at_2[g].rms_difference) << at_1[g].name;
  }
}

TEST(MjcfExport, TheFileSaysWhatItIs) {
  const std::string xml = mjcf_from_model(BodyModel::compile(default_model_spec()), Vec3(0, 0, -9.5));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<compiler angle="radian" inertiafromgeom="false" autolimits="true"/>)"));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<option gravity="0 0 -9.5"/>)"));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<freejoint name="root"/>)"));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<joint name="knee_flexion_r" type="hinge")"));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<joint name="hip_r" type="ball")"));
  EXPECT_THAT(xml, ::testing::HasSubstr(R"(<site name="marker_LKNE")"));
}

}  // namespace
}  // namespace hdm
