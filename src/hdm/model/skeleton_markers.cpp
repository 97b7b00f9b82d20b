#include "hdm/model/skeleton_markers.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"

namespace hdm {

namespace {

// Each body segment, the joint at its far end ("" for an end segment), and the bone names that carry
// it, in the order tried: CMU's ASF, hdm's own BVH (a joint named as the hdm joint turns its child
// segment), the CMU-BVH conversions and Mixamo-style rigs.
struct SegmentBones {
  const char* segment;
  const char* distal_joint;
  std::vector<const char*> bones;
};

const std::vector<SegmentBones>& segment_bones() {
  static const std::vector<SegmentBones> table = {
      {"pelvis", "", {"root", "pelvis", "Hips", "hip", "Pelvis"}},
      {"lower_torso", "lumbar", {"lowerback", "sacral", "LowerBack", "Spine", "abdomen"}},
      {"upper_torso", "thoracic", {"thorax", "lumbar", "Spine1", "Spine2", "Chest", "chest"}},
      {"neck", "cervical", {"lowerneck", "thoracic", "Neck", "neck"}},
      {"head", "", {"head", "cervical", "Head"}},
      {"collar_r", "shoulder_r", {"rclavicle", "clavicle_r", "RightShoulder", "rCollar"}},
      {"collar_l", "shoulder_l", {"lclavicle", "clavicle_l", "LeftShoulder", "lCollar"}},
      {"upper_arm_r", "elbow_r", {"rhumerus", "shoulder_r", "RightArm", "rShldr"}},
      {"upper_arm_l", "elbow_l", {"lhumerus", "shoulder_l", "LeftArm", "lShldr"}},
      {"forearm_r", "wrist_r", {"rradius", "elbow_r", "RightForeArm", "rForeArm"}},
      {"forearm_l", "wrist_l", {"lradius", "elbow_l", "LeftForeArm", "lForeArm"}},
      {"hand_r", "", {"rhand", "wrist_r", "RightHand", "rHand"}},
      {"hand_l", "", {"lhand", "wrist_l", "LeftHand", "lHand"}},
      {"thigh_r", "knee_r", {"rfemur", "hip_r", "RightUpLeg", "rThigh"}},
      {"thigh_l", "knee_l", {"lfemur", "hip_l", "LeftUpLeg", "lThigh"}},
      {"shank_r", "ankle_r", {"rtibia", "knee_r", "RightLeg", "rShin"}},
      {"shank_l", "ankle_l", {"ltibia", "knee_l", "LeftLeg", "lShin"}},
      {"heel_r", "tarsal_r", {"rfoot", "ankle_r", "RightFoot", "rFoot"}},
      {"heel_l", "tarsal_l", {"lfoot", "ankle_l", "LeftFoot", "lFoot"}},
      {"toes_r", "", {"rtoes", "tarsal_r", "RightToeBase", "RightToe"}},
      {"toes_l", "", {"ltoes", "tarsal_l", "LeftToeBase", "LeftToe"}},
  };
  return table;
}

const SegmentBones* table_entry(std::string_view segment) {
  for (const SegmentBones& e : segment_bones())
    if (segment == e.segment) return &e;
  return nullptr;
}

// The length units a BVH file may be in: m, cm, mm, inches, and the Acclaim unit of CMU's skeletons
// (1/0.45 inch), which CMU's BVH conversions keep.
constexpr double kBvhUnits[] = {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45};

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  return v.norm() > 1e-9 ? Vec3(v.normalized()) : fallback;
}

}  // namespace

int SkeletonMotion::find(std::string_view bone) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == bone) return static_cast<int>(i);
  return -1;
}

SkeletonMotion skeleton_motion(const AsfSkeleton& s, const AmcMotion& amc, double rate_hz) {
  SkeletonMotion m;
  m.rate_hz = rate_hz;
  const AsfPose rest = asf_pose(s, nullptr, 0);
  m.bones.push_back({"root", -1, rest.root_position, rest.root_position});
  for (std::size_t b = 0; b < s.bones.size(); ++b) m.bones.push_back({s.bones[b].name, s.bones[b].parent + 1, rest.start[b], rest.end[b]});
  const int frames = static_cast<int>(amc.frames.size());
  m.start.resize(static_cast<std::size_t>(frames));
  m.R.resize(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const AsfPose p = asf_pose(s, &amc, f);
    auto& start = m.start[static_cast<std::size_t>(f)];
    auto& R = m.R[static_cast<std::size_t>(f)];
    start.push_back(p.root_position);
    R.push_back(p.root_R);
    start.insert(start.end(), p.start.begin(), p.start.end());
    R.insert(R.end(), p.R.begin(), p.R.end());
  }
  return m;
}

