// The OpenSim export (model/osim_export.h) placed by hdm's own .osim reader (model/osim_model.h, which
// places OpenSim's own subject01 model on its IK markers: osim_model_test.cpp): at 100 random poses,
// given the OpenSim coordinates of each pose, every body and marker lands where hdm's forward
// kinematics puts it, to 1e-6 m; masses and inertias are hdm's; and the file uses only the elements
// OpenSim 4 itself writes in its models (a schema taken from OpenSim's files, there being no .osim XSD).
#include "hdm/model/osim_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <set>

#include "hdm/core/error.h"
#include "hdm/io/axes.h"
#include "hdm/io/xml_tree.h"
#include "hdm/model/default_model.h"
#include "hdm/model/opensim_coordinates.h"
#include "hdm/model/osim_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

Pose random_pose(std::mt19937& rng) {
  Pose p = reference_pose(model());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < model().dof_count(); ++i) {
    const Dof& d = model().dofs()[static_cast<std::size_t>(i)];
    p.q[i] = d.lo_rad + (d.hi_rad - d.lo_rad) * u(rng);
  }
  p.root_position_W = Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 0.5 + u(rng));
  p.root_orientation_W = Quat(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  return p;
}

// The osim model's coordinate values of a pose, by name from OpenSimCoordinates.
std::vector<double> osim_values(const OsimModel& osim, const Pose& pose) {
  const OpenSimCoordinates map(model());
  std::vector<double> all(static_cast<std::size_t>(map.size()));
  map.coordinates(pose, forward_kinematics(model(), pose), all.data());
  std::vector<double> v(osim.coordinates().size(), 0.0);
  for (int i = 0; i < map.size(); ++i) {
    const int c = osim.find_coordinate(map.names()[static_cast<std::size_t>(i)]);
    if (c >= 0) v[static_cast<std::size_t>(c)] = all[static_cast<std::size_t>(i)];
  }
  return v;
}

TEST(OsimExport, RandomPosesPlaceEveryBodyAndMarkerAsHdmDoes) {
  const OsimModel osim = OsimModel::parse(osim_from_model(model()), "export.osim");
  ASSERT_EQ(osim.bodies().size(), model().segments().size());
  ASSERT_EQ(osim.markers().size(), model().markers().size());
  // Every OpenSim coordinate of the model but OpenSim's lumbar_extension/bending/rotation and arm_*
  // (which span two hdm joints) is one of the file's, and the file has no other.
  const OpenSimCoordinates map(model());
  std::set<std::string> expected;
  for (const std::string& n : map.names())
    if (!n.starts_with("arm_") && n != "lumbar_extension" && n != "lumbar_bending" && n != "lumbar_rotation") expected.insert(n);
  std::set<std::string> got;
  for (const OsimCoordinate& c : osim.coordinates()) got.insert(c.name);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(osim.coordinates().size(), 6u + static_cast<std::size_t>(model().dof_count()));

  const Mat3 R_WG = R_world_from_file(UpAxis::kY);
  Mat3 C;
  C << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  std::mt19937 rng(2024);
  double worst_p = 0, worst_R = 0;
  for (int k = 0; k < 100; ++k) {
    const Pose pose = random_pose(rng);
    const SegmentPoses sp = forward_kinematics(model(), pose);
    const OsimPlacement placed = osim.place(osim_values(osim, pose));
    for (std::size_t s = 0; s < sp.p_W.size(); ++s) {
      const int b = osim.find_body(model().segments()[s].name);
      ASSERT_GE(b, 0);
      worst_p = std::max(worst_p, (R_WG * placed.p_G[static_cast<std::size_t>(b)] - sp.p_W[s]).norm());
      worst_R = std::max(worst_R, (R_WG * placed.R_G[static_cast<std::size_t>(b)] * C.transpose() - sp.R_W[s]).norm());
    }
    const std::vector<Vec3> hdm = marker_positions(model(), sp);
    const std::vector<Vec3> os = osim.marker_positions(placed);
    for (std::size_t m = 0; m < hdm.size(); ++m) worst_p = std::max(worst_p, (R_WG * os[m] - hdm[m]).norm());
  }
  std::printf(".osim export at 100 random poses: bodies and markers within %.2e m, orientations within %.2e\n", worst_p, worst_R);
  EXPECT_LT(worst_p, 1e-6);
  EXPECT_LT(worst_R, 1e-6);
}

