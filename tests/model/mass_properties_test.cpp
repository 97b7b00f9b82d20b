#include "hdm/model/mass_properties.h"

#include <gtest/gtest.h>
#include <ode/ode.h>

#include <numbers>

namespace hdm {
namespace {

// ODE's own mass functions are an independent implementation of the same formulas.
void expect_matches_ode(const MassProperties& ours, const dMass& ode) {
  EXPECT_NEAR(ours.mass_kg, ode.mass, 1e-12 * ode.mass);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ours.inertia_kg_m2(r, c), ode.I[r * 4 + c], 1e-12) << r << "," << c;
}

TEST(MassProperties, SphereMatchesOde) {
  ShapeSpec s;
  s.type = ShapeType::kSphere;
  s.radius_m = 0.13;
  dMass m;
  dMassSetSphere(&m, 1000.0, 0.13);
  expect_matches_ode(shape_mass_properties(s, 1000.0), m);
}

TEST(MassProperties, BoxMatchesOde) {
  ShapeSpec s;
  s.type = ShapeType::kBox;
  s.size_m = Vec3(0.26, 0.21, 0.3);
  dMass m;
  dMassSetBox(&m, 1000.0, 0.26, 0.21, 0.3);
  expect_matches_ode(shape_mass_properties(s, 1000.0), m);
}

TEST(MassProperties, CapsuleMatchesOdeOnEveryAxis) {
  for (int axis = 0; axis < 3; ++axis) {
    ShapeSpec s;
    s.type = ShapeType::kCapsule;
    s.radius_m = 0.08;
    s.length_m = 0.34;
    s.axis = axis;
    dMass m;
    dMassSetCapsule(&m, 1100.0, axis + 1, 0.08, 0.34);
    expect_matches_ode(shape_mass_properties(s, 1100.0), m);
  }
}

TEST(MassProperties, VolumesAndScaling) {
  ShapeSpec s;
  s.type = ShapeType::kCapsule;
  s.radius_m = 0.1;
  s.length_m = 0.0;  // a capsule of zero length is a sphere
  EXPECT_NEAR(shape_volume_m3(s), 4.0 / 3.0 * std::numbers::pi * 1e-3, 1e-15);
  const MassProperties p = shape_mass_properties(s, 1000.0);
  const MassProperties q = scaled_to_mass(p, 2.0 * p.mass_kg);
  EXPECT_NEAR(q.inertia_kg_m2(0, 0), 2.0 * p.inertia_kg_m2(0, 0), 1e-15);
}

TEST(MassProperties, LowestPointOfRotatedShapes) {
  ShapeSpec c;
  c.type = ShapeType::kCapsule;
  c.radius_m = 0.03;
  c.length_m = 0.05;
  c.axis = 0;
  EXPECT_NEAR(shape_lowest_z(c, Vec3(0, 0, 0.03), Mat3::Identity()), 0.0, 1e-15);
  const Mat3 tilt = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()).toRotationMatrix();  // x axis now vertical
  EXPECT_NEAR(shape_lowest_z(c, Vec3(0, 0, 0.03), tilt), 0.03 - 0.025 - 0.03, 1e-15);
}

}  // namespace
}  // namespace hdm
