// Which frames force plates cover: a foot in stance (by its events) that no plate carries is named,
// with the share of body weight the plates carry, and the window where every foot in stance is on a
// plate is found.
#include "hdm/dynamics/plate_coverage.h"

#include <gtest/gtest.h>

#include "hdm/model/contact_geometry.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// A plate under one foot of the standing model carrying `newtons` from frame `from` to `to` (exclusive).
ForcePlate plate_under(const BodyModel& m, const Pose& pose, int foot, int frames, int from, int to, double newtons) {
  const SegmentPoses sp = forward_kinematics(m, pose);
  const Vec3 cop = lowest_contact_point(m, sp, foot).point_W;
  ForcePlate p;
  p.type = 0;
  p.rate_hz = 100.0;
  p.force_W.assign(static_cast<std::size_t>(frames), Vec3::Zero());
  p.moment_W.assign(static_cast<std::size_t>(frames), Vec3::Zero());
  p.cop_W.assign(static_cast<std::size_t>(frames), cop);
  p.free_moment_nm.assign(static_cast<std::size_t>(frames), 0.0);
  for (int k = from; k < to; ++k) p.force_W[static_cast<std::size_t>(k)] = Vec3(0.0, 0.0, newtons);
  return p;
}

int foot_index(const BodyModel& m, const std::string& name) {
  for (std::size_t g = 0; g < m.contact_groups().size(); ++g)
    if (m.contact_groups()[g].name == name) return static_cast<int>(g);
  return -1;
}

TEST(PlateCoverage, AFootInStanceWithoutAPlateIsNamedAndTheCoveredWindowFound) {
  const BodyModel& m = model();
  const int frames = 101;
  const PoseTrack track = test::track_of(std::vector<Pose>(frames, reference_pose(m)), 100.0);
  const int left = foot_index(m, "foot_l"), right = foot_index(m, "foot_r");
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  // Both feet down the whole trial (an off at the end opens each stance from the start).
  const std::vector<Event> events{{"Foot Off", "Left", 0.999}, {"Foot Off", "Right", 0.999}};
  const auto stance = stance_from_events(m, track, frames - 1, events);
  ASSERT_EQ(stance.size(), m.contact_groups().size());
  EXPECT_EQ(stance[static_cast<std::size_t>(left)][0], 1);
  EXPECT_EQ(stance[static_cast<std::size_t>(right)][98], 1);
  // The left foot on a plate throughout; the right foot's plate only from frame 40 to 80.
  const double weight = m.total_mass_kg() * 9.81;
  const std::vector<ForcePlate> plates{plate_under(m, track.poses[0], left, frames, 0, frames, 0.5 * weight),
                                       plate_under(m, track.poses[0], right, frames, 40, 80, 0.5 * weight)};
  Diagnostics used, compared;
  const PlateCoverage c = plate_coverage(m, track, plates, stance, weight, true, used);
  ASSERT_TRUE(c.window_s.has_value());
  EXPECT_EQ(c.window_first, 40);
  EXPECT_EQ(c.window_last, 79);
  EXPECT_NEAR((*c.window_s)[0], 0.40, 1e-9);
  EXPECT_NEAR((*c.window_s)[1], 0.79, 1e-9);
  EXPECT_EQ(c.uncovered_steps.size(), 60u);
  EXPECT_NEAR(c.plates_share_of_weight_uncovered, 0.5, 1e-9);
  EXPECT_NEAR(c.plates_share_of_weight, (0.5 * 60 + 1.0 * 40) / 100.0, 1e-9);
  bool warned = false;
  for (const auto& d : used.items())
    warned = warned || (d.code == "plates.foot_missed" && d.severity == Severity::kWarning &&
                        d.message.find("0-39") != std::string::npos && d.message.find("50%") != std::string::npos);
  EXPECT_TRUE(warned) << used.items().front().message;
  // Plates only compared: the same finding, as a note.
  plate_coverage(m, track, plates, stance, weight, false, compared);
  ASSERT_FALSE(compared.items().empty());
  EXPECT_EQ(compared.items().front().severity, Severity::kInfo);

  // Both plates throughout: covered everywhere, nothing said.
  const std::vector<ForcePlate> full{plates[0], plate_under(m, track.poses[0], right, frames, 0, frames, 0.5 * weight)};
  Diagnostics quiet;
  const PlateCoverage all = plate_coverage(m, track, full, stance, weight, true, quiet);
  EXPECT_TRUE(all.uncovered_steps.empty());
  EXPECT_EQ(all.window_first, 0);
  EXPECT_EQ(all.window_last, frames - 2);
  EXPECT_TRUE(quiet.items().empty());
}

TEST(PlateCoverage, StanceRunsFromEachStrikeToTheNextOffOfThatFoot) {
  const BodyModel& m = model();
  const PoseTrack track = test::track_of(std::vector<Pose>(201, reference_pose(m)), 100.0);
  const int left = foot_index(m, "foot_l");
  const std::vector<Event> events{{"Foot Strike", "Left", 0.20}, {"Foot Off", "Left", 0.80}, {"Foot Strike", "Left", 1.50}};
  const auto stance = stance_from_events(m, track, 200, events);
  const auto& s = stance[static_cast<std::size_t>(left)];
  EXPECT_EQ(s[19], 0);
  EXPECT_EQ(s[20], 1);
  EXPECT_EQ(s[79], 1);
  EXPECT_EQ(s[80], 0);
  EXPECT_EQ(s[149], 0);
  EXPECT_EQ(s[150], 1);
  EXPECT_EQ(s[199], 1);
}

}  // namespace
}  // namespace hdm
