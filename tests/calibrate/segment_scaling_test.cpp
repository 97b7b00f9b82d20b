#include "hdm/calibrate/segment_scaling.h"

#include <gtest/gtest.h>

#include "hdm/model/default_model.h"

namespace hdm {
namespace {

TEST(SegmentScaling, OnlyAxesWithJointCentresAreScaledAndSidesShareThem) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  const SegmentScaling s(m, true);
  std::set<std::string> names;
  for (const auto& p : s.parameters()) names.insert(p.name);
  EXPECT_TRUE(names.contains("thigh.z"));
  EXPECT_FALSE(names.contains("thigh.x"));  // the thigh's joint centres lie on its axis
  EXPECT_TRUE(names.contains("pelvis.x"));  // hip width
  for (const auto& p : s.parameters()) {
    if (p.name == "thigh.z") {
      EXPECT_EQ(p.segments.size(), 2u);  // left and right together
    }
  }
  const SegmentScaling apart(m, false);
  EXPECT_GT(apart.size(), s.size());
}

TEST(SegmentScaling, UnitFactorsLeaveTheModelAloneAndFactorsScaleJointCentres) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  const SegmentScaling s(m, true);
  std::vector<Vec3> offsets;
  for (const auto& mk : m.markers()) offsets.push_back(mk.offset_S);
  const BodyModel same = BodyModel::compile(s.apply(Eigen::VectorXd::Ones(s.size()), offsets));
  EXPECT_NEAR(same.total_mass_kg(), m.total_mass_kg(), 1e-9);
  EXPECT_EQ(segment_lengths_m(same), segment_lengths_m(m));
  Eigen::VectorXd f = Eigen::VectorXd::Ones(s.size());
  for (int k = 0; k < s.size(); ++k)
    if (s.parameters()[static_cast<std::size_t>(k)].name == "thigh.z") f[k] = 1.1;
  const BodyModel longer = BodyModel::compile(s.apply(f, offsets));
  EXPECT_NEAR(segment_lengths_m(longer).at("thigh_r"), 1.1 * segment_lengths_m(m).at("thigh_r"), 1e-12);
  EXPECT_NEAR(segment_lengths_m(longer).at("shank_r"), segment_lengths_m(m).at("shank_r"), 1e-12);
  EXPECT_GT(longer.total_mass_kg(), m.total_mass_kg());  // the shapes grew with it
}

}  // namespace
}  // namespace hdm
