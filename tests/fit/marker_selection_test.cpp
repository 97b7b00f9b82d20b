#include "hdm/fit/marker_selection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hdm/core/error.h"
#include "hdm/model/default_model.h"

namespace hdm {
namespace {

std::vector<std::string> names(const BodyModel& m, const std::vector<int>& idx) {
  std::vector<std::string> out;
  for (int i : idx) out.push_back(m.markers()[static_cast<std::size_t>(i)].name);
  return out;
}

TEST(MarkerSelection, GroupsAndNames) {
  const BodyModel m = BodyModel::compile(default_model_spec());
  using ::testing::UnorderedElementsAre;
  EXPECT_THAT(names(m, select_markers(m, {"head"})), UnorderedElementsAre("LFHD", "RFHD", "LBHD", "RBHD"));
  EXPECT_EQ(select_markers(m, {"hands"}).size(), 6u);
  EXPECT_EQ(select_markers(m, {"feet"}).size(), 8u);
  EXPECT_EQ(select_markers(m, {"head,hands,feet"}).size(), 18u);
  EXPECT_EQ(select_markers(m, {"all"}).size(), 41u);
  EXPECT_EQ(select_markers(m, {"head", "C7", "head"}).size(), 5u);  // no duplicates
  EXPECT_EQ(select_markers(m, {"left"}).size(), 14u);  // head and pelvis markers sit on central segments
  EXPECT_THAT(split_list(" a, b ,,c"), ::testing::ElementsAre("a", "b", "c"));
  try {
    (void)select_markers(m, {"head,handz"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'handz' is neither a marker"));
  }
}

}  // namespace
}  // namespace hdm
