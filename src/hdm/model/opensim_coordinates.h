#pragma once
// OpenSim-compatible coordinates of the default body's poses (docs/model.md, "OpenSim coordinates"):
// the names, signs and rotation sequences of OpenSim's gait2392 and Rajagopal models, so that angles
// and moments can be laid beside OpenSim's IK and ID results.
//
// Frames. OpenSim's ground and body frames have x forward, y up, z to the right. The ground is the
// y-up file frame every hdm writer of OpenSim files uses (io/axes.h: p_G = R_WF^T p_W). Each segment's
// OpenSim-style frame is its hdm frame (parallel to the world in the reference pose, facing +y) with
// its axes relabelled: x_os = +y, y_os = +z, z_os = +x. The reference pose (standing upright, every
// DOF zero) therefore reads 0 at every coordinate but pelvis_rotation, which is the heading in the lab.
//
// Three-DOF joints are body-fixed Z-X-Y Cardan sequences of the child's OpenSim frame relative to the
// parent's, as OpenSim's CustomJoints for the pelvis, hip, back and shoulder: R = Rz(q1) Rx(q2) Ry(q3),
// with the left side's second and third axes negated (OpenSim's hip_l: 0 0 1, -1 0 0, 0 -1 0), so
// that every name means the same motion on both sides. OpenSim's one torso segment is hdm's upper
// torso (lumbar_* = pelvis -> upper_torso, across hdm's sacral and lumbar joints), and its arm hangs
// from the torso (arm_* = upper_torso -> upper_arm, across hdm's clavicle and shoulder). Knee, ankle,
// subtalar, mtp, elbow, forearm and wrist coordinates are hdm's own DOF, which are the same motion
// about the same segment pairs: knee_angle = knee_flexion (+ flexion, as in Rajagopal; gait2392's
// knee_angle is its negative), ankle_angle = ankle_dorsiflexion, subtalar_angle = ankle_inversion,
// mtp_angle = tarsal_dorsiflexion, elbow_flex = elbow_flexion, pro_sup = elbow_pronation (+ pronation),
// wrist_flex = wrist_flexion, wrist_dev = wrist_deviation (+ radial deviation).
//
// hdm's body has more than OpenSim's models: after OpenSim's coordinates come those that complete it, so
// that the coordinates place every segment (and an exported .osim model, model/osim_export.h, replays
// angles.mot exactly): each ball joint that no Cardan coordinate above spans on its own (sacral, lumbar,
// thoracic, cervical, clavicle, shoulder) as Z-X-Y Cardan angles of its child relative to its parent,
// named "<joint>_rz", "<joint>_rx", "<joint>_ry" ("clavicle_rz_r": the side stays last), left sides
// mirrored as above; and each DOF of another joint that none above is (knee_rotation_r/l), by its hdm
// name. OpenSim's own coordinates are the first standard_count().
//
// Generalized forces ("<coordinate>_moment", "<translation>_force", as OpenSim's ID writes them): for
// a Cardan coordinate, the net joint torque on the child projected on that coordinate's rate axis
// (so that sum(moment * rate) is the joint's power); the lumbar moments take the torque hdm's sacral
// joint carries (pelvis to everything above it), the arm moments the shoulder's; for a one-to-one DOF,
// hdm's generalized torque; for the pelvis, the residual wrench on the pelvis.
#include <string>
#include <string_view>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

// Which names, signs and sequences angle and moment files carry.
enum class CoordinateConvention {
  kHdm,      // hdm's DOF (docs/model.md), pelvis translations in the z-up world
  kOpenSim,  // OpenSim's gait2392 / Rajagopal coordinates, y-up ground
};
// "hdm" or "opensim"; throws hdm::Error naming `where` otherwise.
CoordinateConvention parse_coordinate_convention(std::string_view text, std::string_view where = "--coordinates");
std::string_view to_string(CoordinateConvention convention);
// The same, and for "opensim" the check that `model` has what the coordinates need (OpenSimCoordinates'
// error otherwise), so that a run refuses before any computing.
CoordinateConvention coordinate_convention_for(const BodyModel& model, std::string_view text, std::string_view where);

// Columns: OpenSim's axes (x forward, y up, z right) in an hdm segment or world frame, so that a
// vector's OpenSim-style components are C^T v (the relabelling the header describes).
const Mat3& opensim_axes();

// Z-X-Y Cardan angles (a, b, c) of R = Rz(a) Rx(b) Ry(c); b in [-pi/2, pi/2] (gimbal lock at |b| = pi/2).
Vec3 cardan_zxy(const Mat3& R);
Mat3 from_cardan_zxy(const Vec3& angles);

class OpenSimCoordinates {
 public:
  // Throws hdm::Error naming what is missing when the model lacks a segment, joint or DOF the
  // coordinates need (the default model's names: pelvis, upper_torso, thigh_r, knee_flexion_r, ...).
  explicit OpenSimCoordinates(const BodyModel& model);

  [[nodiscard]] int size() const { return static_cast<int>(items_.size()); }
  // OpenSim's gait2392/Rajagopal coordinates come first; the rest complete hdm's body.
  [[nodiscard]] int standard_count() const { return standard_count_; }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  [[nodiscard]] bool is_translation(int i) const;
  // "<name>_moment" for rotations, "<name>_force" for translations.
  [[nodiscard]] std::string force_name(int i) const;

  // The coordinates of placed segments and their pose: rad, and m in the OpenSim ground (y up).
  void coordinates(const Pose& pose, const SegmentPoses& segments, double* out) const;
  // The pose of coordinate values (rad, m; in names() order), the inverse of coordinates(): the pelvis
  // from its six, each joint from its own coordinates (a ball joint from its Z-X-Y Cardan angles,
  // through joint_angles). OpenSim's lumbar_* and arm_* are not read: the completing coordinates
  // carry what they span.
  [[nodiscard]] Pose pose(const double* values) const;

  // Their generalized forces (N m, N) for one inverse-dynamics step: `joint_torque_W` holds 3 values
  // per joint (the net torque on the child about the joint centre, world frame), `tau` the DOF's
  // generalized torques, and the residual wrench on the pelvis (world frame).
  void forces(const SegmentPoses& segments, const double* joint_torque_W, const double* tau, const Vec3& residual_force_W,
              const Vec3& residual_torque_W, double* out) const;

  // What a coordinate is made of.
  enum class Kind { kPelvisRotation, kPelvisTranslation, kCardan, kDof };
  struct Item {
    Kind kind = Kind::kDof;
    int component = 0;  // Cardan: 0 = Z, 1 = X, 2 = Y; pelvis translation: x, y, z of the ground
    double sign = 1.0;
    int parent = -1, child = -1;  // segments (Cardan)
    int torque_joint = -1;        // the hdm joint whose torque the coordinate's moment projects (Cardan)
    int dof = -1;                 // hdm DOF (kDof)
  };
  [[nodiscard]] const Item& item(int i) const { return items_[static_cast<std::size_t>(i)]; }

 private:
  const BodyModel* model_;
  int standard_count_ = 0;
  std::vector<Item> items_;
  std::vector<std::string> names_;
};

}  // namespace hdm
