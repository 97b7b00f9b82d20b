#include "hdm/model/model_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "hdm/core/error.h"
#include "hdm/model/body_model.h"
#include "hdm/model/default_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void expect_same_spec(const ModelSpec& a, const ModelSpec& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mass_model, b.mass_model);
  EXPECT_EQ(a.subject.mass_kg, b.subject.mass_kg);
  EXPECT_EQ(a.subject.height_m, b.subject.height_m);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const auto &x = a.segments[i], &y = b.segments[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.shape.type, y.shape.type);
    EXPECT_EQ(x.shape.radius_m, y.shape.radius_m);
    EXPECT_EQ(x.shape.length_m, y.shape.length_m);
    EXPECT_EQ(x.shape.axis, y.shape.axis);
    EXPECT_EQ(x.shape.size_m, y.shape.size_m);
    EXPECT_EQ(x.density_kg_m3, y.density_kg_m3);
    EXPECT_EQ(x.mass_kg, y.mass_kg);
    EXPECT_EQ(x.mass_fraction, y.mass_fraction);
    EXPECT_EQ(x.contact_group, y.contact_group);
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const auto &x = a.joints[i], &y = b.joints[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.child, y.child);
    EXPECT_EQ(x.anchor_parent_m, y.anchor_parent_m);
    EXPECT_EQ(x.anchor_child_m, y.anchor_child_m);
    ASSERT_EQ(x.dofs.size(), y.dofs.size());
    for (std::size_t k = 0; k < x.dofs.size(); ++k) {
      EXPECT_EQ(x.dofs[k].name, y.dofs[k].name);
      EXPECT_EQ(x.dofs[k].axis, y.dofs[k].axis);
      EXPECT_EQ(x.dofs[k].lo_deg, y.dofs[k].lo_deg);
      EXPECT_EQ(x.dofs[k].hi_deg, y.dofs[k].hi_deg);
      EXPECT_EQ(x.dofs[k].preferred_deg, y.dofs[k].preferred_deg);
    }
  }
  ASSERT_EQ(a.markers.size(), b.markers.size());
  for (std::size_t i = 0; i < a.markers.size(); ++i) {
    EXPECT_EQ(a.markers[i].name, b.markers[i].name);
    EXPECT_EQ(a.markers[i].segment, b.markers[i].segment);
    EXPECT_EQ(a.markers[i].offset_m, b.markers[i].offset_m);
  }
}

TEST(ModelFile, SaveThenLoadGivesAnIdenticalModel) {
  ModelSpec spec = default_model_spec();
  spec.subject.mass_kg = 72.35;
  spec.subject.height_m = 1.7712;
  spec.segments[4].mass_kg = 4.123456789012345;
  spec.joints[2].dofs[0].preferred_deg = 1.0 / 3.0;
  spec.markers[5].offset_m = Vec3(0.1 + 0.2, -1e-17, 0.0123456789);
  const std::string dir = test::temp_dir("roundtrip");
  const std::string path = dir + "/model.toml";
  write_model_file(spec, path);
  const ModelSpec back = read_model_file(path);
  expect_same_spec(spec, back);
  EXPECT_EQ(format_model(spec), format_model(back));
  const BodyModel a = BodyModel::compile(spec), b = BodyModel::compile(back);
  EXPECT_EQ(a.total_mass_kg(), b.total_mass_kg());
  for (std::size_t i = 0; i < a.segments().size(); ++i) EXPECT_EQ(a.segments()[i].mass.inertia_kg_m2, b.segments()[i].mass.inertia_kg_m2);
}

const char* kMinimal = R"(format = "hdm-model"
version = 1
name = "two"

[[segments]]
name = "a"
shape = "sphere"
radius_m = 0.1

[[segments]]
name = "b"
shape = "box"
size_m = [0.1, 0.1, 0.2]

[[joints]]
name = "j"
type = "hinge"
parent = "a"
child = "b"
anchor_parent_m = [0, 0, -0.1]
anchor_child_m = [0, 0, 0.1]
dofs = [ { name = "j_flexion", axis = [1, 0, 0], limits_deg = [-10, 20] } ]
)";

