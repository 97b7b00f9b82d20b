#include "hdm/model/default_model.h"

#include <string>

#include "hdm/model/mass_properties.h"
#include "hdm/model/model_file.h"

namespace hdm {

namespace {

// Mirror of a point or direction across the sagittal plane (x -> -x).
Vec3 mirror_point(const Vec3& v) { return {-v.x(), v.y(), v.z()}; }
// Mirror of a rotation axis (a pseudovector): a rotation about +x stays about +x, y and z flip. Using
// it for the left side's DOF axes makes every named motion positive on both sides.
Vec3 mirror_axis(const Vec3& a) { return {a.x(), -a.y(), -a.z()}; }

ShapeSpec sphere(double r) {
  ShapeSpec s;
  s.type = ShapeType::kSphere;
  s.radius_m = r;
  return s;
}
ShapeSpec capsule(double r, double length, int axis) {
  ShapeSpec s;
  s.type = ShapeType::kCapsule;
  s.radius_m = r;
  s.length_m = length;
  s.axis = axis;
  return s;
}
ShapeSpec box(double x, double y, double z) {
  ShapeSpec s;
  s.type = ShapeType::kBox;
  s.size_m = Vec3(x, y, z);
  return s;
}

struct DofDef {
  const char* name;  // without side suffix
  Vec3 axis;         // right side
  double lo_deg;
  double hi_deg;
};

class Builder {
 public:
  ModelSpec spec;

  void segment(const std::string& name, ShapeSpec shape, double fraction, const std::string& contact = {}) {
    SegmentSpec s;
    s.name = name;
    s.shape = shape;
    s.density_kg_m3 = 1000.0;
    s.mass_fraction = fraction;
    s.contact_group = contact;
    spec.segments.push_back(std::move(s));
  }
  // A left/right pair; `fraction` is per side.
  void segment_pair(const std::string& name, ShapeSpec shape, double fraction, bool contact = false) {
    segment(name + "_r", shape, fraction, contact ? "foot_r" : "");
    segment(name + "_l", shape, fraction, contact ? "foot_l" : "");
  }

  void joint(const std::string& name, JointType type, const std::string& parent, const std::string& child,
             const Vec3& anchor_parent, const Vec3& anchor_child, std::initializer_list<DofDef> dofs) {
    JointSpec j;
    j.name = name;
    j.type = type;
    j.parent = parent;
    j.child = child;
    j.anchor_parent_m = anchor_parent;
    j.anchor_child_m = anchor_child;
    for (const auto& d : dofs) j.dofs.push_back(dof(d.name, d.axis, d.lo_deg, d.hi_deg));
    spec.joints.push_back(std::move(j));
  }

  // The right joint as given and its mirror image on the left. `parent_sided` says whether the parent
  // segment is itself a left/right pair.
  void joint_pair(const std::string& name, JointType type, const std::string& parent, bool parent_sided,
                  const std::string& child, const Vec3& anchor_parent, const Vec3& anchor_child,
                  std::initializer_list<DofDef> dofs) {
    for (const char* side : {"_r", "_l"}) {
      const bool left = side[1] == 'l';
      JointSpec j;
      j.name = name + side;
      j.type = type;
      j.parent = parent_sided ? parent + side : parent;
      j.child = child + side;
      j.anchor_parent_m = left ? mirror_point(anchor_parent) : anchor_parent;
      j.anchor_child_m = left ? mirror_point(anchor_child) : anchor_child;
      for (const auto& d : dofs) j.dofs.push_back(dof(std::string(d.name) + side, left ? mirror_axis(d.axis) : d.axis, d.lo_deg, d.hi_deg));
      spec.joints.push_back(std::move(j));
    }
  }

