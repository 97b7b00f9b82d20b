#pragma once
// The editable description of a body model (MuJoCo's spec idea): plain data, filled from a model file
// or built in code, then compiled once into an immutable BodyModel (body_model.h). Everything here is in
// the units its field names say; angles in the spec are degrees because that is what files hold, and the
// compiled model converts them to radians.
//
// Frames: every segment frame has its origin at the segment's centre (the centre of its shape) and, in
// the reference pose, is parallel to the world frame: z up, the subject facing +y, +x to the subject's
// right. Joint anchors and marker offsets are given in these segment frames.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

// Where a spec element came from, so compile errors can name the file and line.
struct SourceLocation {
  std::string file;  // empty when built in code
  int line = 0;      // 1-based, 0 when unknown
  [[nodiscard]] std::string describe() const;  // "file:line: " or "" when unknown
};

enum class ShapeType { kSphere, kCapsule, kBox };

struct ShapeSpec {
  ShapeType type = ShapeType::kSphere;
  double radius_m = 0.0;          // sphere, capsule
  double length_m = 0.0;          // capsule: length of the cylinder part, without the caps
  int axis = 2;                   // capsule long axis in the segment frame: 0 = x, 1 = y, 2 = z
  Vec3 size_m = Vec3::Zero();     // box: full edge lengths along x, y, z
};

struct SegmentSpec {
  std::string name;
  ShapeSpec shape;
  double density_kg_m3 = 1000.0;
  std::optional<double> mass_kg;        // overrides density * volume when given
  std::optional<double> mass_fraction;  // share of body mass under the de Leva mass model
  std::string contact_group;            // feet: segments in one group share the contact-point budget
  SourceLocation where;
};

enum class JointType { kBall, kUniversal, kHinge };

struct DofSpec {
  std::string name;
  // Unit axis of the DOF. Ball joints: three orthonormal axes in the parent frame. Universal joints:
  // the first axis is fixed in the parent, the second in the child. Hinge: one axis. The sign of the
  // axis makes the named motion positive (knee_flexion_r has axis -x, since flexion turns the shank
  // backwards about +x).
  Vec3 axis = Vec3::UnitX();
  double lo_deg = -180.0;
  double hi_deg = 180.0;
  double preferred_deg = 0.0;  // the prior the pose motors pull towards
  // Joint stiffness (issue 23, the paper's future work): a linear spring-damper about preferred_deg, as
  // co-contraction makes one. Inverse dynamics' net torque does not change; energetics/joint_springs.h
  // reports the spring's share and what the co-contraction costs. 0: none.
  double stiffness_nm_per_rad = 0.0;
  double damping_nm_s_per_rad = 0.0;
  // A time profile of the spring (co-contraction that changes over the trial): [time_s, factor] pairs
  // on the trial's clock, times increasing, factors >= 0; stiffness and damping are multiplied by the
  // factor, linear between the pairs and held beyond them. Empty: constant.
  std::vector<std::array<double, 2>> stiffness_profile;
  SourceLocation where;
};

struct JointSpec {
  std::string name;
  JointType type = JointType::kBall;
  std::string parent;
  std::string child;
  Vec3 anchor_parent_m = Vec3::Zero();  // joint centre in the parent segment frame
  Vec3 anchor_child_m = Vec3::Zero();   // joint centre in the child segment frame
  std::vector<DofSpec> dofs;            // 3 (ball), 2 (universal) or 1 (hinge)
  SourceLocation where;
};

struct MarkerSpec {
  std::string name;
  std::string segment;
  Vec3 offset_m = Vec3::Zero();  // marker position in the segment frame
  SourceLocation where;
};

// How a joint centre is located from markers of a static trial (calibrate.h uses it: in the static
// frames the model joint's centre is drawn toward the located point).
enum class JointCentreRule {
  kMidpoint,    // midway between two markers (lateral and medial epicondyles or malleoli)
  kMarker,      // a virtual marker at the joint centre (one the lab's software wrote, e.g. LFEP)
  kHarrington,  // hip centre by Harrington et al. (2007) from the pelvis width and depth
  kBell,        // hip centre by Bell, Pedersen and Brand (1990) from the pelvis width
};

struct JointCentreSpec {
  std::string joint;  // the model joint whose centre the rule locates
  JointCentreRule rule = JointCentreRule::kMidpoint;
  // Midpoint: the two markers. Marker: the virtual marker's label (it need not be a model marker).
  // Harrington and Bell: left ASIS, right ASIS, then left PSIS and right PSIS, or one sacral marker.
  std::vector<std::string> markers;
  double sigma_m = 0.0;  // how far the model's centre may sit from the located one; 0: the rule's default
  SourceLocation where;
};

enum class MassModel {
  kShapes,  // density * volume of each shape, all rescaled together to the subject's mass when given
  kDeLeva,  // each segment gets mass_fraction * subject mass (de Leva 1996); inertia keeps the shape's
};

struct SubjectSpec {
  std::string name;
  std::optional<double> mass_kg;
  std::optional<double> height_m;
};

struct ModelSpec {
  std::string name;
  SubjectSpec subject;
  MassModel mass_model = MassModel::kShapes;
  std::vector<SegmentSpec> segments;
  std::vector<JointSpec> joints;
  std::vector<MarkerSpec> markers;
  std::vector<JointCentreSpec> joint_centres;  // static-trial joint-centre rules (from the marker set)
  SourceLocation where;  // the file itself
};

const char* to_string(ShapeType type);
const char* to_string(JointType type);
const char* to_string(MassModel model);
const char* to_string(JointCentreRule rule);
// The rule's default sigma_m (m): 1 mm for a midpoint (the centre's definition), 3 mm for a virtual marker, 10 mm for Harrington's
// regression, 15 mm for Bell's.
double default_sigma_m(JointCentreRule rule);
// Number of DOF a joint type has.
int dof_count(JointType type);

}  // namespace hdm