SkeletonMotion skeleton_motion(const BvhMotion& bvh, double length_to_m) {
  SkeletonMotion m;
  m.rate_hz = 1.0 / bvh.frame_time_s;
  // Bones are the non-End-Site joints; each ends at its first child (joint or End Site).
  std::vector<int> bone_of(bvh.joints.size(), -1);
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    if (bvh.joints[j].end_site) continue;
    bone_of[j] = static_cast<int>(m.bones.size());
    const int parent = bvh.joints[j].parent;
    m.bones.push_back({bvh.joints[j].name, parent >= 0 ? bone_of[static_cast<std::size_t>(parent)] : -1, Vec3::Zero(), Vec3::Zero()});
  }
  auto place = [&](const double* values, std::vector<Vec3>& pos, std::vector<Mat3>& rot) {
    pos.assign(bvh.joints.size(), Vec3::Zero());
    rot.assign(bvh.joints.size(), Mat3::Identity());
    int channel = 0;
    for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
      const BvhJoint& joint = bvh.joints[j];
      const int parent = joint.parent;
      Vec3 t = joint.offset;
      std::vector<std::string> rotations;
      std::vector<double> angles;
      for (const std::string& c : joint.channels) {
        const double v = values != nullptr ? values[channel] : 0.0;
        ++channel;
        if (c.size() > 1 && c.substr(1) == "position")
          t[c[0] - 'X'] += v;
        else {
          rotations.push_back(c);
          angles.push_back(v);
        }
      }
      const Mat3 R_local = rotations.empty() ? Mat3::Identity() : bvh_rotation(rotations, angles.data());
      const Vec3 p_parent = parent >= 0 ? pos[static_cast<std::size_t>(parent)] : Vec3::Zero();
      const Mat3 R_parent = parent >= 0 ? rot[static_cast<std::size_t>(parent)] : Mat3::Identity();
      pos[j] = p_parent + R_parent * (t * length_to_m);
      rot[j] = R_parent * R_local;
    }
  };
  std::vector<Vec3> pos;
  std::vector<Mat3> rot;
  place(nullptr, pos, rot);
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    if (bone_of[j] < 0) continue;
    SkeletonBone& b = m.bones[static_cast<std::size_t>(bone_of[j])];
    b.rest_start = b.rest_end = pos[j];
    for (std::size_t c = j + 1; c < bvh.joints.size(); ++c)
      if (bvh.joints[c].parent == static_cast<int>(j)) {
        b.rest_end = pos[c];
        break;
      }
  }
  const Eigen::Index frames = bvh.values.rows();
  m.start.resize(static_cast<std::size_t>(frames));
  m.R.resize(static_cast<std::size_t>(frames));
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = bvh.values;
  for (Eigen::Index f = 0; f < frames; ++f) {
    place(rows.row(f).data(), pos, rot);
    for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
      if (bone_of[j] < 0) continue;
      m.start[static_cast<std::size_t>(f)].push_back(pos[j]);
      m.R[static_cast<std::size_t>(f)].push_back(rot[j]);
    }
  }
  return m;
}

double guess_bvh_length_to_m(const BvhMotion& bvh) {
  const SkeletonMotion rest = skeleton_motion(BvhMotion{bvh.joints, 1.0, Eigen::MatrixXd::Zero(0, bvh.channel_count())}, 1.0);
  Vec3 min = Vec3::Constant(1e300), max = Vec3::Constant(-1e300);
  for (const SkeletonBone& b : rest.bones)
    for (const Vec3& p : {b.rest_start, b.rest_end}) {
      min = min.cwiseMin(p);
      max = max.cwiseMax(p);
    }
  const double extent = (max - min).maxCoeff();  // the standing height or the arm span, whichever axis
  if (!(extent > 0)) return 1.0;
  double best = 1.0, best_error = 1e300;
  for (const double unit : kBvhUnits) {
    const double error = std::abs(std::log(extent * unit / 1.7));
    if (error < best_error) {
      best = unit;
      best_error = error;
    }
  }
  return best;
}

std::vector<int> match_segments_to_bones(const BodyModel& model, const SkeletonMotion& motion, const std::string& name) {
  std::vector<int> bone(model.segments().size(), -1);
  std::vector<std::string> missing;
  for (std::size_t s = 0; s < model.segments().size(); ++s) {
    const SegmentBones* e = table_entry(model.segments()[s].name);
    if (e == nullptr) continue;
    for (const char* candidate : e->bones) {
      bone[s] = motion.find(candidate);
      if (bone[s] >= 0) break;
    }
  }
  for (const char* required : {"pelvis", "thigh_r", "thigh_l", "shank_r", "shank_l", "heel_r", "heel_l"}) {
    const auto s = model.find_segment(required);
    if (!s || bone[static_cast<std::size_t>(*s)] < 0) {
      const SegmentBones* e = table_entry(required);
      missing.push_back(fmt::format("{} (a bone named {})", required, fmt::join(e->bones, " or ")));
    }
  }
  if (!missing.empty()) {
    std::vector<std::string> names;
    for (const SkeletonBone& b : motion.bones) names.push_back(b.name);
    fail(
        "{}: no bone of the skeleton carries the body's {}; its bones are {}. hdm knows CMU's ASF names, its own BVH joints and "
        "the CMU-BVH/Mixamo names",
        name, fmt::join(missing, ", "), fmt::join(names, ", "));
  }
  return bone;
}

