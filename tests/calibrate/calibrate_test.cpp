#include "hdm/calibrate/calibrate.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "hdm/calibrate/segment_scaling.h"
#include "hdm/dynamics/floor_alignment.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

// An analytic Jacobian of a model point (columns: root position, root rotation, the DOF, the size
// factors) against finite differences, at a random pose with random size factors, for each of `count`
// points.
using PointAt = std::function<Vec3(const BodyModel&, const SegmentScaling&, const Pose&, const Eigen::VectorXd&, int)>;
using PointJacobian = std::function<void(const BodyModel&, const SegmentScaling&, const JointAnchors&, const SegmentPoses&, const Pose&,
                                         int, Eigen::MatrixXd&)>;
void expect_jacobian_matches_finite_differences(unsigned seed, int count, const PointAt& point_at, const PointJacobian& jacobian,
                                                const std::function<std::string(int)>& name) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  const SegmentScaling scaling(m, true);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  Pose pose = reference_pose(m);
  for (int i = 0; i < m.dof_count(); ++i) pose.q[i] = u(rng);
  pose.root_orientation_W = Quat(exp_so3(Vec3(u(rng), u(rng), u(rng))));
  Eigen::VectorXd s = Eigen::VectorXd::Constant(scaling.size(), 1.0);
  for (int k = 0; k < scaling.size(); ++k) s[k] += 0.5 * u(rng);
  const JointAnchors anchors = scaling.anchors(s);
  SegmentPoses sp;
  forward_kinematics(m, anchors, pose, sp);
  const int nq = 6 + m.dof_count();
  for (int i = 0; i < count; ++i) {
    Eigen::MatrixXd J;
    jacobian(m, scaling, anchors, sp, pose, i, J);
    const double h = 1e-7;
    for (int c = 0; c < nq + scaling.size(); ++c) {
      Pose p = pose;
      Eigen::VectorXd sf = s;
      if (c < 3)
        p.root_position_W[c] += h;
      else if (c < 6)
        p.root_orientation_W = Quat(exp_so3(Vec3::Unit(c - 3) * h) * pose.root_orientation_W.toRotationMatrix());
      else if (c < nq)
        p.q[c - 6] += h;
      else
        sf[c - nq] += h;
      const Vec3 fd = (point_at(m, scaling, p, sf, i) - point_at(m, scaling, pose, s, i)) / h;
      ASSERT_LT((fd - J.col(c)).norm(), 1e-5) << name(i) << " column " << c;
    }
  }
}

TEST(Calibrate, AnalyticMarkerJacobianMatchesFiniteDifferences) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  expect_jacobian_matches_finite_differences(
      9, static_cast<int>(m.markers().size()),
      [](const BodyModel& b, const SegmentScaling& scaling, const Pose& p, const Eigen::VectorXd& sf, int mk) {
        SegmentPoses q;
        forward_kinematics(b, scaling.anchors(sf), p, q);
        const Marker& marker = b.markers()[static_cast<std::size_t>(mk)];
        return Vec3(q.p_W[static_cast<std::size_t>(marker.segment)] + q.R_W[static_cast<std::size_t>(marker.segment)] * marker.offset_S);
      },
      [](const BodyModel& b, const SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp, const Pose& p, int mk,
         Eigen::MatrixXd& J) { marker_jacobian(b, scaling, anchors, sp, p, mk, b.markers()[static_cast<std::size_t>(mk)].offset_S, J); },
      [&](int mk) { return "marker " + m.markers()[static_cast<std::size_t>(mk)].name; });
}

// A synthetic subject: one seeded factor in [factor_lo, factor_hi] per segment (all its axes), and
// every marker scaled with its segment and moved by up to offset_m in a random direction.
BodyModel random_subject(const BodyModel& base, const SegmentScaling& scaling, std::mt19937& rng, double factor_lo, double factor_hi,
                         double offset_m) {
  std::uniform_real_distribution<double> factor(factor_lo, factor_hi), unit(-1.0, 1.0);
  std::map<std::string, double> by_segment;
  Eigen::VectorXd s(scaling.size());
  for (int k = 0; k < scaling.size(); ++k) {
    const std::string& name = scaling.parameters()[static_cast<std::size_t>(k)].name;
    const std::string segment = name.substr(0, name.find('.'));
    if (!by_segment.contains(segment)) by_segment[segment] = factor(rng);
    s[k] = by_segment[segment];
  }
  std::vector<Vec3> offsets;
  for (const Marker& mk : base.markers()) {
    Vec3 d;
    do d = Vec3(unit(rng), unit(rng), unit(rng));
    while (d.norm() > 1.0);
    offsets.push_back(mk.offset_S.cwiseProduct(scaling.segment_factors(mk.segment, s)) + offset_m * d);
  }
  return BodyModel::compile(scaling.apply(s, offsets));
}