TEST(ModelFile, MinimalModelCompiles) {
  const BodyModel m = BodyModel::compile(parse_model(kMinimal, "two.toml"));
  EXPECT_EQ(m.dof_count(), 1);
  EXPECT_EQ(m.segments().size(), 2u);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(ModelFile, StrictErrorsNameFileAndLine) {
  auto parse = [](const std::string& text) { return error_of([&] { (void)parse_model(text, "bad.toml"); }); };
  EXPECT_THAT(parse(replace(kMinimal, "radius_m = 0.1\n", "radius_m = 0.1\ncolour = \"red\"\n")),
              HasSubstr("bad.toml:9: segment 'a': unknown key 'colour'"));
  EXPECT_THAT(parse(replace(kMinimal, "radius_m = 0.1", "radius_m = \"big\"")), HasSubstr("bad.toml:8: segment 'a': key 'radius_m' must be a number, got a string"));
  EXPECT_THAT(parse(replace(kMinimal, "limits_deg = [-10, 20]", "limits_deg = [20, -10]")),
              HasSubstr("bad.toml:22: joint 'j', dof 'j_flexion': key 'limits_deg' has lower limit 20 above upper limit -10"));
  EXPECT_THAT(parse(replace(kMinimal, "version = 1", "version = 7")), HasSubstr("bad.toml:2: key 'version' is 7"));
  EXPECT_THAT(parse(replace(kMinimal, "shape = \"box\"", "shape = \"cube\"")), HasSubstr("bad.toml:12: segment 'b': key 'shape' must be"));
  EXPECT_THAT(parse(replace(kMinimal, "size_m = [0.1, 0.1, 0.2]", "size_m = [0.1, 0.1]")), HasSubstr("bad.toml:13"));
  EXPECT_THAT(parse(replace(kMinimal, "name = \"j\"", "name = \"j\n")), HasSubstr("bad.toml:16:"));  // TOML syntax error
  EXPECT_THAT(parse(replace(kMinimal, "anchor_child_m = [0, 0, 0.1]\n", "")), HasSubstr("bad.toml:15: joint 'j': missing required key 'anchor_child_m'"));
  EXPECT_THAT(parse(replace(kMinimal, "format = \"hdm-model\"", "format = \"hdm-markerset\"")), HasSubstr("but this reader expects 'hdm-model'"));
  // Errors found when compiling still carry the line of the element.
  const std::string missing = error_of([] { (void)BodyModel::compile(parse_model(replace(kMinimal, "parent = \"a\"", "parent = \"c\""), "bad.toml")); });
  EXPECT_THAT(missing, HasSubstr("bad.toml:15: joint 'j' names parent segment 'c', which is not defined (segments: a, b)"));
}

TEST(ModelFile, MissingFileIsAnError) {
  EXPECT_THAT(error_of([] { (void)read_model_file("/nonexistent/model.toml"); }), HasSubstr("/nonexistent/model.toml: cannot open"));
}

TEST(MarkerSet, BuiltinCmu41) {
  const MarkerSet set = load_markerset("cmu41");
  EXPECT_EQ(set.markers.size(), 41u);
  EXPECT_EQ(set.name, "cmu41");
  EXPECT_THAT(builtin_markersets(), ::testing::Contains("cmu41"));
}

TEST(MarkerSet, FileRoundTripAndErrors) {
  MarkerSet set;
  set.name = "lab";
  set.description = "two markers";
  set.markers.push_back({"R.ASIS", "pelvis", Vec3(0.11, 0.085, 0.03), {}});
  set.markers.push_back({"L.Heel", "heel_l", Vec3(0, -0.065, 0.01), {}});
  const std::string path = test::temp_dir("markerset") + "/lab.toml";
  std::ofstream(path) << format_markerset(set);
  const MarkerSet back = load_markerset(path);
  ASSERT_EQ(back.markers.size(), 2u);
  EXPECT_EQ(back.markers[0].name, "R.ASIS");
  EXPECT_EQ(back.markers[1].offset_m, set.markers[1].offset_m);
  // A marker set whose segment the model lacks fails to compile with the marker's line.
  ModelSpec spec = with_markers(default_model_spec(), back.markers);
  spec.markers[1].segment = "foot_l";
  EXPECT_THAT(error_of([&] { (void)BodyModel::compile(spec); }), HasSubstr("marker 'L.Heel' sits on segment 'foot_l'"));
  EXPECT_THAT(error_of([] { (void)load_markerset("no-such-set"); }), HasSubstr("no built-in marker set of that name (built-in: cmu41"));
}

// [[joint_centres]] (docs/model-format.md): parsed, written back, put on a model with its set, and checked
// against the model's joints and the set's markers with the file and line.
TEST(MarkerSet, JointCentreRules) {
  const std::string text = R"(format = "hdm-markerset"
version = 1
name = "lab"

[[markers]]
name = "R.Knee.Lat"
segment = "thigh_r"
offset_m = [0.07, 0.0, -0.21]

[[markers]]
name = "R.Knee.Med"
segment = "thigh_r"
offset_m = [-0.05, 0.0, -0.21]

[[markers]]
name = "LASI"
segment = "pelvis"
offset_m = [-0.125, 0.085, 0.03]

[[markers]]
name = "RASI"
segment = "pelvis"
offset_m = [0.125, 0.085, 0.03]

[[markers]]
name = "SACR"
segment = "pelvis"
offset_m = [0.0, -0.09, 0.03]

[[joint_centres]]
joint = "knee_r"
rule = "midpoint"
markers = ["R.Knee.Lat", "R.Knee.Med"]

[[joint_centres]]
joint = "hip_r"
rule = "harrington"
markers = ["LASI", "RASI", "SACR"]
sigma_m = 0.008

[[joint_centres]]
joint = "ankle_r"
rule = "marker"
markers = ["RTIO"]
)";
  const MarkerSet set = parse_markerset(text, "lab.toml");
  ASSERT_EQ(set.joint_centres.size(), 3u);
  EXPECT_EQ(set.joint_centres[0].joint, "knee_r");
  EXPECT_EQ(set.joint_centres[0].rule, JointCentreRule::kMidpoint);
  EXPECT_EQ(set.joint_centres[1].rule, JointCentreRule::kHarrington);
  EXPECT_EQ(set.joint_centres[1].sigma_m, 0.008);
  EXPECT_EQ(set.joint_centres[2].markers, std::vector<std::string>{"RTIO"});  // a virtual marker, not one of the set's
  const MarkerSet back = parse_markerset(format_markerset(set), "back.toml");
  ASSERT_EQ(back.joint_centres.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.joint_centres[i].joint, set.joint_centres[i].joint);
    EXPECT_EQ(back.joint_centres[i].rule, set.joint_centres[i].rule);
    EXPECT_EQ(back.joint_centres[i].markers, set.joint_centres[i].markers);
    EXPECT_EQ(back.joint_centres[i].sigma_m, set.joint_centres[i].sigma_m);
  }
  // On the model: compiled with their joints, sides and default sigmas; a model file keeps them.
  ModelSpec spec = default_model_spec();
  apply_markerset(spec, set);
  const BodyModel m = BodyModel::compile(spec);
  ASSERT_EQ(m.joint_centres().size(), 3u);
  EXPECT_EQ(m.joints()[static_cast<std::size_t>(m.joint_centres()[0].joint)].name, "knee_r");
  EXPECT_EQ(m.joint_centres()[0].sigma_m, default_sigma_m(JointCentreRule::kMidpoint));
  EXPECT_EQ(m.joint_centres()[1].side, 1.0);
  EXPECT_EQ(m.joint_centres()[1].sigma_m, 0.008);
  EXPECT_EQ(parse_model(format_model(spec), "subject.toml").joint_centres.size(), 3u);

  // Errors name the file, the line and the entry.
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_THAT(error_of([&] { (void)parse_markerset(with("R.Knee.Med\"]", "R.Knee.Mid\"]"), "lab.toml"); }),
              HasSubstr("lab.toml:30: joint centre 'knee_r' (midpoint): marker 'R.Knee.Mid' is not in this set's [[markers]]"));
  EXPECT_THAT(error_of([&] { (void)parse_markerset(with("rule = \"midpoint\"", "rule = \"centre\""), "lab.toml"); }),
              HasSubstr("lab.toml:32: joint centre 'knee_r': key 'rule' must be \"midpoint\", \"marker\", \"harrington\" or \"bell\""));
  const auto compile_error = [&](const std::string& t) {
    ModelSpec sp = default_model_spec();
    apply_markerset(sp, parse_markerset(t, "lab.toml"));
    return error_of([&] { (void)BodyModel::compile(sp); });
  };
  EXPECT_THAT(compile_error(with("joint = \"knee_r\"", "joint = \"kne_r\"")),
              HasSubstr("lab.toml:30: joint centre 'kne_r' (midpoint): the model has no joint 'kne_r' (joints: sacral"));
  EXPECT_THAT(compile_error(with("markers = [\"R.Knee.Lat\", \"R.Knee.Med\"]", "markers = [\"R.Knee.Lat\"]")),
              HasSubstr("lab.toml:30: joint centre 'knee_r' (midpoint): name two markers (lateral and medial), got 1"));
  EXPECT_THAT(compile_error(with("[\"LASI\", \"RASI\", \"SACR\"]", "[\"LASI\", \"R.Knee.Lat\", \"SACR\"]")),
              HasSubstr("marker 'R.Knee.Lat' sits on segment 'thigh_r', not on the joint's parent 'pelvis'"));
  EXPECT_THAT(compile_error(with("joint = \"ankle_r\"", "joint = \"knee_r\"")),
              HasSubstr("joint centre 'knee_r': the joint has two joint-centre rules; keep one"));
}

// The built-in sets' rules compile on the default model.
TEST(MarkerSet, BuiltinJointCentreRulesCompile) {
  for (const std::string& name : builtin_markersets()) {
    ModelSpec spec = default_model_spec();
    apply_markerset(spec, load_markerset(name));
    const BodyModel m = BodyModel::compile(spec);
    if (name == "opensim-gait2354") {
      EXPECT_EQ(m.joint_centres().size(), 6u);
    }
    if (name == "plug-in-gait") {
      EXPECT_EQ(m.joint_centres().size(), 6u);
    }
  }
}

}  // namespace
}  // namespace hdm