Trial virtual_marker_trial(const BodyModel& model, const SkeletonMotion& motion, UpAxis up, const std::string& source) {
  const std::vector<int> bone = match_segments_to_bones(model, motion, source);
  auto bone_of = [&](const char* segment) {
    const auto s = model.find_segment(segment);
    return s ? bone[static_cast<std::size_t>(*s)] : -1;
  };
  const SkeletonBone& thigh_r = motion.bones[static_cast<std::size_t>(bone_of("thigh_r"))];
  const SkeletonBone& thigh_l = motion.bones[static_cast<std::size_t>(bone_of("thigh_l"))];
  // The skeleton's anatomical axes at rest: up from the hips to the head (or the highest point), right
  // from the left hip to the right.
  const Vec3 hips = 0.5 * (thigh_r.rest_start + thigh_l.rest_start);
  Vec3 top = hips;
  const int head = bone_of("head") >= 0 ? bone_of("head") : bone_of("upper_torso");
  if (head >= 0) {
    top = motion.bones[static_cast<std::size_t>(head)].rest_end;
  } else {
    for (const SkeletonBone& b : motion.bones)
      if ((b.rest_end - hips).norm() > (top - hips).norm()) top = b.rest_end;
  }
  const Vec3 upward = unit_or(top - hips, Vec3::UnitY());
  Vec3 right = thigh_r.rest_start - thigh_l.rest_start;
  right = unit_or(right - upward * right.dot(upward), upward.unitOrthogonal());
  Mat3 A;  // columns: hdm's reference axes (x right, y forward, z up) in the skeleton's file frame
  A.col(0) = right;
  A.col(2) = upward;
  A.col(1) = upward.cross(right);

  // hdm's reference pose: segment frames aligned with the world, whose axes are anatomical.
  const SegmentPoses ref = forward_kinematics(model, reference_pose(model));
  auto joint_centre = [&](int j) {
    const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    return Vec3(ref.p_W[static_cast<std::size_t>(joint.child)] + ref.R_W[static_cast<std::size_t>(joint.child)] * joint.anchor_child_S);
  };
  const int root = model.root_segment();
  Vec3 hdm_hips = Vec3::Zero();
  {
    const auto tr = model.find_segment("thigh_r"), tl = model.find_segment("thigh_l");
    hdm_hips = 0.5 * (joint_centre(model.segments()[static_cast<std::size_t>(*tr)].parent_joint) +
                      joint_centre(model.segments()[static_cast<std::size_t>(*tl)].parent_joint));
  }

  struct Attachment {
    int bone = -1;
    Vec3 local = Vec3::Zero();  // from the bone's start, in its rest orientation (file frame, m)
    std::string name;
  };
  std::vector<Attachment> attached;
  std::vector<std::string> skipped;
  for (const Marker& mk : model.markers()) {
    const auto s = static_cast<std::size_t>(mk.segment);
    const int b = bone[s];
    if (b < 0) {
      skipped.push_back(mk.name);
      continue;
    }
    const SkeletonBone& sb = motion.bones[static_cast<std::size_t>(b)];
    const Vec3 m_ref = ref.p_W[s] + ref.R_W[s] * mk.offset_S;
    Vec3 rest;
    if (mk.segment == root) {
      rest = hips + A * (m_ref - hdm_hips);
    } else {
      const Segment& seg = model.segments()[s];
      const Vec3 p0 = joint_centre(seg.parent_joint);
      Vec3 p1 = p0 + 2.0 * (ref.p_W[s] - p0);
      const SegmentBones* e = table_entry(seg.name);
      if (e != nullptr && *e->distal_joint != '\0') {
        const auto dj = model.find_joint(e->distal_joint);
        if (dj) p1 = joint_centre(*dj);
      }
      const double L_S = std::max((p1 - p0).norm(), 1e-6);
      const Vec3 u_S = A * unit_or(p1 - p0, Vec3::UnitZ());
      double L_B = (sb.rest_end - sb.rest_start).norm();
      const Vec3 u_B = L_B > 1e-6 ? Vec3((sb.rest_end - sb.rest_start) / L_B) : u_S;
      if (L_B <= 1e-6) L_B = L_S;
      const Mat3 Q = Eigen::Quaterniond::FromTwoVectors(u_S, u_B).toRotationMatrix();
      const Vec3 v = A * (m_ref - p0);
      const double along = v.dot(u_S);
      rest = sb.rest_start + along * (L_B / L_S) * u_B + Q * (v - along * u_S);
    }
    attached.push_back({b, rest - sb.rest_start, mk.name});
  }
  if (attached.empty()) fail("{}: none of the model's markers is on a segment the skeleton carries", source);

  Trial t;
  t.source_path = source;
  MarkerData& md = t.markers;
  md.rate_hz = motion.rate_hz;
  for (const Attachment& a : attached) md.labels.push_back(a.name);
  const Mat3 R_WF = R_world_from_file(up == UpAxis::kAuto ? UpAxis::kY : up);
  md.positions_W.reserve(static_cast<std::size_t>(motion.frames()) * attached.size());
  for (int f = 0; f < motion.frames(); ++f)
    for (const Attachment& a : attached) {
      const auto b = static_cast<std::size_t>(a.bone);
      md.positions_W.push_back(R_WF * (motion.start[static_cast<std::size_t>(f)][b] + motion.R[static_cast<std::size_t>(f)][b] * a.local));
    }
  t.metadata["format"] = "virtual markers on a skeleton";
  t.metadata["markers"] = fmt::format("the {} markers of model '{}' placed on the skeleton's bones (hdm model/skeleton_markers.h)",
                                      attached.size(), model.name());
  t.metadata["up_axis"] = up == UpAxis::kZ ? "z (as given)" : "y (the skeleton formats' convention)";
  t.metadata["file_units"] = "m (virtual markers)";
  if (!skipped.empty()) t.metadata["markers_without_bone"] = fmt::format("{}", fmt::join(skipped, " "));
  return t;
}

