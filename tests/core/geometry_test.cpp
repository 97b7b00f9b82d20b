#include "hdm/core/geometry.h"

#include <gtest/gtest.h>

#include <random>

namespace hdm {
namespace {

TEST(Geometry, RigidFitRecoversARandomTransform) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 R = exp_so3(Vec3(u(rng), u(rng), u(rng)) * 2.0);
    const Vec3 t(u(rng), u(rng), u(rng));
    std::vector<Vec3> a, b;
    for (int i = 0; i < 6; ++i) {
      a.emplace_back(u(rng), u(rng), u(rng));
      b.push_back(R * a.back() + t);
    }
    const RigidTransform T = fit_rigid_transform(a, b);
    EXPECT_LT((T.R - R).norm(), 1e-10);
    EXPECT_LT((T.t - t).norm(), 1e-10);
  }
}

TEST(Geometry, RigidFitNeverMirrors) {
  // Points mirrored across x = 0: the best proper rotation, not the reflection.
  std::vector<Vec3> a{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}, b;
  for (const auto& p : a) b.emplace_back(-p.x(), p.y(), p.z());
  const RigidTransform T = fit_rigid_transform(a, b);
  EXPECT_NEAR(T.R.determinant(), 1.0, 1e-12);
}

TEST(Geometry, DegenerateInputGivesIdentityRotation) {
  const RigidTransform T = fit_rigid_transform({{0, 0, 0}, {1, 0, 0}}, {{1, 1, 1}, {2, 1, 1}});
  EXPECT_EQ(T.R, Mat3::Identity());
  EXPECT_LT((T.t - Vec3(1, 1, 1)).norm(), 1e-12);
}

}  // namespace
}  // namespace hdm
