#include "hdm/model/bvh_motion.h"

#include <functional>

#include "hdm/core/error.h"
#include "hdm/io/axes.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/opensim_coordinates.h"

namespace hdm {

namespace {

constexpr double kCm = 100.0;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// The file's (y-up) axes from the world's (z-up) ones.
Mat3 file_from_world() { return R_world_from_file(UpAxis::kY).transpose(); }

const std::vector<std::string> kRootChannels{"Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"};
const std::vector<std::string> kJointChannels{"Zrotation", "Xrotation", "Yrotation"};

}  // namespace

BvhMotion bvh_from_track(const BodyModel& model, const PoseTrack& track) {
  const Mat3 C = file_from_world();
  BvhMotion m;
  m.frame_time_s = track.dt();
  // The hierarchy, with each model joint's node index.
  std::vector<int> node_of_joint(model.joints().size(), -1);
  m.joints.push_back({model.segments()[static_cast<std::size_t>(model.root_segment())].name, -1, Vec3::Zero(), kRootChannels, false});
  // Depth first from the root, each segment's joints in order, an End Site after a leaf's joint.
  std::function<void(int, int)> add = [&](int segment, int parent_node) {
    const Segment& seg = model.segments()[static_cast<std::size_t>(segment)];
    const Vec3 origin = seg.parent_joint >= 0 ? model.joints()[static_cast<std::size_t>(seg.parent_joint)].anchor_child_S : Vec3::Zero();
    for (int ji : seg.child_joints) {
      const Joint& j = model.joints()[static_cast<std::size_t>(ji)];
      node_of_joint[static_cast<std::size_t>(ji)] = static_cast<int>(m.joints.size());
      m.joints.push_back({j.name, parent_node, kCm * (C * (j.anchor_parent_S - origin)), kJointChannels, false});
      add(j.child, node_of_joint[static_cast<std::size_t>(ji)]);
    }
    if (seg.child_joints.empty() && seg.parent_joint >= 0)
      m.joints.push_back({seg.name + "_end", parent_node, kCm * (C * (-2.0 * origin)), {}, true});
  };
  add(model.root_segment(), 0);
  m.values.resize(track.frames(), m.channel_count());
  for (int k = 0; k < track.frames(); ++k) {
    const Pose& p = track.poses[static_cast<std::size_t>(k)];
    const Vec3 pos = kCm * (C * p.root_position_W);
    const Vec3 root = cardan_zxy(C * p.root_orientation_W.toRotationMatrix() * C.transpose()) * kDeg;
    m.values.row(k).head<6>() << pos.x(), pos.y(), pos.z(), root.x(), root.y(), root.z();
    for (std::size_t ji = 0; ji < model.joints().size(); ++ji) {
      const Joint& j = model.joints()[ji];
      const Vec3 a = cardan_zxy(C * joint_rotation(model, j, p.q.data() + j.first_dof) * C.transpose()) * kDeg;
      m.values.row(k).segment<3>(m.first_channel(node_of_joint[ji])) = a;
    }
  }
  return m;
}

PoseTrack track_from_bvh(const BodyModel& model, const BvhMotion& bvh, const std::string& name) {
  const Mat3 C = file_from_world();
  const std::string& root_name = model.segments()[static_cast<std::size_t>(model.root_segment())].name;
  if (bvh.joints.empty() || bvh.joints.front().name != root_name)
    fail("{}: the BVH's root is '{}', not the model's root segment '{}'; hdm reads back the BVH files it writes (hdm export-motion) "
         "for the model they were written with",
         name, bvh.joints.empty() ? std::string() : bvh.joints.front().name, root_name);
  // Each model joint's node, and its parent node's check.
  std::vector<int> node(model.joints().size(), -1);
  for (std::size_t ji = 0; ji < model.joints().size(); ++ji) {
    const Joint& j = model.joints()[ji];
    node[ji] = bvh.find(j.name);
    if (node[ji] < 0) fail("{}: the model's joint '{}' is not in the BVH", name, j.name);
    const Segment& parent = model.segments()[static_cast<std::size_t>(j.parent)];
    const std::string expected =
        parent.parent_joint >= 0 ? model.joints()[static_cast<std::size_t>(parent.parent_joint)].name : root_name;
    const int pn = bvh.joints[static_cast<std::size_t>(node[ji])].parent;
    if (pn < 0 || bvh.joints[static_cast<std::size_t>(pn)].name != expected)
      fail("{}: joint '{}' hangs from '{}' in the BVH but from '{}' in the model", name, j.name,
           pn < 0 ? std::string("nothing") : bvh.joints[static_cast<std::size_t>(pn)].name, expected);
  }
  PoseTrack track;
  track.rate_hz = 1.0 / bvh.frame_time_s;
  const BvhJoint& root = bvh.joints.front();
  for (int k = 0; k < bvh.frames(); ++k) {
    Pose p = reference_pose(model);
    const Eigen::RowVectorXd row = bvh.values.row(k);
    Vec3 pos = Vec3::Zero();
    for (std::size_t c = 0; c < root.channels.size(); ++c)
      if (root.channels[c].size() > 1 && root.channels[c].substr(1) == "position") pos[root.channels[c][0] - 'X'] = row[static_cast<Eigen::Index>(c)];
    p.root_position_W = C.transpose() * (pos / kCm);
    p.root_orientation_W = Quat(C.transpose() * bvh_rotation(root.channels, row.data()) * C).normalized();
    for (std::size_t ji = 0; ji < model.joints().size(); ++ji) {
      const Joint& j = model.joints()[ji];
      const BvhJoint& bj = bvh.joints[static_cast<std::size_t>(node[ji])];
      const Mat3 R = C.transpose() * bvh_rotation(bj.channels, row.data() + bvh.first_channel(node[ji])) * C;
      joint_angles(model, j, R, p.q.data() + j.first_dof);
    }
    track.poses.push_back(std::move(p));
  }
  return track;
}

}  // namespace hdm
