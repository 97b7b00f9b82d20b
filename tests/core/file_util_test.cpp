// write_text_file: whole files only, a fresh temporary name, no symlink followed.
#include "hdm/core/file_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "hdm/core/error.h"
#include "support/test_support.h"

namespace hdm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(WriteTextFile, WritesAndReplacesTheWholeFileLeavingNoTemporary) {
  const std::string dir = test::temp_dir("write");
  write_text_file(dir + "/a.txt", "first, the longer text");
  write_text_file(dir + "/a.txt", "second");
  EXPECT_EQ(read_text_file(dir + "/a.txt"), "second");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"a.txt"});
}

// The old writer opened "<path>.tmp" and followed a symlink planted there, overwriting its target.
TEST(WriteTextFile, APlantedTmpSymlinkIsNotWrittenThrough) {
  const std::string dir = test::temp_dir("planted");
  test::write_file(dir + "/victim.txt", "keep me");
  fs::create_symlink(dir + "/victim.txt", dir + "/summary.json.tmp");
  write_text_file(dir + "/summary.json", "{}\n");
  EXPECT_EQ(read_text_file(dir + "/victim.txt"), "keep me");
  EXPECT_EQ(read_text_file(dir + "/summary.json"), "{}\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir + "/summary.json.tmp")));
}

// A symlink at the path itself is replaced by the new file; its target is left alone.
TEST(WriteTextFile, ASymlinkAtThePathIsReplacedNotFollowed) {
  const std::string dir = test::temp_dir("link");
  test::write_file(dir + "/victim.txt", "keep me");
  fs::create_symlink(dir + "/victim.txt", dir + "/out.txt");
  write_text_file(dir + "/out.txt", "new");
  EXPECT_EQ(read_text_file(dir + "/victim.txt"), "keep me");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir + "/out.txt")));
  EXPECT_EQ(read_text_file(dir + "/out.txt"), "new");
}

TEST(WriteTextFile, AMissingFolderFailsNamingThePath) {
  const std::string dir = test::temp_dir("missing");
  try {
    write_text_file(dir + "/no/such/a.txt", "x");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir + "/no/such/a.txt"));
    EXPECT_THAT(e.what(), HasSubstr("cannot open for writing"));
  }
}

TEST(WriteTextFile, AFolderAtThePathFailsAndLeavesNoTemporary) {
  const std::string dir = test::temp_dir("folder");
  fs::create_directory(dir + "/a.txt");
  try {
    write_text_file(dir + "/a.txt", "x");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("a folder has that name"));
  }
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"a.txt"});
  EXPECT_TRUE(fs::is_empty(dir + "/a.txt"));
}

TEST(WriteTextFile, TemporaryNamesAreFreshEachTime) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string s = random_name_part(10);
    ASSERT_EQ(s.size(), 10u);
    EXPECT_EQ(s.find_first_not_of("0123456789abcdefghijklmnopqrstuvwxyz"), std::string::npos) << s;
    seen.insert(s);
  }
  EXPECT_EQ(seen.size(), 100u);
  EXPECT_EQ(temporary_file_prefix("summary.json"), ".summary.json.hdm-");
}

}  // namespace
}  // namespace hdm
