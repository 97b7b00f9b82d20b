#include "hdm/model/opensim_coordinates.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "hdm/core/error.h"
#include "hdm/io/axes.h"

namespace hdm {

const Mat3& opensim_axes() {
  static const Mat3 C = [] {
    Mat3 m;
    m << 0, 0, 1,  //
        1, 0, 0,   //
        0, 1, 0;
    return m;
  }();
  return C;
}

namespace {

// The OpenSim ground from the hdm world: the y-up file frame every OpenSim writer uses, p_G = R_WF^T p_W.
const Mat3& ground_from_world() {
  static const Mat3 R = R_world_from_file(UpAxis::kY).transpose();
  return R;
}

// The rate axes of R = Rz(a) Rx(b) Ry(c) in the frame R is expressed in: omega = sum_i axis_i * rate_i.
Mat3 cardan_rate_axes(const Vec3& abc) {
  Mat3 A;
  const Mat3 Rz = Eigen::AngleAxisd(abc[0], Vec3::UnitZ()).toRotationMatrix();
  const Mat3 Rx = Eigen::AngleAxisd(abc[1], Vec3::UnitX()).toRotationMatrix();
  A.col(0) = Vec3::UnitZ();
  A.col(1) = Rz * Vec3::UnitX();
  A.col(2) = Rz * Rx * Vec3::UnitY();
  return A;
}

}  // namespace

CoordinateConvention parse_coordinate_convention(std::string_view text, std::string_view where) {
  if (text == "hdm") return CoordinateConvention::kHdm;
  if (text == "opensim") return CoordinateConvention::kOpenSim;
  fail("{} '{}': give hdm (hdm's DOF, docs/model.md) or opensim (OpenSim's gait2392/Rajagopal coordinates)", where, text);
}

std::string_view to_string(CoordinateConvention c) {
  return c == CoordinateConvention::kOpenSim ? "opensim" : "hdm";
}

CoordinateConvention coordinate_convention_for(const BodyModel& model, std::string_view text, std::string_view where) {
  const CoordinateConvention c = parse_coordinate_convention(text, where);
  if (c == CoordinateConvention::kOpenSim) (void)OpenSimCoordinates(model);
  return c;
}

Vec3 cardan_zxy(const Mat3& R) {
  const double b = std::asin(std::clamp(R(2, 1), -1.0, 1.0));
  const double a = std::atan2(-R(0, 1), R(1, 1));
  const double c = std::atan2(-R(2, 0), R(2, 2));
  return {a, b, c};
}

Mat3 from_cardan_zxy(const Vec3& v) {
  return (Eigen::AngleAxisd(v[0], Vec3::UnitZ()) * Eigen::AngleAxisd(v[1], Vec3::UnitX()) * Eigen::AngleAxisd(v[2], Vec3::UnitY()))
      .toRotationMatrix();
}

OpenSimCoordinates::OpenSimCoordinates(const BodyModel& model) : model_(&model) {
  std::vector<std::string> missing;
  auto segment = [&](const std::string& name) {
    const auto s = model.find_segment(name);
    if (!s) missing.push_back("segment " + name);
    return s.value_or(-1);
  };
  auto joint = [&](const std::string& name) {
    const auto j = model.find_joint(name);
    if (!j) missing.push_back("joint " + name);
    return j.value_or(-1);
  };
  auto dof = [&](const std::string& name) {
    const auto d = model.find_dof(name);
    if (!d) missing.push_back("DOF " + name);
    return d.value_or(-1);
  };
  auto add = [&](std::string name, Item item) {
    names_.push_back(std::move(name));
    items_.push_back(item);
  };
  const int pelvis = segment("pelvis");
  for (int k : {0, 1, 2})
    add(std::array{"pelvis_tilt", "pelvis_list", "pelvis_rotation"}[static_cast<std::size_t>(k)], {Kind::kPelvisRotation, k});
  for (int k : {0, 1, 2})
    add(std::array{"pelvis_tx", "pelvis_ty", "pelvis_tz"}[static_cast<std::size_t>(k)], {Kind::kPelvisTranslation, k});
  auto cardan = [&](const std::array<std::string, 3>& names, int parent, int child, int torque_joint, bool left) {
    for (int k = 0; k < 3; ++k) {
      Item it{Kind::kCardan, k, (left && k > 0) ? -1.0 : 1.0, parent, child, torque_joint};
      add(names[static_cast<std::size_t>(k)], it);
    }
  };
  auto one = [&](const std::string& name, const std::string& hdm_dof) {
    Item it{Kind::kDof};
    it.dof = dof(hdm_dof);
    add(name, it);
  };
  for (const char* side : {"r", "l"}) {
    const std::string s = side;
    const bool left = s == "l";
    cardan({"hip_flexion_" + s, "hip_adduction_" + s, "hip_rotation_" + s}, pelvis, segment("thigh_" + s), joint("hip_" + s), left);
    one("knee_angle_" + s, "knee_flexion_" + s);
    one("ankle_angle_" + s, "ankle_dorsiflexion_" + s);
    one("subtalar_angle_" + s, "ankle_inversion_" + s);
    one("mtp_angle_" + s, "tarsal_dorsiflexion_" + s);
  }
  const int torso = segment("upper_torso");
  cardan({"lumbar_extension", "lumbar_bending", "lumbar_rotation"}, pelvis, torso, joint("sacral"), false);
  for (const char* side : {"r", "l"}) {
    const std::string s = side;
    cardan({"arm_flex_" + s, "arm_add_" + s, "arm_rot_" + s}, torso, segment("upper_arm_" + s), joint("shoulder_" + s), s == "l");
    one("elbow_flex_" + s, "elbow_flexion_" + s);
    one("pro_sup_" + s, "elbow_pronation_" + s);
    one("wrist_flex_" + s, "wrist_flexion_" + s);
    one("wrist_dev_" + s, "wrist_deviation_" + s);
  }
  standard_count_ = static_cast<int>(items_.size());
  // The coordinates that complete hdm's body (the header).
  for (std::size_t ji = 0; ji < model.joints().size() && missing.empty(); ++ji) {
    const Joint& j = model.joints()[ji];
    if (j.type == JointType::kBall) {
      const bool spanned = std::any_of(items_.begin(), items_.end(), [&](const Item& it) {
        return it.kind == Kind::kCardan && it.parent == j.parent && it.child == j.child;
      });
      if (spanned) continue;
      const bool sided = j.name.size() > 2 && (j.name.ends_with("_r") || j.name.ends_with("_l"));
      const std::string base = sided ? j.name.substr(0, j.name.size() - 2) : j.name;
      const std::string side = sided ? j.name.substr(j.name.size() - 2) : "";
      cardan({base + "_rz" + side, base + "_rx" + side, base + "_ry" + side}, j.parent, j.child, static_cast<int>(ji), side == "_l");
      continue;
    }
    for (int d = j.first_dof; d < j.first_dof + j.dof_count; ++d) {
      const bool covered = std::any_of(items_.begin(), items_.end(), [&](const Item& it) { return it.kind == Kind::kDof && it.dof == d; });
      if (covered) continue;
      Item it{Kind::kDof};
      it.dof = d;
      add(model.dofs()[static_cast<std::size_t>(d)].name, it);
    }
  }
  if (!missing.empty())
    fail("--coordinates opensim needs the default body's segments, joints and DOF; model '{}' lacks {}", model.name(),
         fmt::join(missing, ", "));
}

bool OpenSimCoordinates::is_translation(int i) const {
  return items_[static_cast<std::size_t>(i)].kind == Kind::kPelvisTranslation;
}

std::string OpenSimCoordinates::force_name(int i) const {
  return names_[static_cast<std::size_t>(i)] + (is_translation(i) ? "_force" : "_moment");
}

void OpenSimCoordinates::coordinates(const Pose& pose, const SegmentPoses& sp, double* out) const {
  const Mat3& C = opensim_axes();
  const Mat3& G = ground_from_world();
  const auto root = static_cast<std::size_t>(model_->root_segment());
  const Vec3 pelvis_angles = cardan_zxy(G * sp.R_W[root] * C);
  const Vec3 pelvis_position = G * sp.p_W[root];
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    switch (it.kind) {
      case Kind::kPelvisRotation:
        out[i] = pelvis_angles[it.component];
        break;
      case Kind::kPelvisTranslation:
        out[i] = pelvis_position[it.component];
        break;
      case Kind::kDof:
        out[i] = pose.q[it.dof];
        break;
      case Kind::kCardan: {
        const Mat3 R =
            C.transpose() * sp.R_W[static_cast<std::size_t>(it.parent)].transpose() * sp.R_W[static_cast<std::size_t>(it.child)] * C;
        out[i] = it.sign * cardan_zxy(R)[it.component];
        break;
      }
    }
  }
}

