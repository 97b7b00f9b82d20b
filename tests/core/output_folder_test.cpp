// OutputFolder and check_output_files: no input overwritten, the folder replaced whole or not at all.
#include "hdm/core/output_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/manifest.h"
#include "support/test_support.h"

namespace hdm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Entries of `dir` whose name starts with `prefix`.
int count_prefixed(const std::string& dir, const std::string& prefix) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(prefix, 0) == 0;
  return n;
}

// The message of the hdm::Error `f` throws, or "" when it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A pid no process has: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

// One run into `target`: writes `files` (relative path -> text) and commits.
void run_into(const std::string& target, const std::map<std::string, std::string>& files, const std::vector<std::string>& inputs = {}) {
  OutputFolder out(target, inputs, "hdm test");
  for (const auto& [rel, text] : files) {
    fs::create_directories(fs::path(out.path(rel)).parent_path());
    write_text_file(out.path(rel), text);
  }
  out.commit();
}

TEST(OutputFolder, StagesBesideTheTargetAndSwapsItIn) {
  const std::string dir = test::temp_dir("new");
  const std::string target = dir + "/out";
  {
    OutputFolder out(target, {}, "hdm analyze walk.c3d -o out");
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(fs::path(out.staging()).parent_path(), fs::path(dir));
    EXPECT_THAT(fs::path(out.staging()).filename().string(), ::testing::StartsWith("out.hdm-tmp-" + std::to_string(getpid()) + "-"));
    write_text_file(out.path("summary.json"), "{}\n");
    out.commit();
  }
  EXPECT_EQ(read_text_file(target + "/summary.json"), "{}\n");
  const ManifestCheck c = verify_manifest(target);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.manifest.command_line, "hdm analyze walk.c3d -o out");
  ASSERT_EQ(c.manifest.files.size(), 1u);
  EXPECT_EQ(count_prefixed(dir, "out.hdm-tmp-"), 0);
}

TEST(OutputFolder, ARerunLeavesNoStaleFile) {
  const std::string target = test::temp_dir("rerun") + "/out";
  run_into(target, {{"subject.toml", "a"}, {"id/replay.sto", "120 Hz"}, {"summary.json", "1"}});
  run_into(target, {{"summary.json", "2"}});
  EXPECT_FALSE(fs::exists(target + "/subject.toml"));
  EXPECT_FALSE(fs::exists(target + "/id"));
  EXPECT_EQ(read_text_file(target + "/summary.json"), "2");
  EXPECT_TRUE(verify_manifest(target).ok());
}

TEST(OutputFolder, AnAbandonedRunLeavesThePreviousResultWhole) {
  const std::string dir = test::temp_dir("abandon");
  const std::string target = dir + "/out";
  run_into(target, {{"summary.json", "1"}});
  {
    OutputFolder out(target, {});
    write_text_file(out.path("summary.json"), "2");
    write_text_file(out.path("extra.txt"), "2");
  }  // an exception while computing: no commit
  EXPECT_EQ(read_text_file(target + "/summary.json"), "1");
  EXPECT_FALSE(fs::exists(target + "/extra.txt"));
  EXPECT_TRUE(verify_manifest(target).ok());
  EXPECT_EQ(count_prefixed(dir, "out.hdm-tmp-"), 0);
}

TEST(OutputFolder, AnEmptyFolderIsReplaced) {
  const std::string target = test::temp_dir("empty");
  run_into(target, {{"a.txt", "a"}});
  EXPECT_TRUE(verify_manifest(target).ok());
}

TEST(OutputFolder, AFolderHoldingAnInputIsRefused) {
  const std::string dir = test::temp_dir("holds_input");
  test::write_file(dir + "/walk.c3d", "trial");
  const std::string e = error_of([&] { OutputFolder out(dir, {dir + "/walk.c3d"}); });
  EXPECT_THAT(e, HasSubstr("holds the input " + dir + "/walk.c3d"));
  EXPECT_THAT(e, HasSubstr("Choose another output folder"));
  // Also through "..", and through a symlink elsewhere that points into the folder.
  fs::create_directory(dir + "/sub");
  EXPECT_THAT(error_of([&] { OutputFolder out(dir + "/sub/..", {dir + "/walk.c3d"}); }), HasSubstr("holds the input"));
  const std::string other = test::temp_dir("holds_input_link");
  fs::create_symlink(dir + "/walk.c3d", other + "/link.c3d");
  EXPECT_THAT(error_of([&] { OutputFolder out(dir, {other + "/link.c3d"}); }), HasSubstr("holds the input " + other + "/link.c3d"));
  EXPECT_TRUE(fs::exists(dir + "/walk.c3d"));
  EXPECT_EQ(count_prefixed(fs::path(dir).parent_path().string(), fs::path(dir).filename().string() + ".hdm-tmp-"), 0);
}

TEST(OutputFolder, AnInputAsTheFolderIsRefused) {
  const std::string dir = test::temp_dir("is_input");
  test::write_file(dir + "/walk.c3d", "trial");
  EXPECT_THAT(error_of([&] { OutputFolder out(dir + "/walk.c3d", {dir + "/walk.c3d"}); }), HasSubstr("is the input"));
  EXPECT_EQ(read_text_file(dir + "/walk.c3d"), "trial");
}

