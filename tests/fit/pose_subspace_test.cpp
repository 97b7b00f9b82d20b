// The learned pose prior (fit/pose_subspace.h): its PCA against a known subspace, its file, and pose
// fitting with it: the prior reproduces the poses it was learned from, with all markers or few.
#include "hdm/fit/pose_subspace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hdm/core/error.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/model/default_model.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

std::vector<std::string> dof_names() {
  std::vector<std::string> n;
  for (const Dof& d : model().dofs()) n.push_back(d.name);
  return n;
}

// Poses on a known plane: mean + a u1 + b u2, a tiny noise off it.
PoseTrack plane_track(const Eigen::VectorXd& mean, const Eigen::VectorXd& u1, const Eigen::VectorXd& u2, int n) {
  std::mt19937 rng(3);
  std::normal_distribution<double> big(0.0, 0.3), tiny(0.0, 1e-4);
  PoseTrack t;
  t.rate_hz = 100;
  for (int k = 0; k < n; ++k) {
    Pose p = reference_pose(model());
    p.q = mean + big(rng) * u1 + 0.5 * big(rng) * u2;
    for (Eigen::Index i = 0; i < p.q.size(); ++i) p.q[i] += tiny(rng);
    t.poses.push_back(p);
  }
  return t;
}

TEST(PoseSubspace, FindsTheSubspaceThePosesLieIn) {
  const auto n = static_cast<Eigen::Index>(model().dof_count());
  Eigen::VectorXd mean = Eigen::VectorXd::LinSpaced(n, -0.2, 0.2);
  Eigen::VectorXd u1 = Eigen::VectorXd::Zero(n), u2 = Eigen::VectorXd::Zero(n);
  u1.head(4).setConstant(0.5);
  u2.segment(10, 2) << std::sqrt(0.5), -std::sqrt(0.5);
  const PoseSubspace s = build_pose_subspace({plane_track(mean, u1, u2, 400)}, dof_names(), {0.99, 0});
  ASSERT_EQ(s.dimension(), 2);
  EXPECT_GT(s.explained_fraction(), 0.999);
  // The plane itself (within it, the sample's axes may turn a little).
  EXPECT_NEAR((s.components * (s.components.transpose() * u1)).norm(), 1.0, 1e-6);
  EXPECT_NEAR((s.components * (s.components.transpose() * u2)).norm(), 1.0, 1e-6);
  EXPECT_GT(std::abs(s.components.col(0).dot(u1)), 0.99) << "the larger variance first";
  EXPECT_LT((s.mean_rad - mean).cwiseAbs().maxCoeff(), 0.05);
  // A pose of the plane projects onto itself; one off it onto the plane's nearest point.
  const Eigen::VectorXd on = mean + 0.2 * u1 - 0.1 * u2;
  EXPECT_LT((s.project(on) - on).norm(), 1e-3);
  Eigen::VectorXd off = on;
  off[20] += 0.3;
  EXPECT_LT((s.project(off) - on).norm(), 1e-3);
  // Components asked for exactly.
  EXPECT_EQ(build_pose_subspace({plane_track(mean, u1, u2, 50)}, dof_names(), {0.5, 7}).dimension(), 7);
  EXPECT_THROW((void)build_pose_subspace({}, dof_names()), Error);
  EXPECT_THROW((void)build_pose_subspace({plane_track(mean, u1, u2, 5)}, dof_names(), {1.5, 0}), Error);
}