// The issue's acceptance test: a synthetic subject with seeded segment factors in [0.85, 1.15] and
// every marker moved by up to 3 cm, recorded in a range-of-motion trial and a static trial, calibrated
// from the default model.
TEST(Calibrate, RecoversASyntheticSubject) {
  const BodyModel base = BodyModel::compile(default_model_spec());
  const SegmentScaling scaling(base, true);
  std::mt19937 rng(2026);
  const BodyModel truth = random_subject(base, scaling, rng, 0.85, 1.15, 0.03);
  RomOptions rom;
  rom.rate_hz = 60.0;
  const SyntheticTrial motion = synthesize_rom(truth, rom);
  std::vector<Pose> still(30, motion.truth.poses.front());  // the plan starts standing in the neutral pose
  const MarkerData static_trial = markers_from_poses(truth, test::track_of(still, 60.0));

  CalibrationOptions o;
  o.frames = 120;
  const CalibrationResult r = calibrate_subject(default_model_spec(), motion.markers, &static_trial, Params{}, o);
  const BodyModel got = BodyModel::compile(r.spec);
  std::printf("synthetic subject: marker RMS %.2f mm -> %.2f mm in %d rounds, %.1f s\n", r.marker_rms_m_start * 1e3, r.marker_rms_m * 1e3,
              r.iterations, r.seconds);
  EXPECT_LE(r.marker_rms_m, 0.003);
  const auto want = segment_lengths_m(truth);
  double worst_length = 0.0;
  for (const auto& [name, length] : segment_lengths_m(got)) {
    EXPECT_NEAR(length, want.at(name), 0.01) << name;
    worst_length = std::max(worst_length, std::abs(length - want.at(name)));
  }
  // Marker offsets compared where they are defined: relative to the segment's proximal joint centre
  // (the frame origin of an end segment such as the head is a convention of the size factors).
  auto relative = [](const BodyModel& m, std::size_t i) {
    const Marker& mk = m.markers()[i];
    const int pj = m.segments()[static_cast<std::size_t>(mk.segment)].parent_joint;
    return pj < 0 ? mk.offset_S : Vec3(mk.offset_S - m.joints()[static_cast<std::size_t>(pj)].anchor_child_S);
  };
  double worst_offset = 0.0;
  for (std::size_t i = 0; i < got.markers().size(); ++i) {
    const double e = (relative(got, i) - relative(truth, i)).norm();
    EXPECT_LT(e, 0.01) << got.markers()[i].name;
    worst_offset = std::max(worst_offset, e);
  }
  std::printf("worst segment length error %.1f mm, worst marker offset error %.1f mm\n", worst_length * 1e3, worst_offset * 1e3);
}

TEST(Calibrate, CmuWalkFitsWithinTenMillimetres) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  const CalibrationResult r = calibrate_subject(default_model_spec(), trial.markers, nullptr, Params{}, CalibrationOptions{});
  std::printf("CMU 02_01: marker RMS %.2f mm with the default model, %.2f mm calibrated (%d rounds, %.1f s)\n", r.marker_rms_m_start * 1e3,
              r.marker_rms_m * 1e3, r.iterations, r.seconds);
  EXPECT_LE(r.marker_rms_m, 0.010);
  EXPECT_LT(r.marker_rms_m, 0.5 * r.marker_rms_m_start);
  EXPECT_EQ(r.final_fit.frames(), 343);
  // The feet's frames: the CMU trial has no static trial, and the foot markers alone let a foot's frame
  // turn against them; a standing foot's sole must lie flat (measured here by the inverse-dynamics
  // preprocessing's own sole-tilt measure on the calibrated fit, not by the calibration's residual).
  const BodyModel model = BodyModel::compile(r.spec);
  PoseTrack poses = r.final_fit.track;
  for (const FootFlattening& f : flatten_feet(model, poses)) {
    std::printf("  %s: sole tilt in stance %+.1f deg along, %+.1f deg across (%d stance frames)\n", f.foot.c_str(),
                f.tilt_before_rad * 180 / M_PI, f.roll_before_rad * 180 / M_PI, f.stance_frames);
    EXPECT_LT(std::abs(f.tilt_before_rad), 5.0 * M_PI / 180.0) << f.foot;
  }
}

