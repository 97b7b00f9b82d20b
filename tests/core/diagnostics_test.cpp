// Diagnostics: warnings grouped by code, most doubtful first, and the console digest built on them.
#include "hdm/core/diagnostics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hdm {
namespace {

using ::testing::HasSubstr;

TEST(Diagnostics, RankedWarningsPutTheMostDoubtfulFirst) {
  Diagnostics d;
  d.warn("marker_gap", "LASI is missing in 12 frames");
  d.warn("mass_from_volume", "no body mass given");
  d.warn("dof_at_stop", "knee_flexion_l is at a stop");
  d.warn("dof_at_stop", "cervical_flexion is at a stop");
  d.info("gait_events", "a note, never a warning");
  d.warn("something_new", "a code the ranking does not know");
  d.warn("replay.fell", "the replay fell at frame 40");
  d.warn("id.torque_bound", "knee torque above 4 N m/kg");
  const std::vector<WarningGroup> g = ranked_warnings(d);
  ASSERT_EQ(g.size(), 6u);
  const std::vector<std::string> codes{g[0].code, g[1].code, g[2].code, g[3].code, g[4].code, g[5].code};
  EXPECT_EQ(codes, (std::vector<std::string>{"id.torque_bound", "replay.fell", "dof_at_stop", "marker_gap", "mass_from_volume",
                                             "something_new"}));
  EXPECT_EQ(g[2].count, 2u);
  EXPECT_EQ(g[2].first_message, "knee_flexion_l is at a stop");
  const std::string digest = warnings_digest(d, 2, "report.html");
  EXPECT_THAT(digest, HasSubstr("  warning: knee torque above 4 N m/kg\n  warning: the replay fell at frame 40\n"));
  EXPECT_THAT(digest, HasSubstr("5 more warnings: report.html"));
  EXPECT_EQ(warnings_digest(Diagnostics{}, 6, "x"), "");
}

}  // namespace
}  // namespace hdm
