#pragma once
// The compiled, immutable body model (Pinocchio's Model / MuJoCo's mjModel): segments with mass
// properties, joints with their DOF, markers. Built once per subject by BodyModel::compile(), which
// either returns a complete model or throws hdm::Error naming the file and line of the problem.
// Algorithms take `const BodyModel&` and keep their scratch memory elsewhere.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hdm/model/mass_properties.h"
#include "hdm/model/model_spec.h"

namespace hdm {

struct Segment {
  std::string name;
  ShapeSpec shape;
  MassProperties mass;          // kg, kg m^2 about the centre, segment frame
  int parent_joint = -1;        // -1 for the root
  std::vector<int> child_joints;
  int contact_group = -1;       // index into BodyModel::contact_groups(), -1 when not a contact segment
};

struct Dof {
  std::string name;
  int joint = -1;
  int index_in_joint = 0;
  Vec3 axis = Vec3::UnitX();  // unit; parent frame (ball, universal first axis, hinge) or child frame
  double lo_rad = 0.0;
  double hi_rad = 0.0;
  double preferred_rad = 0.0;
  double stiffness_nm_per_rad = 0.0;  // the spring-damper about preferred_rad (DofSpec), 0: none
  double damping_nm_s_per_rad = 0.0;
  std::vector<std::array<double, 2>> stiffness_profile;  // [time_s, factor] (DofSpec), empty: constant
};

struct Joint {
  std::string name;
  JointType type = JointType::kBall;
  int parent = -1;  // segment index
  int child = -1;   // segment index
  Vec3 anchor_parent_S = Vec3::Zero();
  Vec3 anchor_child_S = Vec3::Zero();
  int first_dof = 0;  // index of its first DOF in BodyModel::dofs()
  int dof_count = 0;
};

struct Marker {
  std::string name;
  int segment = -1;
  Vec3 offset_S = Vec3::Zero();
};

// A static-trial joint-centre rule (ModelSpec::joint_centres), checked: its joint exists, its markers
// are model markers (but a virtual marker's), their number fits the rule.
struct JointCentre {
  int joint = -1;
  JointCentreRule rule = JointCentreRule::kMidpoint;
  std::vector<std::string> markers;  // trial labels, in the spec's order
  double sigma_m = 0.0;              // > 0
  double side = 0.0;                 // hip rules: +1 right (+x of the pelvis frame), -1 left
};

struct ContactGroup {
  std::string name;
  std::vector<int> segments;
};

class BodyModel {
 public:
  // Validates and compiles a spec. Throws hdm::Error on the first problem found.
  static BodyModel compile(ModelSpec spec);

  [[nodiscard]] const std::string& name() const { return spec_.name; }
  [[nodiscard]] const ModelSpec& spec() const { return spec_; }
  [[nodiscard]] const std::vector<Segment>& segments() const { return segments_; }
  [[nodiscard]] const std::vector<Joint>& joints() const { return joints_; }
  [[nodiscard]] const std::vector<Dof>& dofs() const { return dofs_; }
  [[nodiscard]] const std::vector<Marker>& markers() const { return markers_; }
  [[nodiscard]] const std::vector<ContactGroup>& contact_groups() const { return contact_groups_; }
  [[nodiscard]] const std::vector<JointCentre>& joint_centres() const { return joint_centres_; }
  [[nodiscard]] int root_segment() const { return root_; }
  // Joints ordered so that every joint's parent segment is placed before it (for forward kinematics).
  [[nodiscard]] const std::vector<int>& joints_in_tree_order() const { return tree_order_; }
  [[nodiscard]] int dof_count() const { return static_cast<int>(dofs_.size()); }
  [[nodiscard]] double total_mass_kg() const { return total_mass_kg_; }
  // Pelvis (root) position in the reference pose with the lowest point of the body on z = 0.
  [[nodiscard]] const Vec3& reference_root_position_W() const { return reference_root_position_W_; }
  // Height of the reference pose (top of the highest shape above z = 0), m.
  [[nodiscard]] double reference_height_m() const { return reference_height_m_; }

  [[nodiscard]] std::optional<int> find_segment(std::string_view name) const;
  [[nodiscard]] std::optional<int> find_joint(std::string_view name) const;
  [[nodiscard]] std::optional<int> find_dof(std::string_view name) const;
  [[nodiscard]] std::optional<int> find_marker(std::string_view name) const;
  // Like find_segment() but throws hdm::Error listing the known names.
  [[nodiscard]] int segment_index(std::string_view name) const;

 private:
  BodyModel() = default;
  static BodyModel compile_checked(ModelSpec spec);  // compile() without the ModelError wrapping

  ModelSpec spec_;
  std::vector<Segment> segments_;
  std::vector<Joint> joints_;
  std::vector<Dof> dofs_;
  std::vector<Marker> markers_;
  std::vector<ContactGroup> contact_groups_;
  std::vector<JointCentre> joint_centres_;
  std::vector<int> tree_order_;
  int root_ = 0;
  double total_mass_kg_ = 0.0;
  Vec3 reference_root_position_W_ = Vec3::Zero();
  double reference_height_m_ = 0.0;
};

// A copy of the spec with its marker list replaced (marker sets are separate files).
ModelSpec with_markers(ModelSpec spec, std::vector<MarkerSpec> markers);

}  // namespace hdm
