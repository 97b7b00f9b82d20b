#include "hdm/model/mass_properties.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace hdm {

namespace {
constexpr double kPi = std::numbers::pi;
}

double shape_volume_m3(const ShapeSpec& shape) {
  switch (shape.type) {
    case ShapeType::kSphere:
      return 4.0 / 3.0 * kPi * std::pow(shape.radius_m, 3);
    case ShapeType::kBox:
      return shape.size_m.x() * shape.size_m.y() * shape.size_m.z();
    case ShapeType::kCapsule: {
      const double r = shape.radius_m;
      return kPi * r * r * shape.length_m + 4.0 / 3.0 * kPi * r * r * r;
    }
  }
  return 0.0;
}

MassProperties shape_mass_properties(const ShapeSpec& shape, double density_kg_m3) {
  MassProperties out;
  switch (shape.type) {
    case ShapeType::kSphere: {
      out.mass_kg = density_kg_m3 * shape_volume_m3(shape);
      const double i = 0.4 * out.mass_kg * shape.radius_m * shape.radius_m;
      out.inertia_kg_m2 = Mat3::Identity() * i;
      break;
    }
    case ShapeType::kBox: {
      out.mass_kg = density_kg_m3 * shape_volume_m3(shape);
      const Vec3 s2 = shape.size_m.cwiseProduct(shape.size_m);
      out.inertia_kg_m2 = Vec3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal();
      out.inertia_kg_m2 *= out.mass_kg / 12.0;
      break;
    }
    case ShapeType::kCapsule: {
      // A cylinder of length L plus two hemispherical caps, each with its centre of mass 3r/8 from
      // its flat face.
      const double r = shape.radius_m;
      const double L = shape.length_m;
      const double m_cyl = density_kg_m3 * kPi * r * r * L;
      const double m_cap = density_kg_m3 * 2.0 / 3.0 * kPi * r * r * r;  // one hemisphere
      const double i_axial = 0.5 * m_cyl * r * r + 2.0 * 0.4 * m_cap * r * r;
      const double cap_offset = 0.5 * L + 3.0 * r / 8.0;
      const double i_perp = m_cyl * (r * r / 4.0 + L * L / 12.0) +
                            2.0 * (83.0 / 320.0 * m_cap * r * r + m_cap * cap_offset * cap_offset);
      out.mass_kg = m_cyl + 2.0 * m_cap;
      Vec3 d = Vec3::Constant(i_perp);
      d[shape.axis] = i_axial;
      out.inertia_kg_m2 = d.asDiagonal();
      break;
    }
  }
  return out;
}

MassProperties scaled_to_mass(const MassProperties& props, double mass_kg) {
  assert(props.mass_kg > 0.0);
  MassProperties out = props;
  out.inertia_kg_m2 *= mass_kg / props.mass_kg;
  out.mass_kg = mass_kg;
  return out;
}

double shape_lowest_z(const ShapeSpec& shape, const Vec3& p_W, const Mat3& R_WS) {
  switch (shape.type) {
    case ShapeType::kSphere:
      return p_W.z() - shape.radius_m;
    case ShapeType::kCapsule: {
      const Vec3 half = R_WS.col(shape.axis) * (0.5 * shape.length_m);
      return p_W.z() - std::abs(half.z()) - shape.radius_m;
    }
    case ShapeType::kBox: {
      double extent = 0.0;
      for (int i = 0; i < 3; ++i) extent += std::abs(R_WS(2, i)) * 0.5 * shape.size_m[i];
      return p_W.z() - extent;
    }
  }
  return p_W.z();
}

}  // namespace hdm