// The size updates run the two halves of their frames on two threads, summed in a fixed order: one
// thread and two give the same calibration bit for bit.
TEST(Calibrate, OneThreadAndTwoGiveTheSameSubject) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial trial = read_trial(path);
  CalibrationOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const CalibrationResult a = calibrate_subject(default_model_spec(), trial.markers, nullptr, Params{}, one);
  const CalibrationResult b = calibrate_subject(default_model_spec(), trial.markers, nullptr, Params{}, two);
  std::printf("CMU 02_01 calibrated on one core in %.2f s, on two in %.2f s; marker RMS %.4f / %.4f mm\n", a.seconds, b.seconds,
              a.marker_rms_m * 1e3, b.marker_rms_m * 1e3);
  EXPECT_EQ(a.marker_rms_m, b.marker_rms_m);
  EXPECT_EQ(a.marker_rms_m_start, b.marker_rms_m_start);
  EXPECT_EQ(a.rms_by_round_m, b.rms_by_round_m);
  ASSERT_EQ(a.scale_factors.size(), b.scale_factors.size());
  for (const auto& [name, factor] : a.scale_factors) EXPECT_EQ(factor, b.scale_factors.at(name)) << name;
}

TEST(Calibrate, OpenSimSubject01WithItsOwnMarkerNames) {
  HDM_SHARED_FILE_OR_SKIP(walk, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/subject01_walk1.trc");
  HDM_SHARED_FILE_OR_SKIP(still, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/subject01_static.trc");
  const Trial motion = read_trial(walk), standing = read_trial(still);
  ModelSpec spec = default_model_spec();
  spec.markers = load_markerset("opensim-gait2354").markers;
  CalibrationOptions o;
  o.mass_kg = 72.6;
  o.fit.contacts = false;  // treadmill walking
  const CalibrationResult r = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, o);
  std::printf("OpenSim subject01: marker RMS %.2f mm -> %.2f mm (%.1f s); thigh %.3f m, shank %.3f m, pelvis %.3f m\n",
              r.marker_rms_m_start * 1e3, r.marker_rms_m * 1e3, r.seconds, r.segment_lengths_m.at("thigh_r"),
              r.segment_lengths_m.at("shank_r"), r.segment_lengths_m.at("pelvis"));
  EXPECT_LE(r.marker_rms_m, 0.015);
  EXPECT_NEAR(r.mass_kg, 72.6, 1e-9);
}

TEST(Calibrate, PlugInGaitStaticAndMotion) {
  HDM_SHARED_FILE_OR_SKIP(motion_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  HDM_SHARED_FILE_OR_SKIP(static_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const Trial motion = read_trial(motion_path), standing = read_trial(static_path);
  ModelSpec spec = default_model_spec();
  spec.markers = load_markerset("plug-in-gait").markers;
  CalibrationOptions o;
  o.mass_kg = 47.5;
  const CalibrationResult r = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, o);
  std::printf("BTK Plug-in Gait: marker RMS %.2f mm -> %.2f mm (%.1f s)\n", r.marker_rms_m_start * 1e3, r.marker_rms_m * 1e3, r.seconds);
  EXPECT_LT(r.marker_rms_m, 0.02);
  EXPECT_LT(r.marker_rms_m, 0.5 * r.marker_rms_m_start);
}

// Calibrating a trial made with the very model it starts from gives that model back (or one at least
// as good), never a worse one.
TEST(Calibrate, NeverReturnsAModelWorseThanItsStart) {
  const BodyModel start = BodyModel::compile(default_model_spec());
  WalkOptions w;
  w.strides = 1;
  const MarkerData walk = synthesize_walk(start, w).markers;
  CalibrationOptions co;
  co.mass_kg = 75.0;
  const Params params;
  const CalibrationResult r = calibrate_subject(default_model_spec(), walk, nullptr, params, co);
  ModelSpec start_with_mass = default_model_spec();
  start_with_mass.subject.mass_kg = 75.0;
  const double start_rms = fit_poses(BodyModel::compile(start_with_mass), walk, params, co.fit).marker_rms_m;
  std::printf("calibrating a walk of the start model itself: start %.3f mm, calibrated %.3f mm\n", start_rms * 1e3, r.marker_rms_m * 1e3);
  EXPECT_LE(r.marker_rms_m, start_rms * 1.0001);
}

TEST(Calibrate, JointCentreJacobianMatchesFiniteDifferences) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  expect_jacobian_matches_finite_differences(
      11, static_cast<int>(m.joints().size()),
      [](const BodyModel& b, const SegmentScaling& scaling, const Pose& p, const Eigen::VectorXd& sf, int j) {
        SegmentPoses q;
        const JointAnchors a = scaling.anchors(sf);
        forward_kinematics(b, a, p, q);
        const auto parent = static_cast<std::size_t>(b.joints()[static_cast<std::size_t>(j)].parent);
        return Vec3(q.p_W[parent] + q.R_W[parent] * a.parent_S[static_cast<std::size_t>(j)]);
      },
      [](const BodyModel& b, const SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp, const Pose& p, int j,
         Eigen::MatrixXd& J) { joint_centre_jacobian(b, scaling, anchors, sp, p, j, J); },
      [&](int j) { return "joint " + m.joints()[static_cast<std::size_t>(j)].name; });
}

double mean_abs_difference_deg(const FitResult& a, const FitResult& b, int dof) {
  const int n = std::min(a.frames(), b.frames());
  double sum = 0.0;
  for (int f = 0; f < n; ++f)
    sum += std::abs(a.track.poses[static_cast<std::size_t>(f)].q[dof] - b.track.poses[static_cast<std::size_t>(f)].q[dof]);
  return n > 0 ? sum / n * 180.0 / M_PI : 0.0;
}

const JointCentreFit& centre_of(const CalibrationResult& r, const std::string& joint) {
  for (const JointCentreFit& c : r.joint_centres)
    if (c.joint == joint) return c;
  throw std::runtime_error("no joint centre rule for " + joint);
}

void print_lengths(const char* what, const CalibrationResult& r) {
  std::printf("  %-28s marker RMS %.2f mm (static %.2f mm); thigh %.3f, shank %.3f, pelvis %.3f, upper arm %.3f, forearm %.3f m\n", what,
              r.marker_rms_m * 1e3, r.static_marker_rms_m * 1e3, r.segment_lengths_m.at("thigh_r"), r.segment_lengths_m.at("shank_r"),
              r.segment_lengths_m.at("pelvis"), r.segment_lengths_m.at("upper_arm_r"), r.segment_lengths_m.at("forearm_r"));
  for (const JointCentreFit& c : r.joint_centres)
    std::printf("    %-8s %-40s %5.1f mm RMS, %5.1f mm at most (%d frames)\n", c.joint.c_str(), c.rule.c_str(), c.rms_m * 1e3,
                c.max_m * 1e3, c.frames);
}

// Issue 15 item 4 on OpenSim's subject01: the static trial's knee and ankle Lat/Med markers locate
// those centres, the calibrated model's centres (static trial fitted with it) land on them, and the
// walk's ankle angles with and without the static trial stay close.
TEST(CalibrateStatic, OpenSimSubject01JointCentresFromTheStaticTrial) {
  const std::string dir = "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/";
  HDM_SHARED_FILE_OR_SKIP(walk, dir + "subject01_walk1.trc");
  HDM_SHARED_FILE_OR_SKIP(still, dir + "subject01_static.trc");
  const Trial motion = read_trial(walk), standing = read_trial(still);
  ModelSpec spec = default_model_spec();
  apply_markerset(spec, load_markerset("opensim-gait2354"));
  CalibrationOptions o;
  o.mass_kg = 72.6;
  o.fit.contacts = false;  // treadmill walking
  const CalibrationResult with = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, o);
  CalibrationOptions no_rules = o;
  no_rules.joint_centres = false;
  const CalibrationResult plain = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, no_rules);
  const CalibrationResult walk_only = calibrate_subject(spec, motion.markers, nullptr, Params{}, o);
  std::printf("OpenSim subject01:\n");
  print_lengths("static trial, its rules", with);
  print_lengths("static trial, no rules", plain);
  print_lengths("walk only", walk_only);
  const BodyModel model = BodyModel::compile(with.spec);
  for (const char* dof : {"ankle_dorsiflexion_r", "ankle_dorsiflexion_l", "knee_flexion_r", "hip_flexion_r"}) {
    const int d = *model.find_dof(dof);
    std::printf("  %s: mean |difference| over the walk, static vs walk only %.2f deg, rules vs none %.2f deg\n", dof,
                mean_abs_difference_deg(with.final_fit, walk_only.final_fit, d),
                mean_abs_difference_deg(with.final_fit, plain.final_fit, d));
  }
  // Measured: knees 10.0 and 16.4 mm (16.2 without the rules: the walk's own knee axis holds the right
  // one), ankles 10.0 and 5.5 mm (47 and 23 mm without), over all 300 static frames. The walk's ankle
  // angles with and without the static trial differ by 7.3 deg (right) and 4.4 deg (left) on average,
  // the rules' part of it 1.6 and 0.9 deg: the static trial's neutral pose turns the feet's frames.
  for (const char* joint : {"knee_r", "knee_l", "ankle_r", "ankle_l"}) {
    EXPECT_EQ(centre_of(with, joint).frames, standing.markers.frames()) << joint;
    EXPECT_LT(centre_of(with, joint).rms_m, std::string(joint).starts_with("knee") ? 0.02 : 0.012) << joint;
    EXPECT_LT(centre_of(with, joint).rms_m, centre_of(plain, joint).rms_m + 0.001) << joint;
  }
  EXPECT_LT(centre_of(with, "ankle_l").rms_m, 0.5 * centre_of(plain, "ankle_l").rms_m);
  EXPECT_LT(centre_of(with, "ankle_r").rms_m, 0.5 * centre_of(plain, "ankle_r").rms_m);
  // The static-only markers are placed from the static trial, not left at their templates.
  EXPECT_TRUE(with.unplaced_markers.empty());
  EXPECT_LE(with.marker_rms_m, 0.015);
}

