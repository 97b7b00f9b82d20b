// Skeleton motions as virtual markers (model/skeleton_markers.h, io/asf_amc.h): CMU's ASF skeleton
// reads with its bones, lengths and hierarchy; hdm's own BVH of a known motion gives back markers on
// the model's markers; what the readers refuse, they name.
#include "hdm/model/skeleton_markers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hdm/core/error.h"
#include "hdm/model/bvh_motion.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

TEST(AsfAmc, ReadsCmusSkeleton) {
  HDM_SHARED_FILE_OR_SKIP(asf, "cmu-02_01-walk/examples/135.asf");
  const AsfSkeleton s = read_asf(asf);
  EXPECT_EQ(s.bones.size(), 30u);
  const int femur = s.find("lfemur"), tibia = s.find("ltibia");
  ASSERT_GE(femur, 0);
  ASSERT_GE(tibia, 0);
  EXPECT_EQ(s.bones[static_cast<std::size_t>(tibia)].parent, femur);
  EXPECT_NEAR(s.bones[static_cast<std::size_t>(femur)].length_m, 7.12796 / 0.45 * 0.0254, 1e-12);  // 0.402 m
  EXPECT_EQ(s.bones[static_cast<std::size_t>(femur)].dofs, (std::vector<int>{3, 4, 5}));
  // The rest pose stands about as tall as a person: from the feet to the top of the head.
  const AsfPose rest = asf_pose(s, nullptr, 0);
  double lo = 1e9, hi = -1e9;
  for (const Vec3& p : rest.end) {
    lo = std::min(lo, p.y());
    hi = std::max(hi, p.y());
  }
  std::printf("135.asf: %zu bones, rest height %.3f m\n", s.bones.size(), hi - lo);
  EXPECT_GT(hi - lo, 1.5);
  EXPECT_LT(hi - lo, 2.0);
}

// The convention: a bone turned by its DOF turns about its own local axes (C M C^-1), and its children follow.
TEST(AsfAmc, ABoneTurnsItsChildrenAboutItsOwnAxes) {
  const std::string asf =
      ":version 1.10\n:units\n  length 1\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 "
      "0\n"
      ":bonedata\n  begin\n    id 1\n    name a\n    direction 0 -1 0\n    length 10\n    axis 0 0 90 XYZ\n    dof rx\n    limits (-180 "
      "180)\n  end\n"
      "  begin\n    id 2\n    name b\n    direction 0 -1 0\n    length 5\n    axis 0 0 0 XYZ\n  end\n"
      ":hierarchy\n  begin\n    root a\n    a b\n  end\n";
  const AsfSkeleton s = read_asf_text(asf, "t.asf");
  EXPECT_NEAR(s.bones[0].length_m, 0.254, 1e-12);  // 10 inches
  const AmcMotion m = read_amc_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\na 90\n", s, "t.amc");
  const AsfPose p = asf_pose(s, &m, 0);
  // a's local x is the world's y (axis 0 0 90): rx = 90 turns it about the world y, which leaves the
  // bone (along -y) where it is.
  EXPECT_LT((p.end[0] - Vec3(0, -0.254, 0)).norm(), 1e-12);
  const AmcMotion m2 = read_amc_text("1\nroot 0 0 0 0 0 90\na 0\n", s, "t.amc");
  const AsfPose p2 = asf_pose(s, &m2, 0);  // the root's rz = 90 swings the chain from -y to +x
  EXPECT_LT((p2.end[1] - Vec3(0.381, 0, 0)).norm(), 1e-12);
}