TEST(PoseSubspace, TheFileReadsBackAndBadFilesAreNamed) {
  const auto n = static_cast<Eigen::Index>(model().dof_count());
  const Eigen::VectorXd mean = Eigen::VectorXd::Constant(n, 0.1);
  Eigen::VectorXd u1 = Eigen::VectorXd::Zero(n), u2 = Eigen::VectorXd::Zero(n);
  u1[0] = 1.0;
  u2[5] = 1.0;
  const PoseSubspace s = build_pose_subspace({plane_track(mean, u1, u2, 100)}, dof_names(), {0.99, 0}, {"walk/ik/angles.mot"});
  const std::string dir = test::temp_dir("prior_file");
  write_pose_subspace(dir + "/p.toml", s);
  const PoseSubspace back = read_pose_subspace(dir + "/p.toml");
  EXPECT_EQ(back.dof_names, s.dof_names);
  EXPECT_EQ(back.sources, s.sources);
  EXPECT_EQ(back.frames, s.frames);
  EXPECT_EQ((back.mean_rad - s.mean_rad).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back.components - s.components).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(back.explained_fraction(), s.explained_fraction(), 1e-12);
  auto error_of = [&](const std::string& text) {
    test::write_file(dir + "/bad.toml", text);
    try {
      (void)read_pose_subspace(dir + "/bad.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("[model]\n").find("no [prior] table"), std::string::npos);
  EXPECT_NE(error_of("[prior]\nformat = \"hdm-pose-prior\"\nversion = 1\ndofs = [\"a\", \"b\"]\nmean_rad = [0.0]\nvariances_rad2 = [1.0]\n"
                     "[[component]]\nvalues = [1.0, 0.0]\n")
                .find("mean_rad"),
            std::string::npos);
  EXPECT_NE(error_of("[prior]\nformat = \"hdm-pose-prior\"\nversion = 1\ndofs = [\"a\", \"b\"]\nmean_rad = [0.0, 0.0]\nvariances_rad2 = [1.0]\n"
                     "[[component]]\nvalues = [2.0, 0.0]\n")
                .find("not a unit vector"),
            std::string::npos);
  // A prior of another model's DOF is refused by the fitter, naming what it lacks.
  PoseSubspace other = s;
  other.dof_names[3] = "tail_wag";
  FitOptions o;
  o.subspace = std::make_shared<const PoseSubspace>(other);
  try {
    PoseFitter f(model(), Params{}, o, {"LFHD"}, 120.0);
    FAIL() << "a prior without the model's DOF was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(model().dofs()[3].name), std::string::npos) << e.what();
  }
}

// Per-DOF RMS of a - b, averaged over the DOF (rad).
double mean_rms_difference(const FitResult& a, const FitResult& b) {
  double sum = 0.0;
  for (int i = 0; i < model().dof_count(); ++i) {
    double ss = 0.0;
    for (int f = 0; f < a.frames(); ++f) {
      const double d = a.track.poses[static_cast<std::size_t>(f)].q[i] - b.track.poses[static_cast<std::size_t>(f)].q[i];
      ss += d * d;
    }
    sum += std::sqrt(ss / a.frames());
  }
  return sum / model().dof_count();
}

TEST(PoseSubspace, APriorReproducesThePosesItWasLearnedFrom) {
  WalkOptions w;
  w.strides = 2;
  const SyntheticTrial walk = synthesize_walk(model(), w, 0.001, 5);
  const Params params;
  const FitResult full = fit_poses(model(), walk.markers, params, FitOptions{});
  const auto prior = std::make_shared<const PoseSubspace>(build_pose_subspace({full.track}, dof_names()));
  FitOptions reduced;
  reduced.markers = {"head", "hands", "feet"};
  const FitResult without = fit_poses(model(), walk.markers, params, reduced);
  reduced.subspace = prior;
  const FitResult with = fit_poses(model(), walk.markers, params, reduced);
  FitOptions all;
  all.subspace = prior;
  const FitResult full_with = fit_poses(model(), walk.markers, params, all);
  const double d_without = mean_rms_difference(full, without), d_with = mean_rms_difference(full, with),
               d_full = mean_rms_difference(full, full_with);
  std::cout << "synthetic walk, head/hands/feet against all markers: " << d_without * 180 / M_PI << " deg without the prior, "
            << d_with * 180 / M_PI << " deg with the prior of the full fit (" << prior->dimension() << " components); all markers with the "
            << "prior: " << d_full * 180 / M_PI << " deg\n";
  EXPECT_LT(d_with, 0.5 * d_without) << "the prior must bring the few-marker fit toward the full one";
  EXPECT_LT(d_with * 180 / M_PI, 3.0);
  EXPECT_LT(d_full * 180 / M_PI, 1.5) << "with every marker, the prior of the same fit changes little";
}

}  // namespace
}  // namespace hdm