// The BTK Plug-in Gait pair: no medial markers, but the static trial carries Plug-in Gait's own knee
// and ankle centres (LFEO, LTIO) as virtual markers; the hips by Harrington from the ASIS and PSIS.
TEST(CalibrateStatic, PlugInGaitJointCentresFromTheStaticTrial) {
  HDM_SHARED_FILE_OR_SKIP(motion_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  HDM_SHARED_FILE_OR_SKIP(static_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const Trial motion = read_trial(motion_path), standing = read_trial(static_path);
  ModelSpec spec = default_model_spec();
  apply_markerset(spec, load_markerset("plug-in-gait"));
  CalibrationOptions o;
  o.mass_kg = 47.5;
  const CalibrationResult with = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, o);
  CalibrationOptions no_rules = o;
  no_rules.joint_centres = false;
  const CalibrationResult plain = calibrate_subject(spec, motion.markers, &standing.markers, Params{}, no_rules);
  const CalibrationResult walk_only = calibrate_subject(spec, motion.markers, nullptr, Params{}, o);
  std::printf("BTK Plug-in Gait:\n");
  print_lengths("static trial, its rules", with);
  print_lengths("static trial, no rules", plain);
  print_lengths("walk only", walk_only);
  const BodyModel model = BodyModel::compile(with.spec);
  for (const char* dof : {"ankle_dorsiflexion_r", "ankle_dorsiflexion_l"}) {
    const int d = *model.find_dof(dof);
    std::printf("  %s: mean |difference| over the walk, static vs walk only %.2f deg, rules vs none %.2f deg\n", dof,
                mean_abs_difference_deg(with.final_fit, walk_only.final_fit, d),
                mean_abs_difference_deg(with.final_fit, plain.final_fit, d));
  }
  // The hips against Plug-in Gait's own centre (LFEP/RFEP), which the calibration did not use.
  const FitResult sf = fit_poses(model, standing.markers, Params{}, o.fit);
  for (const char* side : {"l", "r"}) {
    const Joint& hip = model.joints()[static_cast<std::size_t>(*model.find_joint(std::string("hip_") + side))];
    const int col = *standing.markers.find(std::string(side[0] == 'l' ? "L" : "R") + "FEP");
    double s2 = 0.0;
    SegmentPoses sp;
    for (int f = 0; f < sf.frames(); ++f) {
      forward_kinematics(model, sf.track.poses[static_cast<std::size_t>(f)], sp);
      const auto p = static_cast<std::size_t>(hip.parent);
      s2 += (sp.p_W[p] + sp.R_W[p] * hip.anchor_parent_S - standing.markers.at(sf.track.first_frame + f, col)).squaredNorm();
    }
    std::printf("  hip_%s: %.1f mm RMS from Plug-in Gait's hip centre\n", side, std::sqrt(s2 / sf.frames()) * 1e3);
  }
  // Measured: knees 5.6 and 11.7 mm from Plug-in Gait's (32 and 41 mm without the rules), ankles 11.2
  // and 1.4 mm (17 and 13 mm), hips 23 and 28 mm from Harrington's (43 and 52 mm) and 27 and 29 mm from
  // Plug-in Gait's own. Ankle angles with and without the static trial: 6.5 deg (right), 3.2 deg (left).
  for (const char* joint : {"knee_r", "knee_l", "ankle_r", "ankle_l", "hip_r", "hip_l"}) {
    EXPECT_EQ(centre_of(with, joint).frames, standing.markers.frames()) << joint;
    EXPECT_LT(centre_of(with, joint).rms_m, std::string(joint).starts_with("hip") ? 0.035 : 0.015) << joint;
    EXPECT_LT(centre_of(with, joint).rms_m, centre_of(plain, joint).rms_m) << joint;
  }
  EXPECT_LT(with.marker_rms_m, 0.02);
}

// A static trial in a T-pose: its arm pose is fitted, not pulled to neutral, so it neither bends the
// trunk and collars to meet the pull nor pushes a factor to its bound. A synthetic subject with known
// sizes, its range-of-motion trial, and a static trial first standing neutral and then in a T-pose.
TEST(CalibrateSlow, StaticTrialInATPose) {
  const BodyModel base = BodyModel::compile(default_model_spec());
  const SegmentScaling scaling(base, true);
  std::mt19937 rng(415);
  const BodyModel truth = random_subject(base, scaling, rng, 0.9, 1.1, 0.02);
  RomOptions rom;
  rom.rate_hz = 60.0;
  const SyntheticTrial motion = synthesize_rom(truth, rom);
  const Pose neutral = motion.truth.poses.front();
  Pose t_pose = neutral;
  for (const char* dof : {"shoulder_abduction_r", "shoulder_abduction_l"}) t_pose.q[*truth.find_dof(dof)] = M_PI / 2;
  const MarkerData still_neutral = markers_from_poses(truth, test::track_of(std::vector<Pose>(30, neutral), 60.0));
  const MarkerData still_t = markers_from_poses(truth, test::track_of(std::vector<Pose>(30, t_pose), 60.0));

  CalibrationOptions o;
  o.frames = 120;
  const CalibrationResult a = calibrate_subject(default_model_spec(), motion.markers, &still_neutral, Params{}, o);
  const CalibrationResult b = calibrate_subject(default_model_spec(), motion.markers, &still_t, Params{}, o);
  CalibrationOptions held = o;
  held.static_free_angle_rad = 10.0;  // the T-pose pulled to neutral, as before
  const CalibrationResult c = calibrate_subject(default_model_spec(), motion.markers, &still_t, Params{}, held);
  const auto want = segment_lengths_m(truth);
  const auto got_a = segment_lengths_m(BodyModel::compile(a.spec));
  const auto got_b = segment_lengths_m(BodyModel::compile(b.spec));
  const auto got_c = segment_lengths_m(BodyModel::compile(c.spec));
  std::printf("T-pose static trial: marker RMS neutral %.2f mm, T-pose %.2f mm, T-pose pulled to neutral %.2f mm; released: %s\n",
              a.marker_rms_m * 1e3, b.marker_rms_m * 1e3, c.marker_rms_m * 1e3,
              b.released_joints.empty() ? "none" : fmt::format("{}", fmt::join(b.released_joints, ", ")).c_str());
  double worst_a = 0.0, worst_b = 0.0;
  for (const char* seg : {"lower_torso", "upper_torso", "neck", "collar_r", "upper_arm_r", "forearm_r", "pelvis", "thigh_r", "shank_r"}) {
    const double ea = got_a.at(seg) - want.at(seg), eb = got_b.at(seg) - want.at(seg), ec = got_c.at(seg) - want.at(seg);
    std::printf("  %-12s truth %.3f m: error neutral %+5.1f mm, T-pose %+5.1f mm, T-pose pulled to neutral %+5.1f mm\n", seg, want.at(seg),
                ea * 1e3, eb * 1e3, ec * 1e3);
    worst_a = std::max(worst_a, std::abs(ea));
    worst_b = std::max(worst_b, std::abs(eb));
    EXPECT_LT(std::abs(eb), 0.01) << seg;
  }
  EXPECT_LT(worst_b, worst_a + 0.003);
  for (const char* joint : {"shoulder_r", "shoulder_l"})
    EXPECT_NE(std::find(b.released_joints.begin(), b.released_joints.end(), joint), b.released_joints.end()) << joint;
  for (const char* joint : {"sacral", "lumbar", "hip_r", "knee_r"})
    EXPECT_EQ(std::find(b.released_joints.begin(), b.released_joints.end(), joint), b.released_joints.end()) << joint;
  EXPECT_TRUE(a.released_joints.empty());
  EXPECT_TRUE(b.bound_pulls.empty());
  for (const Diagnostic& d : b.diagnostics.items()) EXPECT_NE(d.code, "scale_at_bound") << d.message;
}

// A factor the data push past its proportion bound: the warning names the markers that pulled. A
// synthetic subject whose thighs are 40% longer than the default model's, everything else as it is.
TEST(Calibrate, BoundWarningNamesTheMarkersThatPulled) {
  const BodyModel base = BodyModel::compile(default_model_spec());
  const SegmentScaling scaling(base, true);
  Eigen::VectorXd s = Eigen::VectorXd::Ones(scaling.size());
  for (int k = 0; k < scaling.size(); ++k)
    if (scaling.parameters()[static_cast<std::size_t>(k)].name == "thigh.z") s[k] = 1.4;
  std::vector<Vec3> offsets;
  for (const Marker& mk : base.markers()) offsets.push_back(mk.offset_S.cwiseProduct(scaling.segment_factors(mk.segment, s)));
  const BodyModel truth = BodyModel::compile(scaling.apply(s, offsets));
  WalkOptions w;
  w.strides = 1;
  w.rate_hz = 60.0;
  const MarkerData walk = synthesize_walk(truth, w).markers;
  CalibrationOptions o;
  o.height_m = base.reference_height_m();  // the overall size of the start, so the thighs alone must grow
  const CalibrationResult r = calibrate_subject(default_model_spec(), walk, nullptr, Params{}, o);
  std::string message;
  for (const Diagnostic& d : r.diagnostics.items())
    if (d.code == "scale_at_bound" && d.subject == "thigh.z") message = d.message;
  std::printf("%s\n", message.c_str());
  ASSERT_FALSE(message.empty());
  EXPECT_THAT(message, ::testing::HasSubstr("pulled up by"));
  ASSERT_TRUE(r.bound_pulls.contains("thigh.z"));
  // The strongest pull comes from a leg marker below the hip (thigh, knee, shank, ankle, heel).
  const std::string top = r.bound_pulls.at("thigh.z").front().first;
  const MarkerSpec* mk = nullptr;
  for (const MarkerSpec& m : r.spec.markers)
    if (m.name == top) mk = &m;
  ASSERT_NE(mk, nullptr) << top;
  EXPECT_TRUE(mk->segment.starts_with("thigh") || mk->segment.starts_with("shank") || mk->segment.starts_with("heel") ||
              mk->segment.starts_with("toes"))
      << top << " on " << mk->segment;
}

}  // namespace
}  // namespace hdm