namespace {

std::string find_asf(const std::string& amc_path) {
  namespace fs = std::filesystem;
  const fs::path amc(amc_path);
  const fs::path dir = amc.has_parent_path() ? amc.parent_path() : fs::path(".");
  std::vector<std::string> tried;
  const std::string stem = amc.stem().string();
  auto candidate = [&](const std::string& s) {
    const fs::path p = dir / (s + ".asf");
    tried.push_back(p.string());
    return fs::exists(p) ? p.string() : std::string();
  };
  if (std::string p = candidate(stem); !p.empty()) return p;
  if (const auto us = stem.rfind('_'); us != std::string::npos && us > 0)
    if (std::string p = candidate(stem.substr(0, us)); !p.empty()) return p;
  std::vector<std::string> all;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".asf") all.push_back(e.path().string());
  if (all.size() == 1) return all.front();
  fail("{}: an AMC motion needs its ASF skeleton; none of {} exists{}: give it with --skeleton FILE.asf", amc_path, fmt::join(tried, ", "),
       all.empty() ? std::string(" and the folder has no .asf") : fmt::format(" and the folder has {} .asf files", all.size()));
}

const BodyModel& builtin_body() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

}  // namespace

Trial read_amc_trial(const std::string& amc_path, const std::string& skeleton_path, double amc_rate_hz, UpAxis up) {
  if (!(amc_rate_hz > 0)) fail("{}: the AMC rate must be positive (got {} Hz)", amc_path, amc_rate_hz);
  const std::string asf_path = skeleton_path.empty() ? find_asf(amc_path) : skeleton_path;
  const AsfSkeleton skeleton = read_asf(asf_path);
  const AmcMotion motion = read_amc(amc_path, skeleton);
  Trial t = virtual_marker_trial(builtin_body(), skeleton_motion(skeleton, motion, amc_rate_hz), up, amc_path);
  t.metadata["format"] = "AMC (Acclaim motion), virtual markers on its ASF skeleton";
  t.metadata["skeleton"] = asf_path;
  t.metadata["rate"] = fmt::format("{} Hz (AMC files have none; --amc-rate)", amc_rate_hz);
  return t;
}

Trial read_bvh_trial(const std::string& bvh_path, UpAxis up) {
  const BvhMotion bvh = read_bvh(bvh_path);
  const double to_m = guess_bvh_length_to_m(bvh);
  Trial t = virtual_marker_trial(builtin_body(), skeleton_motion(bvh, to_m), up, bvh_path);
  t.metadata["format"] = "BVH, virtual markers on its skeleton";
  t.metadata["units"] = fmt::format("1 file unit = {} m (the unit that makes the skeleton's rest height or span nearest 1.7 m)", to_m);
  return t;
}

}  // namespace hdm