TEST(AsfAmc, WhatItCannotReadItNames) {
  const std::string asf =
      ":units\n  length 1\n:root\n  order TX TY TZ RX RY RZ\n:bonedata\n  begin\n    name a\n    direction 0 -1 0\n    length 1\n    dof "
      "rx rz\n"
      "  end\n:hierarchy\n  begin\n    root a\n  end\n";
  const AsfSkeleton s = read_asf_text(asf, "t.asf");
  auto amc_error = [&](const std::string& text) {
    try {
      (void)read_amc_text(text, s, "t.amc");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(amc_error("1\nroot 0 0 0 0 0 0\nb 1 2\n"), HasSubstr("t.amc:3: bone 'b' is not in the skeleton"));
  EXPECT_THAT(amc_error("1\nroot 0 0 0 0 0 0\na 1\n"), HasSubstr("t.amc:3: bone 'a' has 1 values; its ASF DOF are 2"));
  EXPECT_THAT(amc_error("1\nroot 0 0 0 0 0 0\na 1 x\n"), HasSubstr("t.amc:3: a value 'x' is not a finite number"));
  EXPECT_THAT(amc_error("1\nroot 0 0 0 0 0 0\na 1 2\n2\nroot 0 0 0 0 0 0\n"), HasSubstr("frame 2 has no line for bone 'a'"));
  EXPECT_THAT(amc_error("1\nroot 0 0 0 0 0 0\na 1 2\n3\n"), HasSubstr("frame 3 follows frame 1"));
  EXPECT_THAT(amc_error(":FULLY-SPECIFIED\n"), HasSubstr("no frames"));
  auto asf_error = [](const std::string& text) {
    try {
      (void)read_asf_text(text, "t.asf");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(asf_error(":bonedata\n  begin\n    name a\n"), HasSubstr("ends inside a bone"));
  EXPECT_THAT(asf_error(":bonedata\n  begin\n    name a\n    direction 0 1 0\n  end\n"), HasSubstr("no :hierarchy"));
  EXPECT_THAT(asf_error(":bonedata\n  begin\n    name a\n    dof rq\n  end\n"), HasSubstr("t.asf:4: 'rq' is not an ASF DOF"));
  EXPECT_THAT(asf_error(":bones\n"), HasSubstr("unknown section ':bones'"));
  EXPECT_THAT(asf_error(":bonedata\n  begin\n    name a\n    direction 0 1 0\n  end\n:hierarchy\n  begin\n    root b\n  end\n"),
              HasSubstr("t.asf:8: the hierarchy names 'b'"));
}

// hdm's own BVH of a synthetic walk: its skeleton is the model's, so the virtual markers land on the
// model's markers. Exactly, because the axes estimated from the skeleton's rest geometry (up from the
// hips to the head's end, right from hip to hip) are the built-in body's own: its head sits above the
// middle of its hips.
TEST(SkeletonMarkers, HdmsOwnBvhPutsThemOnTheModelsMarkers) {
  WalkOptions w;
  w.strides = 1;
  const SyntheticTrial walk = synthesize_walk(model(), w);
  const BvhMotion bvh = bvh_from_track(model(), walk.truth);
  EXPECT_NEAR(guess_bvh_length_to_m(bvh), 0.01, 1e-15);  // hdm writes centimetres
  const Trial t = virtual_marker_trial(model(), skeleton_motion(bvh, 0.01), UpAxis::kY, "walk.bvh");
  ASSERT_EQ(t.markers.markers(), static_cast<int>(model().markers().size()));
  ASSERT_EQ(t.markers.frames(), walk.truth.frames());
  double worst = 0, sum = 0;
  int n = 0;
  for (int f = 0; f < walk.truth.frames(); ++f) {
    const std::vector<Vec3> truth = marker_positions(model(), forward_kinematics(model(), walk.truth.poses[static_cast<std::size_t>(f)]));
    for (int k = 0; k < t.markers.markers(); ++k) {
      const double e = (t.markers.at(f, k) - truth[static_cast<std::size_t>(k)]).norm();
      worst = std::max(worst, e);
      sum += e * e;
      ++n;
    }
  }
  std::printf("hdm's BVH of a synthetic walk as virtual markers: RMS %.2e m, worst %.2e m from the model's markers\n", std::sqrt(sum / n),
              worst);
  EXPECT_LT(worst, 1e-6);  // the BVH's 10 significant digits
}

TEST(SkeletonMarkers, ASkeletonWithoutLegsIsNamedAsSuch) {
  BvhMotion bvh;
  bvh.joints.push_back({"Hips", -1, Vec3::Zero(), {"Xposition", "Yposition", "Zposition"}, false});
  bvh.joints.push_back({"Spine", 0, Vec3(0, 10, 0), {}, false});
  bvh.joints.push_back({"Spine_end", 1, Vec3(0, 10, 0), {}, true});
  bvh.frame_time_s = 0.01;
  bvh.values = Eigen::MatrixXd::Zero(2, 3);
  try {
    (void)virtual_marker_trial(model(), skeleton_motion(bvh, 0.01), UpAxis::kY, "arm.bvh");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("arm.bvh: no bone of the skeleton carries the body's thigh_r"));
    EXPECT_THAT(e.what(), HasSubstr("its bones are Hips, Spine"));
  }
}

}  // namespace
}  // namespace hdm
