#pragma once
// Mass properties of the primitive shapes, at uniform density, about the shape's centre in its frame.
#include "hdm/core/rotation.h"
#include "hdm/model/model_spec.h"

namespace hdm {

struct MassProperties {
  double mass_kg = 0.0;
  Mat3 inertia_kg_m2 = Mat3::Zero();  // about the centre of mass, segment frame
};

// Volume of a shape (m^3).
double shape_volume_m3(const ShapeSpec& shape);

// Mass and inertia of a uniform solid of this shape and density. The centre of mass is the shape
// centre for all three primitives.
MassProperties shape_mass_properties(const ShapeSpec& shape, double density_kg_m3);

// The same body with its mass set to mass_kg and its inertia scaled in proportion.
MassProperties scaled_to_mass(const MassProperties& props, double mass_kg);

// Lowest z of a shape whose centre is at p_W with orientation R_WS (for placing a model on the floor).
double shape_lowest_z(const ShapeSpec& shape, const Vec3& p_W, const Mat3& R_WS);

}  // namespace hdm
