#pragma once
// OpenSim 4 models (.osim, OpenSimDocument Version 40000 and later) read for their kinematics: the
// bodies' mass properties, the joints with their frames, coordinates and spatial transforms, and the
// markers; and forward kinematics from coordinate values. hdm's own, independent of its BodyModel, so
// that an exported model (model/osim_export.h) and OpenSim's own models can be checked by placing them.
//
// Semantics, as OpenSim's: a joint connects a parent frame P (fixed on the parent body) to a child
// frame C (fixed on the child body), each a body or ground or a PhysicalOffsetFrame of the joint with a
// translation and an x-y-z body-fixed orientation. A CustomJoint's transform X_PC is the translation
// sum_i f_ti(q) t_i (axes t_i in P) followed by the rotations R = Rot(r1, f_r1(q)) Rot(r2, f_r2(q))
// Rot(r3, f_r3(q)), each axis in the frame the previous rotations turned. A PinJoint turns about the
// frames' common z, a WeldJoint is rigid. Functions: Constant, LinearFunction, SimmSpline and
// NaturalCubicSpline (natural cubic splines), PiecewiseLinearFunction, MultiplierFunction.
//
// What it does not read: muscles, constraints, contact, wrap objects, mesh files, and joints other
// than CustomJoint, PinJoint and WeldJoint (an hdm::Error names the joint).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

struct OsimFunction {
  enum class Kind { kConstant, kLinear, kSpline, kPiecewiseLinear };
  Kind kind = Kind::kConstant;
  double value = 0.0;                // kConstant
  double slope = 1.0, offset = 0.0;  // kLinear: slope * x + offset
  std::vector<double> x, y;          // knots (kSpline, kPiecewiseLinear)
  std::vector<double> b, c, d;       // spline coefficients between knots
  double scale = 1.0;                // a MultiplierFunction's scale

  [[nodiscard]] double operator()(double q) const;
};

struct OsimCoordinate {
  std::string name;
  double default_value = 0.0;  // rad or m
  double range_lo = 0.0, range_hi = 0.0;
  bool rotational = true;  // used by a rotation axis (values in degrees in a mot with inDegrees=yes)
};

struct OsimTransformAxis {
  Vec3 axis = Vec3::UnitX();  // unit
  int coordinate = -1;        // index into OsimModel::coordinates(), -1 for none (a constant)
  OsimFunction function;
};

struct OsimFrameRef {
  int body = -1;  // -1: ground
  Vec3 translation = Vec3::Zero();
  Mat3 orientation = Mat3::Identity();
};

struct OsimJoint {
  enum class Type { kCustom, kPin, kWeld };
  std::string name;
  Type type = Type::kCustom;
  OsimFrameRef parent, child;
  std::vector<int> coordinates;                     // the joint's own, into OsimModel::coordinates()
  OsimTransformAxis rotations[3], translations[3];  // kCustom
};

struct OsimBody {
  std::string name;
  double mass_kg = 0.0;
  Vec3 mass_center = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();  // about the mass centre, body frame
  int parent_joint = -1;
};

struct OsimMarker {
  std::string name;
  int body = -1;  // -1: ground
  Vec3 location = Vec3::Zero();
};

// Where everything is: body frames in the ground.
struct OsimPlacement {
  std::vector<Vec3> p_G;
  std::vector<Mat3> R_G;
};

class OsimModel {
 public:
  // Throws hdm::Error naming `name` and the line on anything it cannot read.
  static OsimModel parse(std::string_view text, const std::string& name);
  static OsimModel read(const std::string& path);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] int version() const { return version_; }
  [[nodiscard]] const Vec3& gravity() const { return gravity_; }
  [[nodiscard]] const std::vector<OsimBody>& bodies() const { return bodies_; }
  [[nodiscard]] const std::vector<OsimJoint>& joints() const { return joints_; }
  [[nodiscard]] const std::vector<OsimCoordinate>& coordinates() const { return coordinates_; }
  [[nodiscard]] const std::vector<OsimMarker>& markers() const { return markers_; }
  [[nodiscard]] int find_body(std::string_view name) const;        // -1 when absent
  [[nodiscard]] int find_coordinate(std::string_view name) const;  // -1 when absent

  // The coordinates' default values.
  [[nodiscard]] std::vector<double> default_values() const;
  // Body frames for coordinate values (rad, m; in coordinates() order).
  [[nodiscard]] OsimPlacement place(const std::vector<double>& values) const;
  [[nodiscard]] std::vector<Vec3> marker_positions(const OsimPlacement& placement) const;

 private:
  std::string name_;
  int version_ = 0;
  Vec3 gravity_ = Vec3(0.0, -9.80665, 0.0);
  std::vector<OsimBody> bodies_;
  std::vector<OsimJoint> joints_;
  std::vector<int> joint_order_;  // parents placed first
  std::vector<OsimCoordinate> coordinates_;
  std::vector<OsimMarker> markers_;
};

}  // namespace hdm