Pose OpenSimCoordinates::pose(const double* values) const {
  const Mat3& C = opensim_axes();
  const Mat3& G = ground_from_world();
  const BodyModel& model = *model_;
  Pose p = reference_pose(model);
  Vec3 pelvis_angles = Vec3::Zero(), pelvis_position = Vec3::Zero();
  std::vector<Vec3> cardan(model.joints().size(), Vec3::Zero());
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    switch (it.kind) {
      case Kind::kPelvisRotation:
        pelvis_angles[it.component] = values[i];
        break;
      case Kind::kPelvisTranslation:
        pelvis_position[it.component] = values[i];
        break;
      case Kind::kDof:
        p.q[it.dof] = values[i];
        break;
      case Kind::kCardan:
        for (std::size_t j = 0; j < model.joints().size(); ++j)
          if (model.joints()[j].parent == it.parent && model.joints()[j].child == it.child) cardan[j][it.component] = it.sign * values[i];
        break;
    }
  }
  p.root_position_W = G.transpose() * pelvis_position;
  p.root_orientation_W = Quat(Mat3(G.transpose() * from_cardan_zxy(pelvis_angles) * C.transpose())).normalized();
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    const Joint& joint = model.joints()[j];
    if (joint.type != JointType::kBall) continue;
    joint_angles(model, joint, C * from_cardan_zxy(cardan[j]) * C.transpose(), p.q.data() + joint.first_dof);
  }
  return p;
}

