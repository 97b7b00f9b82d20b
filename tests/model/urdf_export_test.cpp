// URDF export: well-formed, the chain's masses are the model's, and a forward kinematics of the file
// itself (its joint origins and axes, parsed back) places every segment's centre of mass where hdm does
// for poses the URDF represents exactly: universal and hinge joints at any angle, each ball joint
// turning about one of its axes (a motion in one anatomical plane).
#include "hdm/model/urdf_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "hdm/core/rotation.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "report/xml_check.h"

namespace hdm {
namespace {

struct UrdfJoint {
  std::string name, parent, child;
  Vec3 origin = Vec3::Zero(), axis = Vec3::UnitX();
};

Vec3 parse_vec(const std::string& s) {
  std::istringstream in(s);
  Vec3 v;
  in >> v.x() >> v.y() >> v.z();
  return v;
}

TEST(UrdfExport, TheFilesOwnKinematicsPlaceTheSegmentsAsHdmDoes) {
  const BodyModel model = BodyModel::compile(default_model_spec());
  const std::string urdf = urdf_from_model(model);
  EXPECT_EQ(report::test::xml_problem(urdf.substr(urdf.find("<robot"))), "");
  // Links, masses and the inertial origins (each segment's centre of mass in its link frame).
  const std::regex link_re(R"re(<link name="([^"]+)">\n    <inertial><origin xyz="([^"]+)" rpy="0 0 0"/><mass value="([^"]+)"/>)re");
  std::map<std::string, Vec3> com;
  double mass = 0.0;
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), link_re); it != std::sregex_iterator(); ++it) {
    com[(*it)[1]] = parse_vec((*it)[2]);
    mass += std::stod((*it)[3]);
  }
  EXPECT_EQ(com.size(), model.segments().size());
  EXPECT_NEAR(mass, model.total_mass_kg(), 1e-9);
  const std::regex joint_re(
      R"re(<joint name="([^"]+)" type="revolute">\n    <parent link="([^"]+)"/>\n    <child link="([^"]+)"/>\n    <origin xyz="([^"]+)" rpy="0 0 0"/>\n    <axis xyz="([^"]+)"/>)re");
  std::map<std::string, UrdfJoint> by_child;
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), joint_re); it != std::sregex_iterator(); ++it)
    by_child[(*it)[3]] = {(*it)[1], (*it)[2], (*it)[3], parse_vec((*it)[4]), parse_vec((*it)[5])};
  ASSERT_EQ(static_cast<int>(by_child.size()), model.dof_count());

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Pose pose = reference_pose(model);
    for (const Joint& j : model.joints()) {
      if (j.type == JointType::kBall) {
        const int d = j.first_dof + static_cast<int>(3 * u(rng)) % 3;  // one axis only
        const Dof& dof = model.dofs()[static_cast<std::size_t>(d)];
        pose.q[d] = dof.lo_rad + (dof.hi_rad - dof.lo_rad) * u(rng);
      } else {
        for (int k = 0; k < j.dof_count; ++k) {
          const Dof& dof = model.dofs()[static_cast<std::size_t>(j.first_dof + k)];
          pose.q[j.first_dof + k] = dof.lo_rad + (dof.hi_rad - dof.lo_rad) * u(rng);
        }
      }
    }
    const SegmentPoses sp = forward_kinematics(model, pose);
    const std::size_t root = static_cast<std::size_t>(model.root_segment());
    // The URDF chain from the root link (placed where hdm's pelvis is) to each link.
    std::map<std::string, std::pair<Vec3, Mat3>> placed;
    placed[model.segments()[root].name] = {sp.p_W[root], sp.R_W[root]};
    std::function<std::pair<Vec3, Mat3>(const std::string&)> place = [&](const std::string& link) {
      if (auto it = placed.find(link); it != placed.end()) return it->second;
      const UrdfJoint& j = by_child.at(link);
      const auto [p, R] = place(j.parent);
      const auto dof = model.find_dof(j.name);
      const double angle = dof ? pose.q[*dof] : 0.0;
      const std::pair<Vec3, Mat3> out{p + R * j.origin, R * exp_so3(j.axis * angle)};
      placed[link] = out;
      return out;
    };
    for (std::size_t s = 0; s < model.segments().size(); ++s) {
      const auto [p, R] = place(model.segments()[s].name);
      const Vec3 c = p + R * com.at(model.segments()[s].name);
      worst = std::max(worst, (c - sp.p_W[s]).norm());
      worst = std::max(worst, (R - sp.R_W[s]).norm());
    }
  }
  std::printf("URDF chain against hdm's forward kinematics over 100 poses it represents exactly: within %.2e (m, and rotation)\n", worst);
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace hdm
