#include "hdm/model/body_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

BodyModel default_model() { return BodyModel::compile(default_model_spec()); }

std::string compile_error(const ModelSpec& spec) {
  try {
    (void)BodyModel::compile(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(BodyModel, DefaultModelHasThePaperTopology) {
  const BodyModel m = default_model();
  EXPECT_EQ(m.segments().size(), 21u);
  EXPECT_EQ(m.joints().size(), 20u);
  EXPECT_EQ(m.dof_count(), 48);
  EXPECT_EQ(m.markers().size(), 41u);
  EXPECT_EQ(m.segments()[static_cast<std::size_t>(m.root_segment())].name, "pelvis");
  int ball = 0, universal = 0, hinge = 0;
  for (const auto& j : m.joints()) {
    ball += j.type == JointType::kBall;
    universal += j.type == JointType::kUniversal;
    hinge += j.type == JointType::kHinge;
  }
  EXPECT_EQ(ball, 10);      // cervical, thoracic, lumbar, sacral, clavicles, shoulders, hips
  EXPECT_EQ(universal, 8);  // elbows, wrists, knees, ankles
  EXPECT_EQ(hinge, 2);      // tarsals
  for (const char* name : {"hip_flexion_r", "hip_adduction_l", "knee_flexion_l", "ankle_dorsiflexion_r", "shoulder_abduction_r",
                           "elbow_pronation_l", "lumbar_flexion", "tarsal_dorsiflexion_l"})
    EXPECT_TRUE(m.find_dof(name).has_value()) << name;
  EXPECT_EQ(m.contact_groups().size(), 2u);
}

TEST(BodyModel, DefaultModelMassFromShapesIsAbout88Kg) {
  const BodyModel m = default_model();
  EXPECT_NEAR(m.total_mass_kg(), 88.0, 1.0);  // brief §2: "about 88 kg" at 1000 kg/m^3
  EXPECT_NEAR(m.reference_root_position_W().z(), 0.97, 1e-12);  // hip joint centres 0.92 m high
  EXPECT_GT(m.reference_height_m(), 1.7);
  EXPECT_LT(m.reference_height_m(), 1.95);
}

TEST(BodyModel, LeftIsTheMirrorOfRight) {
  const BodyModel m = default_model();
  for (const auto& j : m.joints()) {
    if (!j.name.ends_with("_r")) continue;
    const auto li = m.find_joint(j.name.substr(0, j.name.size() - 2) + "_l");
    ASSERT_TRUE(li) << j.name;
    const Joint& l = m.joints()[static_cast<std::size_t>(*li)];
    EXPECT_EQ(l.anchor_parent_S, Vec3(-j.anchor_parent_S.x(), j.anchor_parent_S.y(), j.anchor_parent_S.z()));
    EXPECT_EQ(l.anchor_child_S, Vec3(-j.anchor_child_S.x(), j.anchor_child_S.y(), j.anchor_child_S.z()));
    for (int k = 0; k < j.dof_count; ++k) {
      const Dof& dr = m.dofs()[static_cast<std::size_t>(j.first_dof + k)];
      const Dof& dl = m.dofs()[static_cast<std::size_t>(l.first_dof + k)];
      EXPECT_EQ(dl.axis, Vec3(dr.axis.x(), -dr.axis.y(), -dr.axis.z())) << dr.name;  // pseudovector mirror
      EXPECT_EQ(dl.lo_rad, dr.lo_rad);
      EXPECT_EQ(dl.hi_rad, dr.hi_rad);
    }
  }
  for (const auto& mk : m.markers()) {
    if (mk.name[0] != 'R' || mk.name == "RBAC") continue;
    const auto li = m.find_marker("L" + mk.name.substr(1));
    ASSERT_TRUE(li) << mk.name;
    const Vec3& lo = m.markers()[static_cast<std::size_t>(*li)].offset_S;
    EXPECT_EQ(lo, Vec3(-mk.offset_S.x(), mk.offset_S.y(), mk.offset_S.z())) << mk.name;
  }
}

TEST(BodyModel, MassRescalesToTheSubject) {
  ModelSpec spec = default_model_spec();
  const BodyModel shapes = BodyModel::compile(spec);
  spec.subject.mass_kg = 70.0;
  const BodyModel scaled = BodyModel::compile(spec);
  EXPECT_NEAR(scaled.total_mass_kg(), 70.0, 1e-9);
  const double k = 70.0 / shapes.total_mass_kg();
  for (std::size_t i = 0; i < shapes.segments().size(); ++i) {
    EXPECT_NEAR(scaled.segments()[i].mass.mass_kg, k * shapes.segments()[i].mass.mass_kg, 1e-12);
    EXPECT_NEAR(scaled.segments()[i].mass.inertia_kg_m2(0, 0), k * shapes.segments()[i].mass.inertia_kg_m2(0, 0), 1e-12);
  }
}

TEST(BodyModel, DeLevaFractions) {
  ModelSpec spec = default_model_spec();
  spec.mass_model = MassModel::kDeLeva;
  spec.subject.mass_kg = 80.0;
  const BodyModel m = BodyModel::compile(spec);
  EXPECT_NEAR(m.total_mass_kg(), 80.0, 1e-9);
  EXPECT_NEAR(m.segments()[static_cast<std::size_t>(m.segment_index("thigh_r"))].mass.mass_kg, 0.1416 * 80.0, 1e-9);
  EXPECT_NEAR(m.segments()[static_cast<std::size_t>(m.segment_index("pelvis"))].mass.mass_kg, 0.1117 * 80.0, 1e-9);
  const double foot = m.segments()[static_cast<std::size_t>(m.segment_index("heel_l"))].mass.mass_kg +
                      m.segments()[static_cast<std::size_t>(m.segment_index("toes_l"))].mass.mass_kg;
  EXPECT_NEAR(foot, 0.0137 * 80.0, 1e-9);

  spec.subject.mass_kg.reset();
  EXPECT_THAT(compile_error(spec), HasSubstr("de Leva mass model needs the subject's body mass"));
}

TEST(BodyModel, ErrorsNameTheProblem) {
  ModelSpec spec = default_model_spec();
  spec.joints[3].parent = "nek";
  spec.joints[3].where = {"m.toml", 57};
  EXPECT_THAT(compile_error(spec), HasSubstr("m.toml:57: joint 'cervical' names parent segment 'nek', which is not defined"));

  spec = default_model_spec();
  spec.joints[0].dofs[0].lo_deg = 50;
  spec.joints[0].dofs[0].hi_deg = 10;
  EXPECT_THAT(compile_error(spec), HasSubstr("lower limit 50 deg is above upper limit 10 deg"));

  spec = default_model_spec();
  spec.joints[0].dofs[1].axis = Vec3(1, 1, 0);
  EXPECT_THAT(compile_error(spec), HasSubstr("must be perpendicular"));

  spec = default_model_spec();
  spec.joints[0].dofs.pop_back();
  EXPECT_THAT(compile_error(spec), HasSubstr("ball joint and needs 3 dof entries, found 2"));

  spec = default_model_spec();
  spec.joints.erase(spec.joints.begin() + 3);  // head loses its joint: two roots
  EXPECT_THAT(compile_error(spec), HasSubstr("exactly one root segment"));

  spec = default_model_spec();
  spec.joints.push_back(spec.joints[0]);
  spec.joints.back().name = "extra";
  EXPECT_THAT(compile_error(spec), HasSubstr("is the child of two joints"));

  spec = default_model_spec();
  spec.segments.push_back(spec.segments[0]);
  EXPECT_THAT(compile_error(spec), HasSubstr("segment 'pelvis' is defined twice"));

  spec = default_model_spec();
  spec.markers[0].segment = "hed";
  EXPECT_THAT(compile_error(spec), HasSubstr("sits on segment 'hed', which is not defined"));

  spec = default_model_spec();
  spec.segments[0].shape.radius_m = -0.1;
  EXPECT_THAT(compile_error(spec), HasSubstr("radius_m must be a positive number of metres"));

  spec = default_model_spec();
  spec.subject.mass_kg = -3;
  EXPECT_THAT(compile_error(spec), HasSubstr("subject mass_kg must be a positive number"));
}

TEST(BodyModel, TreeOrderPlacesParentsFirst) {
  const BodyModel m = default_model();
  std::set<int> placed{m.root_segment()};
  for (int j : m.joints_in_tree_order()) {
    const Joint& jt = m.joints()[static_cast<std::size_t>(j)];
    EXPECT_TRUE(placed.contains(jt.parent)) << jt.name;
    placed.insert(jt.child);
  }
  EXPECT_EQ(placed.size(), m.segments().size());
}

}  // namespace
}  // namespace hdm