void OpenSimCoordinates::forces(const SegmentPoses& sp, const double* joint_torque_W, const double* tau, const Vec3& residual_force_W,
                                const Vec3& residual_torque_W, double* out) const {
  const Mat3& C = opensim_axes();
  const Mat3& G = ground_from_world();
  const auto root = static_cast<std::size_t>(model_->root_segment());
  // Pelvis: the residual torque on the rate axes of its Cardan angles in the ground, the force in the ground.
  const Mat3 pelvis_axes_W = G.transpose() * cardan_rate_axes(cardan_zxy(G * sp.R_W[root] * C));
  const Vec3 residual_force_G = G * residual_force_W;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    switch (it.kind) {
      case Kind::kPelvisRotation:
        out[i] = pelvis_axes_W.col(it.component).dot(residual_torque_W);
        break;
      case Kind::kPelvisTranslation:
        out[i] = residual_force_G[it.component];
        break;
      case Kind::kDof:
        out[i] = tau[it.dof];
        break;
      case Kind::kCardan: {
        const Mat3& R_P = sp.R_W[static_cast<std::size_t>(it.parent)];
        const Mat3 R = C.transpose() * R_P.transpose() * sp.R_W[static_cast<std::size_t>(it.child)] * C;
        const Vec3 axis_W = R_P * C * cardan_rate_axes(cardan_zxy(R)).col(it.component);
        const Eigen::Map<const Vec3> T(joint_torque_W + 3 * it.torque_joint);
        out[i] = it.sign * axis_W.dot(T);
        break;
      }
    }
  }
}

}  // namespace hdm