TEST(OutputFolder, AFolderOfTheUsersOwnDataIsRefused) {
  const std::string dir = test::temp_dir("users");
  test::write_file(dir + "/thesis.tex", "years of work");
  const std::string e = error_of([&] { OutputFolder out(dir, {}); });
  EXPECT_THAT(e, HasSubstr("is not empty and is not an hdm output"));
  EXPECT_THAT(e, HasSubstr("choose a new or empty folder"));
  EXPECT_EQ(read_text_file(dir + "/thesis.tex"), "years of work");
}

TEST(OutputFolder, AnOutputWithAFileAddedAfterTheRunIsRefused) {
  const std::string target = test::temp_dir("added") + "/out";
  run_into(target, {{"summary.json", "1"}});
  test::write_file(target + "/notes.txt", "mine");
  const std::string e = error_of([&] { OutputFolder out(target, {}); });
  EXPECT_THAT(e, HasSubstr("did not write (notes.txt)"));
  EXPECT_EQ(read_text_file(target + "/notes.txt"), "mine");
}

TEST(OutputFolder, AFileAsTheFolderIsRefused) {
  const std::string dir = test::temp_dir("file");
  test::write_file(dir + "/out", "x");
  EXPECT_THAT(error_of([&] { OutputFolder out(dir + "/out", {}); }), HasSubstr("exists and is not a folder"));
}

TEST(OutputFolder, AnUnwritableParentFailsAtOnce) {
  // /sys refuses new entries even to root, where a chmod-ed folder would not.
  if (!fs::is_directory("/sys")) GTEST_SKIP() << "no /sys to stand for an unwritable folder";
  const std::string e = error_of([] { OutputFolder out("/sys/hdm-test-out", {}); });
  EXPECT_THAT(e, HasSubstr("/sys/hdm-test-out: cannot write in the folder /sys"));
  const std::string dir = test::temp_dir("parent_file");
  test::write_file(dir + "/file", "x");
  EXPECT_THAT(error_of([&] { OutputFolder out(dir + "/file/out", {}); }), HasSubstr("is not a folder"));
}

TEST(OutputFolder, ALeftoverStagingFolderOfAGoneProcessIsRemoved) {
  const std::string dir = test::temp_dir("stale");
  const std::string stale = dir + "/out.hdm-tmp-" + std::to_string(dead_pid()) + "-abcdef";
  const std::string alive = dir + "/out.hdm-tmp-" + std::to_string(getppid()) + "-abcdef";
  fs::create_directories(stale + "/id");
  test::write_file(stale + "/id/replay.sto", "old");
  fs::create_directories(alive);
  run_into(dir + "/out", {{"a.txt", "a"}});
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(alive));  // another run, still going
}

TEST(OutputFolder, TheSignalCleanupRemovesTheStagingFolder) {
  const std::string dir = test::temp_dir("signal");
  run_into(dir + "/out", {{"a.txt", "1"}});
  OutputFolder out(dir + "/out", {});
  fs::create_directories(out.path("id/deeper"));
  write_text_file(out.path("id/deeper/b.txt"), "2");
  write_text_file(out.path("c.txt"), "2");
  remove_staging_on_signal();
  EXPECT_FALSE(fs::exists(out.staging()));
  EXPECT_EQ(read_text_file(dir + "/out/a.txt"), "1");
  EXPECT_TRUE(verify_manifest(dir + "/out").ok());
}

TEST(CheckNotAnInput, TheSameFileByAnyNameIsFound) {
  const std::string dir = test::temp_dir("names");
  test::write_file(dir + "/x.c3d", "trial");
  fs::create_symlink(dir + "/x.c3d", dir + "/link.c3d");
  fs::create_hard_link(dir + "/x.c3d", dir + "/hard.c3d");
  for (const std::string& out : {dir + "/x.c3d", dir + "/./x.c3d", dir + "/link.c3d", dir + "/hard.c3d"})
    EXPECT_THAT(error_of([&] { check_not_an_input(out, {dir + "/x.c3d"}); }), HasSubstr("is the input " + dir + "/x.c3d")) << out;
  EXPECT_EQ(error_of([&] { check_not_an_input(dir + "/y.c3d", {dir + "/x.c3d", "", "cmu41"}); }), "");
}

TEST(CheckOutputFiles, RefusesFoldersAndSpecialFiles) {
  const std::string dir = test::temp_dir("special");
  fs::create_directory(dir + "/a.toml");
  EXPECT_THAT(error_of([&] { check_output_files({dir + "/a.toml"}, {}); }), HasSubstr("is a folder"));
  ASSERT_EQ(mkfifo((dir + "/pipe.c3d").c_str(), 0600), 0);
  EXPECT_THAT(error_of([&] { check_output_files({dir + "/pipe.c3d"}, {}); }), HasSubstr("not a regular file"));
  if (fs::is_directory("/sys"))
    EXPECT_THAT(error_of([] { check_output_files({"/sys/hdm-test.toml"}, {}); }), HasSubstr("cannot write in the folder /sys"));
}

TEST(CheckOutputFiles, MakesTheFolderAndRemovesATemporaryAKilledRunLeft) {
  const std::string dir = test::temp_dir("files");
  const std::string left = dir + "/new/" + temporary_file_prefix("a.c3d") + std::to_string(dead_pid()) + "-0123456789";
  fs::create_directories(dir + "/new");
  test::write_file(left, "half");
  check_output_files({dir + "/new/a.c3d", dir + "/newer/b.c3d"}, {});
  EXPECT_FALSE(fs::exists(left));
  EXPECT_TRUE(fs::is_directory(dir + "/newer"));
  EXPECT_TRUE(fs::is_empty(dir + "/new"));
}

}  // namespace
}  // namespace hdm