TEST(OsimExport, MassesAndInertiasAreHdms) {
  const OsimModel osim = OsimModel::parse(osim_from_model(model()), "export.osim");
  Mat3 C;
  C << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  double total = 0;
  for (const Segment& s : model().segments()) {
    const OsimBody& b = osim.bodies()[static_cast<std::size_t>(osim.find_body(s.name))];
    EXPECT_DOUBLE_EQ(b.mass_kg, s.mass.mass_kg) << s.name;
    EXPECT_LT((C * b.inertia * C.transpose() - s.mass.inertia_kg_m2).norm(), 1e-15) << s.name;
    EXPECT_EQ(b.mass_center, Vec3::Zero());
    total += b.mass_kg;
  }
  EXPECT_NEAR(total, model().total_mass_kg(), 1e-9);
  EXPECT_NEAR(osim.gravity().y(), -9.81, 1e-12);  // the ground is y up
  // The defaults stand the model on the floor facing +x; the ranges are the DOF's.
  const OsimPlacement standing = osim.place(osim.default_values());
  double lowest = 1e9;
  for (const Vec3& p : standing.p_G) lowest = std::min(lowest, p.y());
  EXPECT_GT(lowest, 0.0);
  const OsimCoordinate& knee = osim.coordinates()[static_cast<std::size_t>(osim.find_coordinate("knee_angle_r"))];
  EXPECT_NEAR(knee.range_hi, model().dofs()[static_cast<std::size_t>(*model().find_dof("knee_flexion_r"))].hi_rad, 1e-12);
  const OsimCoordinate& hip = osim.coordinates()[static_cast<std::size_t>(osim.find_coordinate("hip_flexion_l"))];
  EXPECT_NEAR(hip.range_hi, model().dofs()[static_cast<std::size_t>(*model().find_dof("hip_flexion_l"))].hi_rad, 1e-12);
}

// Every element path of the export (Model/BodySet/objects/Body/mass, ...) is one OpenSim 4 writes in
// its own gait2354 model, but the analytic shapes, which that model (meshes only) does not use.
TEST(OsimExport, UsesOnlyTheElementsOpenSim4Writes) {
  HDM_SHARED_FILE_OR_SKIP(reference, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody.osim");
  auto paths = [](const XmlElement& root) {
    std::set<std::string> out;
    const std::function<void(const XmlElement&, const std::string&)> walk = [&](const XmlElement& e, const std::string& prefix) {
      const std::string p = prefix + "/" + e.name;
      out.insert(p);
      for (const auto& c : e.children) walk(*c, p);
    };
    walk(root, "");
    return out;
  };
  const std::set<std::string> opensim = paths(*read_xml(reference));
  const std::set<std::string> ours = paths(*parse_xml(osim_from_model(model()), "export.osim"));
  std::set<std::string> allowed_shapes;
  for (const std::string& p : ours) {
    if (p.find("/attached_geometry/Sphere") != std::string::npos || p.find("/attached_geometry/Brick") != std::string::npos ||
        p.find("/attached_geometry/Ellipsoid") != std::string::npos)
      continue;
    EXPECT_TRUE(opensim.contains(p)) << p << " is not an element OpenSim 4 writes";
  }
  for (const char* p : {"/OpenSimDocument/Model/BodySet/objects/Body/mass",
                        "/OpenSimDocument/Model/JointSet/objects/CustomJoint/SpatialTransform/TransformAxis/LinearFunction/coefficients",
                        "/OpenSimDocument/Model/MarkerSet/objects/Marker/location"})
    EXPECT_TRUE(ours.contains(p)) << p;
}

TEST(OsimExport, AModelWithoutOpenSimsSegmentsIsAClearError) {
  ModelSpec spec = default_model_spec();
  for (SegmentSpec& s : spec.segments)
    if (s.name == "thigh_r") s.name = "femur_r";
  for (JointSpec& j : spec.joints) {
    if (j.parent == "thigh_r") j.parent = "femur_r";
    if (j.child == "thigh_r") j.child = "femur_r";
  }
  for (MarkerSpec& m : spec.markers)
    if (m.segment == "thigh_r") m.segment = "femur_r";
  const BodyModel renamed = BodyModel::compile(spec);
  try {
    (void)osim_from_model(renamed);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("segment thigh_r"));
  }
}

}  // namespace
}  // namespace hdm