 private:
  static DofSpec dof(const std::string& name, const Vec3& axis, double lo, double hi) {
    DofSpec d;
    d.name = name;
    d.axis = axis;
    d.lo_deg = lo;
    d.hi_deg = hi;
    return d;
  }
};

const Vec3 X = Vec3::UnitX();
const Vec3 Y = Vec3::UnitY();
const Vec3 Z = Vec3::UnitZ();

}  // namespace

ModelSpec default_model_spec() {
  Builder b;
  b.spec.name = "hdm-default";
  b.spec.mass_model = MassModel::kShapes;

  // Shapes and sizes of the original HDM (brief §2). Capsule lengths exclude the caps; capsules
  // along x run left-right. de Leva (1996, male) fractions: head+neck 6.94 %, upper trunk 15.96 %
  // (upper torso and both collars), middle trunk 16.33 %, lower trunk 11.17 %, upper arm 2.71 %,
  // forearm 1.62 %, hand 0.61 %, thigh 14.16 %, shank 4.33 %, foot 1.37 % (heel and toes); where one
  // de Leva segment covers several of ours, it is shared by volume.
  const ShapeSpec head = sphere(0.13), neck = box(0.09, 0.09, 0.10);
  const ShapeSpec upper_torso = capsule(0.135, 0.05, 0), collar = capsule(0.06, 0.06, 0);
  const ShapeSpec heel = sphere(0.06), toes = capsule(0.03, 0.05, 0);
  const double v_head = shape_volume_m3(head), v_neck = shape_volume_m3(neck);
  const double v_ut = shape_volume_m3(upper_torso), v_collar = shape_volume_m3(collar);
  const double v_heel = shape_volume_m3(heel), v_toes = shape_volume_m3(toes);
  const double head_neck = 0.0694, upper_trunk = 0.1596, foot = 0.0137;

  b.segment("pelvis", capsule(0.10, 0.11, 0), 0.1117);
  b.segment("lower_torso", box(0.26, 0.21, 0.26), 0.1633);
  b.segment("upper_torso", upper_torso, upper_trunk * v_ut / (v_ut + 2 * v_collar));
  b.segment("neck", neck, head_neck * v_neck / (v_head + v_neck));
  b.segment("head", head, head_neck * v_head / (v_head + v_neck));
  b.segment_pair("collar", collar, upper_trunk * v_collar / (v_ut + 2 * v_collar));
  b.segment_pair("upper_arm", capsule(0.05, 0.24, 2), 0.0271);
  b.segment_pair("forearm", capsule(0.04, 0.24, 2), 0.0162);
  b.segment_pair("hand", sphere(0.055), 0.0061);
  b.segment_pair("thigh", capsule(0.08, 0.34, 2), 0.1416);
  b.segment_pair("shank", capsule(0.06, 0.36, 2), 0.0433);
  b.segment_pair("heel", heel, foot * v_heel / (v_heel + v_toes), true);
  b.segment_pair("toes", toes, foot * v_toes / (v_heel + v_toes), true);

  // Joint centres place a standing adult of about 1.77 m with the proportions of Winter's (2009)
  // anthropometric table (ankle 0.075 m, knee 0.50 m, hip 0.92 m, shoulder 1.41 m, C7 1.45 m high);
  // the shapes overlap where the trunk is shorter than their stack.
  // Joints. DOF axes carry the sign that makes the named motion positive (docs/model.md): flexion,
  // adduction (hip), abduction (shoulder), internal rotation, dorsiflexion, inversion, pronation,
  // radial deviation, elevation and protraction are positive; spine bending is positive to the right
  // and spine rotation positive to the left. Ranges are the original HDM's, mapped to these signs.
  using JT = JointType;
  b.joint("sacral", JT::kBall, "pelvis", "lower_torso", {0, 0, 0.06}, {0, 0, -0.10},
          {{"sacral_flexion", -X, -30, 45}, {"sacral_bending", Y, -30, 30}, {"sacral_rotation", Z, -60, 60}});
  b.joint("lumbar", JT::kBall, "lower_torso", "upper_torso", {0, 0, 0.10}, {0, 0, -0.10},
          {{"lumbar_flexion", -X, -30, 45}, {"lumbar_bending", Y, -30, 30}, {"lumbar_rotation", Z, -45, 45}});
  b.joint("thoracic", JT::kBall, "upper_torso", "neck", {0, 0, 0.12}, {0, 0, -0.04},
          {{"thoracic_flexion", -X, -20, 45}, {"thoracic_bending", Y, -20, 20}, {"thoracic_rotation", Z, -45, 45}});
  b.joint("cervical", JT::kBall, "neck", "head", {0, 0, 0.05}, {0, 0, -0.10},
          {{"cervical_flexion", -X, -45, 60}, {"cervical_bending", Y, -36, 36}, {"cervical_rotation", Z, -45, 45}});

  b.joint_pair("clavicle", JT::kBall, "upper_torso", false, "collar", {0.02, 0.03, 0.08}, {-0.09, 0, 0},
               {{"clavicle_elevation", -Y, -30, 45}, {"clavicle_protraction", Z, -45, 45}, {"clavicle_rotation", X, -30, 30}});
  b.joint_pair("shoulder", JT::kBall, "collar", true, "upper_arm", {0.09, -0.03, 0}, {0, 0, 0.1625},
               {{"shoulder_flexion", X, -100, 100}, {"shoulder_abduction", -Y, -45, 120}, {"shoulder_rotation", Z, -60, 60}});
  b.joint_pair("elbow", JT::kUniversal, "upper_arm", true, "forearm", {0, 0, -0.1625}, {0, 0, 0.1275},
               {{"elbow_flexion", X, 0, 144}, {"elbow_pronation", Z, -90, 90}});
  b.joint_pair("wrist", JT::kUniversal, "forearm", true, "hand", {0, 0, -0.1275}, {0, 0, 0.05},
               {{"wrist_flexion", Y, -90, 90}, {"wrist_deviation", X, -36, 36}});

  b.joint_pair("hip", JT::kBall, "pelvis", false, "thigh", {0.09, 0, -0.05}, {0, 0, 0.21},
               {{"hip_flexion", X, -60, 120}, {"hip_adduction", Y, -120, 30}, {"hip_rotation", Z, -60, 60}});
  b.joint_pair("knee", JT::kUniversal, "thigh", true, "shank", {0, 0, -0.21}, {0, 0, 0.2125},
               {{"knee_flexion", -X, 0, 144}, {"knee_rotation", Z, -36, 36}});
  b.joint_pair("ankle", JT::kUniversal, "shank", true, "heel", {0, 0, -0.2125}, {0, 0.05, 0.015},
               {{"ankle_dorsiflexion", X, -60, 60}, {"ankle_inversion", Y, -60, 60}});
  b.joint_pair("tarsal", JT::kHinge, "heel", true, "toes", {0, 0.14, -0.03}, {0, -0.04, 0},
               {{"tarsal_dorsiflexion", X, -30, 50}});

  apply_markerset(b.spec, load_markerset("cmu41"));
  return b.spec;
}

}  // namespace hdm
